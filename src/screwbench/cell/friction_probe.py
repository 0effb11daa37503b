"""Friction reallocation under a screw twist (Eq. 6-10), measured through the F/T sensor.

The arm holds the inserted peg against the hole wall (a set-point beyond the wall under which
the servos push with a pure lateral force) and drives it along a screw twist of pitch h about
its own axis: axial speed v_a, spin w = v_a / h. Sliding friction then splits into an axial
part f_a and a tangential part f_t. Nothing here imposes Eq. 9: the split comes from MuJoCo's
friction cone following the slip direction.

Everything is read from the F/T sensor (tool frame, at the tip): f_a = |F_z|, f_t = |M_z| / r
(the tangential friction's moment about the peg axis), and N from the lateral force, which is
the normal force and f_t at right angles: N = sqrt(F_x^2 + F_y^2 - f_t^2). The contact's azimuth
need not be known (a peg turned by friction settles a little around the bore).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench.cell.handle import Cell
from screwbench.cell.motion import press_against_wall, press_offset, ramped_travel, screw_pose
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper


@dataclass(frozen=True, kw_only=True)
class ScrewSlideResult:
    """Mean wrench components over the steady part of a screw slide.

    Attributes:
        r_over_h: the twist's screw parameter k = r/h (0 = linear slide).
        normal_n: N, the wall's normal force on the peg.
        axial_n: f_a = |F_z|.
        tangential_n: f_t = |M_z| / r.
        fz_n: signed F_z (negative: friction against insertion).
        slip_ratio: measured tangential / axial slip speed of the peg surface at the wall (the
            twist actually achieved, for comparison with r_over_h).
    """

    r_over_h: float
    normal_n: float
    axial_n: float
    tangential_n: float
    fz_n: float
    slip_ratio: float

    @property
    def mu_a(self) -> float:
        """Equivalent axial friction coefficient f_a / N (Eq. 7)."""
        return self.axial_n / self.normal_n

    @property
    def mu_t(self) -> float:
        """Equivalent tangential friction coefficient f_t / N (Eq. 8)."""
        return self.tangential_n / self.normal_n


def _angle(travel_m: float, rad_per_m: float, motion_step_m: float | None) -> float:
    """Spin angle after `travel_m`: continuous, or a triangle wave of Eq. 42 strokes."""
    if motion_step_m is None:
        return rad_per_m * travel_m
    phase = travel_m % (2 * motion_step_m)
    return rad_per_m * (phase if phase <= motion_step_m else 2 * motion_step_m - phase)


def screw_slide(
    cell: Cell,
    r_over_h: float,
    normal_force_n: float = 20.0,
    depth_m: float = 0.01,
    speed_m_s: float = 2e-3,
    slide_m: float = 2e-3,
    settle_s: float = 0.3,
    ramp_s: float = 0.1,
    update_period_s: float | None = None,
    motion_step_m: float | None = None,
) -> ScrewSlideResult:
    """Slide the peg along the wall of the hole (hole +x side) with a screw twist.

    Args:
        cell: a cell with the hole on its nominal pose.
        r_over_h: k = r/h of the twist; 0 is a pure axial slide.
        normal_force_n: the normal force aimed at (see `press_against_wall`); the achieved N
            is measured, not assumed.
        depth_m: insertion depth at the start.
        speed_m_s: axial speed v_a.
        slide_m: axial travel; the first third is discarded as transient.
        settle_s: time to press before sliding.
        ramp_s: the twist's speed ramps up over this time (a step in speed would shake the
            peg off the wall).
        update_period_s: how often the joint targets are recomputed by IK (default: every
            step; coarser updates jerk the servos, and the jerks skew MuJoCo's friction
            direction, which follows the acceleration residual as much as the slip).
        motion_step_m: if given, the twist reverses its spin every `motion_step_m` of axial
            travel (the reciprocating stroke of Eq. 42); else it turns one way throughout.

    Returns:
        Mean forces over the last two thirds of the slide, from the sensor reader.
    """
    dt = cell.model.opt.timestep
    run = RunState(cell)
    data = run.data
    reader = cell.wrench_reader()
    r = 0.5 * cell.config.peg_diameter_m
    offset = press_against_wall(run, normal_force_n, depth_m)
    substeps = max(1, int(round((update_period_s or dt) / dt)))
    Stepper(run, dt, reader).settle(settle_s)
    stepper = Stepper(run, substeps * dt, reader)
    spin = speed_m_s * r_over_h / r  # w = v_a / h, h = r / k
    duration = slide_m / speed_m_s + ramp_s / 2
    updates = int(round(duration / (substeps * dt)))
    samples = []
    q = cell.kinematics.solve_ik(screw_pose(cell, depth_m, 0.0, offset), cell.joint_targets(data))
    twist = np.zeros(6)
    for k in range(1, updates + 1):
        travel = ramped_travel(k * substeps * dt, speed_m_s, ramp_s)
        angle = _angle(travel, spin / speed_m_s, motion_step_m)
        q = cell.kinematics.solve_ik(screw_pose(cell, depth_m + travel, angle, offset), q)
        cell.set_joint_targets(data, q)
        stepper.advance()
        wrench = stepper.wrench()
        if k > updates // 3:
            samples.append(_sample(run, wrench, twist))
    return _result(r_over_h, np.mean(samples, axis=0))


def _result(r_over_h: float, means: np.ndarray) -> ScrewSlideResult:
    normal, f_a, f_t, fz, slip_t, slip_a = means
    return ScrewSlideResult(
        r_over_h=r_over_h,
        normal_n=float(normal),
        axial_n=float(f_a),
        tangential_n=float(f_t),
        fz_n=float(fz),
        slip_ratio=float(abs(slip_t / slip_a)),
    )


def _sample(run: RunState, wrench: np.ndarray, twist: np.ndarray) -> list[float]:
    """(N, f_a, f_t, F_z, tangential slip, axial slip) of one sample (module docstring)."""
    cell, data = run.cell, run.data
    r = 0.5 * cell.config.peg_diameter_m
    f_t = abs(wrench[5]) / r
    normal = math.sqrt(max(wrench[0] ** 2 + wrench[1] ** 2 - f_t**2, 0.0))
    # Slip of the peg surface at the wall (hole +x side), for the record.
    mujoco.mj_objectVelocity(run.model, data, mujoco.mjtObj.mjOBJ_SITE, cell.tool_site, twist, 1)
    return [normal, abs(wrench[2]), f_t, wrench[2], r * twist[2], twist[5]]


def hold_creep(
    cell: Cell,
    normal_force_n: float = 20.0,
    fraction: float = 0.5,
    depth_m: float = 0.01,
    settle_s: float = 0.3,
    hold_s: float = 1.0,
) -> tuple[float, float]:
    """How fast a held peg creeps: pressed on the wall with about `normal_force_n`, pushed
    along its axis with `fraction` of mu N (below sliding: Coulomb friction holds it still),
    the peg's mean axial speed over the second half of `hold_s` (m/s), and the axial force the
    sensor reads then (N). Without noslip (`ContactConfig.noslip_iterations` 0) MuJoCo's
    regularised friction is a damper below saturation, not a lock: the speed is what that
    costs, and the push relaxes; with it (the default) the friction sticks."""
    run = RunState(cell)
    data = run.data
    reader = cell.wrench_reader()
    offset = press_against_wall(run, normal_force_n, depth_m)
    dt = cell.model.opt.timestep
    Stepper(run, dt, reader).settle(settle_s)
    q = cell.joint_targets(data)
    axial = cell.T_world_hole[:3, 2]  # the insertion direction (world)
    push = fraction * cell.config.friction * normal_force_n
    extra = press_offset(cell, q, push * axial)
    target = screw_pose(cell, depth_m, 0.0, offset + extra)
    cell.set_joint_targets(data, cell.kinematics.solve_ik(target, q))
    stepper = Stepper(run, dt, reader)
    stepper.settle(0.5 * hold_s)
    start, t0 = data.site_xpos[cell.tool_site].copy(), data.time
    stepper.settle(0.5 * hold_s)
    speed = float((data.site_xpos[cell.tool_site] - start) @ axial / (data.time - t0))
    return speed, float(abs(stepper.wrench()[2]))
