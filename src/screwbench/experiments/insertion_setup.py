"""A scenario -> the insertion loop: what the insertion experiments (clearance, interference)
share. The experiment says which radius the screw's pitch refers to; everything else comes from
the scenario."""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass

import numpy as np

from screwbench.cell import CellConfig, build_cell
from screwbench.control import (
    STRATEGIES,
    InsertionController,
    loop_gain,
)
from screwbench.errors import ConfigError
from screwbench.experiments.base import Progress
from screwbench.scenario.model import Scenario
from screwbench.sim.insertion import InsertionLimits, run_insertion
from screwbench.sim.result import RunResult
from screwbench.sim.summary import InsertionSummary, Refinement, summarize_insertion
from screwbench.sim.validity import check_loop_gain, insertion_validity
from screwbench.units import to_file


def run_insertion_scenario(
    scenario: Scenario, progress: Progress | None, *, screw_radius_m: float
) -> RunResult:
    """Build the scenario's cell, run the insertion loop, summarise it.

    Args:
        scenario: a validated scenario.
        progress: called with the fraction of target depth reached, now and then.
        screw_radius_m: the radius r of the strategy's pitch h = r / (r/h).
    """
    wall_start = time.perf_counter()
    cell = build_cell(scenario.cell_config())
    c = scenario.controller
    gains = c.gains()
    rotation = STRATEGIES.get(c.strategy).motion_term(c, screw_radius_m)
    controller = InsertionController(gains, rotation)
    # The loop acts on the whole chain: joints, sensor and gripper in series (docs/controller.md).
    gain_eigs = loop_gain(gains, cell.tcp_stiffness())
    _refuse_unstable(scenario, float(gain_eigs.max()))  # before anything is simulated
    r = scenario.run
    limits = InsertionLimits(
        target_depth_m=r.depth_m,
        max_time_s=r.max_time_s,
        jam_time_s=r.jam_time_s,
        jam_speed_fraction=r.jam_speed_fraction,
        # Eq. 42 turns the peg from the moment its tip reaches the hole mouth (the chamfer's
        # top): the reciprocation swings about the angle the peg enters with.
        rotation_start_depth_m=-cell.config.chamfer_depth_m,
        # Position control (K_e = 0, the interference fit of Section V.B) runs a programmed
        # trajectory: Eq. 42 then turns with the programmed increment v_a T. With the measured
        # one the servo's axial lag after each reversal (the friction turns axial for ~50 ms)
        # would flatten the twist for ~0.2 s of every stroke (h'_W/h_W 92 % instead of 99.6 %).
        programmed_increment=gains.position_controlled or c.screw_increment == "programmed",
        mouth_depth_m=-cell.config.chamfer_depth_m,
    )
    outcome = run_insertion(cell, controller, limits, progress)
    summary = summarize_insertion(
        status=outcome.status,
        reason=outcome.reason,
        table=outcome.table,
        window_mm=r.window_mm,
        wall_s=time.perf_counter() - wall_start,
        gain_eigs=gain_eigs,
        peg_radius_m=0.5 * cell.config.peg_diameter_m,
        chamfer_depth_m=cell.config.chamfer_depth_m,
        scenario=scenario.to_dict(),
    )
    summary = dataclasses.replace(
        summary,
        hole_pose_error=scenario.hole_pose_error_record(),
        # the diameters this run built (drawn per seed inside the zones of an ISO fit)
        hole_diameter_mm=round(1e3 * cell.config.hole_diameter_m, 9),
        peg_diameter_mm=round(1e3 * cell.config.peg_diameter_m, 9),
        mj_step_time_s=outcome.step_time_s,
        periods_repeated=outcome.periods_repeated,
        mj_steps=outcome.steps_taken,
        refinement=None if outcome.refinement is None else Refinement.of(outcome.refinement),
    )
    return RunResult(
        scenario=scenario,
        status=outcome.status,
        reason=outcome.reason,
        table=outcome.table,
        summary=summary,
        cell=cell,
    )


def preflight(scenario: Scenario, screw_radius_m: float) -> None:
    """Refuse, before anything runs, a scenario whose admittance loop would be unstable, or
    whose strategy's twist the arm's last joint cannot make (`_refuse_unreachable_twist`). The
    arm's facts come from a cell built once per arm and tool geometry."""
    arm = _arm(_neutral(scenario))
    _refuse_unreachable_twist(scenario, screw_radius_m, arm)
    gains = scenario.controller.gains()
    if gains.position_controlled:  # K_e = 0: no loop
        return
    _refuse_unstable(scenario, float(loop_gain(gains, arm.tcp_stiffness).max()))


@dataclass(frozen=True)
class _ArmFacts:
    """What the preflight needs of the arm: its stiffness at the tool, and its last joint (the
    one that turns the peg: home angle, limits, speed limit)."""

    tcp_stiffness: np.ndarray
    q6_home_rad: float
    q6_lower_rad: float
    q6_upper_rad: float
    q6_speed_rad_s: float


def _refuse_unreachable_twist(scenario: Scenario, radius_m: float, arm: _ArmFacts) -> None:
    """A twist whose rate w = v_a (r/h) / r exceeds 90 % of the last joint's speed limit, or
    whose turn from the entry angle (a stroke, or a spin's whole turn) leaves the joint's range,
    is refused naming `controller.r_over_h` (the arm could not make it: the run would not be
    the twist the scenario asks for)."""
    c = scenario.controller
    strategy = STRATEGIES.get(c.strategy)
    k = strategy.twist_r_over_h(c)
    if k == 0:
        return
    rate = c.insertion_speed_m_s * k / radius_m
    if rate > SPEED_FRACTION * arm.q6_speed_rad_s:
        raise ConfigError(
            "controller.r_over_h",
            f"{k:g} turns the peg at {math.degrees(rate):.4g} deg/s at "
            f"{to_file(c.insertion_speed_m_s, 'mm/s'):g} mm/s, beyond {SPEED_FRACTION:.0%} of "
            f"the last joint's {math.degrees(arm.q6_speed_rad_s):.4g} deg/s",
        )
    travel = scenario.run.depth_m + scenario.cell_config().chamfer_depth_m
    low, high = strategy.turn_range_rad(c, radius_m, travel)
    for turn, room in ((high, arm.q6_upper_rad - arm.q6_home_rad),
                       (-low, arm.q6_home_rad - arm.q6_lower_rad)):  # fmt: skip
        if turn > room:
            raise ConfigError(
                "controller.r_over_h",
                f"{k:g} turns the peg {math.degrees(turn):.4g} deg from its entry angle over "
                f"{travel * 1e3:.3g} mm; the last joint has {math.degrees(room):.4g} deg of "
                "range that way from home",
            )


def validity(result: RunResult, *, radial_clearance_m: float | None) -> tuple[list[str], list[str]]:
    """(warnings, invalid reasons) of an insertion run (`sim.validity`)."""
    sensor, summary = result.scenario.sensor, result.summary
    if not isinstance(summary, InsertionSummary):
        raise TypeError(f"{type(summary).__name__} is not an insertion's summary")  # a bug
    drift = sensor.drift_sd_n_s * summary.sim_time_s
    return insertion_validity(
        summary,
        radial_clearance_m=radial_clearance_m,
        force_noise_std_n=sensor.force_noise_n,
        systematic_sd_n=math.hypot(sensor.bias_sd_n, drift),
    )


def _refuse_unstable(scenario: Scenario, gain_max: float) -> None:
    c = scenario.controller
    if c.admittance_step_s is not None:
        step = f"admittance_step_ms = {to_file(c.admittance_step_s, 'ms'):g}"
    else:
        step = f"admittance_step_mm = {to_file(c.admittance_step_m, 'mm'):g}"
    check_loop_gain(gain_max, to_file(c.insertion_speed_m_s, "mm/s"), step)


def _neutral(scenario: Scenario) -> CellConfig:
    """The scenario's cell without what does not change the arm's facts (the hole's and the
    peg's pose errors, friction, the sensor's noise and bias): one build serves a sweep."""
    cfg = scenario.cell_config()
    sensor = dataclasses.replace(
        cfg.sensor,
        force_noise_n=0.0,
        torque_noise_nm=0.0,
        seed=0,
        bias_n=(0.0,) * 3,
        bias_nm=(0.0,) * 3,
    )
    return dataclasses.replace(
        cfg,
        hole_offset_m=(0.0, 0.0),
        hole_tilt_rad=0.0,
        hole_tilt_azimuth_rad=0.0,
        peg_offset_m=(0.0, 0.0),
        peg_tilt_rad=0.0,
        peg_tilt_azimuth_rad=0.0,
        friction=0.15,
        sensor=sensor,
    )


@functools.lru_cache(maxsize=8)
def _arm(cfg: CellConfig) -> _ArmFacts:
    cell = build_cell(cfg)
    kin = cell.kinematics
    return _ArmFacts(
        tcp_stiffness=cell.tcp_stiffness(),
        q6_home_rad=float(cell.q_home[5]),
        q6_lower_rad=float(kin.lower_rad[5]),
        q6_upper_rad=float(kin.upper_rad[5]),
        q6_speed_rad_s=float(kin.velocity_rad_s[5]),
    )


SPEED_FRACTION = 0.9  # of the last joint's speed limit a twist may use (the others move too)
