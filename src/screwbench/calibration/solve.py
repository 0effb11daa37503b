"""The least squares of the calibration: `scipy.optimize.least_squares` (trust region
reflective, box bounds) in the keys scaled to [0, 1], with a forward-difference Jacobian whose
perturbed points run together (`ForwardJacobian`), between them rank-one (Broyden) updates.

Why not `mujoco.minimize.least_squares`: it starts at the Gauss-Newton step and raises its
regulariser by 1.26x per rejected trial, each trial a simulation of every log; nor
`mujoco.sysid`: it rolls out one model open-loop from recorded controls and can not run the
closed loop (Eq. 41/42 reading the simulated sensor, the contact stages, the grasp).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

# The forward difference's step in the scaled keys (a fraction of each key's bounds): CHOSEN.
# The coarse stage's 1 %; the fine stages' 0.1 % (measured on a hidden set of the validation,
# mu 0.12, tilt 0.35 deg: at 1 % the fine stages crept along the bias-azimuth valley and
# stopped with the bias 0.21 N off; at 0.1 % they went on to it).
COARSE_STEP = 1e-2
FINE_STEP = 1e-3
# A Broyden-updated Jacobian is kept while the step it gave reduced the cost by at least this
# fraction of what it predicted; otherwise, and every `REFRESH_EVERY` iterations, the forward
# differences are run again: CHOSEN.
BROYDEN_RATIO = 0.5
REFRESH_EVERY = 4

Carried = tuple[np.ndarray, np.ndarray, np.ndarray]  # a Jacobian's point, residuals, matrix


@dataclass(frozen=True, kw_only=True)
class Stage:
    """One `least_squares` call: its `xtol`, its evaluations at most, its difference step, and
    whether the keys `fit_stages` is told are measured (`held`) stay at their start."""

    xtol: float
    evaluations: int
    step: float
    holds: bool = False


# A coarse fit with the scatter at the start, then fine ones, each with the scatter where the
# last ended (a start short of contact has no scatter where the optimum is in contact), until
# one moves the keys less than `SETTLED` of their bounds: CHOSEN. (Measured: with two stages a
# set's fit stopped at mu 0.2176, tilt 0.2507 deg, azimuth 160.49 deg, bias 0.31 N; started at
# the hidden 0.22, 0.25, 160, 0 it stayed there, every interval covering it.) The coarse stage
# holds the keys whose start is measured on its own (a sensor bias from the logs' free-space
# reading, `start.bias_start`), and a fine stage after a fine one starts from the last one's
# Jacobian rescaled to its weights (`reweighted`), `REFRESH_EVERY` counting anew. Measured on
# the validation's goal (four logs; hidden mu 0.18, tilt 0.3 deg, azimuth 40 deg, bias 0.5 N),
# one after the other on this machine: before, 228 runs, 291 s; the Jacobian carried with its
# count, 216; and the bias started at its free-space reading but free in the coarse stage,
# which took it from 0.49 to 2.7 N (the fine ones back to 0.437 N, its interval missing 0.5),
# 208; held there, 196 runs, 281 s; the count anew, 180 runs, 231 s, every interval covering.
# (Also tried: no seed scatter in the coarse stage, 184 runs, the bias 0.405 N, missing.)
STAGES = (
    Stage(xtol=1e-2, evaluations=10, step=COARSE_STEP, holds=True),
    Stage(xtol=1e-3, evaluations=25, step=FINE_STEP),
    Stage(xtol=1e-3, evaluations=25, step=FINE_STEP),
    Stage(xtol=1e-3, evaluations=25, step=FINE_STEP),
)
SETTLED = 2e-3

Residuals = Callable[[Sequence[np.ndarray]], list[np.ndarray]]


class ForwardJacobian:
    """d residual / d z by forward differences (the points run together through `residuals`),
    updated by Broyden's rank-one formula between refreshes (`BROYDEN_RATIO`,
    `REFRESH_EVERY`): an update costs no run, a refresh one per key and log.

    Args:
        residuals: the weighted residuals at each of a list of scaled points.
        step: the difference step (scaled units); it goes backwards at the upper bound.
        broyden: whether to update between refreshes (False: every call runs the differences).
        progress: called with a line per call.
        carried: another instance's `last` (same step and residuals, rows rescaled to these
            weights, `reweighted`): the first call updates it instead of running the
            differences, and `REFRESH_EVERY` counts from there.
    """

    def __init__(
        self,
        residuals: Residuals,
        step: float,
        *,
        broyden: bool = True,
        progress: Callable[[np.ndarray, np.ndarray, bool], None] | None = None,
        carried: Carried | None = None,
    ) -> None:
        self.residuals, self.step, self.broyden, self.progress = residuals, step, broyden, progress
        self.calls = 0
        self.refreshes = 0
        self.last: Carried | None = carried
        self._since_refresh = 0

    def __call__(self, z: np.ndarray) -> np.ndarray:
        self.calls += 1
        (r,) = self.residuals([z])
        jacobian = self._updated(z, r) if self.broyden else None
        refreshed = jacobian is None
        if jacobian is None:
            jacobian = self.differences(z, r)
            self.refreshes += 1
            self._since_refresh = 0
        else:
            self._since_refresh += 1
        self.last = (z.copy(), r, jacobian)
        if self.progress is not None:
            self.progress(z, r, refreshed)
        return jacobian

    def differences(self, z: np.ndarray, r: np.ndarray | None = None) -> np.ndarray:
        """The forward differences at `z` (`r`: the residuals there, if known)."""
        steps = np.where(z + self.step <= 1.0, self.step, -self.step)
        points = [z + steps[i] * np.eye(len(z))[i] for i in range(len(z))]
        if r is None:
            r, *moved = self.residuals([z, *points])
        else:
            moved = self.residuals(points)
        return np.stack([(m - r) / steps[i] for i, m in enumerate(moved)], axis=1)

    def _updated(self, z: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        """Broyden's update from the last point to `z`, or None when the differences are due:
        the first call (unless a Jacobian was carried), `REFRESH_EVERY` updates, or a step
        that did not reduce the cost by `BROYDEN_RATIO` of the reduction the last Jacobian
        predicted."""
        if self.last is None or self._since_refresh >= REFRESH_EVERY - 1:
            return None
        z0, r0, j0 = self.last
        dz = z - z0
        if not np.any(dz):
            return j0
        predicted = r0 + j0 @ dz
        gain_predicted = float(r0 @ r0 - predicted @ predicted)
        gain = float(r0 @ r0 - r @ r)
        if gain_predicted <= 0.0 or gain < BROYDEN_RATIO * gain_predicted:
            return None
        return j0 + np.outer(r - predicted, dz) / float(dz @ dz)


def reweighted(last: Carried, rows: np.ndarray) -> Carried:
    """A Jacobian's point, residuals and matrix under new weights: residual i and row i of the
    matrix times `rows[i]` (each weight's new value over its old, `StagedProblem.reweight`)."""
    z, r, jacobian = last
    return z, r * rows, jacobian * rows[:, None]


class StagedProblem(Protocol):
    """What `fit_stages` needs of a problem: residuals at scaled points, and weights that it
    sets anew where each stage starts (`reweight` returns each residual's new weight over its
    old one: a Jacobian's rows scale by it)."""

    def residuals(self, points: Sequence[np.ndarray]) -> list[np.ndarray]: ...

    def reweight(self, z: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True, kw_only=True)
class Solution:
    """Where `fit_stages` stopped.

    Attributes:
        z: the scaled point.
        message: the last stage's reason for stopping.
        jacobian_calls: Jacobians asked for (all stages).
        refreshes: of them, forward differences run (the rest Broyden updates).
    """

    z: np.ndarray
    message: str
    jacobian_calls: int
    refreshes: int


def fit_stages(
    problem: StagedProblem,
    z0: np.ndarray,
    *,
    stages: Sequence[Stage] = STAGES,
    max_evaluations: int | None = None,
    broyden: bool = True,
    held: Sequence[bool] | None = None,
    progress: Callable[[int, np.ndarray, np.ndarray, bool], None] | None = None,
) -> Solution:
    """The staged least squares from `z0` (`STAGES`: each reweighted where it starts, the fine
    ones repeated until they move the point less than `SETTLED`; a stage that `holds` fits
    only the keys not `held`, and is skipped if every key is; a stage of the same step and
    keys as the last starts from its Jacobian, `reweighted`).

    Args:
        problem: the residuals and their weights.
        z0: the scaled start.
        stages: the stages.
        max_evaluations: each stage's residual evaluations at most (None: the stage's own).
        broyden: Broyden updates between forward differences (`ForwardJacobian`).
        held: per key, whether its start was measured on its own (a sensor bias from the
            free-space reading, `start.bias_start`): a stage that `holds` keeps it there.
        progress: called per Jacobian with the stage, the point, its residuals and whether the
            differences were run.
    """
    from scipy.optimize import least_squares

    z, message = np.asarray(z0, dtype=float), ""
    if held is not None and len(held) != len(z):
        raise ValueError(f"held has {len(held)} entries for {len(z)} keys")
    calls = refreshes = 0
    last: tuple[ForwardJacobian, np.ndarray] | None = None  # the last stage's, and its keys
    for number, stage in enumerate(stages):
        free = np.ones(len(z), dtype=bool)
        if stage.holds and held is not None:
            free = ~np.asarray(held, dtype=bool)
        if not free.any():
            continue  # every key held: nothing for this stage to fit
        before = z.copy()
        rows = problem.reweight(z)
        carried = None
        # Only a stage of the same step and keys carries (a coarse stage's is not a fine one's).
        if broyden and last is not None and last[0].last is not None:
            same = last[0].step == stage.step and np.array_equal(last[1], free)
            carried = reweighted(last[0].last, rows) if same else None
        residuals = _of_free(problem.residuals, z, free)
        jacobian = ForwardJacobian(
            residuals,
            stage.step,
            broyden=broyden,
            progress=None if progress is None else _shown(progress, number, z, free),
            carried=carried,
        )
        solution = least_squares(
            lambda zi, r=residuals: r([zi])[0],
            z[free],
            jac=jacobian,
            bounds=(np.zeros(int(free.sum())), np.ones(int(free.sum()))),
            method="trf",
            x_scale=1.0,
            xtol=stage.xtol,
            ftol=1e-4,
            gtol=1e-8,
            max_nfev=stage.evaluations
            if max_evaluations is None
            else min(stage.evaluations, max_evaluations),
        )
        z, message = _whole(z, free, solution.x), str(solution.message)
        calls, refreshes = calls + jacobian.calls, refreshes + jacobian.refreshes
        last = (jacobian, free)
        if number > 0 and np.max(np.abs(z - before)) < SETTLED:
            break
    return Solution(z=z, message=message, jacobian_calls=calls, refreshes=refreshes)


def _of_free(residuals: Residuals, z: np.ndarray, free: np.ndarray) -> Residuals:
    """`residuals` of the free keys' values, the others kept at `z`'s (all free: as given)."""
    if free.all():
        return residuals
    held_at = z.copy()

    def of_free(points: Sequence[np.ndarray]) -> list[np.ndarray]:
        return residuals([_whole(held_at, free, p) for p in points])

    return of_free


def _shown(
    progress: Callable[[int, np.ndarray, np.ndarray, bool], None],
    stage: int,
    z: np.ndarray,
    free: np.ndarray,
) -> Callable[[np.ndarray, np.ndarray, bool], None]:
    """A `ForwardJacobian` progress that gives `progress` the stage and the whole point (the
    held keys at `z`'s values)."""

    def shown(zi: np.ndarray, r: np.ndarray, refreshed: bool) -> None:
        progress(stage, _whole(z, free, zi), r, refreshed)

    return shown


def _whole(z: np.ndarray, free: np.ndarray, part: np.ndarray) -> np.ndarray:
    """`z` with its free keys' values replaced by `part`."""
    whole = z.copy()
    whole[free] = part
    return whole


def smoothed_step(
    residuals: Residuals, z: np.ndarray, jacobian: np.ndarray
) -> tuple[np.ndarray, bool]:
    """The Gauss-Newton step of `jacobian` (forward differences at `COARSE_STEP`, a secant
    over 1 % of each key's bounds) from where the least squares stopped, taken if it lowers
    the cost: one run per log.

    Where a screw log's stick-slip falls moves with every key, so the cost is rough on the fine
    step's scale and a trust region can stall on it; the coarse secant sees the slope through
    that roughness. CHOSEN, one step: measured on the validation's first hidden set (mu 0.18,
    tilt 0.3 deg, azimuth 40 deg, bias 0.5 N), the fit stalled at azimuth 40.159 deg, cost
    5646 (the hidden values' cost 4577), where a new fine stage did not move; the step went to
    39.977 deg, cost 4989; two more steps with the same Jacobian went on to 39.921 deg (4847),
    following the roughness. On the other two sets the step raised the cost and was not taken.

    Returns:
        The point (scaled), and whether the step was taken.
    """
    (r,) = residuals([z])
    moved_to = np.clip(z + np.linalg.lstsq(jacobian, -r, rcond=None)[0], 0.0, 1.0)
    (r_moved,) = residuals([moved_to])
    if float(r_moved @ r_moved) < float(r @ r):
        return moved_to, True
    return z, False
