"""The point-contact bench (Section V.A, Tables 1-2): Eq. 40 and the friction split it measures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import run_scenario
from screwbench.experiments.point_contact import calibrate_theta0, contact_forces, eq40_matrix
from screwbench.scenario import load_scenario
from screwbench.sim.summary import PointContactSummary

TABLE1 = [0.3, 0.6, 1.0, 1.2, 1.5, 2.0, 3.0, 4.0]
TABLE2 = {  # setting -> scenario
    "aluminium 30 mm, 0.05 mm/s": "point_contact_al30_slow.yaml",
    "steel 30 mm, 0.1 mm/s": "point_contact_steel30.yaml",
    "steel 40 mm, 0.1 mm/s": "point_contact_steel40.yaml",
}


def _paper_eq40(N: float, f_a: float, f_t: float, beta: float, theta: float) -> np.ndarray:
    """Eq. 40 written out term by term, as printed in the paper."""
    cb, sb, ct, st = math.cos(beta), math.sin(beta), math.cos(theta), math.sin(theta)
    return np.array(
        [
            N * cb * ct - f_a * sb * ct + f_t * st,
            -N * cb * st + f_a * sb * st + f_t * ct,
            -N * sb - f_a * cb,
        ]
    )


@pytest.mark.parametrize("theta0_deg", [-30.0, 0.0, 12.0, 170.0])
def test_eq40_inverse_recovers_the_contact_forces(theta0_deg):
    beta, theta = math.radians(0.5), math.radians(theta0_deg)
    truth = np.array([20.0, 1.3, 2.2])
    force = _paper_eq40(*truth, beta, theta)
    np.testing.assert_allclose(contact_forces(force, beta, theta), truth, rtol=1e-12)
    # The matrix's columns are orthonormal: normal, axial and tangential directions.
    A = eq40_matrix(beta, theta)
    np.testing.assert_allclose(A.T @ A, np.eye(3), atol=1e-12)


def test_theta0_is_calibrated_from_a_linear_stage():
    beta, theta = math.radians(0.5), math.radians(-23.0)
    linear = _paper_eq40(20.0, 2.7, 0.0, beta, theta)  # no tangential friction
    assert calibrate_theta0(linear) == pytest.approx(theta, abs=1e-12)


def _bench(file: str, k: float) -> dict:
    scenario = load_scenario(SCENARIOS / file, [f"controller.r_over_h={k}"])
    return run_scenario(scenario).summary


def _check(summary: PointContactSummary, k: float) -> None:
    mu = summary.scenario["cell"]["friction"]
    a = summary.scenario["cell"]["friction_anisotropy"]  # mu along the lay / mu across
    k_edge = summary.k_theory  # Eq. 12's k of the edge contact (h -> h cos(beta0))
    assert summary.status == "completed"
    # The orthotropic law (mu across = mu, along = a mu; maximum dissipation on the ellipse):
    # k' = a^2 k, mu_a = mu / sqrt(1 + (a k)^2), mu_t = a^2 k mu / sqrt(1 + (a k)^2); with
    # a = 1 these are Eq. 12 and Eq. 10. Measured with the stiff arm and gripper: k'/k 1.01-1.04
    # of a^2 (mu_a up to 3.5 % under, mu_t on the law: the push of the stiff chain through the
    # edge tilts the peg on the plane; docs/experiments.md). Paper's k'/k: 87-103 %.
    root = math.sqrt(1 + (a * k_edge) ** 2)
    assert 0.97 <= summary.k_measured / (a * a * k_edge) <= 1.06
    assert summary.mu_a == pytest.approx(mu / root, rel=0.05)
    assert summary.mu_t == pytest.approx(a * a * k_edge * mu / root, rel=0.03)
    # The linear stage measures mu itself; N is about the push the servos were set up for
    # (the set-point assumes the contact at the tool point, not at the edge: measured +12-16 %).
    assert summary.mu_linear == pytest.approx(mu, rel=0.01)
    assert summary.normal_n == pytest.approx(20.0, rel=0.2)
    assert summary.max_penetration_mm < 0.005


@pytest.mark.parametrize("k", [0.3, 3.0])
def test_point_contact_follows_eq_12(k):
    _check(_bench("point_contact.yaml", k), k)


@pytest.mark.slow
@pytest.mark.parametrize("k", TABLE1)
def test_table1(k):
    _check(_bench("point_contact.yaml", k), k)


@pytest.mark.slow
@pytest.mark.parametrize("k", [0.3, 0.6, 1.0, 2.0, 3.0])
@pytest.mark.parametrize("setting", list(TABLE2))
def test_table2(setting, k):
    _check(_bench(TABLE2[setting], k), k)
