"""A forged or damaged baseline (its checksum recomputed, as anyone can) is bad input: exit 2, one
line naming the file and the key, before anything is simulated or written; an engine-version
mismatch (exit 3) is found before anything is simulated too."""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import pytest

import screwbench as sb
from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.regression.baseline import _checksum

pytestmark = pytest.mark.xdist_group("baseline")  # one worker: the baseline is recorded once


def _forge(content: dict, path: Path) -> Path:
    """`content` written as a baseline whose checksum matches it."""
    content = {k: v for k, v in content.items() if k != "checksum"}
    content["checksum"] = _checksum(content)
    path.write_text(json.dumps(content))  # NaN is written as NaN, which json reads back
    return path


def _renamed(content: dict, old: str, new: str) -> dict:
    """A run renamed everywhere (its key and the points that name it)."""
    content["runs"] = {new if k == old else k: v for k, v in content["runs"].items()}
    for point in content["points"]:
        for which in ("linear_runs", "screw_runs"):
            point[which] = [new if n == old else n for n in point[which]]
    return content


def _first_run(content: dict) -> str:
    return content["points"][0]["screw_runs"][0]


FORGERIES = {
    "dotdot-name": (lambda c: _renamed(c, _first_run(c), "../escaped"), "runs.'../escaped'"),
    "slash-name": (lambda c: _renamed(c, _first_run(c), "a/b"), "runs.'a/b'"),
    "no-runs": (lambda c: c | {"runs": {}}, "runs: must name at least one run"),
    "unknown-run": (
        lambda c: c["points"][0].update(screw_runs=["nope"]) or c,
        "points[0].screw_runs: names 'nope', which is not in runs",
    ),
    "text-mean": (lambda c: c["points"][0].update(mean_pct="abc") or c, "points[0].mean_pct"),
    "no-points": (lambda c: c | {"points": []}, "points: must list at least one grid point"),
    "nan-tolerance": (
        lambda c: c | {"tolerance_pp": math.nan},
        "tolerance_pp: must be a number > 0 and <= 100",
    ),
    "text-force": (
        lambda c: c["runs"][_first_run(c)].update(fz_window_n="x") or c,
        ".fz_window_n: must be a finite, non-zero force",
    ),
    "old-format": (
        lambda c: (
            {k: v for k, v in c.items() if k not in ("tolerance_pct", "tolerance_pp")}
            | {"format": 2}
        ),
        "format 2",
    ),
}


@pytest.fixture(name="no_simulation")
def _no_simulation(monkeypatch):
    """Anything that reaches the simulation fails the test (the check runs in this process)."""

    def simulate(*args, **kwargs):
        raise AssertionError("simulated before the baseline was checked")

    monkeypatch.setattr("screwbench.regression.check.run_in_temp", simulate)
    monkeypatch.setattr("screwbench.regression.check.validate_jobs", simulate)


@pytest.mark.parametrize("forgery", FORGERIES, ids=list(FORGERIES))
def test_a_forged_baseline_is_refused_before_anything_runs(
    baseline, tmp_path, monkeypatch, no_simulation, forgery
):
    change, needle = FORGERIES[forgery]
    path = _forge(change(json.loads(baseline.read_text())), tmp_path / "forged.json")
    temp = tmp_path / "temp"  # the check's temp folder goes here: nothing may stay in it
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    err = one_line_error(
        run_cli("check", str(path), "--junit-xml", "check.xml", "--workers", "1", cwd=tmp_path)
    )
    assert "forged.json" in err and needle in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["forged.json", "temp"]
    assert list(temp.iterdir()) == []


@pytest.mark.parametrize("value", ["nan", "inf", "0", "-1"])
@pytest.mark.parametrize("flag", ["--tolerance-pct", "--tolerance-pp"])
def test_a_tolerance_that_is_not_a_finite_positive_number_is_refused(
    baseline, tmp_path, no_simulation, flag, value
):
    err = one_line_error(run_cli("check", str(baseline), flag, value, cwd=tmp_path))
    assert flag in err and "a number > 0 and <= 100" in err
    assert list(tmp_path.iterdir()) == []


def test_another_engine_is_found_before_anything_runs(baseline, tmp_path, monkeypatch):
    content = json.loads(baseline.read_text())
    for run in content["runs"].values():
        run["fingerprint"]["engine"] = run["fingerprint"]["engine"].replace(
            "mujoco=", "mujoco=0.0.1-was-"
        )
    path = _forge(content, tmp_path / "old_engine.json")

    def simulate(*args, **kwargs):
        raise AssertionError("simulated though the engine differs")

    monkeypatch.setattr("screwbench.regression.check.run_in_temp", simulate)
    result = sb.check(path)
    assert result.exit_code == 3 and not result.passed and result.points == []
    assert "MuJoCo 0.0.1-was-" in (result.engine_change or "")
    cli = run_cli("check", str(path), "--junit-xml", "check.xml", cwd=tmp_path)
    assert cli.returncode == 3 and "another physics engine" in cli.stderr
    assert 'errors="1"' in (tmp_path / "check.xml").read_text()  # CI shows it as an error


@pytest.mark.parametrize("flag", ["--tolerance-pct", "--tolerance-pp"])
def test_a_baseline_is_not_recorded_with_an_infinite_tolerance(tmp_path, flag):
    table5 = str(SCENARIOS / "table5.yaml")
    args = (
        "baseline",
        table5,
        "--param",
        "controller.r_over_h=0,1",
        flag,
        "inf",  # (nan was refused before; inf was recorded, and no check could fail)
        "--out",
        "b.json",
    )
    err = one_line_error(run_cli(*args, cwd=tmp_path))
    assert flag in err and "a number > 0 and <= 100" in err and list(tmp_path.iterdir()) == []


def test_a_tolerance_a_check_can_never_fail_is_refused():
    import math

    from screwbench.errors import ConfigError
    from screwbench.regression.baseline_schema import MAX_TOLERANCE, tolerance

    assert tolerance(MAX_TOLERANCE, "--tolerance-pct") == MAX_TOLERANCE
    for bad in (1e308, math.inf, math.nan, 0.0, -1.0, 100.5):
        with pytest.raises(ConfigError, match="--tolerance-pct: must be a number > 0 and <= 100"):
            tolerance(bad, "--tolerance-pct")
