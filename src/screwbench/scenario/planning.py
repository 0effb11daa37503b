"""The reciprocation planner's hook in a scenario (Eq. 28-32): `controller.screw: auto` takes
the planner's choice; explicit screw parameters are checked against the constraints."""

from __future__ import annotations

import dataclasses
import math
import warnings

from screwbench import planner
from screwbench.control import Screw
from screwbench.errors import ConfigError, ScrewConstraintWarning
from screwbench.scenario.model import Scenario


def apply_plan(scenario: Scenario) -> Scenario:
    """The scenario with `controller.screw: auto` resolved, or its explicit screw checked.

    With `auto` the planner's choice replaces strategy, r/h and motion step. A violation of
    Eq. 28 (mating precision) or Eq. 30 (resonance) by explicit parameters is issued as a
    `ScrewConstraintWarning`. Eq. 32 says how much friction reduction the user asks for (k_f):
    its violation is a warning only when `controller.k_f` differs from the default; against
    the default (0.7, ours, not the paper's, whose own Table 5 runs r/h 0.6 and 1) it is a
    note, kept in `Scenario.notes` and summary.json, so a resolved scenario reloads as quietly
    as it loaded.

    Raises:
        ConfigError: `auto` for a fit the planner does not plan, or no feasible stroke.
    """
    c = scenario.controller
    if c.screw == "auto" and not scenario.is_clearance_fit:
        raise ConfigError("controller.screw", "auto plans clearance fits only (Eq. 28-32)")
    if c.screw == "auto":
        result = planner.plan(plan_inputs(scenario, r_over_h=None))
        if not result.feasible or result.r_over_h is None or result.motion_step_mm is None:
            raise ConfigError("controller.screw", "auto: no feasible stroke: " + result.violated[0])
        c = c.replace(
            strategy=Screw.name,
            r_over_h=result.r_over_h,
            motion_step_m=result.motion_step_mm * 1e-3,
        )
        scenario = dataclasses.replace(scenario, controller=c)
        scenario.validate()
    elif scenario.effective_r_over_h > 0 and scenario.is_clearance_fit:
        inputs = plan_inputs(scenario, c.r_over_h)
        user_k_f = c.k_f != type(c)().k_f
        notes = []
        for problem in planner.check(inputs, c.r_over_h, c.motion_step_m):
            if problem.startswith("Eq. 32") and not user_k_f:
                notes.append(f"controller: {problem}")
            else:
                warnings.warn(ScrewConstraintWarning(f"controller: {problem}"), stacklevel=3)
        scenario = dataclasses.replace(scenario, notes=tuple(notes))
    if c.strategy == Screw.name and scenario.effective_r_over_h > 0:
        _check_reversal_acceleration(scenario)
    return scenario


# Joint 6's angular acceleration: ABB publishes none for the IRB 1200; 60-105 rad/s^2 is the
# range of the usual 10 x v_max estimate (v_max 600 deg/s; ros-industrial/abb issue 44) and of
# published wrists of the class. Eq. 42's reversal changes the twist rate by 2 w within one
# control period (the set-point ramp); below the range's low end the arm makes it as modelled.
AXIS6_ACCELERATION_RAD_S2 = (60.0, 105.0)


def _check_reversal_acceleration(scenario: Scenario) -> None:
    """Warn when Eq. 42's reversal asks joint 6 for more than the low end of
    `AXIS6_ACCELERATION_RAD_S2` (the reversal would then take longer than modelled)."""
    c = scenario.controller
    rate = c.insertion_speed_m_s * scenario.effective_r_over_h / (0.5 * scenario.diameters_m()[1])
    needed = 2.0 * rate / c.control_period_s
    if needed > AXIS6_ACCELERATION_RAD_S2[0]:
        warnings.warn(
            ScrewConstraintWarning(
                f"controller: Eq. 42's reversals ask joint 6 for {needed:.3g} rad/s^2 within one "
                f"control period; an IRB 1200's wrist makes {AXIS6_ACCELERATION_RAD_S2[0]:g}-"
                f"{AXIS6_ACCELERATION_RAD_S2[1]:g} (estimated: ABB publishes none), so the real "
                "reversal takes longer than this run's"
            ),
            stacklevel=4,
        )


def plan_inputs(scenario: Scenario, r_over_h: float | None) -> planner.PlanInputs:
    """The planner's inputs for a scenario's cell, misalignment and controller."""
    c, m = scenario.controller, scenario.misalignment
    hole_m, peg_m = scenario.diameters_m()  # (drawn in the zones of a fit, `cell.fit`)
    # a drawn offset is unknown to the planner: it plans for the largest the range allows
    if m.drawn("draw_peg_offset_m") and m.draw_peg_offset_m is not None:
        axis_offset_m = m.draw_peg_offset_m[1]
    else:
        axis_offset_m = math.hypot(*m.peg_offset_m)
    inputs = planner.PlanInputs(
        clearance_m=hole_m - peg_m,
        axis_offset_m=axis_offset_m,
        resonance_hz=c.resonance_hz,
        radius_m=0.5 * peg_m,
        speed_m_s=c.insertion_speed_m_s,
        k_m=c.k_m,
        k_i=c.k_i,
        k_f=c.k_f,
        r_over_h=r_over_h,
        preferred_motion_step_m=c.motion_step_m,
    )
    try:
        inputs.validate()
    except ConfigError as exc:  # the only inputs a validated scenario can get wrong
        raise ConfigError(f"controller.{exc.param}", exc.problem) from None
    return inputs
