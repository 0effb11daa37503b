"""`calibrate`: fit scenario keys to measured insertion logs by least squares of the simulated
wrench against the measured one over depth, all logs at once; intervals from the Jacobian at
the optimum (`residual.intervals`).

Every residual is a whole closed-loop screwbench run per log (`evaluator`: the fit's cell, the
runs on the sweep's pool); the least squares is `solve` (trust region in the keys scaled to
their bounds, forward differences with Broyden updates between them), started where `start`
says, weighted by the log's noise and the model's own seed scatter (`residual.seed_scatter`),
its intervals widened by what the fit can not repeat (`residual.nuisance_columns`).
docs/calibration.md says why each piece is there, with what was measured without it.
"""

from __future__ import annotations

import os
import time
import warnings as warnings_module
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from screwbench.calibration.evaluator import MEAN_CELL, Evaluator
from screwbench.calibration.keys import FitKey, overrides, parse_fit
from screwbench.calibration.log_set import (
    check_contacts,
    check_files_once,
    contact_of,
    distinct_labels,
)
from screwbench.calibration.logs import MeasuredLog, read_log
from screwbench.calibration.problem import SCATTER_SEEDS, Problem
from screwbench.calibration.residual import (
    CHANNELS,
    UNDETERMINED_FRACTION,
    bin_edges,
    bins_with_free_space,
    channel_noise,
    free_space_span,
    intervals,
)
from screwbench.calibration.solve import (
    COARSE_STEP,
    STAGES,
    ForwardJacobian,
    fit_stages,
    smoothed_step,
)
from screwbench.calibration.start import azimuth_start, bias_start, start_of
from screwbench.cell.handle import site_to_tool
from screwbench.cell.sensor import raw_to_tool
from screwbench.errors import ConfigError, ScrewConstraintWarning
from screwbench.jobs.size import describe_time, run_seconds
from screwbench.outputs.folders import check_folder, claim_folder
from screwbench.scenario import load_scenario

__all__ = ["Calibration", "calibrate"]

POLISHED = " Then the intervals' Gauss-Newton step (solve.smoothed_step)."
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
        free: each log's free-space span (mm), whose bin is the first row of its bin means
            (the reading before contact: the sensor's zero), or None.
        measured: each log's measured bin means (bins x 6).
        fitted: each log's simulated bin means at the fitted values.
        initial_fit: each log's simulated bin means at the initial values.
        evaluations: runs (all logs, every point the fit asked for).
        simulated: of them, the runs simulated (the rest reused from the folder: a resume).
        iterations: the optimiser's Jacobians (forward differences or Broyden updates).
        refreshes: of them, the forward differences run.
        wall_time_s: how long it took.
        message: the optimiser's reason for stopping.
        fixed: the `--set` overrides the fit kept.
        fitted_sets: the overrides that set the fitted values (a vector key written whole).
        outside_validity: the runs at the fitted values (the fit's, the nuisance's; the seed
            scatter's where the last stage was weighted) outside the model's validity, "LOG:
            REASON" (`sim.validity.outside_the_model`): the fit is then not a result.
        runs_outside: how many of all the fit's runs were outside it.
        warnings: what else makes the fit doubtful (a log without contact, `log_set`; a log
            whose simulated run touches nothing).
        scenario_path: the scenario the logs were taken in.
        window_mm: the `--window` given (None: each log's own, `edges`).
        bin_mm: the depth bins' width.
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
    free: list[tuple[float, float] | None]
    measured: list[np.ndarray]
    fitted: list[np.ndarray]
    initial_fit: list[np.ndarray]
    evaluations: int
    simulated: int
    iterations: int
    refreshes: int
    wall_time_s: float
    message: str
    scenario_path: Path
    window_mm: tuple[float, float] | None
    bin_mm: float
    fixed: tuple[str, ...] = ()
    fitted_sets: tuple[str, ...] = ()
    outside_validity: tuple[str, ...] = ()
    runs_outside: int = 0
    warnings: tuple[str, ...] = ()

    def interval(self, i: int) -> tuple[float, float]:
        """The 95 % interval of key i, clipped to its bounds."""
        k = self.keys[i]
        lo, hi = self.values[i] - self.half_width[i], self.values[i] + self.half_width[i]
        return max(lo, k.lo), min(hi, k.hi)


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
        max_evaluations: each stage's residual evaluations at most (each runs every log; the
            forward differences are not counted; a stage's own limit is kept if lower).
        progress: called with a line of progress (the first: the bound on the runs and
            their time, `most_runs`).

    Raises:
        ConfigError: bad keys, bounds, window or logs (naming the file or flag; a log given
            twice, one whose F_z reads along the insertion, no log with contact: `log_set`).
        RunsFailedError: a simulation failed.
        CalibrationInterruptedError: Ctrl-C (the finished runs are kept, and counted).
    """
    started = time.perf_counter()
    scenario_path = Path(scenario)
    if bin_mm <= 0:
        raise ConfigError("--bin-mm", f"must be > 0, got {bin_mm:g}")
    if not measured:
        raise ConfigError("--measured", "give at least one log")
    check_folder(Path(out), "calibration")
    check_files_once(measured)
    logs = distinct_labels([read_log(p, window_mm=window_mm) for p in measured])
    cell = (*MEAN_CELL, *fixed)
    base = load_scenario(scenario_path, list(cell))
    tree = base.to_dict()
    drawn = load_scenario(scenario_path, list(fixed)).to_dict()
    keys = [start_of(k, drawn) for k in parse_fit(fit, tree)]
    windows = [_window(log, window_mm) for log in logs]
    edges = [bin_edges(w, bin_mm) for w in windows]
    for log in logs:  # every log's scenario, and the keys at both bounds, before anything runs
        _check_no_conflict(fixed, log)
        load_scenario(scenario_path, [*cell, *log.overrides])
    for corner in ([k.lo for k in keys], [k.hi for k in keys]):
        load_scenario(scenario_path, [*cell, *overrides(keys, corner, tree)])
    mouth_mm = 1e3 * base.cell_config().chamfer_depth_m
    free = [free_space_span(log.depth_mm, log.wrench, mouth_mm) for log in logs]
    contacts = [contact_of(log, f, w) for log, f, w in zip(logs, free, windows, strict=True)]
    log_warnings = check_contacts(logs, contacts, windows, keys)
    measured_bins, counts = _measured(logs, edges, free)

    claim_folder(Path(out), "calibration")
    evaluate = Evaluator(
        scenario_path,
        logs,
        keys,
        edges,
        tree,
        Path(out) / "evaluations",
        workers,
        progress,
        tuple(fixed),
        free,
    )
    evaluate.most_runs = most_runs(len(keys), len(logs), max_evaluations)
    if progress is not None:
        progress(_plan(evaluate, keys, workers))
        for line in log_warnings:
            progress(f"warning: {line}")
    scenario_start = [k.initial for k in keys]
    # The starts change the keys' initial values only (the evaluator reads their names).
    keys = azimuth_start(keys, evaluate, measured_bins, progress)
    has_free = [f is not None for f in free]
    A_tool_raw = raw_to_tool(site_to_tool(base.cell_config()))
    keys, held = bias_start(
        keys, evaluate, measured_bins, has_free, A_tool_raw, progress, at=scenario_start
    )
    noise = np.median([channel_noise(log.wrench) for log in logs], axis=0)
    seeds = [base.run.seed + i for i in range(1, SCATTER_SEEDS + 1)]
    problem = Problem(keys, evaluate, measured_bins, counts, noise, seeds, has_free)

    def shown(stage: int, z: np.ndarray, r: np.ndarray, refreshed: bool) -> None:
        if progress is not None:
            at = ", ".join(
                f"{k.name} {v:.5g}" for k, v in zip(keys, problem.values_of(z), strict=True)
            )
            how = "differences" if refreshed else "Broyden"
            progress(f"stage {stage + 1}: cost {0.5 * float(r @ r):.4g} ({how}) at {at}")

    solution = fit_stages(
        problem,
        problem.scaled([k.initial for k in keys]),
        max_evaluations=max_evaluations,
        held=held,
        progress=shown,
    )
    # The intervals' Jacobian: forward differences at the coarse step (measured: with the fine
    # step's, in a cell with the noise of one seed, a bias interval 12x narrower, missing),
    # and its Gauss-Newton step where it lowers the cost (`solve.smoothed_step`).
    jacobian = ForwardJacobian(problem.residuals, COARSE_STEP).differences(solution.z)
    z, polished = smoothed_step(problem.residuals, solution.z, jacobian)
    if polished and progress is not None:
        progress("the intervals' Gauss-Newton step lowered the cost: the fit moves there")
    values = problem.values_of(z)
    jacobian = jacobian / problem.spans[None, :]  # d r / d value (file units)
    fitted = evaluate([values])[0]
    found = intervals(
        jacobian, problem.residual_of(fitted), problem.sequences(), problem.nuisance(z)
    )
    determined = [
        bool(np.isfinite(h) and 2 * h < UNDETERMINED_FRACTION * k.span)
        for k, h in zip(keys, found.half_width, strict=True)
    ]
    weighted_at = problem.values_of(problem.weighted_at)
    outside = [
        *evaluate.outside_validity([values]),
        *evaluate.outside_validity([weighted_at] * SCATTER_SEEDS, seeds),
        *evaluate.outside_validity([values] * SCATTER_SEEDS, seeds, zero=True),
    ]
    warnings = [
        *log_warnings,
        *(
            f"{label}: the simulated run at the fitted values touches nothing in the window: "
            "fit or --set the fixture's tilt or offset (misalignment.*) so that the model's peg "
            "meets the bore where the log's does"
            for label in evaluate.never_touching([values])
        ),
    ]
    if progress is not None:
        late = warnings[len(log_warnings) :]
        for line in [*(f"outside the model's validity: {r}" for r in outside[:1]), *late]:
            progress(f"warning: {line}")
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
        free=free,
        measured=measured_bins,
        fitted=fitted,
        initial_fit=initial,
        evaluations=evaluate.runs,
        simulated=evaluate.runs_new,
        iterations=solution.jacobian_calls,
        refreshes=solution.refreshes,
        wall_time_s=time.perf_counter() - started,
        message=f"{solution.message}{POLISHED if polished else ''}",
        scenario_path=scenario_path,
        window_mm=window_mm,
        bin_mm=bin_mm,
        fixed=tuple(fixed),
        fitted_sets=tuple(overrides(keys, list(values), tree)),
        outside_validity=tuple(dict.fromkeys(outside)),
        warnings=tuple(warnings),
        runs_outside=evaluate.runs_outside,
    )


def most_runs(keys: int, logs: int, max_evaluations: int) -> int:
    """At most how many runs a calibration of `keys` keys on `logs` logs asks for: per log,
    the starts' 3 points (`start.azimuth_start`'s 2, `start.bias_start`'s 1), per stage
    (`solve.STAGES`) its evaluations (at most `max_evaluations`) each with a Jacobian of
    forward differences and the seed scatter's `SCATTER_SEEDS` runs, then the intervals'
    differences, their Gauss-Newton step, the nuisance's runs and the initial values' run."""
    stages = sum(min(s.evaluations, max_evaluations) * (1 + keys) + SCATTER_SEEDS for s in STAGES)
    return logs * (3 + stages + keys + 1 + SCATTER_SEEDS + 1)


def _plan(evaluate: Evaluator, keys: list[FitKey], workers: int | None) -> str:
    """The progress's first line: the bound on the runs (`most_runs`) and what they take
    (`jobs.size.run_seconds` of each log's run; a point's runs go together, one per log)."""
    with warnings_module.catch_warnings():
        warnings_module.simplefilter("ignore", ScrewConstraintWarning)
        seconds = [
            run_seconds(load_scenario(evaluate.scenario_path, list(job.overrides)))
            for job in evaluate.jobs(np.array([k.initial for k in keys]))
        ]
    logs, most = len(evaluate.logs), evaluate.most_runs or 0
    parallel = min(workers or os.cpu_count() or 1, logs)
    total = describe_time(most / logs * sum(seconds) / parallel)
    return (
        f"{logs} log{'s' * (logs > 1)}, {len(keys)} key{'s' * (len(keys) > 1)}: at most {most} "
        f"runs (the validation's fits of 4 keys took 45-48 a log), a run about "
        f"{np.mean(seconds):.2g} s: at most {total.removeprefix('about ')} on {parallel} "
        f"worker{'s' * (parallel > 1)}"
    )


def _measured(
    logs: list[MeasuredLog],
    edges: list[np.ndarray],
    free: list[tuple[float, float] | None],
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Each log's measured bin means and sample counts, the free-space bin first where the log
    has one (a bin with no sample: ConfigError)."""
    measured_bins, counts = [], []
    for log, e, f in zip(logs, edges, free, strict=True):
        means, count = bins_with_free_space(log.depth_mm, log.wrench, e, f)
        window = count[1:] if f is not None else count
        if (window == 0).any():
            empty = float(e[int(np.argmax(window == 0))])
            raise ConfigError(
                str(log.path), f"no sample in the depth bin from {empty:g} mm: use a wider --bin-mm"
            )
        measured_bins.append(means)
        counts.append(count)
    return measured_bins, counts


def _check_no_conflict(fixed: Sequence[str], log: MeasuredLog) -> None:
    """A `--set` key that a log's header also sets (its strategy) is refused: the header's
    value would win without a word."""
    header = {o.split("=", 1)[0].strip(): o for o in log.overrides}
    for item in fixed:
        key = item.split("=", 1)[0].strip()
        if key in header and header[key].replace(" ", "") != item.replace(" ", ""):
            raise ConfigError(
                "--set",
                f"{item}: {log.path}'s header sets {header[key]} (a log's strategy is its "
                "header's; drop the --set)",
            )


def _window(log: MeasuredLog, window_mm: tuple[float, float] | None) -> tuple[float, float]:
    lo, hi = log.depth_span_mm
    if window_mm is not None:
        return window_mm
    start = max(lo, MOUTH_SKIP_MM)
    if hi - start < 1.0:
        raise ConfigError(
            str(log.path),
            f"reaches {hi:g} mm: too short to compare (it must reach {start + 1.0:g} mm, 1 mm "
            "past the window's start)",
        )
    return start, hi
