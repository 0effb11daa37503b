"""The insertion loop: the cell in MuJoCo, the controller every control period, the guards.

Each control period the loop (1) steps MuJoCo T / dt times with the joint set-points held (the
cell's set-point filter interpolates them), (2) reads the F/T sensor, (3) asks the controller for
Delta P (Eq. 41, plus the strategy's rotation term, e.g. Eq. 42, which turns by the measured
axial increment of the last period or, with `InsertionLimits.programmed_increment`, by the
programmed v_a T), (4) maps it to joint set-points through Pinocchio's tool Jacobian at the
set-point. The guards (`screwbench.sim.guards`) end the run as "aborted" (MuJoCo warning,
non-finite state, joint limit, protective stop when a wrench component reaches the sensor
range), "jammed" (no depth progress while F_z holds near F_ref) or "missed" (the same, with the
tip still on the hole's top face: the peg landed beside the mouth); reaching the target depth
is "inserted".

The loop knows nothing of experiments or strategies: it is given a cell, a controller and its
limits, and returns the table.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from screwbench.cell import Cell, RunState
from screwbench.cell.error_control import ErrorControl
from screwbench.cell.stepping import Stepper, health_check
from screwbench.control import InsertionController, joint_increment
from screwbench.sim.guards import JamWatch, JointLimits
from screwbench.sim.result import (
    COLUMNS,
    CONTACT_NORMAL,
    DELTA_P,
    DEPTH,
    GRIP_SLIP,
    PENETRATION,
    TIME,
    WRENCH,
    Q,
)

# The loop writes a row in one assignment, in this order of the columns.
_row_order = (TIME, DEPTH, Q, WRENCH, DELTA_P, PENETRATION, CONTACT_NORMAL, GRIP_SLIP)
assert _row_order == (0, 1, slice(2, 8), slice(8, 14), slice(14, 20), 20, 21, 22)
assert len(COLUMNS) == 23

_TO_MM_DEG = np.r_[np.full(3, 1e3), np.full(3, np.degrees(1.0))].tolist()  # Delta P: mm, deg
_NO_DELTA_P = (0.0,) * 6  # the row of a period that ends before the controller's step


@dataclass(frozen=True, kw_only=True)
class InsertionLimits:
    """When and how an insertion ends, and when the rotation term acts.

    Attributes:
        target_depth_m: tip depth (below the chamfer bottom) at which the run is "inserted".
        max_time_s: time limit ("jammed" beyond); None: 3 x the nominal time + 5 s.
        jam_time_s, jam_speed_fraction: the jam criterion (`guards.JamWatch`).
        rotation_start_depth_m: depth from which the rotation term turns (the hole mouth, so
            the reciprocation swings about the angle the peg enters with).
        programmed_increment: the rotation term turns by the programmed v_a T instead of the
            measured axial increment (a driven screw; position control always is).
        mouth_depth_m: depth of the hole's top face; a peg that stops within `MISSED_BAND_M`
            below it (or anywhere above) has "missed" the hole instead of jamming in it. None:
            never "missed" (a point-contact slide has no mouth).
    """

    target_depth_m: float
    max_time_s: float | None
    jam_time_s: float
    jam_speed_fraction: float
    rotation_start_depth_m: float
    programmed_increment: bool
    mouth_depth_m: float | None = None


MISSED_BAND_M = 0.05e-3  # a stalled tip this close to the top face sits on it


@dataclass(frozen=True, kw_only=True)
class InsertionOutcome:
    """How the loop ended: status, reason, the table (`sim.result.COLUMNS`), the time
    spent inside mj_step, the control periods stepped twice because the peg outran the
    pruned pairs' reach (`cell.reach`), the MuJoCo steps taken (a machine-independent cost),
    and what the step's error control refined (`ErrorControl.summary`; None without it)."""

    status: str
    reason: str
    table: np.ndarray
    step_time_s: float
    periods_repeated: int = 0
    steps_taken: int = 0
    refinement: dict[str, object] | None = None


def run_insertion(
    cell: Cell,
    controller: InsertionController,
    limits: InsertionLimits,
    progress: Callable[[float], None] | None = None,
) -> InsertionOutcome:
    """Insert the peg of `cell` under `controller` until a guard or the target ends the run."""
    loop = _Loop(cell, controller, limits)
    status, reason = loop.run(progress)
    health = health_check(loop.data)
    if health:  # a warning in the last few periods still aborts the run
        status, reason = "aborted", health
    return InsertionOutcome(
        status=status,
        reason=reason,
        table=loop.table[: loop.rows],
        step_time_s=loop.stepper.step_time_s,
        periods_repeated=loop.stepper.repeated_periods,
        steps_taken=loop.stepper.steps_taken,
        refinement=None
        if loop.stepper.error_control is None
        else loop.stepper.error_control.summary(),
    )


class _Loop:
    """State of one insertion: MjData views, set-point, guards (the hot path of every run)."""

    def __init__(self, cell: Cell, controller: InsertionController, limits: InsertionLimits):
        gains = controller.gains
        self.cell, self.controller, self.limits = cell, controller, limits
        run = RunState(cell)  # the run's own model and data: the cell's model stays as built
        self.data = data = run.data
        self.period = gains.period_s
        ec = cell.config.error_control
        control = None if ec is None else ErrorControl(config=ec)
        self.stepper = Stepper(run, self.period, error_control=control)
        self.reader = self.stepper.reader
        kin = cell.kinematics
        self.joint_limits = JointLimits(
            kin.lower_rad, kin.upper_rad, kin.velocity_rad_s, self.period
        )
        self.start_depth = cell.depth_m(data)
        expected = (limits.target_depth_m - self.start_depth) / gains.insertion_speed_m_s
        self.max_time = limits.max_time_s or 3.0 * expected + 5.0
        self.jam = JamWatch(
            jam_time_s=limits.jam_time_s,
            jam_speed_fraction=limits.jam_speed_fraction,
            speed_m_s=gains.insertion_speed_m_s,
            period_s=self.period,
            fz_ref_n=gains.reference_wrench[2],
        )
        self.dz_command = gains.insertion_speed_m_s * self.period
        self.table = np.zeros((int(self.max_time / self.period), len(COLUMNS)))
        self.rows = 0
        self.q_sp = cell.q_home.copy()  # the joint set-point (Pinocchio reads it)
        self._q_sp = self.q_sp.tolist()
        self.hole_origin = cell.T_world_hole[:3, 3].tolist()
        self.hole_axis = cell.T_world_hole[:3, 2].tolist()

    def run(self, progress: Callable[[float], None] | None) -> tuple[str, str]:
        """Step until a guard or the target ends the run; returns (status, reason).

        The hot path of every run: the per-period arithmetic is on plain floats (a numpy call
        on a 3- or 6-vector costs more than the arithmetic), in the order and with the
        operations the array code had (the tables are bit-identical to it), and each row of
        the table is written in one assignment."""
        cell, data, table, limits = self.cell, self.data, self.table, self.limits
        stepper, target = self.stepper, limits.target_depth_m
        reader, sensor_raw, R_site = self.reader, stepper.sensor_raw, stepper.R_site
        read, advance, jam = reader.read_floats, stepper.advance, self.jam
        hold = stepper.error_control.hold if stepper.error_control is not None else None
        depths = table[:, DEPTH]
        # Persistent views into MjData (MuJoCo never reallocates them): attribute lookups cost
        # about a microsecond each.
        q_view = data.qpos[:6]  # the arm comes first (Cell checks)
        tool_pos, tool_z = data.site_xpos[cell.tool_site], data.site_xmat[cell.tool_site][2::3]
        tip_pos = data.site_xpos[cell.peg_tip_site]
        (ox, oy, oz), (ax, ay, az) = self.hole_origin, self.hole_axis
        px, py, pz = tool_pos.tolist()
        for k in range(len(table)):
            if reason := advance():
                return "aborted", reason
            wrench = read(sensor_raw, R_site, data.time)
            # Measured insertion increment along the tool axis (MuJoCo's tool site is the same
            # forward kinematics as Pinocchio's, to 1e-15 m).
            x, y, z = tool_pos.tolist()
            zx, zy, zz = tool_z.tolist()
            dz_measured = (x - px) * zx + (y - py) * zy + (z - pz) * zz
            px, py, pz = x, y, z
            tx, ty, tz = tip_pos.tolist()
            depth = (tx - ox) * ax + (ty - oy) * ay + (tz - oz) * az  # `Cell.depth_m`
            head = [data.time, depth * 1e3, *q_view.tolist(), *wrench]
            tail = [0.0, 0.0, math.degrees(cell.grip_slip_rad(data))]
            if data.ncon:
                contact = data.contact
                tail[0] = 1e3 * (contact.includemargin - contact.dist).max()
                rows_n = contact.efc_address  # the first row of a contact is its normal
                tail[1] = data.efc_force[rows_n[rows_n >= 0]].sum()
            self.rows = k + 1
            if reader.saturated:
                table[k] = [*head, *_NO_DELTA_P, *tail]
                return "aborted", (
                    f"protective stop: wrench {np.round(wrench, 1).tolist()} reached the sensor "
                    f"range at depth {depth * 1e3:.2f} mm"
                )
            delta_p, reason = self._next_set_point(wrench, dz_measured, depth)
            table[k] = [*head, *[delta_p[i] * _TO_MM_DEG[i] for i in range(6)], *tail]
            if reason:
                return "aborted", reason
            cell.set_joint_targets(data, self.q_sp)
            if depth >= target:
                return "inserted", f"reached {target * 1e3:g} mm"
            if reason := jam.reason(k, depths, wrench[2]):
                return self._stalled(depth, reason)
            if hold is not None:  # a stall is stepped finer (`ErrorControl.hold`)
                hold(jam.stalling(k, depths, wrench[2]))
            if progress is not None and k % 250 == 0:
                progress(max(0.0, (depth - self.start_depth) / (target - self.start_depth)))
        reason = f"time limit: {self.max_time:.0f} s without reaching {target * 1e3:g} mm"
        return self._stalled(cell.depth_m(data), reason)

    def _stalled(self, depth_m: float, reason: str) -> tuple[str, str]:
        """("missed", ...) for a peg stopped on the hole's top face, else ("jammed", reason)."""
        mouth = self.limits.mouth_depth_m
        if mouth is not None and depth_m < mouth + MISSED_BAND_M:
            return "missed", f"landed on the top face beside the mouth: {reason}"
        return "jammed", reason

    def _next_set_point(
        self, wrench: list[float], dz_measured: float, depth: float
    ) -> tuple[list[float], str]:
        """Eq. 41 (+ the rotation term) -> Delta P -> the joint set-point `q_sp`; returns
        Delta P and why the set-point is outside the limits ("" if it is inside)."""
        limits = self.limits
        dz = self.dz_command if limits.programmed_increment else dz_measured
        delta_p = self.controller.step_floats(
            wrench, dz if depth >= limits.rotation_start_depth_m else 0.0
        )
        dq = joint_increment(self.cell.kinematics, self.q_sp, delta_p).tolist()
        dq = self.joint_limits.scale_floats(dq)
        q = self._q_sp
        q = self._q_sp = [q[i] + dq[i] for i in range(6)]
        self.q_sp[:] = q
        if self.joint_limits.inside(q):
            return delta_p, ""
        return delta_p, self.joint_limits.violation(self.q_sp, self.data.time)
