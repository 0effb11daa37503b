"""The one place a cell's MuJoCo state is stepped by control periods (`Stepper`), and what makes
a state unusable (`health_check`: a MuJoCo warning, a non-finite value).

Every loop that drives a cell by set-points (the insertion loop, the point-contact bench, the
friction probe, a settle at rest) advances a run of it (`cell.run_state.RunState`: its own
model, which is all the stepper writes) with a `Stepper`: `substeps` MuJoCo steps of one
control period with the set-points held, the contact stages switched for where the peg now is
(`cell.stages`; the stage also sets MuJoCo's step, finer in the mouth, and the count of
substeps follows it; within the stage only the pairs the peg can reach in the period act, and
a period in which the peg came nearer a switched-off pair than the bound allowed is stepped
again from its start with every staged pair on: `cell.reach`), with error control a period
that leaves a contact deeper than its trip stepped again from its start at a finer step
(`cell.error_control`), a health check every `HEALTH_EVERY` periods, and the F/T sensor read
through persistent views into MjData (attribute lookups cost about a microsecond each). The
sensors are computed in a period's last step only (`mjDSBL_SENSOR` over the others): a period
is read once, after its last step, and MuJoCo's force and torque sensors cost a pass of
`mj_rnePostConstraint` each step (0.8 us of a 21 us contact step); nothing of the dynamics
reads them. The time spent inside mj_step (`step_time_s`) and the steps taken (`steps_taken`)
are kept for the speed benchmarks.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager

import mujoco
import numpy as np

from screwbench.cell.error_control import ErrorControl
from screwbench.cell.pairs import ContactAtStep
from screwbench.cell.run_state import RunState
from screwbench.cell.sensor import WrenchReader
from screwbench.cell.stages import ContactStages
from screwbench.units import whole_steps

HEALTH_EVERY = 25  # control periods between checks for MuJoCo warnings and non-finite state
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # all that the next step depends on
REACH_CHECK_S = 1e-3  # time between checks that the peg stayed within the pairs' reach
_SENSOR = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
_DONE, _OUTRAN, _TRIPPED = 0, 1, 2  # how a period's chunks ended (`Stepper._chunks`)


def health_check(data: mujoco.MjData) -> str:
    """Why the state is unusable ("" if it is fine): a MuJoCo warning or a non-finite value."""
    if data.warning.number.any():
        names = [mujoco.mjtWarning(i).name for i, n in enumerate(data.warning.number) if n]
        return f"MuJoCo warning {', '.join(names)} at t = {data.time:.3f} s"
    if not math.isfinite(float(data.qpos.sum() + data.qvel.sum())):
        return f"non-finite state at t = {data.time:.3f} s"
    return ""


@contextmanager
def mujoco_warnings_kept() -> Iterator[list[str]]:
    """MuJoCo's warning messages into a list, while the block runs.

    MuJoCo's default handler prints each warning on stdout and appends it to MUJOCO_LOG.TXT in
    the current directory: a user's folder would gain a file nobody asked for. A run's warnings
    are `health_check`'s to report (the run ends "aborted" naming the warning); the text (the
    DOF it happened at) goes into the summary. The previous handler is restored on exit. The
    handler is MuJoCo's, one per process: runs in threads of one process share it (a sweep
    runs each in a process of its own).
    """
    kept: list[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(kept.append)
    try:
        yield kept
    finally:
        mujoco.set_mju_user_warning(previous)


class Stepper:
    """Advance a run of a cell by control periods of `period_s` (module docstring): its data,
    with its own model (`cell.run_state`: what the stepper switches is the run's, never the
    cell's).

    Args:
        run: the run's state (`RunState`).
        period_s: the control period (a whole number of timesteps).
        reader: the F/T sensor's reader (default: one sampled at the period).
        error_control: the step's error control (None: none).
    """

    def __init__(
        self,
        run: RunState,
        period_s: float,
        reader: WrenchReader | None = None,
        error_control: ErrorControl | None = None,
    ) -> None:
        cell, data = run.cell, run.data
        self.run, self.cell, self.data, self.model = run, cell, data, run.model
        self._opt = run.model.opt  # (a view of the model's options: one lookup fewer)
        self.period_s = period_s
        self._timestep_s = 0.0
        self.substeps = self._substeps()
        self.reader = reader or cell.wrench_reader(sample_period_s=period_s)
        self.periods = 0
        self.repeated_periods = 0  # stepped again: the peg outran the pruned pairs' reach
        self.step_time_s = 0.0
        self.steps_taken = 0  # MuJoCo steps, those of periods stepped again included
        self._state = np.empty(mujoco.mj_stateSize(self.model, _STATE))
        self.error_control = error_control
        # the contact at each of the error control's steps, as a run at that step has it
        self._contact: ContactAtStep | None = run.contact if error_control is not None else None
        self._warning_number = data.warning.number  # a view into `data`
        self._warnings = np.zeros_like(self._warning_number)
        # the sensor's raw reading and the orientation of its site: views into `data`
        self.sensor_raw = data.sensordata[cell.force_adr : cell.force_adr + 6]
        self.R_site = data.site_xmat[cell.ft_site].reshape(3, 3)

    def advance(self) -> str:
        """Step one control period; why the state is unusable ("" if it is fine: checked every
        `HEALTH_EVERY` periods, from the first)."""
        if self._opt.timestep != self._timestep_s:  # a stage set a finer or coarser step
            self.substeps = self._substeps()
        stages = self.run.stages
        pruned = stages if stages is not None and stages.pruned else None
        if self.error_control is not None:
            self._step_controlled(pruned)
        elif pruned is not None:
            self._step_pruned(pruned)
        else:
            self._mj_step(self.substeps)
        self.cell.follow_grip_slip(self.data)
        k, self.periods = self.periods, self.periods + 1
        if k % HEALTH_EVERY == 0 and (reason := health_check(self.data)):
            return reason
        # which peg geoms meet what, from where the peg is and where it can be by the next call
        self.run.stage_contacts(self.period_s)
        return ""

    def _mj_step(self, n: int) -> None:
        """`n` MuJoCo steps, the sensors computed in the last only (module docstring), timed
        (`step_time_s`: the raw stepping cost, nothing of Python's)."""
        t0 = time.perf_counter()
        self._steps_read_last(n, self._opt.disableflags)
        self.step_time_s += time.perf_counter() - t0
        self.steps_taken += n

    def _steps_read_last(self, n: int, flags: int) -> None:
        """`n` MuJoCo steps with the sensors off in all but the last; MuJoCo's disable flags
        are left at `flags` (the caller's, before any sensor was switched off)."""
        opt = self._opt
        if n > 1:
            opt.disableflags = flags | _SENSOR
            try:
                mujoco.mj_step(self.model, self.data, n - 1)
            finally:
                opt.disableflags = flags
        else:
            opt.disableflags = flags
        mujoco.mj_step(self.model, self.data, 1)

    def _step_pruned(self, stages: ContactStages) -> None:
        """One period with some staged pairs off as out of reach: in chunks of
        `REACH_CHECK_S`, and again from the period's start with every pair of the stage on
        if the peg moved as far as the nearest switched-off pair (`cell.reach`)."""
        self._save()
        if self._chunks(stages, 0, None) == _OUTRAN:
            self._restore()
            stages.act_all()
            self.repeated_periods += 1
            self._mj_step(self.substeps)

    def _step_controlled(self, stages: ContactStages | None) -> None:
        """One period under error control (`cell.error_control`): in chunks at the control's
        present level of refinement; a chunk that leaves a contact deeper than the trip (and not
        settled at its load: `ErrorControl.too_deep`) sends the period back to its start, one
        level finer, up to the finest (where it is kept, and counted unresolved if beyond the
        limit and not settled). A period outrunning the pruned pairs is stepped again at the
        same level with every pair of the stage on."""
        control = self.error_control
        assert control is not None
        self._save()
        level, start = control.level, control.level
        while True:
            result = self._chunks(stages, level, control if level < control.max_halvings else None)
            if result == _DONE:
                break
            self._restore()
            if result == _OUTRAN:
                assert stages is not None  # (only a pruned period outruns)
                stages.act_all()
                self.repeated_periods += 1
                stages = None
            else:
                level += 1
        tripped = level > start
        depth_m = self.cell.depth_m(self.data) if tripped else 0.0
        control.after_period(level, depth_m, self.data, tripped=tripped)

    def _save(self) -> None:
        mujoco.mj_getState(self.model, self.data, self._state, _STATE)
        self._warnings[:] = self._warning_number

    def _restore(self) -> None:
        mujoco.mj_setState(self.model, self.data, self._state, _STATE)
        self._warning_number[:] = self._warnings

    def _chunks(
        self, stages: ContactStages | None, level: int, control: ErrorControl | None
    ) -> int:
        """Step the period at the step halved `level` times in chunks of `REACH_CHECK_S`;
        stop early with `_OUTRAN` if the peg outran the pruned pairs (`stages`, if given),
        or `_TRIPPED` if a chunk left a contact deeper than `control`'s trip (if given).
        The chunks' loop binds what it calls to locals: it runs every millisecond of
        simulated time."""
        m, d, opt = self.model, self.data, self._opt
        dt = opt.timestep
        substeps = self.substeps << level
        chunk = max(1, int(REACH_CHECK_S / self._timestep_s + 1e-9)) << level
        reach = stages.reach if stages is not None else None
        outran = reach.outran if reach is not None else None
        too_deep = control.too_deep if control is not None else None
        step, clock, spent, done, result = mujoco.mj_step, time.perf_counter, 0.0, 0, _DONE
        flags = opt.disableflags
        opt.disableflags = flags | _SENSOR  # the sensors in the period's last step only
        if level:
            opt.timestep = dt / (1 << level)
            if self._contact is not None:
                self._contact.apply(opt.timestep)
        try:
            while done < substeps:
                n = min(chunk, substeps - done)
                t0 = clock()
                if done + n < substeps:
                    step(m, d, n)
                else:
                    self._steps_read_last(n, flags)
                spent += clock() - t0
                done += n
                if outran is not None and outran():
                    result = _OUTRAN
                    break
                if too_deep is not None and too_deep(d):
                    result = _TRIPPED
                    break
        finally:
            opt.disableflags = flags
            if level:
                opt.timestep = dt
                if self._contact is not None:
                    self._contact.apply(dt)
            self.step_time_s += spent
            self.steps_taken += done
        return result

    def _substeps(self) -> int:
        """MuJoCo steps per control period at the model's current timestep (the period must
        be a whole number of them, at the run's step and the mouth's alike)."""
        self._timestep_s = self.model.opt.timestep
        if not (n := whole_steps(self.period_s, self._timestep_s)):
            raise ValueError(
                f"a control period of {self.period_s:g} s is not a whole number of "
                f"{self._timestep_s:g} s MuJoCo steps"
            )
        return n

    def wrench(self) -> np.ndarray:
        """The sensor's reading of the environment's wrench on the peg (tool frame, at the tip)."""
        return self.reader.read_raw(self.sensor_raw, self.R_site, self.data.time)

    def settle(self, seconds: float) -> str:
        """Step `seconds` with the set-points held (rounded to whole periods); why the state
        is unusable, if it became so."""
        for _ in range(int(round(seconds / self.period_s))):
            if reason := self.advance():
                return reason
        return ""
