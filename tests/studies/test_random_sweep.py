"""Sweep files of seeded draws (`studies.random_sweep`): jobs, success rates with their Wilson
interval, bad files; the jam rates in the cell (docs/jamming.md, slow)."""

import json
import math

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import run_scenario, theory
from screwbench.cli import main
from screwbench.jobs import Job, run_jobs
from screwbench.scenario import load_scenario
from screwbench.studies import random_sweep
from screwbench.studies.random_sweep import (
    load_sweep_file,
    random_jobs,
    row_passed_through,
    success_rates,
)

SWEEP = SCENARIOS / "jam_rate.yaml"
PEG_RADIUS_M = 14.98e-3
# r/h = 1 is below Eq. 32's 1.02 for k_f = 0.7: the scenario says so, as it should.
pytestmark = pytest.mark.filterwarnings("ignore:.*Eq. 32:UserWarning")


def _quadrangles(mu: float, depth_mm: float) -> tuple:
    """(linear, screw at r/h = 1) quadrangles of Eq. 21-25 at the tip's depth below the mouth."""
    return theory.jamming_quadrangles(mu, 1e-3 * depth_mm, PEG_RADIUS_M, 1.0)


def test_a_tilt_that_jams_linear_insertion_makes_the_driven_screw_slip_in_the_grasp():
    """1.4 deg of hole tilt: linear and Eq. 42 on the achieved dz both stall at the entry wedge
    (~1.7 mm); the driven screw keeps turning the wedged peg until the grasp's friction torque,
    then the peg turns in the fingers: M_z stays at the grasp's limit (with the sensor's noise)
    instead of winding up to the sensor's 15 N m, and the run is a jam, not an abort."""
    spec = load_sweep_file(SWEEP)
    draw = [
        "misalignment.hole_tilt_deg=1.4",
        "misalignment.hole_tilt_azimuth_deg=40",
        "cell.friction=0.15",
    ]
    results = {
        name: run_scenario(load_scenario(spec.scenario, spec.overrides + draw + extra))
        for name, extra in spec.strategies.items()
    }
    for name in ("linear", "eq42_actual"):
        r = results[name]
        assert r.status == "jammed" and r.summary.depth_reached_mm < 3.0, (name, r.reason)
    screw = results["screw"]
    limit = screw.cell.config.tool.grip_torque_nm
    assert screw.status == "jammed" and screw.summary.depth_reached_mm < 3.0, screw.reason
    assert screw.summary.max_abs_grip_slip_deg > 0.5  # the peg turned in the fingers
    assert screw.summary.max_abs_mz_nm < limit + 0.2  # (sensor noise and sampling)


@pytest.mark.slow
def test_eq42_inserts_as_often_as_linear_and_the_driven_screw_slips_instead_of_aborting(tmp_path):
    spec = load_sweep_file(SWEEP)
    rows = run_jobs(spec.scenario, random_jobs(spec), tmp_path, writers=None)
    assert len(rows) == 450 and not [r for r in rows if r["status"] == "failed"]
    rates = success_rates(rows, spec.levels["key"], np.asarray(spec.levels["edges"]))
    for lin, eq42 in zip(rates["linear"], rates["eq42_actual"], strict=True):
        assert eq42["success_rate"] >= lin["success_rate"], (lin, eq42)
    # The driven screw that winds a wedged peg slips in the grasp (M_z held at the grasp's
    # friction torque) instead of reaching the sensor's 15 N m: no valid run stops on M_z.
    # The mouth's finer step resolves the chamfer crossings (448 of 450 valid; 406 at a uniform
    # 0.5 ms, docs/jamming.md).
    valid = [r for r in rows if not row_passed_through(r)]
    assert len(valid) >= 0.98 * len(rows)
    assert len([r for r in valid if r["status"] == "aborted"]) <= 0.01 * len(valid)
    assert max(r["max_abs_mz_nm"] for r in valid) < 0.9 + 0.3
    # Inserted runs with a window F_z above the noise (|F_z| >= 1 N: with this study's fast
    # rotational admittance most insert at 0.4-1.4 N) lie inside their quadrangle (Eq. 21-25).
    for r in valid:
        if r["status"] == "inserted" and abs(r["mean_fz_window_n"]) >= 1.0:
            linear_quad, screw_quad = _quadrangles(r["cell.friction"], r["jam_depth_from_mouth_mm"])
            quad = linear_quad if r["variant"] == "linear" else screw_quad
            assert quad.contains(r["jam_fx_over_fz"], r["jam_my_over_rfz"]), r["name"]


@pytest.mark.slow
def test_the_jam_boundary_with_eq42_on_the_achieved_dz(tmp_path):
    """One azimuth (40 deg), mu = 0.15, hole tilt 0.6-2.0 deg in 0.2 deg steps, Eq. 42 on the
    achieved dz: measured, the largest tilt inserted is 1.0 deg for linear and every r/h (Eq.
    9's mu / mu_a would move it by 1.12, 1.41, 2.24); every tilt below it inserts too. (r/h 2
    inserted at 1.2 deg while the coarse step's contact was 4.6 times Hertz's stiffness; at
    Hertz's, `cell.row_factor`, it jams at 3.0 mm there, as at a uniform 0.125 ms step.)"""
    spec = load_sweep_file(SWEEP)
    tilts = np.round(np.arange(0.6, 2.01, 0.2), 2)
    draw = ["misalignment.hole_tilt_azimuth_deg=40", "cell.friction=0.15"]
    jobs = []
    for k in (0.0, 0.5, 1.0, 2.0):
        strategy = (
            ["controller.strategy=linear"]
            if k == 0
            else [
                "controller.strategy=screw",
                f"controller.r_over_h={k}",
                "controller.screw_increment=actual",
            ]
        )
        for tilt in tilts:
            overrides = spec.overrides + draw + [f"misalignment.hole_tilt_deg={tilt}"] + strategy
            jobs.append(Job(f"k{k}_tilt{tilt}", tuple(overrides), {"k": k, "tilt": tilt}))
    rows = run_jobs(spec.scenario, jobs, tmp_path, writers=None)
    boundary = {}
    for k in (0.0, 0.5, 1.0, 2.0):
        own = sorted((r for r in rows if r["k"] == k), key=lambda r: r["tilt"])
        inserted = [r["status"] == "inserted" for r in own]
        n = inserted.index(False) if False in inserted else len(inserted)
        assert not any(inserted[n:]), (k, inserted)  # no insertion above the first jam
        boundary[k] = tilts[n - 1] if n else 0.0
    assert boundary[0.0] == 1.0, boundary
    assert boundary[0.0] <= boundary[0.5] <= boundary[1.0] <= boundary[2.0], boundary


SCENARIO = SCENARIOS / "clearance_linear.yaml"


def test_random_jobs_are_seeded_and_the_cli_reports_success_rates(tmp_path):
    sweep_file = tmp_path / "jam.yaml"
    sweep_file.write_text(
        f"scenario: {SCENARIO}\n"
        "samples: 2\nseed: 7\n"
        "set: [run.depth_mm=3, 'run.window_mm=[1,3]']\n"
        "strategies:\n"
        "  linear: [controller.strategy=linear]\n"
        "random:\n  misalignment.hole_tilt_deg: {uniform: [0.1, 0.3]}\n"
        "  misalignment.hole_offset_mm: [{normal: [0, 0.1]}, {uniform: [0.2, 0.3]}]\n"
    )
    spec = random_sweep.load_sweep_file(sweep_file)
    a, b = random_sweep.random_jobs(spec), random_sweep.random_jobs(spec)
    # `set` reaches every job, before the draw and the strategy's own overrides.
    assert all(j.overrides[:2] == ("run.depth_mm=3", "run.window_mm=[1,3]") for j in a)
    assert a[0].overrides[-1] == "controller.strategy=linear"
    # A vector key is drawn per component, set as a list, and tabled as key[0], key[1].
    (offset,) = [o for o in a[0].overrides if o.startswith("misalignment.hole_offset_mm=")]
    x, y = (
        a[0].params["misalignment.hole_offset_mm[0]"],
        a[0].params["misalignment.hole_offset_mm[1]"],
    )
    assert offset == f"misalignment.hole_offset_mm={[x, y]}" and 0.2 <= y <= 0.3
    assert (
        a == b
        and a[0].params["misalignment.hole_tilt_deg"] != a[1].params["misalignment.hole_tilt_deg"]
    )
    assert 0.1 <= a[0].params["misalignment.hole_tilt_deg"] <= 0.3
    assert main(["sweep", str(sweep_file), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    rates = json.loads((tmp_path / "out" / "success_rates.json").read_text())
    # Both runs are binned: as results, or counted apart when their contact passed through a
    # wall (a 0.2-0.3 mm offset crossing the chamfer at 0.5 ms can: docs/jamming.md).
    assert sum(b["runs"] + b["passed_through"] for b in rates["bins"]["linear"]) == 2
    assert (tmp_path / "out" / "success_rate.png").is_file()


def test_bad_sweep_file_is_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        f"scenario: {SCENARIO}\nsamples: 2\nrandom:\n  cell.friction: {{beta: [1, 2]}}\n"
    )
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "random.cell.friction" in err
    bad.write_text(f"scenario: {SCENARIO}\nset: run.depth_mm=3\nrandom: {{}}\n")
    assert main(["sweep", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and ": set" in err and "KEY.PATH=VALUE" in err
    with pytest.raises(SystemExit):
        main(["sweep"])


@pytest.mark.parametrize(
    ("lines", "field"),
    [
        ("set: [run.seed=5]\n", "set: run.seed"),
        ("strategies:\n  linear: [controller.strategy=linear, run.seed=5]\n", "strategies.linear"),
        ("random:\n  run.seed: {uniform: [0, 9]}\n", "random.run.seed"),
    ],
)
def test_a_sweep_files_own_run_seed_is_refused(tmp_path, lines, field):
    """Sample i runs run.seed = i: a seed in `set:` was silently replaced by it, one in a
    strategy replaced it (every sample of that strategy ran one seed)."""
    from screwbench.errors import ConfigError

    bad = tmp_path / "bad.yaml"
    bad.write_text(f"scenario: {SCENARIO}\nsamples: 2\n{lines}")
    with pytest.raises(ConfigError, match="leave run.seed out") as caught:
        load_sweep_file(bad)
    assert f"bad.yaml: {field}" in str(caught.value)


def test_success_rates_carry_the_wilson_interval():
    """8 of 26 inserted: the 95 % Wilson interval in closed form, (p + z^2/2n +- z sqrt(p(1-p)/n
    + z^2/4n^2)) / (1 + z^2/n), z = 1.95996; 0 of n has a lower bound of exactly 0."""
    rows = [
        {
            "variant": "v",
            "x": 0.5,
            "status": "inserted" if i < 8 else "jammed",
            "depth_reached_mm": 1.0,
            "mean_fz_window_n": None,
        }
        for i in range(26)
    ] + [{"variant": "v", "x": 1.5, "status": "jammed", "depth_reached_mm": 1.0}] * 5
    low_bin, high_bin = random_sweep.success_rates(rows, "x", np.array([0.0, 1.0, 2.0]))["v"]
    n, p, z = 26, 8 / 26, 1.959963985
    centre, half = p + z**2 / (2 * n), z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))
    expected = [(centre - half) / (1 + z**2 / n), (centre + half) / (1 + z**2 / n)]
    assert low_bin["success_rate"] == pytest.approx(p)
    assert low_bin["ci95"] == pytest.approx(expected, rel=1e-6)
    assert high_bin["ci95"][0] == 0.0 and 0.4 < high_bin["ci95"][1] < 0.5  # 0 of 5
