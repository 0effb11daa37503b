"""Run a scenario: the cell in MuJoCo, the controller every control period, guards, results.

Each control period the loop (1) steps MuJoCo T / dt times with the joint set-points held (the
cell's set-point filter interpolates them), (2) reads the F/T sensor, (3) asks the controller for
Delta P, (4) maps it to joint set-points through Pinocchio's tool Jacobian at the set-point.
Eq. 42 turns with the actual insertion increment of the last period, or under position control
(K_e = 0) or with `controller.screw_increment: programmed` with the programmed one, v_a T.
Guards end the run as "aborted" (MuJoCo warning, non-finite state, joint limit, protective stop
when a wrench component reaches the sensor range) or "jammed" (no depth progress for
`run.jam_time_s`, i.e. slower than `run.jam_speed_fraction` of v_a, while F_z holds near
F_ref); reaching `run.depth_mm` is "inserted".
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from screwbench.cell import Cell, build_cell
from screwbench.controller import (
    AdmittanceGains,
    InsertionController,
    ScrewTerm,
    cartesian_stiffness,
    joint_increment,
    loop_gain,
)
from screwbench.scenario import Scenario

HEALTH_EVERY = 25  # control periods between checks for MuJoCo warnings and non-finite state

COLUMNS = (
    ["time_s", "depth_mm"]
    + [f"q{i}_rad" for i in range(1, 7)]
    + ["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"]
    + ["dx_mm", "dy_mm", "dz_mm", "dthx_deg", "dthy_deg", "dthz_deg"]
    + ["penetration_mm"]
)


@dataclass
class RunResult:
    """What a run produced.

    Attributes:
        scenario: the resolved scenario.
        status: "inserted", "jammed" or "aborted".
        reason: why the run ended, in words.
        table: one row per control period, columns `COLUMNS` (SI except where named).
        summary: the summary.json content.
        cell: the cell it ran in (the recording replays poses from the joint columns).
    """

    scenario: Scenario
    status: str
    reason: str
    table: np.ndarray
    summary: dict[str, Any]
    cell: Cell = field(repr=False)


def admittance_gains(s: Scenario) -> AdmittanceGains:
    """The Eq. 41 gains of a scenario, in SI."""
    c = s.controller
    return AdmittanceGains.from_paper_units(
        c.stiffness,
        c.damping,
        c.reference_wrench,
        c.control_period_ms * 1e-3,
        c.insertion_speed_mm_s * 1e-3,
        admittance_step_s(s),
    )


def admittance_step_s(s: Scenario) -> float:
    """T_s: the time to insert `admittance_step_mm` at v_a, or the fixed `admittance_step_ms`.

    Per unit of depth the admittance then corrects alike at every speed, so the moment the
    tilted hole needs (M ~ v_a T_s / k_theta, docs/controller.md) does not grow with v_a.
    """
    c = s.controller
    if c.admittance_step_ms is not None:
        return c.admittance_step_ms * 1e-3
    return c.admittance_step_mm / c.insertion_speed_mm_s


def run_scenario(scenario: Scenario, progress: Callable[[float], None] | None = None) -> RunResult:
    """Simulate one insertion.

    Args:
        scenario: a validated scenario.
        progress: called with the fraction of target depth reached, now and then.
    """
    if scenario.experiment == "point_contact":
        from screwbench.point_contact import run_point_contact

        return run_point_contact(scenario, progress)
    wall_start = time.perf_counter()
    cell = build_cell(scenario.cell_config())
    m, kin = cell.model, cell.kinematics
    data = cell.make_data()
    gains = admittance_gains(scenario)
    period = gains.period_s
    substeps = int(round(period / m.opt.timestep))
    reader = cell.wrench_reader(sample_period_s=period)
    c = scenario.controller
    # The screw's pitch h = r / (r/h) refers to the radius the peg slides at: its own in a
    # clearance fit, the bore's in an interference fit (Eq. 39: h_W = r_h^2 / h).
    radius = 0.5 * (
        cell.config.hole_diameter_m
        if scenario.experiment == "interference"
        else cell.config.peg_diameter_m
    )
    screw = (
        ScrewTerm(c.r_over_h, radius, c.motion_step_mm * 1e-3) if c.strategy == "screw" else None
    )
    controller = InsertionController(gains, screw)
    kp = m.actuator_gainprm[cell.actuator_ids, 0].copy()
    gain_eigs = loop_gain(gains, cartesian_stiffness(kin, cell.q_home, kp))
    mid, half_range = 0.5 * (kin.upper_rad + kin.lower_rad), 0.5 * (kin.upper_rad - kin.lower_rad)
    inv_max_dq = 1.0 / (kin.velocity_rad_s * period)

    target = scenario.run.depth_mm * 1e-3
    start_depth = cell.depth_m(data)
    expected = (target - start_depth) / gains.insertion_speed_m_s
    max_time = scenario.run.max_time_s or 3.0 * expected + 5.0
    jam_rows = max(1, int(round(scenario.run.jam_time_s / period)))
    jam_progress_mm = (
        1e3 * scenario.run.jam_speed_fraction * gains.insertion_speed_m_s * scenario.run.jam_time_s
    )
    fz_ref = gains.reference_wrench[2]
    # Eq. 42 turns the peg from the moment its tip reaches the hole mouth (the chamfer's top):
    # the reciprocation swings about the angle the peg enters with.
    screw_start = -cell.config.chamfer_depth_m
    # Position control (K_e = 0, the interference fit of Section V.B) runs a programmed
    # trajectory: Eq. 42 then turns with the programmed increment v_a T. With the actual one the
    # servo's axial lag after each reversal (the friction turns axial for ~50 ms) would flatten
    # the twist for ~0.2 s of every stroke (h'_W/h_W 92 % instead of 99.6 % at r/h 2).
    programmed = not np.any(gains.stiffness) or c.screw_increment == "programmed"
    dz_command = gains.insertion_speed_m_s * period

    n_periods = int(max_time / period)
    table = np.zeros((n_periods, len(COLUMNS)))
    scale = np.r_[np.full(3, 1e3), np.full(3, np.degrees(1.0))]  # Delta P to mm and deg
    q_sp = cell.q_home.copy()
    p_prev = data.site_xpos[cell.tool_site].copy()
    status, reason = "aborted", ""
    rows = 0
    step_time = 0.0
    clock = time.perf_counter
    # Persistent views into MjData (MuJoCo never reallocates them): attribute lookups cost
    # about a microsecond each, and the loop below is the hot path of every run.
    q_view, ctrl_view = data.qpos[:6], data.ctrl[:6]  # the arm comes first (Cell checks)
    tool_pos, tool_z = data.site_xpos[cell.tool_site], data.site_xmat[cell.tool_site][2::3]
    sensor_raw = data.sensordata[cell.force_adr : cell.force_adr + 6]
    R_site = data.site_xmat[cell.ft_site].reshape(3, 3)
    for k in range(n_periods):
        t0 = clock()
        mujoco.mj_step(m, data, nstep=substeps)
        step_time += clock() - t0
        if k % HEALTH_EVERY == 0:
            reason = health_check(data)
            if reason:
                break
        wrench = reader.read_raw(sensor_raw, R_site)
        # Actual insertion increment along the tool axis, from the measured joints (MuJoCo's
        # tool site is the same forward kinematics as Pinocchio's, to 1e-15 m).
        p_tool = tool_pos.copy()
        dz_actual = float((p_tool - p_prev) @ tool_z)
        p_prev = p_tool
        depth = cell.depth_m(data)
        row = table[k]
        row[0], row[1], row[2:8], row[8:14] = data.time, depth * 1e3, q_view, wrench
        if data.ncon:
            row[20] = 1e3 * (data.contact.includemargin - data.contact.dist).max()
        rows = k + 1
        if reader.saturated:
            reason = (
                f"protective stop: wrench {np.round(wrench, 1).tolist()} reached the sensor range "
                f"at depth {depth * 1e3:.2f} mm"
            )
            break
        dz_screw = dz_command if programmed else dz_actual
        delta_p = controller.step(wrench, dz_screw if depth >= screw_start else 0.0)
        row[14:20] = delta_p * scale
        dq = joint_increment(kin, q_sp, delta_p)
        over = (np.abs(dq) * inv_max_dq).max()
        if over > 1.0:  # joint speed limits: slow the whole increment down
            dq /= over
        q_sp = q_sp + dq
        if (np.abs(q_sp - mid) > half_range).any():
            j = int(np.argmax(np.abs(q_sp - mid) - half_range))
            reason = f"joint {j + 1} set-point left its limits at t = {data.time:.3f} s"
            break
        ctrl_view[:] = q_sp
        if depth >= target:
            status, reason = "inserted", f"reached {target * 1e3:g} mm"
            break
        if (
            k >= jam_rows
            and wrench[2] <= 0.9 * fz_ref
            and depth * 1e3 - table[k - jam_rows, 1] < jam_progress_mm
        ):
            status = "jammed"
            reason = (
                f"no depth progress for {scenario.run.jam_time_s:g} s at {depth * 1e3:.2f} mm "
                f"with F_z = {wrench[2]:.1f} N"
            )
            break
        if progress is not None and k % 250 == 0:
            progress(max(0.0, (depth - start_depth) / (target - start_depth)))
    else:
        status = "jammed"
        reason = f"time limit: {max_time:.0f} s without reaching {target * 1e3:g} mm"
    health = health_check(data)
    if health:  # a warning in the last few periods still aborts the run
        status, reason = "aborted", health
    table = table[:rows]
    wall = time.perf_counter() - wall_start
    summary = summarize(scenario, status, reason, table, wall, gain_eigs)
    summary["mj_step_time_s"] = step_time
    if scenario.experiment == "interference":
        from screwbench import interference

        summary.update(interference.summarize(scenario, table))
    return RunResult(scenario, status, reason, table, summary, cell)


def health_check(data: mujoco.MjData) -> str:
    """Why the state is unusable ("" if it is fine): a MuJoCo warning or a non-finite value."""
    if data.warning.number.any():
        names = [mujoco.mjtWarning(i).name for i, n in enumerate(data.warning.number) if n]
        return f"MuJoCo warning {', '.join(names)} at t = {data.time:.3f} s"
    if not math.isfinite(float(data.qpos.sum() + data.qvel.sum())):
        return f"non-finite state at t = {data.time:.3f} s"
    return ""


def summarize(
    scenario: Scenario,
    status: str,
    reason: str,
    table: np.ndarray,
    wall_s: float,
    gain_eigs: np.ndarray,
) -> dict[str, Any]:
    """The summary.json content of a run."""
    col = {name: i for i, name in enumerate(COLUMNS)}
    lo, hi = scenario.run.window_mm
    depth = table[:, col["depth_mm"]]
    window = (depth >= lo) & (depth <= hi)
    in_window = bool(window.any())

    def mean(name: str, absolute: bool = False) -> float | None:
        if not in_window:
            return None
        values = table[window, col[name]]
        return float(np.mean(np.abs(values) if absolute else values))

    forces = table[:, col["fx_n"] : col["fz_n"] + 1]
    t = table[:, col["time_s"]]
    speed = None
    if window.sum() > 1:
        tw, dw = t[window], depth[window]
        speed = float((dw[-1] - dw[0]) / (tw[-1] - tw[0]))
    sim_time = float(t[-1]) if len(t) else 0.0
    return {
        "status": status,
        "reason": reason,
        "depth_reached_mm": float(depth.max()) if len(depth) else None,
        "mean_fz_window_n": mean("fz_n"),
        "mean_abs_fx_window_n": mean("fx_n", True),
        "mean_abs_fy_window_n": mean("fy_n", True),
        "mean_abs_mz_window_nm": mean("mz_nm", True),
        "max_abs_force_n": float(np.abs(forces).max()) if len(forces) else 0.0,
        "max_abs_mz_nm": float(np.abs(table[:, col["mz_nm"]]).max()) if len(table) else 0.0,
        "max_penetration_mm": float(table[:, col["penetration_mm"]].max()) if len(table) else 0.0,
        "insertion_speed_mm_s": speed,
        "sim_time_s": sim_time,
        "wall_time_s": wall_s,
        "realtime_factor": sim_time / wall_s if wall_s > 0 else None,
        "loop_gain_max": float(gain_eigs.max()),
        "jamming_point": _jamming_point(scenario, table[window]) if in_window else None,
        "scenario": scenario.to_dict(),
    }


def _jamming_point(scenario: Scenario, rows: np.ndarray) -> dict[str, float]:
    """The window's wrench as a point of the jamming diagram (Eq. 21-24).

    The applied wrench (minus the environment's) is taken in the plane of the lateral moment:
    y' along the mean lateral moment, x' = y' x z, so the point is (F_x' / F_z, M_y' / (r F_z))
    with l = the mean tip depth below the hole mouth (chamfer top) that the quadrangle needs.
    """
    applied = -rows[:, 8:14].mean(axis=0)
    moment = applied[3:5]
    norm = float(np.hypot(*moment))
    u = moment / norm if norm > 0 else np.array([0.0, 1.0])
    x_axis = np.array([u[1], -u[0]])
    cfg = scenario.cell_config()
    fz = applied[2]
    return {
        "fx_over_fz": float(applied[:2] @ x_axis / fz),
        "my_over_rfz": float(applied[3:5] @ u / (0.5 * cfg.peg_diameter_m * fz)),
        "depth_from_mouth_mm": float(rows[:, 1].mean() + 1e3 * cfg.chamfer_depth_m),
    }
