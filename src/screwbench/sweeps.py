"""Sweeps at scale: a list of runs, executed on a process pool or a Dask cluster, one row each.

A sweep is a base scenario and a list of jobs (name + `--set` overrides). Jobs come from a grid
(`--param`) or from a sweep YAML with seeded random distributions (`load_sweep_file`). Each
finished job leaves `rows/<name>.json` (written atomically), so an interrupted sweep resumes by
skipping the names it finds; `results.csv` and `results.parquet` are assembled from the rows.
A job that raises is a row with status "failed" and the reason; a job that kills its worker
process is found by re-running the jobs of the broken pool one at a time, and is recorded the
same way. The sweep goes on either way.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import warnings
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from screwbench.errors import ConfigError

# Summary fields that measure the machine, not the physics (left out of "identical" checks).
TIMING_FIELDS = ("wall_time_s", "realtime_factor", "mj_step_time_s")
ROW_FIELDS = (
    "status",
    "reason",
    "depth_reached_mm",
    "mean_fz_window_n",
    "mean_abs_fx_window_n",
    "mean_abs_fy_window_n",
    "max_abs_force_n",
    "max_abs_mz_nm",
    "max_penetration_mm",
    "insertion_speed_mm_s",
    "sim_time_s",
    "wall_time_s",
)


@dataclass(frozen=True)
class Job:
    """One run of a sweep: a unique name and the overrides applied to the base scenario."""

    name: str
    overrides: tuple[str, ...]
    params: dict[str, Any] = field(default_factory=dict)


def execute(
    scenario_path: str, job: Job, runs_dir: str | None, rerun: bool = False
) -> dict[str, Any]:
    """Run one job (in a worker) and return its row; never raises for a failing simulation."""
    from screwbench.scenario import ScrewConstraintWarning, load_scenario
    from screwbench.simulation import run_scenario

    row: dict[str, Any] = {"name": job.name, **job.params}
    try:
        with warnings.catch_warnings():  # the sweep's caller has shown them when validating
            warnings.simplefilter("ignore", ScrewConstraintWarning)
            scenario = load_scenario(scenario_path, list(job.overrides))
        result = run_scenario(scenario)
        if runs_dir is not None:
            from screwbench.recorder import write_run

            write_run(result, Path(runs_dir) / job.name, rerun=rerun)
    except Exception as exc:  # a sweep records the failure and goes on
        row.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        return row
    s = result.summary
    row.update({k: s.get(k) for k in ROW_FIELDS})
    c = scenario.controller
    row["strategy"] = c.strategy
    row["r_over_h"] = c.r_over_h if c.strategy == "screw" else 0.0
    point = s.get("jamming_point") or {}
    for key in ("fx_over_fz", "my_over_rfz", "depth_from_mouth_mm"):
        row[f"jam_{key}"] = point.get(key)
    row["summary"] = json.dumps({k: v for k, v in s.items() if k not in TIMING_FIELDS})
    return row


def _failed(job: Job, reason: str) -> dict[str, Any]:
    return {"name": job.name, **job.params, "status": "failed", "reason": reason}


class RowStore:
    """rows/<name>.json under a sweep folder: the resumable record of finished jobs."""

    def __init__(self, out_dir: Path) -> None:
        self.dir = Path(out_dir) / "rows"
        self.dir.mkdir(parents=True, exist_ok=True)

    def finished(self) -> set[str]:
        """Names with a row that is not a failure (failures are retried on resume)."""
        done = set()
        for p in self.dir.glob("*.json"):
            if json.loads(p.read_text()).get("status") != "failed":
                done.add(p.stem)
        return done

    def put(self, row: dict[str, Any]) -> None:
        fd, tmp = tempfile.mkstemp(dir=self.dir, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump(row, f)
        os.replace(tmp, self.dir / f"{row['name']}.json")

    def rows(self, names: Iterable[str]) -> list[dict[str, Any]]:
        return [json.loads((self.dir / f"{n}.json").read_text()) for n in names]


def run_jobs(
    scenario_path: Path,
    jobs: list[Job],
    out_dir: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    write_runs: bool = True,
    rerun: bool = False,
    progress: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Execute the jobs not yet finished in `out_dir`; return every job's row, in job order.

    Args:
        scenario_path: the base scenario file.
        jobs: the runs (names unique).
        out_dir: sweep folder (rows/, runs/, results.csv, results.parquet).
        workers: local process-pool size (default: one per core, at most one per job).
        scheduler: address of a Dask scheduler (tcp://HOST:PORT) to run on instead.
        dask_local: start a Dask LocalCluster with this many single-threaded workers.
        write_runs: also write each run's folder (runs/<name>/) from the worker.
        rerun: with `write_runs`, also write each run's run.rrd.
        progress: called with each new row as it arrives.
    """
    names = [j.name for j in jobs]
    if len(set(names)) != len(names):
        raise ConfigError("sweep", "job names must be unique")
    store = RowStore(out_dir)
    done = store.finished()
    todo = [j for j in jobs if j.name not in done]
    runs_dir = str(Path(out_dir) / "runs") if write_runs else None

    def record(row: dict[str, Any]) -> None:
        store.put(row)
        if progress is not None:
            progress(row)

    if todo:
        if scheduler or dask_local:
            _run_dask(str(scenario_path), todo, runs_dir, rerun, scheduler, dask_local, record)
        else:
            n = workers or min(len(todo), os.cpu_count() or 1)
            _run_pool(str(scenario_path), todo, runs_dir, rerun, n, record)
    rows = store.rows(names)
    write_results(rows, Path(out_dir))
    return rows


def _run_pool(
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    rerun: bool,
    workers: int,
    record: Callable[[dict[str, Any]], None],
) -> None:
    suspects: list[Job] = []
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [(j, pool.submit(execute, scenario_path, j, runs_dir, rerun)) for j in jobs]
        for job, fut in futures:
            try:
                record(fut.result())
            except BrokenProcessPool:
                suspects.append(job)
    for job in suspects:  # one at a time in a fresh process: find the job that kills it
        with ProcessPoolExecutor(max_workers=1) as pool:
            try:
                record(pool.submit(execute, scenario_path, job, runs_dir, rerun).result())
            except BrokenProcessPool:
                record(_failed(job, "worker process died (crash in the simulation)"))


def _run_dask(
    scenario_path: str,
    jobs: list[Job],
    runs_dir: str | None,
    rerun: bool,
    scheduler: str | None,
    dask_local: int | None,
    record: Callable[[dict[str, Any]], None],
) -> None:
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=dask_local, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        scenario_path = str(Path(scenario_path).resolve())
        if runs_dir is not None:
            runs_dir = str(Path(runs_dir).resolve())
        futures = {
            client.submit(
                execute, scenario_path, j, runs_dir, rerun, key=f"run-{j.name}", pure=False
            ): j
            for j in jobs
        }
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                record(fut.result())
            except Exception as exc:  # KilledWorker and friends: the worker died on this job
                record(_failed(job, f"{type(exc).__name__}: {exc}"))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def write_results(rows: list[dict[str, Any]], out_dir: Path) -> None:
    """results.csv and results.parquet: one row per run (the summary JSON as a string column)."""
    import csv

    import pyarrow as pa
    import pyarrow.parquet as pq

    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    columns = {k: [r.get(k) for r in rows] for k in keys}
    pq.write_table(pa.table(columns), Path(out_dir) / "results.parquet")
    with open(Path(out_dir) / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in keys if k != "summary"], extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


# --- randomised sweeps ----------------------------------------------------------------------


@dataclass(frozen=True)
class SweepFile:
    """A sweep YAML: base scenario, strategies, random parameters, number of samples."""

    scenario: Path
    samples: int
    seed: int
    random: dict[str, Any]  # key -> distribution, or a list of them (a vector)
    strategies: dict[str, list[str]]
    levels: dict[str, Any] | None
    overrides: list[str] = field(default_factory=list)


def load_sweep_file(path: str | Path) -> SweepFile:
    """Read a sweep YAML.

    Format::

        scenario: table5.yaml          # relative to this file
        samples: 100                   # random draws (each run with every strategy)
        seed: 0
        set: [controller.motion_step_mm=0.5]   # overrides for every run (optional)
        strategies:                    # name -> overrides
          linear: [controller.strategy=linear]
          screw: [controller.strategy=screw, controller.r_over_h=1]
        random:                        # key path -> {uniform: [lo, hi]} | {normal: [mean, sd]}
          misalignment.hole_tilt_deg: {uniform: [0.1, 1.0]}
          cell.friction: {normal: [0.15, 0.02]}
          misalignment.hole_offset_mm: [{normal: [0, 0.1]}, {normal: [0, 0.1]}]   # a vector

    Raises:
        ConfigError: naming the file and the field.
    """
    path = Path(path)
    try:
        tree = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(str(path), f"cannot read sweep file ({type(exc).__name__})") from None
    known = {"scenario", "samples", "seed", "set", "random", "strategies", "levels"}
    for key in tree:
        if key not in known:
            raise ConfigError(f"{path}: {key}", f"unknown key; one of {sorted(known)}")
    if "scenario" not in tree:
        raise ConfigError(f"{path}: scenario", "missing")
    samples = tree.get("samples", 10)
    if not isinstance(samples, int) or samples < 1:
        raise ConfigError(f"{path}: samples", f"must be a positive integer, got {samples!r}")
    random = tree.get("random", {}) or {}
    for key, spec in random.items():
        for part in spec if isinstance(spec, list) and spec else [spec]:
            if not (
                isinstance(part, dict) and len(part) == 1 and next(iter(part)) in DISTRIBUTIONS
            ):
                raise ConfigError(
                    f"{path}: random.{key}",
                    f"must be one of {list(DISTRIBUTIONS)} (or a list of them for a vector)",
                )
            (args,) = part.values()
            if not (isinstance(args, list) and len(args) == 2):
                raise ConfigError(f"{path}: random.{key}", "needs two numbers")
    strategies = tree.get("strategies") or {"linear": ["controller.strategy=linear"]}
    common = tree.get("set") or []
    for name, items in [("set", common)] + [(f"strategies.{k}", v) for k, v in strategies.items()]:
        if not (isinstance(items, list) and all(isinstance(o, str) and "=" in o for o in items)):
            raise ConfigError(f"{path}: {name}", "must be a list of KEY.PATH=VALUE overrides")
    return SweepFile(
        scenario=(path.parent / tree["scenario"]).resolve(),
        samples=samples,
        seed=int(tree.get("seed", 0)),
        random=random,
        strategies={k: list(v) for k, v in strategies.items()},
        levels=tree.get("levels"),
        overrides=list(common),
    )


DISTRIBUTIONS = ("uniform", "normal")


def _draw(rng: np.random.Generator, spec: dict[str, list[float]]) -> float:
    """One value of `{uniform: [lo, hi]}` or `{normal: [mean, sd]}`, to 6 significant digits."""
    ((kind, (a, b)),) = spec.items()
    value = rng.uniform(a, b) if kind == "uniform" else rng.normal(a, b)
    return float(f"{value:.6g}")


def random_jobs(sweep: SweepFile) -> list[Job]:
    """One job per sample and strategy; the draws depend only on (seed, sample index), in the
    order the keys are listed. A vector key's components are the columns `key[0]`, `key[1]`..."""
    jobs = []
    for i in range(sweep.samples):
        rng = np.random.default_rng([sweep.seed, i])
        draw: dict[str, float | list[float]] = {}
        columns: dict[str, float] = {}
        for key, spec in sweep.random.items():
            if isinstance(spec, list):
                draw[key] = [_draw(rng, part) for part in spec]
                columns.update({f"{key}[{j}]": v for j, v in enumerate(draw[key])})
            else:
                draw[key] = columns[key] = _draw(rng, spec)
        overrides = sweep.overrides + [f"{k}={v}" for k, v in draw.items()] + [f"run.seed={i}"]
        for name, extra in sweep.strategies.items():
            params = {"sample": i, "variant": name, **columns}
            jobs.append(Job(f"{name}_{i:05d}", tuple(overrides + extra), params))
    return jobs


def success_rates(
    rows: list[dict[str, Any]], key: str, edges: np.ndarray
) -> dict[str, list[dict[str, Any]]]:
    """Per variant and bin of `key`: runs, success rate (status inserted) with its 95 % Wilson
    interval (`ci95`, scipy's binomtest), mean depth, mean F_z of the inserted runs."""
    from scipy.stats import binomtest

    out: dict[str, list[dict[str, Any]]] = {}
    for variant in sorted({r["variant"] for r in rows}):
        bins = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            sel = [r for r in rows if r["variant"] == variant and lo <= r[key] < hi]
            ok = [r for r in sel if r["status"] == "inserted"]
            fz = [r["mean_fz_window_n"] for r in ok if r.get("mean_fz_window_n") is not None]
            ci = binomtest(len(ok), len(sel)).proportion_ci(method="wilson") if sel else None
            bins.append(
                {
                    "lo": float(lo),
                    "hi": float(hi),
                    "runs": len(sel),
                    "success_rate": len(ok) / len(sel) if sel else math.nan,
                    "ci95": [float(ci.low), float(ci.high)] if ci else [math.nan, math.nan],
                    "mean_depth_mm": float(np.mean([r["depth_reached_mm"] or 0 for r in sel]))
                    if sel
                    else math.nan,
                    "mean_fz_n": float(np.mean(fz)) if fz else math.nan,
                }
            )
        out[variant] = bins
    return out
