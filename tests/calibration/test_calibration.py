"""The calibration (`screwbench calibrate`, `calibration`): the intervals against a
closed-form regression, the `calibrated:` draw against its distribution, bad input refused,
and a fit that recovers a hidden friction from a log screwbench wrote."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.calibration import calibrate, synthesize_log
from screwbench.calibration.keys import DEFAULT_FIT, overrides, parse_fit
from screwbench.calibration.outputs import write_calibration
from screwbench.calibration.residual import (
    bin_edges,
    bins_with_free_space,
    depth_bins,
    free_space_span,
    intervals,
)
from screwbench.errors import ConfigError
from screwbench.scenario import load_scenario
from screwbench.scenario.calibrated import apply_calibrated

TABLE5 = SCENARIOS / "table5.yaml"


def test_default_keys_start_at_the_scenario_and_vectors_are_written_whole():
    tree = load_scenario(TABLE5, ["sensor.bias_n=[0.1, 0.2, 0.3]"]).to_dict()
    keys = parse_fit(None, tree)
    assert [k.name for k in keys] == [k for k, _, _ in DEFAULT_FIT]
    assert keys[0].initial == 0.15 and keys[-1].initial == 0.3
    sets = overrides(keys[-2:], [1.5, -2.0], tree)
    assert sets == ["sensor.bias_n=[0.1, 1.5, -2.0]"]
    assert load_scenario(TABLE5, sets).sensor.bias_n == (0.1, 1.5, -2.0)


@pytest.mark.parametrize(
    ("spec", "problem"),
    [
        ("cell.nothing=0:1", "not a key"),
        ("cell.frction", "did you mean 'friction'"),
        ("cell.friction=0.3:0.1", "LO < HI"),
        ("cell.friction=a:b", "LO:HI"),
        ("sensor.bias_n", "is a vector"),
        ("sensor.bias_n[5]=0:1", "no component"),
        ("cell.peg_diameter_mm", "no default bounds"),
        ("robot=0:1", "expected KEY"),
    ],
)
def test_bad_fit_specs_name_the_problem(spec, problem):
    with pytest.raises(ConfigError, match=problem):
        parse_fit([spec], load_scenario(TABLE5).to_dict())


def test_depth_bins_are_the_means_of_the_samples_inside():
    depth = np.array([0.1, 0.4, 0.6, 0.55, 0.9, 1.2])  # 0.55: backed off, still at 0.6
    wrench = np.arange(36.0).reshape(6, 6)
    means, counts = depth_bins(depth, wrench, bin_edges((0.0, 1.0), 0.5))
    assert counts.tolist() == [2, 3]
    np.testing.assert_allclose(means[0], wrench[:2].mean(axis=0))
    np.testing.assert_allclose(means[1], wrench[2:5].mean(axis=0))


def test_the_free_space_bin_is_the_reading_before_the_mouth_or_the_first_contact():
    """A log 2 mm above the mouth down to 10 mm reading a zero of (0.1, -0.2, 0.5) N plus noise
    until a contact at 4 mm (or none): its free-space bin ends 0.25 mm above the mouth (1 mm up)
    or above the contact, whichever is first, and its mean is the zero."""
    rng = np.random.default_rng(2)
    depth = np.linspace(-3.0, 10.0, 1301)
    zero = np.array([0.1, -0.2, 0.5, 0.0, 0.0, 0.0])
    wrench = zero + rng.normal(0.0, 0.02, (depth.size, 6))
    assert free_space_span(depth, wrench, mouth_mm=1.0) == (-3.0, -1.25)
    touching = wrench.copy()
    touching[depth >= -2.0, 2] -= 5.0  # a contact before the mouth (a fixture far off)
    start, end = free_space_span(depth, touching, mouth_mm=1.0)
    assert start == -3.0 and end == pytest.approx(-2.25, abs=0.011)
    means, counts = bins_with_free_space(depth, wrench, bin_edges((1.0, 10.0), 0.5), (-3.0, -1.25))
    assert counts[0] == np.sum(depth < -1.25) and len(means) == 19
    np.testing.assert_allclose(means[0], zero, atol=3 * 0.02 / np.sqrt(counts[0]))
    assert free_space_span(depth[depth > -1.1], wrench[depth > -1.1], mouth_mm=1.0) is None


def test_intervals_cover_a_linear_model_at_their_rate_with_correlated_noise():
    """y = X b + e with AR(1) noise (rho 0.6) along each of 4 sequences of 60: the nominal 95 %
    intervals cover the true b in at least 85 % of 400 draws (measured 88 %: Newey-West's
    small-sample bias, docs/calibration.md), where H^-1 s^2 alone covers 64-67 %."""
    rng = np.random.default_rng(7)
    n, truth, hits = 60, np.array([1.0, -0.5]), np.zeros(2)
    x = np.linspace(0, 1, n)
    design = np.concatenate([np.stack([np.ones(n), x], axis=1)] * 4)
    sequences = [np.arange(i * n, (i + 1) * n) for i in range(4)]
    for _ in range(400):
        noise = np.zeros(4 * n)
        for seq in sequences:
            e = rng.normal(size=n)
            for t in range(1, n):
                e[t] += 0.6 * e[t - 1]
            noise[seq] = e
        y = design @ truth + noise
        fitted = np.linalg.lstsq(design, y, rcond=None)[0]
        found = intervals(design, y - design @ fitted, sequences)
        hits += np.abs(fitted - truth) <= found.half_width
    assert np.all((hits / 400 >= 0.85) & (hits / 400 <= 0.99)), hits / 400


def test_intervals_cover_per_log_offsets_that_only_a_few_runs_measure():
    """y = X b + an offset per sequence (sd 1, what a log's sensor zero does) + white noise;
    the nuisance columns are 4 runs of such offsets: the intercept's nominal 95 % interval
    covers it in at least 93 % of 400 draws (measured 94.8 %; with the residuals' t instead of
    Welch-Satterthwaite's 3-ish degrees of freedom, 92.5 %)."""
    rng = np.random.default_rng(11)
    n, truth = 60, np.array([1.0, -0.5])
    x = np.linspace(0, 1, n)
    design = np.concatenate([np.stack([np.ones(n), x], axis=1)] * 4)
    sequences = [np.arange(i * n, (i + 1) * n) for i in range(4)]

    def offsets() -> np.ndarray:
        return np.concatenate([np.full(n, rng.normal()) for _ in sequences])

    hits = np.zeros(2)
    for _ in range(400):
        y = design @ truth + offsets() + rng.normal(0, 0.1, 4 * n)
        fitted = np.linalg.lstsq(design, y, rcond=None)[0]
        runs = np.stack([offsets() + rng.normal(0, 0.1, 4 * n) for _ in range(4)], axis=1)
        columns = (runs - runs.mean(axis=1, keepdims=True)) / np.sqrt(3.0)
        found = intervals(design, y - design @ fitted, sequences, columns)
        hits += np.abs(fitted - truth) <= found.half_width
    assert 0.93 <= hits[0] / 400 <= 0.99, hits / 400

    # Residuals of zero: the variance is the columns' alone, and its t has their 3 degrees of
    # freedom (the closed form: t_0.975(3) times the shift's standard deviation).
    found = intervals(design, np.zeros(4 * n), sequences, columns)
    shift = np.linalg.pinv(design.T @ design) @ design.T @ columns
    sd = np.sqrt(np.sum(shift**2, axis=1))
    np.testing.assert_allclose(found.half_width, stats.t.ppf(0.975, 3) * sd, rtol=1e-9)


def test_a_parameter_the_residuals_do_not_see_has_no_interval():
    design = np.stack([np.linspace(0, 1, 50), np.zeros(50)], axis=1)
    found = intervals(design, np.random.default_rng(0).normal(size=50), [np.arange(50)])
    assert np.isfinite(found.half_width[0]) and np.isinf(found.half_width[1])


SECTION = {
    "keys": ["cell.friction", "sensor.bias_n[2]"],
    "value": [0.2, 1.0],
    "covariance": [[1e-4, 1.2e-3], [1.2e-3, 4e-2]],  # correlation 0.6
    "bounds": [[0.02, 0.8], [-3.0, 3.0]],
    "draw": True,
}


def test_the_calibrated_section_draws_from_its_distribution():
    draws = []
    for seed in range(400):
        tree, notes = apply_calibrated(
            {"run": {"seed": seed}, "sensor": {"bias_n": [0, 0, 0]}, "calibrated": SECTION}
        )
        draws.append([tree["cell"]["friction"], tree["sensor"]["bias_n"][2]])
        assert notes and "calibrated: drew" in notes[0]
    draws = np.array(draws)
    np.testing.assert_allclose(draws.mean(axis=0), SECTION["value"], atol=0.03)
    cov = np.cov(draws.T)  # (clipping at the bounds is far: 6 sd and more)
    np.testing.assert_allclose(cov, SECTION["covariance"], rtol=0.2, atol=1e-5)
    again, _ = apply_calibrated(
        {"run": {"seed": 3}, "calibrated": SECTION, "sensor": {"bias_n": [0, 0, 0]}}
    )
    assert again["cell"]["friction"] == draws[3, 0]  # the seed decides the draw


def test_a_scenario_with_the_section_loads_and_draw_false_keeps_the_values():
    drawn = load_scenario(
        TABLE5, {"calibrated": SECTION, "run.seed": 2, "sensor.bias_n": [0, 0, 0]}
    )
    assert drawn.cell.friction != 0.15 and any("calibrated: drew" in n for n in drawn.notes)
    kept = load_scenario(
        TABLE5, {"calibrated": {**SECTION, "draw": False}, "sensor.bias_n": [0, 0, 0]}
    )
    assert kept.cell.friction == 0.15


@pytest.mark.parametrize(
    ("section", "where"),
    [
        ({**SECTION, "value": [0.2]}, "calibrated.value"),
        ({**SECTION, "covariance": [[1.0, 2.0], [2.0, 1.0]]}, "calibrated.covariance"),
        ({**SECTION, "colour": 1}, "calibrated.colour"),
        ({**SECTION, "draw": "yes"}, "calibrated.draw"),
        ({**SECTION, "keys": ["friction!"]}, "calibrated.keys"),
    ],
)
def test_a_bad_calibrated_section_names_its_field(section, where):
    with pytest.raises(ConfigError, match=where.replace(".", r"\.")):
        apply_calibrated({"calibrated": section})


def test_bad_calibrate_input_exits_2_and_writes_nothing(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("# controller:\n#   strategy: linear\ntime_s,depth_mm\n")
    out = tmp_path / "cal"
    for args, says in [
        (["--measured", str(tmp_path / "none.csv")], "none.csv"),
        (["--measured", str(log)], "log.csv"),
        (["--measured", str(log), "--window", "3:1"], "--window"),
        (["--measured", str(log), "--bin-mm", "0"], "--bin-mm"),
    ]:
        err = one_line_error(
            run_cli("calibrate", str(TABLE5), *args, "--out", str(out), cwd=tmp_path)
        )
        assert says in err
        assert not out.exists()


def _log(tmp_path: Path, hidden: list[str], seed: int) -> Path:
    return synthesize_log(TABLE5, tmp_path / f"log{seed}.csv", hidden, seed=seed)


SHORT = [
    "run.depth_mm=9",
    "run.window_mm=[1, 9]",
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
    "misalignment.hole_tilt_deg=0.6",
    "misalignment.hole_tilt_azimuth_deg=30",
]


@pytest.fixture(scope="module")
def linear_log(tmp_path_factory) -> Path:
    """A linear log written at mu 0.2 with the sensor's noise, zero and drift."""
    hidden = [*SHORT, "cell.friction=0.2", "controller.strategy=linear"]
    return synthesize_log(TABLE5, tmp_path_factory.mktemp("logs") / "log5.csv", hidden, seed=5)


HOLE = [s for s in SHORT if s.startswith("misalignment.hole")]


def test_a_hidden_friction_is_recovered_from_a_linear_log(linear_log, tmp_path):
    """The fit of mu, started at the scenario's 0.15, finds the log's 0.2 within 2 % with an
    interval covering it (23 runs). The written calibrated.yaml loads and draws mu per seed;
    with `draw: false` it is the fitted value."""
    cal = calibrate(
        TABLE5, [linear_log], fit=["cell.friction"], out=tmp_path / "cal", workers=2, fixed=HOLE
    )
    lo, hi = cal.interval(0)
    assert abs(cal.values[0] - 0.2) < 0.004 and lo <= 0.2 <= hi, (cal.values, lo, hi)
    assert cal.determined == [True]
    files = write_calibration(cal, tmp_path / "cal")
    assert [k["determined"] for k in json.loads(files[1].read_text())["keys"]] == [True]
    section = yaml.safe_load(files[0].read_text())["calibrated"]
    assert section["keys"] == ["cell.friction"] and section["bounds"] == [[0.02, 0.8]]
    drawn = load_scenario(files[0], ["run.seed=1"])
    assert drawn.cell.friction == pytest.approx(0.2, abs=0.02)
    assert drawn.cell.friction != pytest.approx(cal.values[0], abs=1e-12)
    point = load_scenario(files[0], ["calibrated.draw=false"])
    assert point.cell.friction == pytest.approx(cal.values[0])
    assert "NOT DETERMINED" not in files[0].read_text()
    assert "calibration" in files[2].read_text()


def test_a_key_the_log_does_not_move_is_flagged_and_kept_out_of_the_draw(linear_log, tmp_path):
    """A linear insertion's wrench does not move with the friction's anisotropy: fitted beside
    mu (one evaluation a stage, 14 runs), it is flagged as not determined in the result and in
    calibration.json, and calibrated.yaml keeps its value and leaves it out of its draw."""
    cal = calibrate(
        TABLE5,
        [linear_log],
        fit=["cell.friction", "cell.friction_anisotropy"],
        out=tmp_path / "cal",
        workers=2,
        fixed=HOLE,
        max_evaluations=1,
    )
    assert cal.determined == [True, False]
    files = write_calibration(cal, tmp_path / "cal")
    content = json.loads(files[1].read_text())
    assert [k["determined"] for k in content["keys"]] == [True, False]
    assert content["keys"][1]["note"] == "not determined by these logs"
    section = yaml.safe_load(files[0].read_text())["calibrated"]
    assert section["keys"] == ["cell.friction"] and section["bounds"] == [[0.02, 0.8]]
    drawn = load_scenario(files[0], ["run.seed=1"])
    assert drawn.cell.friction != pytest.approx(cal.values[0], abs=1e-12)
    assert drawn.cell.friction_anisotropy == pytest.approx(cal.values[1])  # kept, not drawn
    assert "NOT DETERMINED" in files[0].read_text()


@pytest.mark.slow
def test_a_hidden_friction_is_recovered_and_the_anisotropy_flagged_from_a_linear_log(
    linear_log, tmp_path
):
    """The two tests above in one fit (45 runs): mu and the anisotropy, started at the
    scenario's 0.15 and 0.96, fitted to convergence together; mu is found within 2 % with an
    interval covering it, and the anisotropy is flagged. The written calibrated.yaml loads,
    draws mu per seed and leaves the flagged key out of its draw."""
    cal = calibrate(
        TABLE5,
        [linear_log],
        fit=["cell.friction", "cell.friction_anisotropy"],
        out=tmp_path / "cal",
        workers=2,
        fixed=HOLE,
    )
    lo, hi = cal.interval(0)
    assert abs(cal.values[0] - 0.2) < 0.004 and lo <= 0.2 <= hi, (cal.values, lo, hi)
    assert cal.determined == [True, False]
    files = write_calibration(cal, tmp_path / "cal")
    content = json.loads(files[1].read_text())
    assert [k["determined"] for k in content["keys"]] == [True, False]
    assert content["keys"][1]["note"] == "not determined by these logs"
    section = yaml.safe_load(files[0].read_text())["calibrated"]
    assert section["keys"] == ["cell.friction"] and section["bounds"] == [[0.02, 0.8]]
    drawn = load_scenario(files[0], ["run.seed=1"])
    assert drawn.cell.friction == pytest.approx(0.2, abs=0.02)
    assert drawn.cell.friction != pytest.approx(cal.values[0], abs=1e-12)
    assert drawn.cell.friction_anisotropy == pytest.approx(cal.values[1])  # kept, not drawn
    point = load_scenario(files[0], ["calibrated.draw=false"])
    assert point.cell.friction == pytest.approx(cal.values[0])
    assert "NOT DETERMINED" in files[0].read_text() and "calibration" in files[2].read_text()


@pytest.mark.slow
def test_hidden_sets_are_recovered_and_a_held_out_setting_predicted(tmp_path):
    """Issue 23's validation (benchmarks/calibrate.py prints the same; ~9 min on 2 cores):
    for three hidden sets (friction, tilt, azimuth, a z force bias), logs of linear and screw
    r/h 1 insertion written with the sensor's noise, per-log zero and drift, every run at
    0.25 ms: every determined key's interval covers its hidden value, friction within 5 % and
    angles within 0.03 deg; a held-out screw r/h 2 log's mean F_z lies inside the 95 %
    prediction interval of the calibrated scenario's r/h 2 runs."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "bench_calibrate", Path(__file__).resolve().parents[2] / "benchmarks" / "calibrate.py"
    )
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    for s, values in enumerate(bench.SETS):
        result = bench.validate(values, s, tmp_path / f"set{s}", depth_mm=16.0, repeats=8)
        for key, truth, fitted, (lo, hi), determined in result["keys"]:
            assert determined, (s, key, lo, hi)  # two logs determine all four keys
            assert lo <= truth <= hi, (s, key, truth, fitted, lo, hi)
            if key.endswith("_deg"):
                assert abs(fitted - truth) <= 0.03, (s, key, truth, fitted)
            elif key == "cell.friction":
                assert abs(fitted - truth) <= 0.05 * truth, (s, key, truth, fitted)
        assert result["held_out_inside"], (s, result["held_out"])
        assert not result["outside"] and not result["invalid"], (s, result)


def test_a_fit_whose_runs_are_outside_the_models_validity_says_so(tmp_path):
    """With a contact 30 times softer than Hertz's (2 N/um) and without the step's error
    control the fit's runs press their contacts deeper than the penetration limit (3.5 um, the
    Hertz contact's under 200 N: `sim.validity`): the result, calibration.json,
    calibrated.yaml and calibration.html say the fitted values' runs are outside the model's
    validity. (A 2 ms step did it while the coarse step's contact was stiffer than Hertz's:
    since `cell.row_factor` its runs are valid.)"""
    log = _log(tmp_path, [*SHORT, "controller.strategy=linear"], seed=3)
    hole = [s for s in SHORT if s.startswith("misalignment.hole")]
    soft = ["cell.contact.stiffness_n_m=2e6", "run.error_control=false"]
    command = dict(
        fit=["cell.friction"],
        out=tmp_path / "cal",
        workers=2,
        fixed=[*hole, *soft],
        max_evaluations=2,
    )
    cal = calibrate(TABLE5, [log], **command)
    assert cal.outside_validity and cal.runs_outside >= 1
    assert cal.simulated == cal.evaluations  # a new folder: every run simulated
    again = calibrate(TABLE5, [log], **command)  # the same command into the same folder
    # resumes: nothing simulated, the same fit
    assert again.simulated == 0 and again.evaluations == cal.evaluations
    np.testing.assert_array_equal(again.values, cal.values)
    assert all(
        ("penetration" in r or "contact passed through" in r) and r.startswith("log3: ")
        for r in cal.outside_validity
    )
    files = write_calibration(cal, tmp_path / "cal")
    content = json.loads(files[1].read_text())
    assert content["outside_validity"] == list(cal.outside_validity)
    assert "WARNING: outside the model's validity" in files[0].read_text()
    assert "outside the model's validity" in files[2].read_text()


def test_a_fit_whose_bore_touches_nothing_says_so_and_is_not_called_invalid(tmp_path):
    """The log was taken in a bore tilted 0.6 deg; the fit's bore is the scenario's, untilted
    and not fitted: its runs touch nothing in the window. That is a warning naming the log and
    what to fit, not a run outside the model's validity (no penetration, nothing passed
    through)."""
    log = _log(tmp_path, [*SHORT, "controller.strategy=linear"], seed=4)
    cal = calibrate(
        TABLE5,
        [log],
        fit=["cell.friction"],
        out=tmp_path / "cal",
        workers=2,
        fixed=["misalignment.draw_tilt_deg=null", "misalignment.hole_tilt_deg=0"],
        max_evaluations=1,
    )
    assert cal.outside_validity == ()
    assert len(cal.warnings) == 1 and cal.warnings[0].startswith("log4: ")
    assert "touches nothing" in cal.warnings[0] and "misalignment" in cal.warnings[0]


def test_a_set_that_a_logs_header_overrides_is_refused(tmp_path):
    log = _log(tmp_path, [*SHORT, "controller.strategy=linear"], seed=6)
    out = tmp_path / "cal"
    err = one_line_error(
        run_cli(
            "calibrate",
            str(TABLE5),
            "--measured",
            str(log),
            "--set",
            "controller.strategy=screw",
            "--out",
            str(out),
            cwd=tmp_path,
        )
    )
    assert "--set" in err and "controller.strategy=screw" in err and "header" in err
    assert not out.exists()


def test_a_fitted_bias_starts_at_the_logs_free_space_reading(tmp_path):
    """Two logs written with a raw force bias of (0.3, 0, 0.7) N (site frame; the log reads it
    flipped, and the x one also as a moment about the tip) with the sensor's noise, per-log
    zero and drift: the fit's x and z biases, whose scenario value is 0, start within 0.1 N
    of it (the zero's 0.03 N sd and its drift over the approach are what is left), from the
    runs at the scenario's start and nothing else."""
    from screwbench.calibration.evaluator import MEAN_CELL, Evaluator
    from screwbench.calibration.logs import read_log
    from screwbench.calibration.start import bias_start
    from screwbench.cell.handle import site_to_tool
    from screwbench.cell.sensor import raw_to_tool

    hidden = [*SHORT, "cell.friction=0.2", "sensor.bias_n=[0.3, 0, 0.7]"]
    paths = [
        _log(tmp_path, [*hidden, "controller.strategy=linear"], seed=3),
        _log(tmp_path, [*hidden, "controller.strategy=screw"], seed=4),
    ]
    logs = [read_log(p) for p in paths]
    hole = [s for s in SHORT if s.startswith("misalignment.hole")]
    base = load_scenario(TABLE5, [*MEAN_CELL, *hole])
    tree = base.to_dict()
    keys = parse_fit(["cell.friction", "sensor.bias_n[0]", "sensor.bias_n[2]"], tree)
    mouth_mm = 1e3 * base.cell_config().chamfer_depth_m
    free = [free_space_span(log.depth_mm, log.wrench, mouth_mm) for log in logs]
    edges = [bin_edges((1.0, 9.0), 0.5) for _ in logs]
    measured = [
        bins_with_free_space(log.depth_mm, log.wrench, e, f)[0]
        for log, e, f in zip(logs, edges, free, strict=True)
    ]
    out = tmp_path / "runs"
    evaluate = Evaluator(TABLE5, logs, keys, edges, tree, out, 2, None, tuple(hole), free)
    to_tool = raw_to_tool(site_to_tool(base.cell_config()))
    started, held = bias_start(
        keys, evaluate, measured, [f is not None for f in free], to_tool, None
    )
    assert held == [False, True, True]
    # Without a free-space bin (or with the tare's mass error fitted too) nothing starts there.
    assert bias_start(keys, evaluate, measured, [False, False], to_tool, None) == (
        keys,
        [False] * 3,
    )
    tare = parse_fit(["sensor.bias_n[2]", "sensor.tool_mass_error_kg=-0.1:0.1"], tree)
    assert bias_start(tare, evaluate, measured, [True, True], to_tool, None)[1] == [False] * 2
    assert evaluate.runs == 2  # one run per log, at the scenario's start
    assert started[0].initial == keys[0].initial
    assert started[1].initial == pytest.approx(0.3, abs=0.1)
    assert started[2].initial == pytest.approx(0.7, abs=0.1)


def test_reweighting_returns_each_residuals_new_weight_over_its_old():
    """`Problem.reweight` on a stand-in for the runs: four seeds whose bin means scatter by a
    known sd; the weights become 1 / sqrt(noise^2 / n + sd^2), and what it returns is the
    ratio to the weights before, residual by residual (a Jacobian's rows scale by it)."""
    from screwbench.calibration.problem import Problem

    keys = parse_fit(["cell.friction"], load_scenario(TABLE5).to_dict())
    spread = np.array([-1.5, -0.5, 0.5, 1.5])  # sd (ddof 1) 1.29
    scale = np.arange(1.0, 13.0).reshape(2, 6) * 0.01

    def runs(points, seeds=None, zero=False):
        return [[np.full((2, 6), 3.0) + k * scale] for k in spread[: len(points)]]

    counts = [np.array([4, 9])]
    noise = np.full(6, 0.1)
    problem = Problem(keys, runs, [np.zeros((2, 6))], counts, noise, [1, 2, 3, 4])
    before = problem.weights[0].copy()
    rows = problem.reweight(np.array([0.5]))
    sd = np.std(spread, ddof=1) * scale
    expected = 1.0 / np.sqrt(noise[None, :] ** 2 / counts[0][:, None] + sd**2)
    np.testing.assert_allclose(problem.weights[0], expected, rtol=1e-12)
    np.testing.assert_allclose(rows, (expected / before).ravel(), rtol=1e-12)
