"""The contract of a control strategy (`Strategy`), and the reference it is compared with.

A strategy says what it adds to the Eq. 41 loop: its parameters (the `controller` keys that
define it, which comparisons, baselines and the report group runs by), its motion term on
Delta theta_z (`MotionTerm`, or None for Eq. 41's own, from M_z), and the r/h of the twist it
drives (Eq. 9's k; 0 for none). `Linear` is the Eq. 41 loop alone and the reference every
ratio R'_Fz divides by (`REFERENCE`): the one place that says what "linear" means.

A strategy's own keys are its `section` (a `StrategySection` dataclass beside the class; the
file writes them flat in `controller:`). To add a strategy: a module with a `Strategy`
subclass (its `name`, its section) and one line in `screwbench.control.strategies`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar

from screwbench.control.config import ControllerConfig, StrategySection
from screwbench.control.motion_term import MotionTerm
from screwbench.units import param

REFERENCE = "linear"  # the strategy every R'_Fz divides by
# r/h up to 100 (Eq. 9 then leaves 1 % of the axial friction; the twist's rate and stroke must
# also fit the arm's last joint, which the experiments check before they run).
MAX_R_OVER_H = 100.0


def r_over_h_param() -> Any:
    """The `r_over_h` key (k = r / h of Eq. 9) as every twisting strategy declares it: one
    file key, read by each section that has it."""
    return param(1.0, ge=0, le=MAX_R_OVER_H)


class Strategy(ABC):
    """What a control strategy adds to the Eq. 41 loop (module docstring).

    Attributes:
        name: its registry name (`controller.strategy`).
        parameters: the `controller` file keys that define a run of it (with the strategy,
            the identity of its rows in comparisons).
        section: the class of its own keys (None: it has none).
    """

    name: ClassVar[str]
    parameters: ClassVar[tuple[str, ...]] = ()
    section: ClassVar[type[StrategySection] | None] = None

    def validate(self, controller: ControllerConfig) -> None:
        """Raise `ConfigError` if the strategy cannot run with these parameters."""

    def twist_r_over_h(self, controller: ControllerConfig) -> float:
        """The r/h of the screw twist the strategy drives (Eq. 9's k; 0: no twist)."""
        return 0.0

    def turn_range_rad(
        self, controller: ControllerConfig, radius_m: float, travel_m: float
    ) -> tuple[float, float]:
        """(most negative, most positive) turn about the peg axis from the entry angle that its
        motion term makes over `travel_m` of insertion: what the arm's last joint must reach
        (none for a strategy without a twist)."""
        return 0.0, 0.0

    @abstractmethod
    def motion_term(self, controller: ControllerConfig, radius_m: float) -> MotionTerm | None:
        """The term that replaces Delta theta_z (None: Eq. 41's own, from M_z); `radius_m` is
        the r the twist's pitch h = r / (r/h) refers to."""

    def label(self, params: Mapping[str, Any]) -> str:
        """How a row of this strategy is named ("screw r/h 1"), from its `parameters`."""
        k = params.get("r_over_h")
        return self.name if k is None else f"{self.name} r/h {float(k):g}"


class Linear(Strategy):
    """Eq. 41 alone; Delta theta_z follows M_z through k_thz (the paper's linear insertion)."""

    name = REFERENCE

    def motion_term(self, controller: ControllerConfig, radius_m: float) -> MotionTerm | None:
        return None
