"""`screwbench run` and `compare` (`cli.run`): outputs, the measurements printed, refused input."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import one_line_error, run_cli

ROOT = Path(__file__).resolve().parents[2]


def test_run_writes_the_outputs_and_compare_reads_them(tmp_path):
    scenario = ROOT / "scenarios" / "table5.yaml"
    short = ["--set", "run.depth_mm=2", "--set", "run.window_mm=[0,2]"]
    lin = run_cli(
        "run", str(scenario), "--out", str(tmp_path / "lin"), *short, "--recording", cwd=tmp_path
    )
    assert lin.returncode == 0, lin.stderr
    assert {p.name for p in (tmp_path / "lin").iterdir()} == {
        ".screwbench",  # the marker that makes it a screwbench run folder
        "summary.json",
        "timeseries.csv",
        "fz_vs_depth.png",
        "run.rrd",
    }
    assert "run.rrd" in lin.stdout and "inserted" in lin.stdout
    rrd = (tmp_path / "lin" / "run.rrd").read_bytes()
    assert rrd[:4] == b"RRF2"  # a rerun recording file
    for entity in (
        b"/wrench/fz_n",
        b"/motion/depth_mm",
        b"/world/peg",
        b"/world/hole",
        b"/world/arm",
    ):
        assert entity in rrd
    scr = run_cli(
        "run",
        str(scenario),
        "--out",
        str(tmp_path / "scr"),
        "--set",
        "controller.strategy=screw",
        *short,
        cwd=tmp_path,
    )
    assert scr.returncode == 0, scr.stderr
    # Like a sweep, run records only on request (it wrote run.rrd unless --no-recording).
    assert not (tmp_path / "scr" / "run.rrd").exists() and "run.rrd" not in scr.stdout
    cmp = run_cli(
        "compare",
        str(tmp_path / "lin"),
        str(tmp_path / "scr"),
        "--out",
        str(tmp_path / "cmp"),
        cwd=tmp_path,
    )
    assert cmp.returncode == 0, cmp.stderr
    rows = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert [r["strategy"] for r in rows] == ["linear", "screw"]
    assert (tmp_path / "cmp" / "fz_overlay.png").stat().st_size > 0
    assert "Eq. 9 %" in cmp.stdout and "R'_Fz %" in cmp.stdout


def test_point_contact_and_interference_runs_print_their_measurements(tmp_path):
    pc = run_cli(
        "run",
        str(ROOT / "scenarios" / "point_contact.yaml"),
        "--out",
        str(tmp_path / "pc"),
        "--no-recording",
        cwd=tmp_path,
    )
    assert pc.returncode == 0, pc.stderr
    assert "mu_a = " in pc.stdout and "k' = " in pc.stdout
    assert {p.name for p in (tmp_path / "pc").iterdir()} == {
        ".screwbench",
        "summary.json",
        "timeseries.csv",
        "wrench_vs_time.png",
    }
    # It says what it wrote (it used to list fz_vs_depth.png, which it never writes).
    listed = pc.stdout.split("outputs in", 1)[1]
    assert "wrench_vs_time.png" in listed and "fz_vs_depth.png" not in listed
    summary = json.loads((tmp_path / "pc" / "summary.json").read_text())
    assert {"mu_a", "mu_t", "k_measured"} <= set(summary)
    fit = run_cli(
        "run",
        str(ROOT / "scenarios" / "interference_taper.yaml"),
        "--out",
        str(tmp_path / "fit"),
        "--set",
        "run.depth_mm=10",
        "--set",
        "run.window_mm=[8,10]",
        "--no-recording",
        cwd=tmp_path,
    )
    assert fit.returncode == 0, fit.stderr
    summary = json.loads((tmp_path / "fit" / "summary.json").read_text())
    assert {"fa_n", "mt_nm", "h_w_mm", "fa_theory_n", "mt_theory_nm"} <= set(summary)
    assert summary["fa_n"] > 0 and summary["mt_nm"] > 0


def test_compare_refuses_runs_of_different_experiments(tmp_path):
    for name, kind in (("a", "clearance"), ("b", "point_contact")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text(
            json.dumps({"scenario": {"experiment": kind}, "status": "inserted"})
        )
    result = run_cli("compare", str(tmp_path / "a"), str(tmp_path / "b"), cwd=tmp_path)
    assert (
        result.returncode == 2 and "experiment clearance (a) vs point_contact (b)" in result.stderr
    )


TABLE5 = str(ROOT / "scenarios" / "table5.yaml")


def test_compare_refuses_a_run_given_twice(tmp_path):
    run = run_cli(
        "run",
        TABLE5,
        "--set",
        "run.depth_mm=2",
        "--set",
        "run.window_mm=[0,2]",
        "--no-recording",
        "--out",
        "a",
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    result = run_cli("compare", "a", str(tmp_path / "a"), cwd=tmp_path)
    assert result.returncode == 2 and "given twice" in result.stderr


def test_an_output_is_left_out_by_name(tmp_path):
    scenario = str(ROOT / "scenarios" / "clearance_linear.yaml")
    short = ["--set", "run.depth_mm=2", "--set", "run.window_mm=[0,2]"]
    result = run_cli(
        "run", scenario, *short, "--without", "figures", "--recording", "--out", "a", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    written = {p.name for p in (tmp_path / "a").iterdir()}
    assert "fz_vs_depth.png" not in written and {"summary.json", "run.rrd"} <= written


def test_bad_input_is_refused_before_anything_is_simulated(tmp_path, monkeypatch):
    """An unknown `--without` output (it was refused after the whole run), a folder given as the
    scenario (it said "not found")."""
    import screwbench.experiments

    def no_simulation(*args, **kwargs):
        raise AssertionError("simulated before refusing the input")

    monkeypatch.setattr(screwbench.experiments, "run_scenario", no_simulation)
    scenario = str(ROOT / "scenarios" / "clearance_linear.yaml")
    err = one_line_error(
        run_cli("run", scenario, "--without", "figure", "--out", "b", cwd=tmp_path)
    )
    assert "--without: unknown output writer 'figure'" in err and "did you mean 'figures'" in err
    assert not (tmp_path / "b").exists()
    err = one_line_error(run_cli("run", str(ROOT / "scenarios"), cwd=tmp_path))
    assert err.endswith("scenarios is a folder; give a YAML file (e.g. scenarios/table5.yaml)")
    assert "not found" not in err


def test_a_run_that_ended_before_its_window_says_it_measured_nothing():
    from screwbench.cli.run import result_line
    from screwbench.scenario import load_scenario
    from screwbench.sim.summary import RunSummary

    scenario = load_scenario(ROOT / "scenarios" / "table5.yaml")
    tree = {
        "status": "aborted",
        "reason": "MuJoCo warning: bad inertia",
        "depth_reached_mm": 0.5,
        "mean_fz_window_n": None,
        "window_samples": 0,
        "realtime_factor": 8.0,
        "scenario": scenario.to_dict(),
    }
    line = result_line(scenario, RunSummary.from_json_dict(tree))  # (not "mean F_z ... = - N")
    assert line == "depth 0.50 mm, no window reached (22-28 mm): nothing measured"
    reached = RunSummary.from_json_dict(
        dict(tree, status="inserted", mean_fz_window_n=-9.5, window_samples=400)
    )
    assert "mean F_z in 22-28 mm = -9.500 N" in result_line(scenario, reached)
