"""Continuous spin: the screw twist of pitch h = r / (r/h) without reversals.

Every control period the peg turns by Delta theta_z = dz / h about its axis, always the same
way, so the twist of Eq. 1 (h = v_a / w) holds throughout and Eq. 9 predicts its axial friction
as for the reciprocating screw; the turn accumulates to depth / h (at r/h 2 on the 29.96 mm peg,
30 mm of insertion turn it 4 rad). The paper reciprocates (Eq. 42) to bound the wrist's turn
and the radial run-out of an axis offset (Eq. 27: 2 d once the turn passes pi); this strategy
is the comparison that shows what the reversals cost.
"""

from __future__ import annotations

from dataclasses import dataclass

from screwbench.control.config import ControllerConfig, StrategySection
from screwbench.control.motion_term import MotionTerm
from screwbench.control.strategy import Strategy, r_over_h_param
from screwbench.errors import ConfigError


@dataclass(frozen=True, kw_only=True)
class SpinSection(StrategySection):
    """The spin's key (flat in `controller:`): the twist's r/h (the screw's key of that name)."""

    r_over_h: float = r_over_h_param()


class SpinTerm(MotionTerm):
    """Delta theta_z = dz / h, h = r / (r/h): a helix of constant pitch.

    Args:
        r_over_h: screw parameter k = r / h (> 0).
        radius_m: radius r the peg slides at.
    """

    def __init__(self, r_over_h: float, radius_m: float) -> None:
        if not r_over_h > 0:
            raise ConfigError("controller.r_over_h", "must be > 0 for a spin")
        self.pitch_m = radius_m / r_over_h
        self.turned_rad = 0.0  # the accumulated turn

    def rotation(self, dz_m: float) -> float:
        dtheta = dz_m / self.pitch_m
        self.turned_rad += dtheta
        return dtheta


class Spin(Strategy):
    """Eq. 41 with Delta theta_z replaced by a continuous spin at the twist of r/h."""

    name = "spin"
    parameters = ("r_over_h",)
    section = SpinSection

    def validate(self, controller: ControllerConfig) -> None:
        if controller.section(SpinSection).r_over_h == 0:
            raise ConfigError("controller.r_over_h", "a spin needs r_over_h > 0")

    def twist_r_over_h(self, controller: ControllerConfig) -> float:
        return float(controller.section(SpinSection).r_over_h)

    def turn_range_rad(
        self, controller: ControllerConfig, radius_m: float, travel_m: float
    ) -> tuple[float, float]:
        """0 to travel / h: the turn accumulates, in the positive sense."""
        return 0.0, travel_m * controller.section(SpinSection).r_over_h / radius_m

    def motion_term(self, controller: ControllerConfig, radius_m: float) -> MotionTerm | None:
        return SpinTerm(controller.section(SpinSection).r_over_h, radius_m)
