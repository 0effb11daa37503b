"""The calibration's least squares (`calibration.solve`) on problems with closed-form
answers: forward differences against the analytic Jacobian, Broyden's update against the
secant it must satisfy, and the staged fit against the known minimum of a nonlinear model."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from screwbench.calibration.solve import (
    ForwardJacobian,
    Stage,
    fit_stages,
    reweighted,
    smoothed_step,
)

T = np.linspace(0.0, 3.0, 40)


def _model(z: np.ndarray) -> np.ndarray:
    """A decaying exponential and an offset, in [0, 1]-scaled parameters."""
    amplitude, rate, offset = 1.0 + 2.0 * z[0], 0.2 + 1.5 * z[1], -1.0 + 2.0 * z[2]
    return amplitude * np.exp(-rate * T) + offset


def _analytic(z: np.ndarray) -> np.ndarray:
    amplitude, rate = 1.0 + 2.0 * z[0], 0.2 + 1.5 * z[1]
    e = np.exp(-rate * T)
    return np.stack([2.0 * e, -1.5 * amplitude * T * e, np.full_like(T, 2.0)], axis=1)


class _Calls:
    def __init__(self, target: np.ndarray) -> None:
        self.target, self.points, self.reweighted = target, 0, 0

    def residuals(self, points: Sequence[np.ndarray]) -> list[np.ndarray]:
        self.points += len(points)
        return [_model(np.asarray(z)) - self.target for z in points]

    def reweight(self, z: np.ndarray) -> np.ndarray:
        self.reweighted += 1
        return np.ones(T.size)


def test_forward_differences_match_the_analytic_jacobian_to_the_step():
    z = np.array([0.3, 0.6, 1.0])  # the offset at its upper bound: its step goes backwards
    calls = _Calls(np.zeros_like(T))
    step = 1e-4
    numeric = ForwardJacobian(calls.residuals, step).differences(z)
    exact = _analytic(z)
    # The forward difference's error is h/2 f'' (f'' of the rate column ~ A t^2 e^(-rt) * 1.5^2).
    assert np.max(np.abs(numeric - exact)) < step * 10.0
    assert calls.points == 4  # one run of the point and one per parameter


def test_a_broyden_update_satisfies_the_secant_and_is_exact_on_a_linear_residual():
    a = np.random.default_rng(3).normal(size=(40, 3))
    b = np.random.default_rng(4).normal(size=40)
    residuals = lambda points: [a @ z + b for z in points]  # noqa: E731
    jacobian = ForwardJacobian(residuals, 1e-2)
    z0 = np.array([0.5, 0.5, 0.5])
    np.testing.assert_allclose(jacobian(z0), a, atol=1e-9)
    # Half the Gauss-Newton step: the cost falls as the Jacobian predicted, so the next call
    # is an update (no difference run), and on a linear residual it changes nothing.
    z1 = z0 - 0.5 * np.linalg.lstsq(a, a @ z0 + b, rcond=None)[0]
    j1 = jacobian(z1)
    assert jacobian.refreshes == 1 and jacobian.calls == 2
    np.testing.assert_allclose(j1, a, atol=1e-9)

    # On a nonlinear residual the update satisfies the secant J1 (z1 - z0) = r1 - r0.
    nonlinear = _Calls(_model(np.array([0.45, 0.55, 0.52])))
    broyden = ForwardJacobian(nonlinear.residuals, 1e-3)
    j0 = broyden(z0)
    (r0,) = nonlinear.residuals([z0])
    z1 = z0 - 0.5 * np.linalg.lstsq(j0, r0, rcond=None)[0]
    j = broyden(z1)
    (r1,) = nonlinear.residuals([z1])
    assert broyden.refreshes == 1
    np.testing.assert_allclose(j @ (z1 - z0), r1 - r0, atol=1e-12)
    assert not np.allclose(j, j0)


def test_the_staged_fit_finds_a_nonlinear_minimum_with_fewer_difference_runs():
    hidden = np.array([0.35, 0.55, 0.62])
    rng = np.random.default_rng(7)
    target = _model(hidden) + rng.normal(0.0, 1e-3, T.size)
    stages = (Stage(xtol=1e-6, evaluations=50, step=1e-4),)
    found = {}
    for broyden in (False, True):
        calls = _Calls(target)
        solution = fit_stages(calls, np.array([0.8, 0.2, 0.3]), stages=stages, broyden=broyden)
        found[broyden] = (solution, calls.points)
        # The closed-form answer: the least squares of the noisy target (the same model and
        # noise: a Gauss-Newton from the hidden point converges to it).
        exact = hidden.copy()
        for _ in range(20):
            j = _analytic(exact)
            exact = exact - np.linalg.lstsq(j, _model(exact) - target, rcond=None)[0]
        np.testing.assert_allclose(solution.z, exact, atol=1e-4)
        assert calls.reweighted == 1
    plain, with_updates = found[False], found[True]
    assert with_updates[0].refreshes < plain[0].refreshes
    assert with_updates[1] < plain[1]


class _Reweighted:
    """A linear residual W (A z + b) whose weights W change at each reweight (rows of the
    Jacobian scale by the ratio the reweight returns)."""

    def __init__(self) -> None:
        rng = np.random.default_rng(11)
        self.a = rng.normal(size=(30, 3))
        self.b = -self.a @ np.array([0.3, 0.6, 0.4]) + rng.normal(0.0, 0.05, 30)
        self.weights = np.ones(30)
        self.stages_weights = [rng.uniform(0.5, 2.0, 30) for _ in range(3)]
        self.points = 0

    def residuals(self, points: Sequence[np.ndarray]) -> list[np.ndarray]:
        self.points += len(points)
        return [self.weights * (self.a @ z + self.b) for z in points]

    def reweight(self, z: np.ndarray) -> np.ndarray:
        old, self.weights = self.weights, self.stages_weights.pop(0)
        return self.weights / old


def _first_calls(stages: Sequence[Stage]) -> tuple[np.ndarray, np.ndarray, dict[int, bool]]:
    """The staged fit of `_Reweighted`: its solution, the closed-form weighted least squares
    under the last weights, and per stage whether its first Jacobian ran the differences."""
    problem = _Reweighted()
    first: dict[int, bool] = {}
    solution = fit_stages(
        problem,
        np.array([0.5, 0.5, 0.5]),
        stages=stages,
        progress=lambda n, z, r, refreshed: first.setdefault(n, refreshed),
    )
    w = problem.weights
    exact = np.linalg.lstsq(w[:, None] * problem.a, -w * problem.b, rcond=None)[0]
    assert np.all((exact > 0.1) & (exact < 0.9))  # inside the bounds: the plain solution
    return solution.z, exact, first


def test_a_jacobian_carried_into_the_next_stage_is_rescaled_to_its_weights():
    # Each stage reweights; the next starts from the last Jacobian with its rows scaled by
    # the weights' ratio (no difference run), exact on a linear residual: the fit still ends
    # at the closed-form minimum of the last weights (a Jacobian left unscaled would give
    # every step of the next stage the old weights' direction).
    z, exact, first = _first_calls((Stage(xtol=1e-10, evaluations=20, step=1e-3),) * 3)
    np.testing.assert_allclose(z, exact, atol=1e-6)
    assert first == {0: True, 1: False, 2: False}


def test_a_coarse_stage_jacobian_is_not_carried_into_a_finer_stage():
    stages = (
        Stage(xtol=1e-10, evaluations=20, step=1e-2),
        Stage(xtol=1e-10, evaluations=20, step=1e-3),
    )
    z, exact, first = _first_calls(stages)
    np.testing.assert_allclose(z, exact, atol=1e-6)
    assert first == {0: True, 1: True}


def test_a_reweighted_jacobian_is_the_new_weights_forward_differences():
    problem = _Reweighted()
    z = np.array([0.2, 0.7, 0.4])
    jacobian = ForwardJacobian(problem.residuals, 1e-3)
    old = (z, *problem.residuals([z]), jacobian.differences(z))
    rows = problem.reweight(z)
    z1, r1, j1 = reweighted(old, rows)
    np.testing.assert_allclose(r1, problem.residuals([z])[0], rtol=1e-12)
    np.testing.assert_allclose(
        j1, ForwardJacobian(problem.residuals, 1e-3).differences(z), rtol=1e-9
    )


def test_a_stage_that_holds_keeps_the_measured_keys_at_their_start():
    problem = _Reweighted()
    progress: list[tuple[int, np.ndarray]] = []
    stages = (Stage(xtol=1e-10, evaluations=30, step=1e-3, holds=True),)
    solution = fit_stages(
        problem,
        np.array([0.5, 0.5, 0.5]),
        stages=stages,
        held=[False, False, True],
        progress=lambda n, z, r, refreshed: progress.append((n, z)),
    )
    # The closed-form least squares of the first two keys with the third at 0.5.
    w = problem.weights
    a, b = w[:, None] * problem.a, w * (problem.b + 0.5 * problem.a[:, 2])
    exact = np.linalg.lstsq(a[:, :2], -b, rcond=None)[0]
    np.testing.assert_allclose(solution.z, [*exact, 0.5], atol=1e-5)  # ftol 1e-4 stops it
    assert all(len(z) == 3 and z[2] == 0.5 for _, z in progress)  # the whole point is shown


def test_a_holding_stage_with_every_key_held_is_skipped():
    problem = _Reweighted()
    stages = (
        Stage(xtol=1e-10, evaluations=20, step=1e-2, holds=True),
        Stage(xtol=1e-10, evaluations=20, step=1e-3),
    )
    solution = fit_stages(problem, np.array([0.5, 0.5, 0.5]), stages=stages, held=[True] * 3)
    w = problem.weights
    exact = np.linalg.lstsq(w[:, None] * problem.a, -w * problem.b, rcond=None)[0]
    np.testing.assert_allclose(solution.z, exact, atol=1e-5)
    assert len(problem.stages_weights) == 2  # one reweight: the skipped stage ran nothing


def test_the_smoothed_step_goes_to_a_linear_minimum_and_not_uphill():
    problem = _Reweighted()
    z = np.array([0.5, 0.5, 0.5])
    moved, taken = smoothed_step(problem.residuals, z, problem.weights[:, None] * problem.a)
    w = problem.weights
    exact = np.linalg.lstsq(w[:, None] * problem.a, -w * problem.b, rcond=None)[0]
    assert taken
    np.testing.assert_allclose(moved, exact, atol=1e-12)  # Gauss-Newton on a linear residual
    # A Jacobian of the wrong sign points uphill: the step is not taken, the point kept.
    kept, taken = smoothed_step(problem.residuals, z, -problem.a)
    assert not taken and np.array_equal(kept, z)


def test_a_holding_stage_then_a_free_one_of_the_same_step_runs_new_differences():
    # The held stage's Jacobian has only the free keys' columns: carried into a stage that
    # fits every key it would not fit the point (a shape error); it starts anew instead.
    problem = _Reweighted()
    first: dict[int, bool] = {}
    stages = (
        Stage(xtol=1e-10, evaluations=20, step=1e-3, holds=True),
        Stage(xtol=1e-10, evaluations=20, step=1e-3),
    )
    solution = fit_stages(
        problem,
        np.array([0.5, 0.5, 0.5]),
        stages=stages,
        held=[False, False, True],
        progress=lambda n, z, r, refreshed: first.setdefault(n, refreshed),
    )
    w = problem.weights
    exact = np.linalg.lstsq(w[:, None] * problem.a, -w * problem.b, rcond=None)[0]
    np.testing.assert_allclose(solution.z, exact, atol=1e-5)
    assert first == {0: True, 1: True}
