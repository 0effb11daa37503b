"""The point-contact bench of Section V.A (Fig. 12-14, Tables 1-2) and its Eq. 40 analysis.

The arm presses the edge of the peg's end onto a plane that makes beta0 with the peg axis
(`screwbench.fixtures.add_plane`) and slides it along the plane at v_A = v_a cos(beta0)
(Eq. 11): first linearly, then with the screw twist w = v_a / h about the peg's own axis (h =
r / (r/h)). The push is a set-point beyond the plane under which the servos apply a pure force
(`cell.motion.press_offset`), so the peg stays parallel to itself.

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

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from screwbench import theory
from screwbench.cell import Cell, CellConfig, RunState, build_cell
from screwbench.cell.fixtures import PlaneSection
from screwbench.cell.motion import press_offset, ramped_travel, rotation_matrix
from screwbench.cell.probe import place_tool
from screwbench.cell.stepping import Stepper
from screwbench.experiments.base import ComparisonRow, Experiment, Progress, number
from screwbench.json_types import JsonValue
from screwbench.scenario.model import ExperimentSection, Scenario
from screwbench.sim.result import (
    COLUMNS,
    DEPTH,
    DTHZ,
    DZ,
    FORCE,
    FX,
    FY,
    FZ,
    MZ,
    PENETRATION,
    TIME,
    WRENCH,
    Q,
    RunResult,
)
from screwbench.sim.summary import PointContactSummary, RunSummary
from screwbench.units import param, to_file

RAMP_S = 0.1  # speed ramps, the press over twice that (steps would shake the peg)


@dataclass(frozen=True, kw_only=True)
class PointContactSection(ExperimentSection):
    """The point-contact bench (Fig. 12, Tables 1-2), the scenario section `point_contact`: the
    peg's edge slides along a plane at beta0 to its axis, first linearly, then with the screw
    twist of `controller.r_over_h`.

    `normal_force_n` is the push the servos are set up for (the achieved N is measured);
    `stage_mm` the slide of each stage at `controller.insertion_speed_mm_s`; the first
    `discard_fraction` of each stage is transient and left out of the means;
    `contact_depth_mm` where along the nominal axis the plane meets the peg's edge.

    Bounds: a push up to 1 kN (the sensor's range is 165 N), stages up to 100 mm, a settle of
    up to 10 min, the contact within 100 mm of the plane's frame (the peg is 80 mm long).
    """

    plane_tilt_rad: float = param(0.5, "deg", ge=0, lt=10)
    normal_force_n: float = param(20.0, "N", gt=0, le=1000)
    stage_m: float = param(0.3, "mm", gt=0, le=100)
    settle_s: float = param(0.5, "s", gt=0, le=600)
    discard_fraction: float = param(0.3, ge=0, lt=0.9)
    contact_depth_m: float = param(5.0, "mm", ge=-100, le=100)

    def cell_presets(self) -> dict[str, JsonValue]:
        return {"peg_chamfer_mm": None}  # the bench slides the round peg's edge (Fig. 12)

    def apply_to_cell(self, cell: CellConfig, scenario: Scenario) -> CellConfig:
        """What the bench changes in the cell: a tilted plane instead of the hole."""
        return dataclasses.replace(
            cell,
            fixture="plane",
            peg_chamfer_m=None,  # the bench slides the round peg's edge (Fig. 12)
            fixture_section=PlaneSection(
                tilt_rad=self.plane_tilt_rad, contact_depth_m=self.contact_depth_m
            ),
        )


def point_contact_summary(summary: RunSummary) -> PointContactSummary:
    """The summary as the bench's (it ran this experiment)."""
    if not isinstance(summary, PointContactSummary):
        raise TypeError(f"{type(summary).__name__} is not the point-contact bench's")  # a bug
    return summary


def section_of(scenario: Scenario) -> PointContactSection:
    """The scenario's point-contact section (it runs this experiment)."""
    if not isinstance(scenario.section, PointContactSection):
        raise TypeError(f"{scenario.name} does not run the point-contact bench")  # a bug
    return scenario.section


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
    forces: np.ndarray = np.linalg.solve(eq40_matrix(beta0_rad, theta0_rad), force)
    return forces


@dataclass(frozen=True, kw_only=True)
class _Stages:
    """Timing of the bench: settle until `t_linear_s`, linear stage, screw stage from
    `t_screw_s`, end at `t_end_s`."""

    t_linear_s: float
    t_screw_s: float
    t_end_s: float
    period_s: float

    @property
    def stage_s(self) -> float:
        return self.t_screw_s - self.t_linear_s

    def of(self, t: float) -> int:
        """0 settle, 1 linear, 2 screw."""
        return 0 if t < self.t_linear_s else (1 if t < self.t_screw_s else 2)


class _Bench:
    """The bench of one scenario: the peg held on the plane, its poses, the slide."""

    def __init__(self, scenario: Scenario, cell: Cell) -> None:
        pc, c = section_of(scenario), scenario.controller
        self.cell, self.pc = cell, pc
        self.state = RunState(cell)  # the bench's own model and data
        self.data = self.state.data
        self.beta = pc.plane_tilt_rad
        v_a = c.insertion_speed_m_s
        self.spin = v_a * scenario.effective_r_over_h / (0.5 * cell.config.peg_diameter_m)
        self.v_slide = v_a * math.cos(self.beta)  # Eq. 11
        self.along = np.array([math.sin(self.beta), 0.0, math.cos(self.beta)])  # hole frame
        period = c.control_period_s
        stage_s = pc.stage_m / v_a
        self.stages = _Stages(
            t_linear_s=pc.settle_s,
            t_screw_s=pc.settle_s + stage_s,
            t_end_s=pc.settle_s + 2 * stage_s,
            period_s=period,
        )
        self.T0 = cell.T_world_tool_at_depth(pc.contact_depth_m)
        self.q0 = place_tool(self.state, self.T0)
        # The servos push with a pure force of ~N onto the plane (the face normal points at +x).
        b = self.beta
        normal_world = cell.T_world_hole[:3, :3] @ np.array([math.cos(b), 0.0, -math.sin(b)])
        self.offset = press_offset(cell, self.q0, -pc.normal_force_n * normal_world)

    def pose(self, slide_m: float, angle_rad: float, press: float) -> np.ndarray:
        """Tool pose slid `slide_m` along the plane, turned `angle_rad`, `press` of the push."""
        T0, offset = self.T0, self.offset
        T = T0.copy()
        T[:3, 3] += self.cell.T_world_hole[:3, :3] @ (self.along * slide_m) + press * offset[:3]
        T[:3, :3] = (
            rotation_matrix(press * offset[3:])
            @ T0[:3, :3]
            @ rotation_matrix(np.array([0.0, 0.0, angle_rad]))
        )
        return T

    def run(self, progress: Progress | None) -> tuple[str, str, np.ndarray, np.ndarray, np.ndarray]:
        """Settle, linear stage, screw stage: (status, reason, table, stage, forces)."""
        cell, data, st = self.cell, self.data, self.stages
        n_periods = int(round(st.t_end_s / st.period_s))
        table = np.zeros((n_periods, len(COLUMNS)))
        stepper = Stepper(self.state, st.period_s)
        stage = np.zeros(n_periods, dtype=int)  # 0 settle, 1 linear, 2 screw
        forces = np.zeros((n_periods, 3))  # in the tool frame of the stage start
        status, reason = "completed", f"slid {2 * self.pc.stage_m * 1e3:g} mm"
        q_sp, rows, prev = self.q0.copy(), 0, np.zeros(2)
        for i in range(n_periods):
            t = (i + 1) * st.period_s
            slide = ramped_travel(t - st.t_linear_s, self.v_slide, RAMP_S)
            angle = self.spin * ramped_travel(t - st.t_screw_s, 1.0, RAMP_S)
            press = min(1.0, t / (2 * RAMP_S))
            q_sp = cell.kinematics.solve_ik(self.pose(slide, angle, press), q_sp)
            cell.set_joint_targets(data, q_sp)
            if reason_h := stepper.advance():
                status, reason = "aborted", reason_h
                break
            wrench = stepper.wrench()
            R_tool = data.site_xmat[cell.tool_site].reshape(3, 3)
            forces[i] = (self.T0[:3, :3].T @ R_tool) @ wrench[:3]
            stage[i] = st.of(t)
            row = table[i]
            row[TIME], row[DEPTH], row[Q], row[WRENCH] = (
                data.time,
                slide * 1e3,
                data.qpos[:6],
                wrench,
            )
            row[[DZ, DTHZ]] = (slide - prev[0]) * 1e3, math.degrees(angle - prev[1])
            prev[:] = slide, angle
            if data.ncon:
                row[PENETRATION] = 1e3 * (data.contact.includemargin - data.contact.dist).max()
            rows = i + 1
            if stepper.reader.saturated:
                status, reason = (
                    "aborted",
                    f"protective stop: wrench {np.round(wrench, 1).tolist()}",
                )
                break
            if progress is not None and i % 100 == 0:
                progress(t / st.t_end_s)
        return status, reason, table[:rows], stage[:rows], forces[:rows]


def run_point_contact(scenario: Scenario, progress: Progress | None = None) -> RunResult:
    """Run the bench: settle, linear stage, screw stage (module docstring).

    The table has the insertion runs' columns; `depth_mm` holds the slide along the plane.
    """
    wall_start = time.perf_counter()
    cell = build_cell(scenario.cell_config())
    bench = _Bench(scenario, cell)
    status, reason, table, stage, forces = bench.run(progress)
    summary = _summary(scenario, status, reason, table)
    if status == "completed":
        summary = _eq40(summary, scenario, table, stage, forces, bench.stages)
    wall_s = time.perf_counter() - wall_start
    summary = dataclasses.replace(
        summary, wall_time_s=wall_s, realtime_factor=summary.sim_time_s / wall_s
    )
    return RunResult(
        scenario=scenario, status=status, reason=reason, table=table, summary=summary, cell=cell
    )


def _summary(
    scenario: Scenario, status: str, reason: str, table: np.ndarray
) -> PointContactSummary:
    """The summary of a point-contact run without its measurement: theory (Eq. 9, 10, 12)."""
    pc = section_of(scenario)
    beta = pc.plane_tilt_rad
    mu = scenario.cell.friction
    k = scenario.effective_r_over_h
    t = table[:, TIME] if len(table) else np.zeros(0)
    return PointContactSummary(
        status=status,
        reason=reason,
        beta0_deg=to_file(pc.plane_tilt_rad, "deg"),
        k=k,
        # Eq. 12: on the edge h becomes h cos(alpha), so f_t / f_a = k / cos(alpha).
        k_theory=k / math.cos(beta),
        mu_a_theory=theory.mu_axial(mu, k, edge_angle_rad=beta),
        mu_t_theory=theory.mu_tangential(mu, k, edge_angle_rad=beta),
        sim_time_s=float(t[-1]) if len(t) else 0.0,
        max_abs_force_n=float(np.abs(table[:, FORCE]).max()) if len(table) else 0.0,
        max_abs_mz_nm=float(np.abs(table[:, MZ]).max()) if len(table) else 0.0,
        max_penetration_mm=float(table[:, PENETRATION].max()) if len(table) else 0.0,
        scenario=scenario.to_dict(),
    )


def _eq40(
    summary: PointContactSummary,
    scenario: Scenario,
    table: np.ndarray,
    stage: np.ndarray,
    forces: np.ndarray,
    st: _Stages,
) -> PointContactSummary:
    """Eq. 40 on the steady part of each stage: theta0 from the linear stage, then (N, f_a,
    f_t) of the screw stage, into the summary; the summary as it was when a stage has no
    steady samples."""
    pc = section_of(scenario)
    beta = pc.plane_tilt_rad
    t = table[:, TIME]

    def steady(which: int, start: float) -> np.ndarray:
        mask: np.ndarray = (stage == which) & (t >= start + pc.discard_fraction * st.stage_s)
        return mask

    linear, screw = steady(1, st.t_linear_s), steady(2, st.t_screw_s)
    if not linear.any() or not screw.any():
        return summary
    theta0 = calibrate_theta0(forces[linear].mean(axis=0))
    n_lin, fa_lin, _ = contact_forces(forces[linear].mean(axis=0), beta, theta0)
    normal, f_a, f_t = contact_forces(forces[screw].mean(axis=0), beta, theta0)
    return dataclasses.replace(
        summary,
        theta0_deg=math.degrees(theta0),
        normal_n=float(normal),
        mu_linear=float(fa_lin / n_lin),
        mu_a=float(f_a / normal),
        mu_t=float(abs(f_t) / normal),
        k_measured=float(abs(f_t) / f_a) if f_a > 0 else None,
        slide_speed_mm_s=float(
            (table[screw, DEPTH][-1] - table[screw, DEPTH][0])
            / max(table[screw, TIME][-1] - table[screw, TIME][0], st.period_s)
        ),
    )


def plot_wrench_vs_time(result: RunResult, path: Path) -> None:
    """The bench's forces and M_z against time, the stages marked (Fig. 13)."""
    t, s = result.table[:, TIME], point_contact_summary(result.summary)
    pc = section_of(result.scenario)
    stage_s = pc.stage_m / result.scenario.controller.insertion_speed_m_s
    fig, (ax, ax_m) = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    for col, name in ((FX, "F_x"), (FY, "F_y"), (FZ, "F_z")):
        ax.plot(t, result.table[:, col], lw=0.8, label=name)
    ax_m.plot(t, result.table[:, MZ], lw=0.8, color="C3", label="M_z")
    for a in (ax, ax_m):
        a.axvspan(pc.settle_s, pc.settle_s + stage_s, color="0.93", zorder=0)
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="upper right")
    ax.set_ylabel("force on the peg (N)")
    ax_m.set_ylabel("moment (N m)")
    ax_m.set_xlabel("time (s); shaded: linear stage, then screw stage")
    k = s.k_measured
    ax.set_title(
        f"point contact, r/h = {number(s.k, 'g')}: k' = {k:.3f}"
        if k is not None
        else "point contact"
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


class PointContact(Experiment):
    """Section V.A: the edge of the peg slid along a tilted plane, linearly then screwing."""

    name = "point_contact"
    section = PointContactSection
    comparison_keys = ("k_measured", "mu_a", "mu_a_theory", "mu_t", "mu_t_theory", "normal_n")

    def run(self, scenario: Scenario, progress: Progress | None = None) -> RunResult:
        return run_point_contact(scenario, progress)

    def figures(self, result: RunResult, folder: Path) -> list[str]:
        plot_wrench_vs_time(result, folder / "wrench_vs_time.png")
        return ["wrench_vs_time.png"]

    def result_line(self, scenario: Scenario, summary: RunSummary) -> str:
        s = point_contact_summary(summary)
        return (
            f"mu_a = {number(s.mu_a, '.4f')} (Eq. 12: {number(s.mu_a_theory, '.4f')}), mu_t = "
            f"{number(s.mu_t, '.4f')} ({number(s.mu_t_theory, '.4f')}), k' = "
            f"{number(s.k_measured, '.3f')} (k = {number(s.k, 'g')}), "
            f"N = {number(s.normal_n, '.1f')} N, "
            f"{number(s.realtime_factor, '.1f')}x realtime"
        )

    def derived_columns(self, r_over_h: float, row: ComparisonRow) -> ComparisonRow:
        """k'/k in % (Tables 1-2)."""
        k_measured = row["k_measured"]
        if not r_over_h or not isinstance(k_measured, float) or not k_measured:
            return {"k_ratio_pct": None}
        return {"k_ratio_pct": 100 * k_measured / r_over_h}
