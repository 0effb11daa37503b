"""The per-period hot paths on plain floats against independent numpy computations.

Each hot path has one implementation, on Python floats for speed: the F/T reader's pipeline
(`cell.sensor.WrenchReader.read_floats`), Eq. 41 (`control.admittance.InsertionController.
step_floats`) and the speed limit (`sim.guards.JointLimits.scale_floats`). Here each one is
fed random inputs and compared with the same maths written on arrays from its definition.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from screwbench.cell.sensor import SensorConfig, WrenchReader
from screwbench.control.admittance import AdmittanceGains, InsertionController
from screwbench.control.motion_term import MotionTerm
from screwbench.sim.guards import JointLimits

RTOL = 1e-12


def _rotation(rng: np.random.Generator) -> np.ndarray:
    """A random rotation matrix (QR of a Gaussian matrix, det +1)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# -- the F/T reader ---------------------------------------------------------------------------

SENSORS = {
    # every stage on, ranges low enough that some samples saturate, torque not quantised
    "full": SensorConfig(
        force_range_n=60.0,
        torque_range_nm=4.0,
        force_noise_n=0.5,
        torque_noise_nm=0.05,
        cutoff_hz=80.0,
        bias_n=(0.3, -0.2, 1.0),
        bias_nm=(0.01, 0.0, -0.02),
        tool_mass_error_kg=0.05,
        torque_lsb_nm=0.0,
        seed=7,
    ),
    "defaults": SensorConfig(seed=3),
    "ideal": SensorConfig.ideal(),
}


def _reference_reads(reader_args, config, raws, Rs, times):
    """The reader's pipeline (`WrenchReader`'s docstring) on arrays, every read at once."""
    mass_kg, com_site_m, T_site_tool, period_s, gravity, point_tool_m = reader_args
    n = len(raws)
    force_torque = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    pick = lambda f, t: f * force_torque + t * (1.0 - force_torque)  # noqa: E731
    # the per-run zero (its own stream of the seed) and the noise (the seed's stream, in order)
    zero = np.random.default_rng([config.seed, 0xB1A5])
    bias = np.array([*config.bias_n, *config.bias_nm])
    bias = bias + zero.normal(0.0, 1.0, 6) * pick(config.bias_sd_n, config.bias_sd_nm)
    drift = zero.normal(0.0, 1.0, 6) * pick(config.drift_sd_n_s, config.drift_sd_nm_s)
    noise = np.random.default_rng(config.seed).normal(0.0, 1.0, (n, 6))
    x = raws + bias + drift * times[:, None]
    x = x + noise * pick(config.force_noise_n, config.torque_noise_nm)
    top = pick(config.force_range_n, config.torque_range_nm)
    saturated = (np.abs(x) > top).any(axis=1)
    x = np.clip(x, -top, top)
    lsb = pick(config.force_lsb_n, config.torque_lsb_nm)
    x = np.where(lsb > 0, np.round(x / np.where(lsb > 0, lsb, 1.0)) * lsb, x)
    filtered = x.copy()
    if config.cutoff_hz is not None:
        alpha = period_s / (1.0 / (2.0 * math.pi * config.cutoff_hz) + period_s)
        for k in range(1, n):
            filtered[k] = filtered[k - 1] + alpha * (x[k] - filtered[k - 1])
    # tare: the tool load's reading at rest, parent on child: -W and -(c x W), W in the site
    weight_site = np.einsum("kji,j->ki", Rs, (mass_kg + config.tool_mass_error_kg) * gravity)
    rest = np.hstack([-weight_site, -np.cross(com_site_m, weight_site)])
    env_site = -(filtered - rest)  # the environment on the peg, moments about the site
    R_site_tool = T_site_tool[:3, :3]
    point_site = T_site_tool[:3, 3] + R_site_tool @ point_tool_m
    moment_point = env_site[:, 3:] - np.cross(point_site, env_site[:, :3])
    wrench_tool = np.hstack([env_site[:, :3] @ R_site_tool, moment_point @ R_site_tool])
    return wrench_tool, saturated


@pytest.mark.parametrize("name", SENSORS)
def test_reader_matches_its_pipeline_on_arrays(name):
    config = SENSORS[name]
    rng = np.random.default_rng(11)
    T_site_tool = np.eye(4)
    T_site_tool[:3, :3] = _rotation(rng)
    T_site_tool[:3, 3] = rng.uniform(-0.05, 0.15, 3)
    args = (0.4, rng.uniform(-0.02, 0.08, 3), T_site_tool, 0.004, np.array([0, 0, -9.81]))
    point_tool_m = rng.uniform(-0.01, 0.01, 3)
    reader = WrenchReader(config, *args, point_tool_m=point_tool_m)
    n = 600  # more reads than the noise drawn at once (`NOISE_AHEAD`)
    raws = np.hstack([rng.normal(0.0, 30.0, (n, 3)), rng.normal(0.0, 2.0, (n, 3))])
    Rs = np.array([_rotation(rng) for _ in range(n)])
    times = np.cumsum(rng.uniform(0.0, 0.01, n))
    got, saturated = [], []
    for k in range(n):
        got.append(reader.read_floats(raws[k], Rs[k], float(times[k])))
        saturated.append(reader.saturated)
    want, want_saturated = _reference_reads((*args, point_tool_m), config, raws, Rs, times)
    np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-10)
    np.testing.assert_array_equal(saturated, want_saturated)
    if name == "full":
        assert 0 < sum(saturated) < n  # the clip is exercised, not every sample
    # the array entry points are the same implementation
    reader.reset()
    np.testing.assert_array_equal(reader.read_raw(raws[0], Rs[0], float(times[0])), got[0])


# -- Eq. 41 -----------------------------------------------------------------------------------


class _Twist(MotionTerm):
    """A stand-in rotation term: Delta theta_z proportional to the axial increment."""

    def rotation(self, dz_m: float) -> float:
        return 250.0 * dz_m


@pytest.mark.parametrize("damped", [False, True])
@pytest.mark.parametrize("twist", [False, True])
def test_admittance_matches_eq41_on_arrays(damped, twist):
    rng = np.random.default_rng(5 + 2 * damped + twist)
    stiffness = rng.uniform(1e-6, 2e-4, 6)
    damping = rng.uniform(1e-7, 1e-5, 6) if damped else np.zeros(6)
    gains = AdmittanceGains(
        stiffness=stiffness,
        damping=damping,
        reference_wrench=np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0]) + rng.normal(0, 1, 6),
        period_s=0.004,
        insertion_speed_m_s=1e-3,
        step_s=0.7,
    )
    controller = InsertionController(gains, _Twist() if twist else None)
    n = 200
    wrenches = np.hstack([rng.normal(0.0, 40.0, (n, 3)), rng.normal(0.0, 1.0, (n, 3))])
    wrenches[:, 2] -= 50.0  # F_z around the reference: both sides of the axial bound
    dz_m = rng.uniform(0.0, 5e-6, n)
    got = [controller.step_floats(wrenches[k].tolist(), float(dz_m[k])) for k in range(n)]
    # Eq. 41 per control period: K_e (F - F_ref) T / T_s + B_e (e_k - e_{k-1}) / T_s
    error = wrenches - gains.reference_wrench
    want = stiffness * gains.period_s / gains.step_s * error
    want[1:] += damping * np.diff(error, axis=0) / gains.step_s
    want[:, 2] = gains.insertion_speed_m_s * gains.period_s + np.minimum(want[:, 2], 0.0)
    if twist:
        want[:, 5] = 250.0 * dz_m
    np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-18)
    assert (want[:, 2] < 0.999 * gains.insertion_speed_m_s * gains.period_s).any()  # pulls back


# -- the speed limit --------------------------------------------------------------------------


def test_speed_limit_matches_numpy():
    rng = np.random.default_rng(2)
    speed_rad_s = rng.uniform(2.0, 6.0, 6)
    lower = -rng.uniform(1.0, 3.0, 6)
    limits = JointLimits(lower, -lower, speed_rad_s, 0.004)
    max_dq = speed_rad_s * 0.004
    scaled = 0
    for _ in range(500):
        dq = rng.normal(0.0, 1.0, 6) * max_dq * rng.uniform(0.1, 2.0)
        over = np.max(np.abs(dq) / max_dq)
        want = dq / over if over > 1.0 else dq
        got = limits.scale_floats(dq.tolist())
        np.testing.assert_allclose(got, want, rtol=RTOL, atol=0.0)
        assert np.max(np.abs(got) / max_dq) <= 1.0 + 1e-12
        scaled += over > 1.0
        q = lower * rng.uniform(-1.2, 1.2, 6)  # inside and outside the limits
        assert limits.inside(q.tolist()) == bool(np.all(np.abs(q) <= -lower))
    assert 0 < scaled < 500  # both branches


def test_speed_limit_leaves_a_nan_unscaled():
    limits = JointLimits(-np.ones(6), np.ones(6), np.ones(6), 0.004)
    for where in (0, 3):
        dq = [1.0] * 6
        dq[where] = math.nan
        got = limits.scale_floats(dq)
        assert math.isnan(got[where])
        assert [d for i, d in enumerate(got) if i != where] == [1.0] * 5
