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


@dataclass(frozen=True, kw_only=True)
class Stage:
    """One `least_squares` call: its `xtol`, its evaluations at most and its difference step."""

    xtol: float
    evaluations: int
    step: float


# A coarse fit with the scatter at the start, then fine ones, each with the scatter where the
# last ended (a start short of contact has no scatter where the optimum is in contact), until
# one moves the keys less than `SETTLED` of their bounds: CHOSEN. (Measured: with two stages a
# set's fit stopped at mu 0.2176, tilt 0.2507 deg, azimuth 160.49 deg, bias 0.31 N; started at
# the hidden 0.22, 0.25, 160, 0 it stayed there, every interval covering it.)
STAGES = (
    Stage(xtol=1e-2, evaluations=10, step=COARSE_STEP),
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
    """

    def __init__(
        self,
        residuals: Residuals,
        step: float,
        *,
        broyden: bool = True,
        progress: Callable[[np.ndarray, np.ndarray, bool], None] | None = None,
    ) -> None:
        self.residuals, self.step, self.broyden, self.progress = residuals, step, broyden, progress
        self.calls = 0
        self.refreshes = 0
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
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
        self._last = (z.copy(), r, jacobian)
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
        the first call, `REFRESH_EVERY` updates, or a step that did not reduce the cost by
        `BROYDEN_RATIO` of the reduction the last Jacobian predicted."""
        if self._last is None or self._since_refresh >= REFRESH_EVERY - 1:
            return None
        z0, r0, j0 = self._last
        dz = z - z0
        if not np.any(dz):
            return j0
        predicted = r0 + j0 @ dz
        gain_predicted = float(r0 @ r0 - predicted @ predicted)
        gain = float(r0 @ r0 - r @ r)
        if gain_predicted <= 0.0 or gain < BROYDEN_RATIO * gain_predicted:
            return None
        return j0 + np.outer(r - predicted, dz) / float(dz @ dz)


class StagedProblem(Protocol):
    """What `fit_stages` needs of a problem: residuals at scaled points, and weights that it
    sets anew where each stage starts."""

    def residuals(self, points: Sequence[np.ndarray]) -> list[np.ndarray]: ...

    def reweight(self, z: np.ndarray) -> None: ...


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
    progress: Callable[[int, np.ndarray, np.ndarray, bool], None] | None = None,
) -> Solution:
    """The staged least squares from `z0` (`STAGES`: each reweighted where it starts, the fine
    ones repeated until they move the point less than `SETTLED`).

    Args:
        problem: the residuals and their weights.
        z0: the scaled start.
        stages: the stages.
        max_evaluations: each stage's residual evaluations at most (None: the stage's own).
        broyden: Broyden updates between forward differences (`ForwardJacobian`).
        progress: called per Jacobian with the stage, the point, its residuals and whether the
            differences were run.
    """
    from scipy.optimize import least_squares

    z, message = np.asarray(z0, dtype=float), ""
    calls = refreshes = 0
    for number, stage in enumerate(stages):
        before = z.copy()
        problem.reweight(z)

        def shown(zi: np.ndarray, r: np.ndarray, refreshed: bool, n: int = number) -> None:
            if progress is not None:
                progress(n, zi, r, refreshed)

        jacobian = ForwardJacobian(problem.residuals, stage.step, broyden=broyden, progress=shown)
        solution = least_squares(
            lambda zi: problem.residuals([zi])[0],
            z,
            jac=jacobian,
            bounds=(np.zeros(len(z)), np.ones(len(z))),
            method="trf",
            x_scale=1.0,
            xtol=stage.xtol,
            ftol=1e-4,
            gtol=1e-8,
            max_nfev=stage.evaluations
            if max_evaluations is None
            else min(stage.evaluations, max_evaluations),
        )
        z, message = np.asarray(solution.x), str(solution.message)
        calls, refreshes = calls + jacobian.calls, refreshes + jacobian.refreshes
        if number > 0 and np.max(np.abs(z - before)) < SETTLED:
            break
    return Solution(z=z, message=message, jacobian_calls=calls, refreshes=refreshes)
