"""Eq. 42: the screw strategy's alternating rotation about the peg axis.

Each motion step i turns the peg by +dz_i / h (odd i) or -dz_i / h (even i), h = r / (r/h) the
pitch. A motion step lasts `motion_step_m` of insertion depth and the first one half of that, so
the peg swings by +-theta_screw about the angle it entered with: theta_screw = motion_step /
(2 h) and f_screw = v_a / (2 motion_step) = w / (4 theta_screw), the relation of the paper's
Table 3 (w = v_a / h; e.g. 16.98 deg/s, 3.82 deg -> 1.11 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from screwbench.control.config import ControllerConfig, StrategySection
from screwbench.control.motion_term import MotionTerm
from screwbench.control.strategy import Strategy, r_over_h_param
from screwbench.errors import ConfigError
from screwbench.units import param


@dataclass(frozen=True, kw_only=True)
class ScrewSection(StrategySection):
    """The screw's keys (flat in `controller:`): Eq. 42's r/h and motion step, the increment it
    turns by, and the reciprocation planner's (Eq. 28-32, `screwbench.planner`).

    `screw: auto` lets the planner choose the screw's r/h and motion step from `resonance_hz`
    (f_r) and the factors `k_m`, `k_i`, `k_f`; explicit screw parameters that violate Eq. 28-32
    load with a warning. `screw_increment` is the dz that Eq. 42 turns by: the "programmed"
    increment of the same step, v_a T (the SPEC's reading: the paper revises the dthz of the
    Delta P whose dz Eq. 41 commands, so a held-up peg keeps turning, the arm supplying M_z),
    or the "actual" insertion of the last period (turns only as far as the peg goes in;
    position control, K_e = 0, always turns by the programmed increment).
    """

    r_over_h: float = r_over_h_param()
    motion_step_m: float = param(1.0, "mm", gt=0, le=30)
    screw: Literal["manual", "auto"] = "manual"
    screw_increment: Literal["programmed", "actual"] = "programmed"
    resonance_hz: float = param(20.0, "Hz", gt=0, le=1000)
    k_m: float = param(0.3, gt=0, lt=1)
    k_i: float = param(0.3, gt=0, lt=1)
    k_f: float = param(0.7, gt=0, lt=1)


class ScrewTerm(MotionTerm):
    """Eq. 42: alternating rotation about the peg axis, proportional to the insertion increment.

    Args:
        r_over_h: screw parameter k = r / h (> 0).
        radius_m: radius r the peg slides at.
        motion_step_m: insertion depth of one motion step (half a reciprocation cycle). The
            first step is half as long, so the rotation swings symmetrically about the entry
            angle by +-theta_screw = motion_step_m / (2 h).
    """

    def __init__(self, r_over_h: float, radius_m: float, motion_step_m: float) -> None:
        if not r_over_h > 0:
            raise ConfigError("controller.r_over_h", "must be > 0 for the screw term")
        if not motion_step_m > 0:
            raise ConfigError("controller.motion_step_mm", "must be > 0")
        self.pitch_m = radius_m / r_over_h
        self.motion_step_m = motion_step_m
        self.step_index = 1  # i of Eq. 42, 1-based: odd steps turn +, even steps turn -
        self.progress_m = 0.5 * motion_step_m  # insertion done in the current motion step

    @property
    def sign(self) -> float:
        return 1.0 if self.step_index % 2 == 1 else -1.0

    def rotation(self, dz_m: float) -> float:
        """Delta theta_z (rad) for an insertion increment `dz_m`.

        An increment that crosses the end of a motion step is split: the part inside the step
        turns with its sign, the rest with the next step's.
        """
        remaining, dtheta = abs(dz_m), 0.0
        direction = 1.0 if dz_m >= 0 else -1.0
        while remaining > 0.0:
            part = min(remaining, self.motion_step_m - self.progress_m)
            dtheta += self.sign * direction * part / self.pitch_m
            self.progress_m += part
            remaining -= part
            if self.progress_m >= self.motion_step_m - 1e-15:
                self.step_index += 1
                self.progress_m = 0.0
        return dtheta


class Screw(Strategy):
    """Eq. 41 with Delta theta_z replaced by the reciprocating Eq. 42 term (the paper's screw
    insertion); its parameters: r/h, the motion step and which increment it turns by."""

    name = "screw"
    parameters = ("r_over_h", "motion_step_mm", "screw_increment")
    section = ScrewSection

    def validate(self, controller: ControllerConfig) -> None:
        if controller.section(ScrewSection).r_over_h == 0:
            raise ConfigError("controller.r_over_h", "a screw strategy needs r_over_h > 0")

    def twist_r_over_h(self, controller: ControllerConfig) -> float:
        return float(controller.section(ScrewSection).r_over_h)

    def turn_range_rad(
        self, controller: ControllerConfig, radius_m: float, travel_m: float
    ) -> tuple[float, float]:
        """+-theta_screw = motion step / (2 h): the stroke swings about the entry angle."""
        own = controller.section(ScrewSection)
        theta = 0.5 * min(own.motion_step_m, travel_m) * own.r_over_h / radius_m
        return -theta, theta

    def motion_term(self, controller: ControllerConfig, radius_m: float) -> MotionTerm | None:
        own = controller.section(ScrewSection)
        return ScrewTerm(own.r_over_h, radius_m, own.motion_step_m)
