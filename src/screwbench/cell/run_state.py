"""One run's state of a built cell (`RunState`), apart from the cell: the cell is the compiled
model and what addresses it, built once and never written after; a run owns what it switches
while it steps (Pinocchio's model and data, mjlab's Entity and EntityData).

What a run switches is MuJoCo model data, not state: the staged pairs' geoms (`cell.stages`,
`pair_geom1/2`), the step (finer in the mouth, `CellConfig.mouth_timestep_s`, and under error
control, `cell.error_control`), the contact's impedance at each step it takes
(`cell.pairs.ContactAtStep`, `pair/geom_solref/solimp`), the sensors' disable flag within a
period (`cell.stepping`) and the arm's table test (`cell.workload.TableReach`,
`geom_contype`). MjData has no switch for a pair or the step, so a run steps its own copy of
the cell's model (`copy.copy`: MuJoCo's `mj_copyModel`, the same numbers); the copy costs
~0.25 ms for the 1.8 MB IRB 1200 cell, against ~0.5 s for the shortest (3 mm) insertion run.
Runs of one cell, in turn, interleaved or in threads, then see nothing of each other:
tests/cell/test_run_state.py steps two at once and gets each one's single-run table.
"""

from __future__ import annotations

import copy

import mujoco

from screwbench.cell.handle import Cell
from screwbench.cell.pairs import ContactAtStep
from screwbench.cell.stages import ContactStages
from screwbench.cell.workload import TableReach
from screwbench.robots.arm_builder import ARM_CONTYPE


class RunState:
    """A run of `cell`: its own model (a copy of the cell's), its MjData at the home keyframe
    (servos holding home, forward dynamics computed, the contact stages set for it) and the
    switches that write its model (module docstring).

    Args:
        cell: the built cell (read, never written).

    Attributes:
        cell: the cell.
        model: the run's model, which the run's switches and stepper write.
        data: the run's MjData.
        contact: the physical contact's impedance at each step the run takes
            (`cell.pairs.ContactAtStep`).
        stages: the run's contact stages (None without staged pairs: `cell.stages`).
        table_reach: the arm's table test, off while no link can reach the table (None
            without `prune_pairs`: `cell.workload`).
    """

    def __init__(self, cell: Cell) -> None:
        self.cell = cell
        self.model = model = copy.copy(cell.model)
        self.data = data = mujoco.MjData(model)
        # the physical contact's impedance at each step the run takes (built before a stage
        # switches the step: the model is at the step it was compiled with)
        self.contact = ContactAtStep(model, cell.config)
        self.stages: ContactStages | None = cell.contact_stages(model, data)
        self.table_reach = TableReach.of(model, ARM_CONTYPE) if cell.config.prune_pairs else None
        mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
        mujoco.mj_kinematics(model, data)
        self.stage_contacts()
        mujoco.mj_forward(model, data)

    def stage_contacts(self, horizon_s: float | None = None) -> None:
        """Switch the staged pairs for the peg's pose in `data`, and MuJoCo's timestep with them:
        `CellConfig.mouth_timestep_s` while the mouth's pairs act, `timestep_s` otherwise (no-op
        without stages). With `horizon_s`, the time until the next call, only the pairs the peg
        can reach before then act (`cell.reach`), and the arm meets the table only if a link
        can reach it by then (`cell.workload.TableReach`)."""
        if self.table_reach is not None:
            self.table_reach.update(self.data, horizon_s)
        if self.stages is None:
            return
        self.stages.update(horizon_s)
        config = self.cell.config
        if config.mouth_timestep_s is not None:
            mouth = self.stages.active is not None and self.stages.active[0]
            timestep_s = config.mouth_timestep_s if mouth else config.timestep_s
            if timestep_s != self.model.opt.timestep:
                self.model.opt.timestep = timestep_s
                self.contact.apply(timestep_s)  # the contact as a run at that step has it
