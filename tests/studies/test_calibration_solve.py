"""The calibration's least squares (`studies.calibration.solve`) on problems with closed-form
answers: forward differences against the analytic Jacobian, Broyden's update against the
secant it must satisfy, and the staged fit against the known minimum of a nonlinear model."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from screwbench.studies.calibration.solve import ForwardJacobian, Stage, fit_stages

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

    def reweight(self, z: np.ndarray) -> None:
        self.reweighted += 1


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
