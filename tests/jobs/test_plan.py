"""What a resume re-runs and why (`jobs.plan`): by content, not by name."""

from __future__ import annotations

import json

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.jobs import TIMING_FIELDS

GRID = [
    "--param",
    "controller.r_over_h=0,1",
    "--param",
    "run.depth_mm=2",
    "--param",
    "run.window_mm=[0,2]",
]


def _summaries(folder) -> dict[str, dict]:
    rows = {}
    for p in sorted((folder / "rows").glob("*.json")):
        row = json.loads(p.read_text())
        s = json.loads(row["summary"])
        rows[row["name"]] = {k: v for k, v in s.items() if k not in TIMING_FIELDS}
    return rows


def test_an_edited_scenario_is_run_again_not_reused(tmp_path):
    scenario = tmp_path / "t5.yaml"
    text = (SCENARIOS / "table5.yaml").read_text()
    scenario.write_text(text)
    first = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = _summaries(tmp_path / "sw")
    scenario.write_text(text.replace("friction: 0.15", "friction: 0.30"))
    second = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert "2 runs: 2 re-run (scenario changed)" in second.stderr
    after = _summaries(tmp_path / "sw")
    for name in before:
        assert before[name]["scenario"]["cell"]["friction"] == 0.15
        assert after[name]["scenario"]["cell"]["friction"] == 0.30
    third = run_cli("sweep", str(scenario), *GRID, "--out", "sw", cwd=tmp_path)
    assert "2 runs: 2 reused" in third.stderr and "[2/2] done, 2 reused" in third.stderr


def test_a_changed_model_or_screwbench_is_named():
    current = {"scenario": "a", "model": "b", "code": "c", "version": "0.1.0"}
    from screwbench.provenance import what_changed

    assert what_changed(current, dict(current)) is None
    assert what_changed(current, dict(current, model="x")) == "model parameters changed"
    assert what_changed(current, dict(current, code="x")) == "screwbench changed"
    assert what_changed(None, current).startswith("no fingerprint")


def test_a_resumed_sweep_writes_the_recordings_it_is_asked_for(tmp_path):
    scenario = str(SCENARIOS / "table5.yaml")
    assert run_cli("sweep", scenario, *GRID, "--out", "sw", cwd=tmp_path).returncode == 0
    again = run_cli("sweep", scenario, *GRID, "--out", "sw", "--recording", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "re-run (outputs asked for that it did not write)" in again.stderr
    for run in (tmp_path / "sw" / "runs").iterdir():
        assert (run / "run.rrd").stat().st_size > 0


def test_a_damaged_or_deleted_run_is_re_run_and_named(tmp_path):
    """A truncated summary.json, a cut timeseries.csv, a deleted run folder: each run is run
    again (not a traceback, not a refusal), said why, and the folder ends as a fresh one."""
    scenario = str(SCENARIOS / "table5.yaml")
    grid = [*GRID, "--repeats", "2"]
    assert run_cli("sweep", scenario, *grid, "--out", "sw", cwd=tmp_path).returncode == 0
    fresh = _summaries(tmp_path / "sw")
    runs = sorted(p for p in (tmp_path / "sw" / "runs").iterdir() if not p.name.startswith("."))
    summary = runs[0] / "summary.json"
    summary.write_text(summary.read_text()[:40])  # truncated
    table = runs[1] / "timeseries.csv"
    table.write_text("\n".join(table.read_text().splitlines()[:3])[:-3])  # cut mid-line
    for p in runs[2].iterdir():
        p.unlink()
    runs[2].rmdir()  # deleted
    again = run_cli("sweep", scenario, *grid, "--out", "sw", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    plan = again.stderr.splitlines()[0]
    assert "1 re-run (summary.json unreadable)" in plan
    assert "1 re-run (timeseries.csv unreadable)" in plan
    assert "1 re-run (run folder missing)" in plan and "1 reused" in plan
    assert _summaries(tmp_path / "sw") == fresh
    json.loads(summary.read_text())  # whole again


def test_compare_of_a_damaged_run_is_exit_2_one_line(tmp_path):
    scenario = str(SCENARIOS / "table5.yaml")
    assert run_cli("sweep", scenario, *GRID, "--out", "sw", cwd=tmp_path).returncode == 0
    run = next(p for p in (tmp_path / "sw" / "runs").iterdir() if not p.name.startswith("."))
    (run / "summary.json").write_text('{"scenario": {"name": "t')
    err = one_line_error(run_cli("compare", str(run), "--out", "cmp", cwd=tmp_path))
    assert f"{run / 'summary.json'}: unreadable" in err
    assert not (tmp_path / "cmp").exists()
