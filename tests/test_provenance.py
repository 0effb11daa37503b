"""What a result records of how it was made (`provenance`): the versions of screwbench, MuJoCo,
Pinocchio, numpy and Python in every summary, results row, baseline and report; the physics
engine in the fingerprint, so that a resume across an upgrade re-runs and says why, and a
`check` across one exits 3 naming it."""

from __future__ import annotations

import csv
import json
import platform
import xml.etree.ElementTree as ET
from importlib.metadata import version

import pytest

import screwbench as sb
from conftest import SCENARIOS, SHORT, run_cli
from screwbench.provenance import engine_change, fingerprint, versions, what_changed
from screwbench.regression.baseline import _checksum
from screwbench.scenario import load_scenario

TABLE5 = str(SCENARIOS / "table5.yaml")
GRID = ["--param", "controller.r_over_h=0,1", *[a for o in SHORT for a in ("--param", o)]]


def test_versions_are_the_installed_ones():
    """Against the package metadata pip installed (an independent source)."""
    found = versions()
    assert found["mujoco"] == version("mujoco")
    assert found["pinocchio"] == version("pin")
    assert found["numpy"] == version("numpy")
    assert found["screwbench"] == version("screwbench") == sb.__version__
    assert found["python"] == platform.python_version()


def test_an_engine_change_is_said_in_words():
    old = "mujoco=4.0.1;numpy=2.4.6;pinocchio=4.1.0;python=3.11.7"
    new = "mujoco=4.1.0;numpy=2.4.6;pinocchio=4.1.0;python=3.11.7"
    assert engine_change(old, new) == "MuJoCo 4.0.1 -> 4.1.0"
    assert engine_change(new, new) is None
    both = "mujoco=4.1.0;numpy=2.5.0;pinocchio=4.1.0;python=3.11.7"
    assert engine_change(old, both) == "MuJoCo 4.0.1 -> 4.1.0, NumPy 2.4.6 -> 2.5.0"
    now = fingerprint(load_scenario(TABLE5))
    assert what_changed({**now, "engine": old}, now) == f"MuJoCo 4.0.1 -> {version('mujoco')}"


def test_a_resume_across_an_engine_upgrade_re_runs_naming_it(tmp_path):
    first = run_cli("sweep", TABLE5, *GRID, "--without", "figures", "--out", "sw", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    summary = json.loads(next((tmp_path / "sw" / "runs").glob("*/summary.json")).read_text())
    assert summary["versions"] == versions()
    with open(tmp_path / "sw" / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["mujoco_version"] for r in rows} == {version("mujoco")}
    assert {r["pinocchio_version"] for r in rows} == {version("pin")}
    for path in (tmp_path / "sw" / "rows").glob("*.json"):  # as MuJoCo 4.0.1 would have made
        row = json.loads(path.read_text())
        engine = row["fingerprint"]["engine"]
        row["fingerprint"]["engine"] = engine.replace(f"mujoco={version('mujoco')}", "mujoco=4.0.1")
        path.write_text(json.dumps(row))
    again = run_cli("sweep", TABLE5, *GRID, "--without", "figures", "--out", "sw", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert f"2 runs: 2 re-run (MuJoCo 4.0.1 -> {version('mujoco')})" in again.stderr


@pytest.mark.xdist_group("baseline")
def test_a_check_against_another_engines_baseline_exits_3_naming_it(baseline, tmp_path):
    content = json.loads(baseline.read_text())
    assert content["versions"] == versions()
    for run in content["runs"].values():
        engine = run["fingerprint"]["engine"]
        run["fingerprint"]["engine"] = engine.replace(f"mujoco={version('mujoco')}", "mujoco=4.0.1")
    content["checksum"] = _checksum({k: v for k, v in content.items() if k != "checksum"})
    old = tmp_path / "old_engine.json"
    old.write_text(json.dumps(content))
    result = run_cli("check", str(old), "--junit-xml", "check.xml", cwd=tmp_path)
    assert result.returncode == 3, result.stderr
    assert f"MuJoCo 4.0.1 -> {version('mujoco')}" in result.stderr
    suite = ET.parse(tmp_path / "check.xml").getroot().find("testsuite")
    assert suite.get("errors") == "1"  # a CI system shows it red, not as a pass
    error = next(suite.iter("error"))
    assert f"MuJoCo 4.0.1 -> {version('mujoco')}" in error.get("message")
