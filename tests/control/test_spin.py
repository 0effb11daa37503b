"""The continuous spin (`control.spin`): a helix of constant pitch, Eq. 9 for a twist without
reversals, its accumulated turn, and its rows apart from the screw's at the same r/h."""

from __future__ import annotations

import math

import pytest

from conftest import SCENARIOS
from screwbench import theory
from screwbench.control import SpinTerm
from screwbench.experiments import run_scenario
from screwbench.experiments.clearance import Clearance
from screwbench.scenario import load_scenario
from screwbench.sim.result import Q

# The ideal cell: isotropic friction (Eq. 9 has no lay), the peg centred in the gripper (a
# continuous turn about an offset axis runs out by 2 d, Eq. 27).
IDEAL = ["cell.friction_anisotropy=1.0", "misalignment.draw_peg_offset_mm=null"]


def test_the_spin_turns_dz_over_h_always_the_same_way():
    radius, k = 0.015, 2.0
    spin = SpinTerm(k, radius)
    steps = [spin.rotation(12e-6) for _ in range(1000)]
    assert all(s == pytest.approx(12e-6 * k / radius, rel=1e-12) for s in steps)
    assert spin.turned_rad == pytest.approx(12e-3 * k / radius, rel=1e-9)  # depth / h
    with pytest.raises(ValueError, match="r_over_h"):
        SpinTerm(0.0, radius)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for strategy in ("linear", "screw", "spin"):
        s = load_scenario(
            SCENARIOS / "table5.yaml",
            [*IDEAL, f"controller.strategy={strategy}", "controller.r_over_h=1"],
        )
        out[strategy] = run_scenario(s)
    return out


def test_a_spin_follows_eq9_and_turns_depth_over_h(runs):
    lin, spin = runs["linear"], runs["spin"]
    assert lin.status == spin.status == "inserted" and spin.summary.is_valid
    ratio = spin.summary.mean_fz_window_n / lin.summary.mean_fz_window_n
    assert 100 * ratio == pytest.approx(100 * theory.axial_force_ratio(1.0), abs=3.0)
    # It turns from the mouth on (Eq. 42's start, the same for the spin) by the depth over h.
    q6 = spin.table[:, Q][:, 5]
    cell = spin.cell.config
    travel = spin.summary.depth_reached_mm * 1e-3 + cell.chamfer_depth_m
    h = 0.5 * cell.peg_diameter_m / 1.0
    assert q6[-1] - q6[0] == pytest.approx(travel / h, rel=0.02)
    assert math.degrees(q6[-1] - q6[0]) > 100  # no reversal: the screw's stays within +-2 deg
    assert abs(math.degrees(runs["screw"].table[-1, Q][5] - q6[0])) < 5


def test_spin_rows_stand_apart_from_the_screws_at_the_same_r_over_h(runs):
    rows = Clearance().comparison_rows([r.summary for r in runs.values()])
    assert [(r["strategy"], r["r_over_h"]) for r in rows] == [
        ("linear", 0.0),
        ("screw", 1.0),
        ("spin", 1.0),
    ]
    spin = rows[2]
    assert spin["label"] == "spin r/h 1" and spin["paper_pct"] is None  # the paper never spun
    assert spin["theory_pct"] == pytest.approx(100 * theory.axial_force_ratio(1.0))
