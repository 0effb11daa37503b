"""`calibrate`: fit scenario keys to measured insertion logs by least squares of the simulated
wrench against the measured one over depth, all logs at once; intervals from the Jacobian at
the optimum (`residual.intervals`).

How (docs/calibration.md says why): every residual is a whole closed-loop screwbench run per
log (Eq. 41/42 reading the simulated sensor, the contact stages, the grasp), so the fit is
`scipy.optimize.least_squares` (trust region, box bounds) in the keys scaled to their bounds,
with a forward-difference Jacobian whose perturbed points run together on the sweep's process
pool (`studies.jobs.run_jobs`: content-keyed rows, so a stopped calibration resumes from its
finished evaluations, and a result is never reused when its inputs or versions changed).
`mujoco.sysid` rolls out one model open-loop from recorded controls and can not run this loop;
`mujoco.minimize.least_squares` starts at the Gauss-Newton step and raises its regulariser by
1.26x per rejected trial, each trial a simulation of every log.

The fit's cell is the scenario with every draw off (a log is one clamping of one fixture: the
drawn ranges describe many) and its sensor without the per-run zero and drift (the fitted bias
takes the zero's place); its noise and quantisation stay, from one seed, so a finite
difference is not the difference of two noise draws. What the fit can not repeat (the zero
and drift of each log, where stick-slip falls) is measured by runs of other seeds with the
scenario's sensor (`_scatter`): it weights the residuals and widens the intervals.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from screwbench.errors import ConfigError, RunsFailedError
from screwbench.outputs.folders import check_folder, claim_folder
from screwbench.scenario import load_scenario
from screwbench.studies.calibration.keys import FD_STEP_FRACTION, FitKey, overrides, parse_fit
from screwbench.studies.calibration.logs import MeasuredLog, read_log
from screwbench.studies.calibration.residual import (
    CHANNELS,
    UNDETERMINED_FRACTION,
    bin_edges,
    channel_noise,
    depth_bins,
    intervals,
)
from screwbench.studies.jobs.job import Job

# The logs' fixture: one clamping, no draw (module docstring).
FIXTURE_ONCE = (
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
    "misalignment.random_tilt_deg=0",
    "misalignment.random_offset_mm=0",
)
# The fit's cell: that fixture, and the sensor without its per-run zero and drift (the fitted
# bias takes the zero's place; the scatter's runs keep them, `_Evaluator.jobs`).
MEAN_CELL = (
    *FIXTURE_ONCE,
    "sensor.bias_sd_n=0",
    "sensor.bias_sd_nm=0",
    "sensor.drift_sd_n_s=0",
    "sensor.drift_sd_nm_s=0",
)
MOUTH_SKIP_MM = 1.0  # the default window starts this far below the chamfer's bottom: the mouth's
# transient (the tip finding the chamfer) depends on the approach more than on any fitted key


@dataclass(kw_only=True)
class Calibration:
    """What `calibrate` found.

    Attributes:
        keys: the fitted keys (bounds, initial values).
        values: the fitted values (file units).
        half_width: each value's 95 % interval half-width (inf: the logs do not see it).
        determined: whether the interval covers less than half the key's bounds.
        correlation: the parameters' correlation matrix.
        covariance: their covariance (file units).
        residual_rms: per channel, the RMS of simulated minus measured bin means (N, N m).
        logs: the measured logs.
        edges: each log's depth-bin edges (mm).
        measured: each log's measured bin means (bins x 6).
        fitted: each log's simulated bin means at the fitted values.
        initial_fit: each log's simulated bin means at the initial values.
        evaluations: simulated runs (all logs, every point the fit asked for).
        iterations: the optimiser's Jacobian evaluations.
        wall_time_s: how long it took.
        message: the optimiser's reason for stopping.
        fixed: the `--set` overrides the fit kept.
        fitted_sets: the overrides that set the fitted values (a vector key written whole).
    """

    keys: list[FitKey]
    values: np.ndarray
    half_width: np.ndarray
    determined: list[bool]
    correlation: np.ndarray
    covariance: np.ndarray
    residual_rms: dict[str, float]
    logs: list[MeasuredLog]
    edges: list[np.ndarray]
    measured: list[np.ndarray]
    fitted: list[np.ndarray]
    initial_fit: list[np.ndarray]
    evaluations: int
    iterations: int
    wall_time_s: float
    message: str
    scenario_path: Path
    window_mm: tuple[float, float] | None
    bin_mm: float
    fixed: tuple[str, ...] = ()
    fitted_sets: tuple[str, ...] = ()

    def interval(self, i: int) -> tuple[float, float]:
        """The 95 % interval of key i, clipped to its bounds."""
        k = self.keys[i]
        lo, hi = self.values[i] - self.half_width[i], self.values[i] + self.half_width[i]
        return max(lo, k.lo), min(hi, k.hi)


class _Evaluator:
    """Runs the logs' scenarios at points (fitted values), caching bin means by point."""

    def __init__(
        self,
        scenario_path: Path,
        logs: list[MeasuredLog],
        keys: list[FitKey],
        edges: list[np.ndarray],
        tree: dict[str, Any],
        out_dir: Path,
        workers: int | None,
        progress: Callable[[str], None] | None,
        fixed: tuple[str, ...],
    ) -> None:
        self.scenario_path, self.logs, self.keys, self.edges = scenario_path, logs, keys, edges
        self.tree, self.out_dir, self.workers, self.progress = tree, out_dir, workers, progress
        self.fixed = fixed
        self.cache: dict[tuple[Any, ...], list[np.ndarray]] = {}
        self.runs = 0

    def jobs(self, values: np.ndarray, seed: int | None = None, zero: bool = False) -> list[Job]:
        """The logs' runs at `values`: the fit's cell with the scenario's seed or `seed`; with
        `zero`, the scenario's sensor, its zero and drift drawn from the seed."""
        jobs = []
        cell = (*(FIXTURE_ONCE if zero else MEAN_CELL), *self.fixed)
        if seed is not None:
            cell = (*cell, f"run.seed={seed}")
        for log, edges in zip(self.logs, self.edges, strict=True):
            depth = _run_depth(float(edges[-1]))
            sets = (
                *cell,
                *log.overrides,
                f"run.depth_mm={depth!r}",
                f"run.window_mm=[{float(edges[0])!r}, {depth!r}]",
                *overrides(self.keys, list(values), self.tree),
            )
            digest = hashlib.sha1("\n".join(sets).encode()).hexdigest()[:12]
            jobs.append(Job(name=f"{log.label}-{digest}", overrides=sets))
        return jobs

    def __call__(
        self,
        points: Sequence[np.ndarray],
        seeds: Sequence[int | None] | None = None,
        zero: bool = False,
    ) -> list[list[np.ndarray]]:
        """Each point's simulated bin means, per log (runs what is not cached, together);
        `seeds`: a `run.seed` per point (None: the scenario's); `zero`: see `jobs`."""
        from screwbench.studies.jobs.runner import run_jobs

        seeds = [None] * len(points) if seeds is None else list(seeds)
        keys = [(*np.round(p, 12), s, zero) for p, s in zip(points, seeds, strict=True)]
        todo = {
            k: (p, s) for k, p, s in zip(keys, points, seeds, strict=True) if k not in self.cache
        }
        if todo:
            jobs = {k: self.jobs(p, s, zero) for k, (p, s) in todo.items()}
            flat = [j for js in jobs.values() for j in js]
            rows = run_jobs(
                self.scenario_path,
                flat,
                self.out_dir,
                workers=self.workers,
                writers=("timeseries",),
            )
            by_name = {r["name"]: r for r in rows}
            self.runs += len(flat)
            for k, js in jobs.items():
                self.cache[k] = [
                    self._bins(j, by_name[j.name], e) for j, e in zip(js, self.edges, strict=True)
                ]
            if self.progress is not None:
                self.progress(f"{len(flat)} runs done ({self.runs} in all)")
        return [self.cache[k] for k in keys]

    def _bins(self, job: Job, row: dict[str, Any], edges: np.ndarray) -> np.ndarray:
        import pandas as pd

        if row.get("status") == "failed":
            raise RunsFailedError(f"calibrate: run {job.name} failed: {row.get('reason')}")
        table = pd.read_csv(self.out_dir / "runs" / job.name / "timeseries.csv")
        means, _ = depth_bins(table["depth_mm"].to_numpy(), table[list(CHANNELS)].to_numpy(), edges)
        # A run that stopped short (jammed, missed) keeps its last wrench over the bins it did
        # not reach: finite, and far from a log that went on.
        for i in range(1, len(means)):
            if np.isnan(means[i]).any():
                means[i] = means[i - 1]
        return np.nan_to_num(means)


def _run_depth(window_end_mm: float) -> float:
    """The simulated run's depth: the window's end (on a 0.01 mm grid)."""
    return math.ceil(window_end_mm * 100.0 - 1e-9) / 100.0


def calibrate(
    scenario: str | Path,
    measured: Sequence[str | Path],
    *,
    fit: Sequence[str] | None = None,
    fixed: Sequence[str] = (),
    out: str | Path,
    window_mm: tuple[float, float] | None = None,
    bin_mm: float = 0.5,
    workers: int | None = None,
    max_evaluations: int = 25,
    progress: Callable[[str], None] | None = None,
) -> Calibration:
    """Fit scenario keys to measured logs.

    Args:
        scenario: the scenario the logs were taken in (robot, peg, hole, controller).
        measured: the logs (docs/calibration.md: CSV or Parquet, with the strategy in a header).
        fit: `KEY` or `KEY=LO:HI` specs (file units; default `keys.DEFAULT_FIT`).
        fixed: `key=value` overrides of the scenario that the fit keeps (what the user knows
            of the cell: a measured hole tilt, the sensor's noise).
        out: the calibration folder (its evaluations/ is a sweep folder: finished runs are reused).
        window_mm: the depth range compared (default: from `MOUTH_SKIP_MM` to where each log
            ends).
        bin_mm: the depth bins' width.
        workers: processes (default one per core).
        max_evaluations: the optimiser's residual evaluations at most (each runs every log).
        progress: called with a line of progress.

    Raises:
        ConfigError: bad keys, bounds, window or logs (naming the file or flag).
        RunsFailedError: a simulation failed.
        SweepInterruptedError: Ctrl-C (the finished evaluations are kept).
    """
    from scipy.optimize import least_squares

    started = time.perf_counter()
    scenario_path = Path(scenario)
    if bin_mm <= 0:
        raise ConfigError("--bin-mm", f"must be > 0, got {bin_mm:g}")
    if not measured:
        raise ConfigError("--measured", "give at least one log")
    check_folder(Path(out), "calibration")
    logs = [read_log(p, window_mm=window_mm) for p in measured]
    cell = (*MEAN_CELL, *fixed)
    base = load_scenario(scenario_path, list(cell))
    tree = base.to_dict()
    drawn = load_scenario(scenario_path, list(fixed)).to_dict()
    keys = [_start(k, drawn) for k in parse_fit(fit, tree)]
    edges = [bin_edges(_window(log, window_mm), bin_mm) for log in logs]
    for log in logs:  # every log's scenario, and the keys at both bounds, before anything runs
        load_scenario(scenario_path, [*cell, *log.overrides])
    for corner in ([k.lo for k in keys], [k.hi for k in keys]):
        load_scenario(scenario_path, [*cell, *overrides(keys, corner, tree)])

    measured_bins, counts = [], []
    for log, e in zip(logs, edges, strict=True):
        means, count = depth_bins(log.depth_mm, log.wrench, e)
        if (count == 0).any():
            empty = float(e[int(np.argmax(count == 0))])
            raise ConfigError(
                str(log.path), f"no sample in the depth bin from {empty:g} mm: use a wider --bin-mm"
            )
        measured_bins.append(means)
        counts.append(count)

    claim_folder(Path(out), "calibration")
    evaluate = _Evaluator(
        scenario_path,
        logs,
        keys,
        edges,
        tree,
        Path(out) / "evaluations",
        workers,
        progress,
        tuple(fixed),
    )
    spans = np.array([k.span for k in keys])

    def values_of(z: np.ndarray) -> np.ndarray:
        return np.array([k.unscaled(float(zi)) for k, zi in zip(keys, z, strict=True)])

    def residual_of(sim: list[np.ndarray]) -> np.ndarray:
        return np.concatenate(
            [((s - m) * w).ravel() for s, m, w in zip(sim, measured_bins, weights, strict=True)]
        )

    def fun(z: np.ndarray) -> np.ndarray:
        return residual_of(evaluate([values_of(z)])[0])

    iterations = [0]

    def jac(z: np.ndarray) -> np.ndarray:
        iterations[0] += 1
        steps = np.where(z + FD_STEP_FRACTION <= 1.0, FD_STEP_FRACTION, -FD_STEP_FRACTION)
        points = [z] + [z + steps[i] * np.eye(len(z))[i] for i in range(len(z))]
        sims = evaluate([values_of(p) for p in points])
        r0 = residual_of(sims[0])
        columns = [(residual_of(s) - r0) / steps[i] for i, s in enumerate(sims[1:])]
        if progress is not None:
            cost = 0.5 * float(r0 @ r0)
            shown = ", ".join(f"{k.name} {v:.4g}" for k, v in zip(keys, values_of(z), strict=True))
            progress(f"iteration {iterations[0]}: cost {cost:.4g} at {shown}")
        return np.stack(columns, axis=1)

    keys = _azimuth_start(keys, evaluate, measured_bins, progress)
    noise = np.median([channel_noise(log.wrench) for log in logs], axis=0)
    seeds = [base.run.seed + i for i in range(1, SCATTER_SEEDS + 1)]
    z = np.array([k.scaled(k.initial) for k in keys])
    weights: list[np.ndarray] = []
    message = ""
    for stage, (xtol, most) in enumerate(STAGES):  # each weighted by the scatter where it starts
        before = z.copy()
        scatter = _scatter(evaluate([values_of(z)] * SCATTER_SEEDS, seeds))
        weights[:] = [
            1.0 / np.sqrt(noise[None, :] ** 2 / c[:, None] + sd**2)
            for c, sd in zip(counts, scatter, strict=True)
        ]
        solution = least_squares(
            fun,
            z,
            jac=jac,
            bounds=(np.zeros(len(keys)), np.ones(len(keys))),
            method="trf",
            x_scale=1.0,
            xtol=xtol,
            ftol=1e-4,
            gtol=1e-8,
            max_nfev=min(most, max_evaluations),
        )
        z, message = np.asarray(solution.x), str(solution.message)
        if stage > 0 and np.max(np.abs(z - before)) < SETTLED:
            break
    values = values_of(z)
    jacobian = jac(z) / spans[None, :]  # d r / d value (file units)
    fitted = evaluate([values])[0]
    r = residual_of(fitted)
    sequences, start = [], 0
    for m in measured_bins:
        idx = np.arange(m.size).reshape(m.shape)
        sequences += [start + idx[:, c] for c in range(6)]
        start += m.size
    # What each log's own sensor zero and drift add (runs with them drawn): the intervals'
    # nuisance, not the weights (weighted by it, a linear log's bins lose 20x and a screw
    # log's stick-slip decides the fit: measured, mu 0.175 and a 1.5 N bias for 0.18 and 0).
    spread = _spread(evaluate([values] * SCATTER_SEEDS, seeds, zero=True), weights)
    found = intervals(jacobian, r, sequences, spread)
    determined = [
        bool(np.isfinite(h) and 2 * h < UNDETERMINED_FRACTION * k.span)
        for k, h in zip(keys, found.half_width, strict=True)
    ]
    diff = np.concatenate([s - m for s, m in zip(fitted, measured_bins, strict=True)])
    rms = {c: float(np.sqrt(np.mean(diff[:, i] ** 2))) for i, c in enumerate(CHANNELS)}
    initial = evaluate([np.array([k.initial for k in keys])])[0]
    return Calibration(
        keys=keys,
        values=values,
        half_width=found.half_width,
        determined=determined,
        correlation=found.correlation,
        covariance=found.covariance,
        residual_rms=rms,
        logs=logs,
        edges=edges,
        measured=measured_bins,
        fitted=fitted,
        initial_fit=initial,
        evaluations=evaluate.runs,
        iterations=iterations[0],
        wall_time_s=time.perf_counter() - started,
        message=message,
        scenario_path=scenario_path,
        window_mm=window_mm,
        bin_mm=bin_mm,
        fixed=tuple(fixed),
        fitted_sets=tuple(overrides(keys, list(values), tree)),
    )


# A fitted key set to zero whose scenario draws it starts at its drawn range's middle (a hole
# tilt of 0 touches nothing, and a fit started there sees no gradient).
_DRAWN_START = {"misalignment.hole_tilt_deg": "draw_tilt_deg"}
START_INSIDE = 0.05  # a start on a bound is moved this fraction of the bounds inside


def _start(key: FitKey, tree: dict[str, Any]) -> FitKey:
    """Where the fit of `key` starts (`_DRAWN_START`, `START_INSIDE`)."""
    initial = key.initial
    drawn = (tree.get("misalignment") or {}).get(_DRAWN_START.get(key.name, ""), None)
    if initial == 0.0 and drawn:
        initial = 0.5 * (float(drawn[0]) + float(drawn[1]))
    margin = START_INSIDE * key.span
    initial = min(max(initial, key.lo + margin), key.hi - margin)
    return dataclasses.replace(key, initial=initial)


AZIMUTH = "misalignment.hole_tilt_azimuth_deg"
# Runs of a point with other seeds, whose spread is the model's own scatter per bin (and, with
# the sensor's zero and drift drawn, the intervals' nuisance): CHOSEN, 4.
SCATTER_SEEDS = 4
# (xtol, evaluations at most) of the stages: a coarse fit with the scatter at the start, then
# fine ones, each with the scatter where the last ended (a start short of contact has no
# scatter where the optimum is in contact), until one moves the keys less than `SETTLED` of
# their bounds: CHOSEN. (Measured: with two stages a set's fit stopped at mu 0.2176, tilt
# 0.2507 deg, azimuth 160.49 deg, bias 0.31 N; started at the hidden 0.22, 0.25, 160, 0 it
# stayed there, every interval covering it.)
STAGES = ((1e-2, 10), (1e-3, 25), (1e-3, 25), (1e-3, 25))
SETTLED = 2e-3


def _spread(runs: list[list[np.ndarray]], weights: list[np.ndarray]) -> np.ndarray:
    """The scatter's runs as residual columns (`residual.intervals`' nuisance): each run's
    weighted deviation from their mean over sqrt(runs - 1), so that the columns' outer product
    estimates the covariance of a run's residual from what the fit does not estimate (a
    sensor's zero and drift, where stick-slip falls)."""
    columns = []
    per_log = [np.stack(bins) for bins in zip(*runs, strict=True)]  # runs x bins x 6, per log
    for k in range(len(runs)):
        columns.append(
            np.concatenate(
                [
                    ((sims[k] - sims.mean(axis=0)) * w).ravel()
                    for sims, w in zip(per_log, weights, strict=True)
                ]
            )
        )
    return np.stack(columns, axis=1) / np.sqrt(max(len(runs) - 1, 1))


def _scatter(runs: list[list[np.ndarray]]) -> list[np.ndarray]:
    """Per log, the standard deviation of each bin mean over runs that differ only in their
    seed: a screw insertion's stick-slip events fall at other depths from seed to seed (a
    bin's F_z moves by up to 10 N at r/h 1), a linear one's by ~0.01 N. A residual is weighted
    by this scatter and the log's noise together: the fit does not chase what the model itself
    can not repeat, and its cost is smooth enough to difference. (Measured on a linear log: the
    sensor's drawn zero and drift move a bin in contact by up to 0.2 N through the loop, more
    than the 0.03 N zero itself: a torque zero makes Eq. 41 tilt the peg.)"""
    per_log = zip(*runs, strict=True)
    return [np.std(np.stack(bins), axis=0, ddof=1) for bins in per_log]


def _tilt_moment_angle_deg(bins: Sequence[np.ndarray]) -> float | None:
    """The direction of the moment (mx, my) summed over every log's bins (deg), or None if
    it is too small to point anywhere (below 0.01 N m on average). A tilted bore bears on the
    peg at its tip and at the mouth: the couple's axis turns with the tilt's azimuth."""
    moment = np.concatenate([b[:, 3:5] for b in bins])
    total = moment.sum(axis=0)
    if np.linalg.norm(total) < 0.01 * len(moment):
        return None
    return float(np.degrees(np.arctan2(total[1], total[0])))


def _azimuth_start(
    keys: list[FitKey],
    evaluate: _Evaluator,
    measured: list[np.ndarray],
    progress: Callable[[str], None] | None,
) -> list[FitKey]:
    """Start the hole's tilt azimuth where the tilt's moment points as measured
    (`_tilt_moment_angle_deg`: it turns with the azimuth, one for one); two runs per log (the
    start and the start + 90 deg) give its offset and sense. A least squares started 90 deg or
    more away from the azimuth stops in another local minimum (measured: started at 0 deg for
    a hidden 40 deg, it ended at 96 deg with a 2 N force bias making up the difference)."""
    index = next((i for i, k in enumerate(keys) if k.name == AZIMUTH), None)
    wanted = _tilt_moment_angle_deg(measured)
    if index is None or wanted is None:
        return keys
    start = np.array([k.initial for k in keys])
    quarter = start.copy()
    up = start[index] + 90.0 <= keys[index].hi
    quarter[index] = start[index] + 90.0 if up else start[index] - 90.0
    sims = evaluate([start, quarter])
    at_start, at_quarter = _tilt_moment_angle_deg(sims[0]), _tilt_moment_angle_deg(sims[1])
    if at_start is None or at_quarter is None:
        return keys
    sense = np.sign(_wrap(at_quarter - at_start) * (quarter[index] - start[index])) or 1.0
    azimuth = _wrap(start[index] + sense * _wrap(wanted - at_start))
    k = keys[index]
    azimuth = min(max(azimuth, k.lo), k.hi)
    if progress is not None:
        progress(f"{AZIMUTH} starts at {azimuth:.1f} deg (the direction of the measured moment)")
    return [*keys[:index], dataclasses.replace(k, initial=azimuth), *keys[index + 1 :]]


def _wrap(angle_deg: float) -> float:
    return float((angle_deg + 180.0) % 360.0 - 180.0)


def _window(log: MeasuredLog, window_mm: tuple[float, float] | None) -> tuple[float, float]:
    lo, hi = log.depth_span_mm
    if window_mm is not None:
        return window_mm
    start = max(lo, MOUTH_SKIP_MM)
    if hi - start < 1.0:
        raise ConfigError(str(log.path), f"reaches {hi:g} mm: too short to compare (needs 2 mm)")
    return start, hi
