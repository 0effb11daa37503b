"""The public API (`screwbench`, its `__init__`) as the README shows it."""

from __future__ import annotations

import re

import numpy as np

import screwbench as sb
from conftest import SCENARIOS
from screwbench.sim.result import FZ


def test_the_readme_python_example_runs(tmp_path, monkeypatch):
    readme = (SCENARIOS.parent / "README.md").read_text()
    code = re.search(r"## Python API.*?```python\n(.*?)```", readme, re.S).group(1)
    (tmp_path / "scenarios").symlink_to(SCENARIOS)  # as in a checkout, without writing in it
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # the example as a user pastes it
    r, df = namespace["r"], namespace["df"]
    assert r.status == "inserted" and r.summary.is_valid
    assert list(df.columns)[:2] == ["time_s", "depth_mm"] and len(df) == len(r.table)
    assert np.allclose(df["fz_n"].to_numpy(), r.table[:, FZ])
    assert list(namespace["table"]["strategy"]) == ["linear", "screw"]


def test_sweep_takes_string_paths_and_single_values_and_returns_a_dataframe(tmp_path):
    frame = sb.sweep(
        str(SCENARIOS / "table5.yaml"),
        {"controller.r_over_h": [0, 1], "run.depth_mm": 2, "run.window_mm": [[0, 2]]},
        str(tmp_path / "sw"),
        workers=2,
    )
    assert list(frame["strategy"]) == ["linear", "screw"]
    assert [r["strategy"] for r in frame.attrs["rows"]] == ["linear", "screw"]
    assert (tmp_path / "sw" / "comparison.csv").is_file()


def test_run_scenario_takes_a_path_or_a_shipped_name_with_overrides(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no scenarios/ here: the shipped one is found by name
    result = sb.run_scenario("clearance_linear.yaml", ["run.depth_mm=2", "run.window_mm=[0,2]"])
    assert result.status == "inserted" and result.scenario.name == "clearance_linear"


def test_the_public_api_is_listed():
    for name in (
        "load_scenario",
        "run_scenario",
        "build_cell",
        "RunResult",
        "sweep",
        "ConfigError",
    ):
        assert name in sb.__all__ and hasattr(sb, name)
    assert set(sb.__all__) <= set(dir(sb))  # the names imported when first used, too


def test_importing_screwbench_does_not_load_the_simulation():
    # The command line handles Ctrl-C only once it runs: its imports must be quick.
    import subprocess
    import sys

    code = "import sys, screwbench.cli; print('mujoco' in sys.modules, 'trimesh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
