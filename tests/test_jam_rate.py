"""Jam-rate study (slow): screw insertion jams no more often than linear at any misalignment.

scenarios/jam_rate.yaml: 100 seeded draws of hole tilt (0.1-1.5 deg), its azimuth and friction
(0.15 +- 0.02), each inserted linearly and with the screw (r/h = 1): 200 runs.
"""

from pathlib import Path

import numpy as np
import pytest

from screwbench import theory
from screwbench.sweeps import load_sweep_file, random_jobs, run_jobs, success_rates

SWEEP = Path(__file__).parents[1] / "scenarios" / "jam_rate.yaml"


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="measured (200 runs, jammed = under 10 % of v_a for 2 s): 33 vs 33 inserted, screw "
    "38 % vs linear 54 % at 0.5-0.7 deg, ahead at 0.3-0.5 and 0.9-1.1 deg; both stall at the "
    "same entry wedges and Eq. 42 stops turning with the insertion; 1 of 33 inserted linear "
    "runs sits 4 % beyond lambda of the exact quadrangle, all screw runs inside (docs/jamming.md)",
)
def test_screw_success_rate_is_at_least_linear_and_points_sit_in_the_quadrangle(tmp_path):
    spec = load_sweep_file(SWEEP)
    rows = run_jobs(spec.scenario, random_jobs(spec), tmp_path, write_runs=False)
    assert len(rows) >= 200 and not [r for r in rows if r["status"] == "failed"]
    key = spec.levels["key"]
    rates = success_rates(rows, key, np.asarray(spec.levels["edges"]))
    for lin, scr in zip(rates["linear"], rates["screw"], strict=True):
        assert scr["success_rate"] >= lin["success_rate"], (lin, scr)
    # Every inserted run's window wrench lies inside its jamming quadrangle (Eq. 21-25).
    for r in rows:
        if r["status"] != "inserted":
            continue
        mu = r["cell.friction"]
        mu_eff = theory.mu_axial(mu, r["r_over_h"]) if r["strategy"] == "screw" else mu
        quad = theory.JammingQuadrangle(mu_eff, 1e-3 * r["jam_depth_from_mouth_mm"], 14.98e-3)
        assert quad.contains(r["jam_fx_over_fz"], r["jam_my_over_rfz"]), r["name"]
