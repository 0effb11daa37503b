"""Grid sweeps: `--param key=v1,v2` axes -> named jobs (`grid_overrides`), and `sweep`, which
runs them (`jobs`) and writes the comparison (`studies.compare`)."""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from screwbench.control import REFERENCE, Screw, strategy_for
from screwbench.errors import ConfigError
from screwbench.jobs.job import Job
from screwbench.jobs.runner import SWEEP_OUTPUTS, run_jobs, validate_jobs
from screwbench.jobs.size import check_size
from screwbench.jobs.store import row_text
from screwbench.json_types import JsonValue
from screwbench.outputs.folders import check_folder
from screwbench.scenario import load_yaml
from screwbench.sim.summary import RunSummary
from screwbench.studies.compare import Comparison, RunRecord, write_comparison

R_OVER_H = "controller.r_over_h"
STRATEGY = "controller.strategy"
SEED = "run.seed"  # an axis of it: the first seed of each point's repeats (`grid_overrides`)


def parse_grid(params: list[str]) -> dict[str, list[Any]]:
    """`key.path=v1,v2,...` strings -> {key.path: [values]} (values parsed as YAML)."""
    grid: dict[str, list[Any]] = {}
    for item in params:
        key, sep, values = (part.strip() for part in item.partition("="))
        if not sep or not key:
            raise ConfigError("--param", f"expected key.path=v1,v2,..., got {item!r}")
        if key in grid:
            raise ConfigError("--param", f"{key} given twice (list all its values in one --param)")
        texts = _split_top_level(values)
        if not values:
            raise ConfigError(f"--param {key}", "no values given")
        if not all(t.strip() for t in texts):  # "0,,1" or "0,1,": a value left out by mistake
            raise ConfigError(f"--param {key}", f"an empty value in {values!r}")
        try:
            grid[key] = [load_yaml(t) for t in texts]
        except yaml.YAMLError:
            raise ConfigError("--param", f"{key}: values are not valid YAML: {values!r}") from None
    return grid


def _split_top_level(text: str) -> list[str]:
    """Split on commas outside brackets: "0,[0,2],1" -> ["0", "[0,2]", "1"]."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch in "[{"
        depth -= ch in "]}"
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return parts


def grid_overrides(grid: dict[str, list[Any]], repeats: int) -> list[tuple[str, list[str]]]:
    """(run name, overrides) for every grid point and repeat. An r/h axis sets the strategy
    too (`control.strategy_for`: r/h = 0 means linear insertion; any other value the grid's
    `controller.strategy`, screw by default). Points that resolve to the same runs (linear
    insertion under every twisting strategy of a strategy axis) are run once.

    Repeat k of a point runs `run.seed` = s + k, where s is the point's value of a `run.seed`
    axis, or 0 without one (`check_seeds`: seed axes whose repeats would share a seed are
    refused).

    Raises:
        ConfigError: a `run.seed` axis that is not distinct non-negative integers at least
            `repeats` apart (`check_seeds`).
    """
    if SEED in grid:
        check_seeds(grid[SEED], repeats)
    runs, seen = [], set()
    keys = list(grid)
    for values in itertools.product(*(grid[k] for k in keys)):
        point = dict(zip(keys, values, strict=True))
        first_seed = int(point.get(SEED, 0))
        overrides = [f"{k}={v}" for k, v in point.items() if k not in (R_OVER_H, STRATEGY, SEED)]
        if R_OVER_H in point:
            strategy = strategy_for(point[R_OVER_H], str(point.get(STRATEGY, Screw.name)))
            if strategy != REFERENCE:  # a linear run's r/h means nothing
                overrides.append(f"{R_OVER_H}={point[R_OVER_H]}")
            overrides.append(f"{STRATEGY}={strategy}")
        elif STRATEGY in point:
            overrides.append(f"{STRATEGY}={point[STRATEGY]}")
        same = frozenset([*overrides, f"{SEED}={first_seed}"])
        if same in seen:
            continue
        seen.add(same)
        for rep in range(repeats):
            runs.append((run_name(point, rep), [*overrides, f"{SEED}={first_seed + rep}"]))
    return runs


def check_seeds(seeds: Sequence[Any], repeats: int) -> None:
    """A `run.seed` axis: distinct non-negative integers, at least `repeats` apart (repeat k
    of seed s runs seed s + k: 101 and 102 with 2 repeats would both run seed 102).

    Raises:
        ConfigError: naming `--param run.seed` and the values.
    """
    flag = f"--param {SEED}"
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise ConfigError(flag, f"a seed must be a non-negative integer, got {s!r}")
    ordered = sorted(seeds)
    for a, b in zip(ordered, ordered[1:], strict=False):
        if a == b:
            raise ConfigError(flag, f"{a} given twice")
        if b - a < repeats:
            raise ConfigError(
                flag,
                f"{a} and {b} are closer than --repeats ({repeats}): repeat k of seed s runs "
                f"seed s + k, so seed {b} would run twice; give seeds at least {repeats} apart",
            )


def grid_size(grid: dict[str, list[Any]]) -> int:
    """The number of grid points (every combination of the axes' values)."""
    return math.prod(len(v) for v in grid.values())


def run_name(point: Mapping[str, JsonValue], rep: int) -> str:
    """The run name of a grid point and repeat: "r_over_h=1_insertion_speed_mm_s=2_rep0"."""
    name = "_".join(f"{k.split('.')[-1]}={_slug(v)}" for k, v in point.items())
    return f"{name}_rep{rep}"


def _slug(value: Any) -> str:
    """A grid value as a folder-name fragment."""
    if isinstance(value, (list, tuple)):
        return "-".join(str(v) for v in value)
    return str(value)


def _values(axis: Any) -> list[Any]:
    """A grid axis's values: a single value (`{"controller.r_over_h": 1}`) is an axis of one."""
    if isinstance(axis, (str, bytes, dict)) or not isinstance(axis, Iterable):
        return [axis]
    return list(axis)


def run_grid(
    scenario_path: Path,
    grid: Mapping[str, JsonValue],
    out_dir: Path,
    *,
    repeats: int = 1,
    workers: int | None = None,
    writers: Sequence[str] | None = SWEEP_OUTPUTS,
    progress: Callable[[str, str], None] | None = None,
    monitor=None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    yes: bool = False,
) -> Comparison:
    """Run the grid in parallel; write runs/, results.* and the comparison into `out_dir`.

    `writers` are each run folder's outputs (`outputs.run_folder.WRITERS`); `scheduler` /
    `dask_local` run the grid on a Dask cluster instead of the local process pool; a rerun of
    the same command reuses the runs whose inputs have not changed (`jobs`); `monitor`
    is told the plan and each row (`jobs.Monitor`); more than `jobs.size.MAX_RUNS`
    runs need `yes`. String paths are fine.
    """
    scenario_path, out_dir = Path(scenario_path), Path(out_dir)
    axes = {k: _values(v) for k, v in grid.items()}
    check_size(grid_size(axes) * repeats, yes)
    check_folder(out_dir, "sweep")
    # the grid's own axes as columns of results.* and, where they vary beyond r/h and speed, as
    # groups of the comparison (the comparison's rows are per strategy, r/h and speed; a seed
    # axis's runs are repeats of one point, pooled with the --repeats)
    pooled = {R_OVER_H, STRATEGY, SEED, "controller.insertion_speed_mm_s"}
    columns = [k for k in axes if k != R_OVER_H]
    jobs = [
        Job(name, tuple(ov), {k: _value_of(ov, k) for k in columns})
        for name, ov in grid_overrides(axes, repeats)
    ]
    fingerprints = validate_jobs(scenario_path, jobs, monitor)  # every point, before any runs
    rows = run_jobs(
        scenario_path,
        jobs,
        out_dir,
        workers=workers,
        scheduler=scheduler,
        dask_local=dask_local,
        writers=writers,
        progress=None
        if progress is None
        else lambda r: progress(row_text(r, "name"), row_text(r, "status")),
        monitor=monitor,
        fingerprints=fingerprints,
    )
    records = [
        RunRecord(
            out_dir / "runs" / row_text(r, "name"),
            RunSummary.from_json_dict(json.loads(row_text(r, "summary"))),
        )
        for r in rows
        if r["status"] != "failed"
    ]
    varied = [k for k in axes if k not in pooled and len(axes[k]) > 1]
    return write_comparison(records, out_dir, varied)


def _value_of(overrides: Sequence[str], key: str) -> Any:
    """The value a job's overrides give `key` (a number where it is one)."""
    text = next(o.split("=", 1)[1] for o in overrides if o.split("=", 1)[0] == key)
    try:
        return float(text)
    except ValueError:
        return text
