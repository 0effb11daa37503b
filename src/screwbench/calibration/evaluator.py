"""The fit's simulations: each log's scenario run at a point (fitted values), its wrench
averaged over the log's depth bins (`Evaluator`).

The fit's cell is the scenario with every draw off (a log is one clamping of one fixture: the
drawn ranges describe many) and its sensor without the per-run zero and drift (the fitted bias
takes the zero's place), its noise and its quantisation (`NOISELESS`: a bin mean's
expectation; with the noise of one seed, a finite difference also differenced the samples a
bin gained or lost as the depth moved). Runs with other seeds, with the scenario's noise, and
with the sensor's zero and drift drawn, measure what the fit can not repeat
(`residual.seed_scatter`, `residual.nuisance_columns`).

The runs go together through the sweep's process pool (`jobs.run_jobs`): content-keyed
rows, so a stopped calibration resumes from its finished evaluations, and a result is never
reused when its inputs or versions changed.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from screwbench.calibration.keys import FitKey, overrides
from screwbench.calibration.log_set import job_tags
from screwbench.calibration.logs import MeasuredLog
from screwbench.calibration.residual import CHANNELS, bins_with_free_space
from screwbench.errors import RunsFailedError
from screwbench.jobs.job import Job
from screwbench.jobs.runner import SweepInterruptedError
from screwbench.jobs.size import describe_time
from screwbench.jobs.store import Row
from screwbench.json_types import JsonObject
from screwbench.sim.summary import RunSummary
from screwbench.sim.validity import NO_CONTACT, outside_the_model

# The logs' fixture: one clamping, no draw (module docstring).
FIXTURE_ONCE = (
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
    "misalignment.random_tilt_deg=0",
    "misalignment.random_offset_mm=0",
)
# The fit's cell: that fixture, and the sensor without its per-run zero and drift (the fitted
# bias takes the zero's place; runs with `zero=True` keep them, `Evaluator.jobs`).
MEAN_CELL = (
    *FIXTURE_ONCE,
    "sensor.bias_sd_n=0",
    "sensor.bias_sd_nm=0",
    "sensor.drift_sd_n_s=0",
    "sensor.drift_sd_nm_s=0",
)

# The fit's own runs read the wrench without noise or quantisation (module docstring). CHOSEN
# (measured on the validation's second hidden set, mu 0.12, tilt 0.35 deg, azimuth -100 deg,
# bias -0.8 N, fine steps 0.1 %: with the noise of one seed 260 runs, 354 s, bias -0.775 N and
# its interval missing; without, 184 runs, 219 s, every interval covering).
NOISELESS = (
    "sensor.force_noise_n=0",
    "sensor.torque_noise_nm=0",
    "sensor.force_lsb_n=0",
    "sensor.torque_lsb_nm=0",
)

BinMeans = list[np.ndarray]  # per log, the simulated wrench's bin means (bins x 6)


class CalibrationInterruptedError(SweepInterruptedError):
    """Ctrl-C or SIGTERM stopped a calibration; the runs finished are kept in its folder and
    the same command reuses them (the CLI exits 130).

    Args:
        before: the calibration's runs done before the interrupted batch (all kept).
        stopped: the batch's interruption (its `kept` of its `total`).
        folder: the runs' sweep folder.
    """

    def __init__(self, before: int, stopped: SweepInterruptedError, folder: Path) -> None:
        super().__init__(before + stopped.kept, before + stopped.total)
        self.args = (
            f"interrupted: {self.kept} runs of the calibration kept in {folder} ({before} "
            f"before the last batch and {stopped.kept} of its {stopped.total}); run the same "
            "command to resume: the kept runs are reused",
        )


class Evaluator:
    """Runs the logs' scenarios at points (fitted values), caching bin means by point.

    Args:
        scenario_path: the scenario the logs were taken in.
        logs: the measured logs (each gives its strategy's overrides).
        keys: the fitted keys (a point is one value per key, file units).
        edges: each log's depth-bin edges (mm).
        tree: the scenario's data (vector keys are written whole, `keys.overrides`).
        out_dir: the runs' sweep folder (finished runs are reused).
        workers: processes (default one per core).
        progress: called with a line of progress.
        fixed: the `--set` overrides the fit keeps.
        free: each log's free-space span (mm; `residual.free_space_span`), or None.
    """

    def __init__(
        self,
        scenario_path: Path,
        logs: list[MeasuredLog],
        keys: list[FitKey],
        edges: list[np.ndarray],
        tree: JsonObject,
        out_dir: Path,
        workers: int | None,
        progress: Callable[[str], None] | None,
        fixed: tuple[str, ...],
        free: Sequence[tuple[float, float] | None] | None = None,
    ) -> None:
        self.scenario_path, self.logs, self.keys, self.edges = scenario_path, logs, keys, edges
        self.tree, self.out_dir, self.workers, self.progress = tree, out_dir, workers, progress
        self.fixed = fixed
        self.free = list(free) if free is not None else [None] * len(logs)
        self.cache: dict[tuple[Any, ...], BinMeans] = {}
        self.outside: dict[tuple[Any, ...], list[str]] = {}  # by point: "LOG: REASON"
        self.no_contact: dict[tuple[Any, ...], list[str]] = {}  # by point: logs never touching
        self.runs = 0
        self.runs_new = 0  # of them, simulated (the rest reused from `out_dir`)
        self.runs_outside = 0
        self.tags = job_tags(logs)  # each log's part of its runs' names (unique)
        self.most_runs: int | None = None  # the fit's bound, shown with the progress
        self.started = time.perf_counter()

    def jobs(self, values: np.ndarray, seed: int | None = None, zero: bool = False) -> list[Job]:
        """The logs' runs at `values`: the fit's cell (`MEAN_CELL`, `NOISELESS`); with `seed`,
        the scenario's noise drawn from it; with `zero` too, the scenario's sensor, its zero
        and drift drawn."""
        jobs = []
        cell = (*(FIXTURE_ONCE if zero else MEAN_CELL), *self.fixed)
        cell = (*cell, *NOISELESS) if seed is None else (*cell, f"run.seed={seed}")
        for log, tag, edges in zip(self.logs, self.tags, self.edges, strict=True):
            depth = run_depth(float(edges[-1]))
            sets = (
                *cell,
                *log.overrides,
                f"run.depth_mm={depth!r}",
                f"run.window_mm=[{float(edges[0])!r}, {depth!r}]",
                *overrides(self.keys, list(values), self.tree),
            )
            digest = hashlib.sha1("\n".join(sets).encode()).hexdigest()[:12]
            jobs.append(Job(name=f"{tag}-{digest}", overrides=sets))
        return jobs

    def __call__(
        self,
        points: Sequence[np.ndarray],
        seeds: Sequence[int | None] | None = None,
        zero: bool = False,
    ) -> list[BinMeans]:
        """Each point's simulated bin means, per log (runs what is not cached, together);
        `seeds`: a `run.seed` per point (None: the scenario's); `zero`: see `jobs`."""
        from screwbench.jobs.runner import run_jobs

        seeds = [None] * len(points) if seeds is None else list(seeds)
        keys = _cache_keys(points, seeds, zero)
        todo = {
            k: (p, s) for k, p, s in zip(keys, points, seeds, strict=True) if k not in self.cache
        }
        if todo:
            jobs = {k: self.jobs(p, s, zero) for k, (p, s) in todo.items()}
            flat = [j for js in jobs.values() for j in js]
            new = [0]

            def simulated(row: Row) -> None:
                new[0] += 1

            try:
                rows = run_jobs(
                    self.scenario_path,
                    flat,
                    self.out_dir,
                    workers=self.workers,
                    writers=("timeseries",),
                    progress=simulated,
                )
            except SweepInterruptedError as stopped:
                raise CalibrationInterruptedError(self.runs, stopped, self.out_dir) from None
            self.runs_new += new[0]
            by_name = {r["name"]: r for r in rows}
            self.runs += len(flat)
            for k, js in jobs.items():
                self.cache[k] = [
                    self._bins(j, by_name[j.name], e, f)
                    for j, e, f in zip(js, self.edges, self.free, strict=True)
                ]
                self.outside[k], self.no_contact[k] = [], []
                for j, log in zip(js, self.logs, strict=True):
                    row = by_name[j.name]
                    reasons = _invalid_reasons(row)
                    if row.get("valid") is False:
                        physics = outside_the_model(reasons)
                        self.outside[k] += [f"{log.label}: {r}" for r in physics[:1]]
                    if any(str(r).startswith(NO_CONTACT) for r in reasons):
                        self.no_contact[k].append(log.label)
                self.runs_outside += len(self.outside[k])
            if self.progress is not None:
                plural = "s" if len(flat) > 1 else ""
                self.progress(
                    f"{len(flat)} run{plural} done, {new[0]} simulated, {len(flat) - new[0]} "
                    f"reused from {self.out_dir} ({self._so_far()})"
                )
        return [self.cache[k] for k in keys]

    def _so_far(self) -> str:
        """ "12 of at most 140 runs in all, 9 s; at most 1 min more at this rate"."""
        elapsed_s = time.perf_counter() - self.started
        if self.most_runs is None:
            return f"{self.runs} in all, {elapsed_s:.0f} s"
        left = max(0, self.most_runs - self.runs)
        more = describe_time(left * elapsed_s / max(1, self.runs))
        return (
            f"{self.runs} of at most {self.most_runs} runs in all, {elapsed_s:.0f} s; at most "
            f"{more.removeprefix('about ')} more at this rate"
        )

    def outside_validity(
        self,
        points: Sequence[np.ndarray],
        seeds: Sequence[int | None] | None = None,
        zero: bool = False,
    ) -> list[str]:
        """The runs of these points (run already) whose physics is outside the model's
        validity, as "LOG: REASON" (`sim.validity.outside_the_model`: a penetration past its
        limit, a contact passed through), each once."""
        return self._found(self.outside, points, seeds, zero)

    def never_touching(self, points: Sequence[np.ndarray]) -> list[str]:
        """The logs whose runs at these points have no contact in their window."""
        return self._found(self.no_contact, points, None, False)

    def _found(
        self,
        table: dict[tuple[Any, ...], list[str]],
        points: Sequence[np.ndarray],
        seeds: Sequence[int | None] | None,
        zero: bool,
    ) -> list[str]:
        found: list[str] = []
        for k in _cache_keys(points, seeds, zero):
            found += [r for r in table.get(k, []) if r not in found]
        return found

    def _bins(
        self,
        job: Job,
        row: Row,
        edges: np.ndarray,
        free: tuple[float, float] | None,
    ) -> np.ndarray:
        import pandas as pd

        if row.get("status") == "failed":
            raise RunsFailedError(f"calibrate: run {job.name} failed: {row.get('reason')}")
        table = pd.read_csv(self.out_dir / "runs" / job.name / "timeseries.csv")
        means, _ = bins_with_free_space(
            table["depth_mm"].to_numpy(), table[list(CHANNELS)].to_numpy(), edges, free
        )
        # A run that stopped short (jammed, missed) keeps its last wrench over the bins it did
        # not reach: finite, and far from a log that went on.
        for i in range(2 if free is not None else 1, len(means)):
            if np.isnan(means[i]).any():
                means[i] = means[i - 1]
        return np.nan_to_num(means)


def run_depth(window_end_mm: float) -> float:
    """The simulated run's depth: the window's end (on a 0.01 mm grid)."""
    return math.ceil(window_end_mm * 100.0 - 1e-9) / 100.0


def _invalid_reasons(row: Row) -> tuple[str, ...]:
    """Why a row's run is not valid (`RunSummary.invalid_reasons`; none for a failed job)."""
    raw = row.get("summary")
    if not isinstance(raw, str):
        return ()
    import json

    return RunSummary.from_json_dict(json.loads(raw)).invalid_reasons


def _cache_keys(
    points: Sequence[np.ndarray], seeds: Sequence[int | None] | None, zero: bool
) -> list[tuple[Any, ...]]:
    """The cache's key of each point: its values to 1e-12, its seed and `zero`."""
    seeds = [None] * len(points) if seeds is None else list(seeds)
    return [(*np.round(p, 12), s, zero) for p, s in zip(points, seeds, strict=True)]
