"""The point-contact bench of Section V.A (Fig. 12-14, Tables 1-2) and its Eq. 40 analysis.

The arm presses the edge of the peg's end onto a plane that makes beta0 with the peg axis
(`screwbench.fixtures.add_plane`) and slides it along the plane at v_A = v_a cos(beta0)
(Eq. 11): first linearly, then with the screw twist w = v_a / h about the peg's own axis (h =
r / (r/h)). The push is a set-point beyond the plane under which the servos apply a pure force
(`friction_probe.press_offset`), so the peg stays parallel to itself.

Everything is then recovered from the F/T sensor as the paper does (Eq. 40): with theta0 the
direction of the plane's normal in the sensor's x-y plane, calibrated from the linear stage
(where f_t = 0: theta0 = atan2(-F_y, F_x)), the measured force is

    F = N n + f_a (-d) + f_t t,   n = (cos b cos t0, -cos b sin t0, -sin b),
                                  d = (sin b cos t0, -sin b sin t0, cos b),
                                  t = (sin t0, cos t0, 0)                      (Eq. 40)

a 3 x 3 linear system for (N, f_a, f_t); mu_a = f_a / N, mu_t = |f_t| / N, k' = mu_t / mu_a.
The sensor turns with the peg; its readings are taken back into the frame the tool had at the
start of the stage with the measured joint angles (the robot knows its own rotation), so
theta0 holds for the whole stage.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from screwbench import theory
from screwbench.cell import build_cell
from screwbench.cell_probe import place_tool
from screwbench.friction_probe import press_offset, ramped_travel, rotation_matrix
from screwbench.scenario import Scenario
from screwbench.simulation import COLUMNS, HEALTH_EVERY, RunResult, health_check

RAMP_S = 0.1  # speed ramps, the press over twice that (steps would shake the peg)


def eq40_matrix(beta0_rad: float, theta0_rad: float) -> np.ndarray:
    """Columns n, -d, t of Eq. 40: F = A (N, f_a, f_t)."""
    cb, sb = math.cos(beta0_rad), math.sin(beta0_rad)
    ct, st = math.cos(theta0_rad), math.sin(theta0_rad)
    n = [cb * ct, -cb * st, -sb]
    d = [sb * ct, -sb * st, cb]
    t = [st, ct, 0.0]
    return np.column_stack([n, -np.asarray(d), t])


def calibrate_theta0(force_linear: np.ndarray) -> float:
    """theta0 from the mean force of the linear stage (f_t = 0 in Eq. 40)."""
    return math.atan2(-force_linear[1], force_linear[0])


def contact_forces(force: np.ndarray, beta0_rad: float, theta0_rad: float) -> np.ndarray:
    """(N, f_a, f_t) from a measured force by Eq. 40."""
    return np.linalg.solve(eq40_matrix(beta0_rad, theta0_rad), force)


def run_point_contact(
    scenario: Scenario, progress: Callable[[float], None] | None = None
) -> RunResult:
    """Run the bench: settle, linear stage, screw stage (module docstring).

    The table has the insertion runs' columns; `depth_mm` holds the slide along the plane.
    """
    wall_start = time.perf_counter()
    cell = build_cell(scenario.cell_config())
    m, kin = cell.model, cell.kinematics
    data = cell.make_data()
    pc, c = scenario.point_contact, scenario.controller
    beta = math.radians(pc.plane_tilt_deg)
    r = 0.5 * cell.config.peg_diameter_m
    v_a = c.insertion_speed_mm_s * 1e-3
    k = c.r_over_h if c.strategy == "screw" else 0.0
    spin = v_a * k / r  # w = v_a / h (Eq. 1)
    along = np.array([math.sin(beta), 0.0, math.cos(beta)])  # the slide, hole frame
    period = c.control_period_ms * 1e-3
    substeps = int(round(period / m.opt.timestep))
    stage_s = pc.stage_mm * 1e-3 / v_a

    T0 = cell.T_world_tool_at_depth(pc.contact_depth_mm * 1e-3)
    q = place_tool(cell, data, T0)
    # The servos push with a pure force of ~N onto the plane (the face normal points at +x).
    normal_world = cell.T_world_hole[:3, :3] @ np.array([math.cos(beta), 0.0, -math.sin(beta)])
    offset = press_offset(cell, q, -pc.normal_force_n * normal_world)

    def pose(slide_m: float, angle_rad: float, press: float) -> np.ndarray:
        T = T0.copy()
        T[:3, 3] += cell.T_world_hole[:3, :3] @ (along * slide_m) + press * offset[:3]
        T[:3, :3] = (
            rotation_matrix(press * offset[3:])
            @ T0[:3, :3]
            @ rotation_matrix(np.array([0.0, 0.0, angle_rad]))
        )
        return T

    t_lin, t_screw = pc.settle_s, pc.settle_s + stage_s
    t_end = t_screw + stage_s
    n_periods = int(round(t_end / period))
    table = np.zeros((n_periods, len(COLUMNS)))
    reader = cell.wrench_reader(sample_period_s=period)
    R_tool0 = T0[:3, :3]
    stage = np.zeros(n_periods, dtype=int)  # 0 settle, 1 linear, 2 screw
    forces = np.zeros((n_periods, 3))  # in the tool frame of the stage start
    status, reason = "completed", f"slid {2 * pc.stage_mm:g} mm"
    q_sp, rows, prev = q.copy(), 0, np.zeros(2)
    v_slide = v_a * math.cos(beta)  # Eq. 11
    for i in range(n_periods):
        t = (i + 1) * period
        slide = ramped_travel(t - t_lin, v_slide, RAMP_S)
        angle = spin * ramped_travel(t - t_screw, 1.0, RAMP_S)
        q_sp = kin.solve_ik(pose(slide, angle, min(1.0, t / (2 * RAMP_S))), q_sp)
        data.ctrl[cell.actuator_ids] = q_sp
        mujoco.mj_step(m, data, nstep=substeps)
        if i % HEALTH_EVERY == 0 and (reason_h := health_check(data)):
            status, reason = "aborted", reason_h
            break
        wrench = cell.read_wrench(data, reader)
        R_tool = data.site_xmat[cell.tool_site].reshape(3, 3)
        forces[i] = (R_tool0.T @ R_tool) @ wrench[:3]
        stage[i] = 0 if t < t_lin else (1 if t < t_screw else 2)
        row = table[i]
        row[0], row[1], row[2:8], row[8:14] = data.time, slide * 1e3, data.qpos[:6], wrench
        row[[16, 19]] = (slide - prev[0]) * 1e3, math.degrees(angle - prev[1])
        prev[:] = slide, angle
        if data.ncon:
            row[20] = 1e3 * (data.contact.includemargin - data.contact.dist).max()
        rows = i + 1
        if reader.saturated:
            status, reason = "aborted", f"protective stop: wrench {np.round(wrench, 1).tolist()}"
            break
        if progress is not None and i % 100 == 0:
            progress(t / t_end)
    table, stage, forces = table[:rows], stage[:rows], forces[:rows]
    summary = _summary(scenario, status, reason, table, stage, forces, t_lin, t_screw, period)
    summary["wall_time_s"] = time.perf_counter() - wall_start
    summary["realtime_factor"] = summary["sim_time_s"] / summary["wall_time_s"]
    return RunResult(scenario, status, reason, table, summary, cell)


def _summary(
    scenario: Scenario,
    status: str,
    reason: str,
    table: np.ndarray,
    stage: np.ndarray,
    forces: np.ndarray,
    t_lin: float,
    t_screw: float,
    period: float,
) -> dict[str, Any]:
    """summary.json of a point-contact run: Eq. 40 per stage, beside Eq. 9, 10 and 12."""
    pc, c = scenario.point_contact, scenario.controller
    beta = math.radians(pc.plane_tilt_deg)
    mu = scenario.cell.friction
    k = c.r_over_h if c.strategy == "screw" else 0.0
    stage_s = t_screw - t_lin
    t = table[:, 0] if len(table) else np.zeros(0)

    def steady(which: int, start: float) -> np.ndarray:
        return (stage == which) & (t >= start + pc.discard_fraction * stage_s)

    out: dict[str, Any] = {
        "status": status,
        "reason": reason,
        "experiment": "point_contact",
        "beta0_deg": pc.plane_tilt_deg,
        "k": k,
        # Eq. 12: on the edge h becomes h cos(alpha), so f_t / f_a = k / cos(alpha).
        "k_theory": k / math.cos(beta),
        "mu_a_theory": theory.mu_axial(mu, k, edge_angle_rad=beta),
        "mu_t_theory": theory.mu_tangential(mu, k, edge_angle_rad=beta),
        "sim_time_s": float(t[-1]) if len(t) else 0.0,
        "max_abs_force_n": float(np.abs(table[:, 8:11]).max()) if len(table) else 0.0,
        "max_abs_mz_nm": float(np.abs(table[:, 13]).max()) if len(table) else 0.0,
        "max_penetration_mm": float(table[:, 20].max()) if len(table) else 0.0,
        "mu_a": None,
        "mu_t": None,
        "k_measured": None,
        "scenario": scenario.to_dict(),
    }
    linear, screw = steady(1, t_lin), steady(2, t_screw)
    if status != "completed" or not linear.any() or not screw.any():
        return out
    theta0 = calibrate_theta0(forces[linear].mean(axis=0))
    n_lin, fa_lin, _ = contact_forces(forces[linear].mean(axis=0), beta, theta0)
    normal, f_a, f_t = contact_forces(forces[screw].mean(axis=0), beta, theta0)
    out.update(
        {
            "theta0_deg": math.degrees(theta0),
            "normal_n": float(normal),
            "mu_linear": float(fa_lin / n_lin),
            "mu_a": float(f_a / normal),
            "mu_t": float(abs(f_t) / normal),
            "k_measured": float(abs(f_t) / f_a) if f_a > 0 else None,
            "slide_speed_mm_s": float(
                (table[screw, 1][-1] - table[screw, 1][0])
                / max(table[screw, 0][-1] - table[screw, 0][0], period)
            ),
        }
    )
    return out
