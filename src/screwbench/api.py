"""The Python API's entry points that take what a user has at hand: a scenario or its file
(`run_scenario`), a grid whose comparison comes back as a DataFrame (`sweep`). The package's
`__init__` exposes them as `sb.run_scenario` and `sb.sweep`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from screwbench.experiments import Progress
from screwbench.experiments import run_scenario as _run
from screwbench.json_types import JsonValue
from screwbench.scenario import Scenario, load_scenario
from screwbench.sim.result import RunResult


def run_scenario(
    scenario: Scenario | str | Path,
    overrides: list[str] | Mapping[str, JsonValue] | None = None,
    progress: Progress | None = None,
) -> RunResult:
    """Simulate one scenario (`experiments.run_scenario`).

    Args:
        scenario: a loaded scenario, or a scenario file (its path, or a shipped scenario's
            name: "table5.yaml").
        overrides: `--set`-style overrides of a file (as `load_scenario` takes them).
        progress: called with the fraction done, now and then.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    elif overrides:
        raise TypeError("overrides apply to a scenario file; load_scenario(path, overrides)")
    return _run(scenario, progress)


def sweep(
    scenario_path: str | Path,
    grid: Mapping[str, JsonValue],
    out_dir: str | Path,
    **options: Any,
) -> Any:
    """`screwbench sweep --param`: run the grid into `out_dir` (new, empty, or a sweep folder of
    screwbench's; finished runs reused) and return its comparison as a pandas DataFrame, one
    row per strategy with its parameters, r/h and speed (the rows as `comparison.json`:
    `DataFrame.attrs["rows"]` keeps them as dicts). `options` are `studies.grid.run_grid`'s
    (`repeats`, `workers`, `writers`, `monitor`, `scheduler`, `dask_local`, `yes`)."""
    import pandas as pd

    from screwbench.studies.grid import run_grid

    rows = run_grid(Path(scenario_path), grid, Path(out_dir), **options).rows
    frame = pd.DataFrame(rows)
    frame.attrs["rows"] = rows
    return frame
