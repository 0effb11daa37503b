"""The controller's parameters, the scenario section `controller`: Eq. 41's admittance and the
control strategy's name (`ControllerConfig`), with each registered strategy's own keys
(`StrategySection`, beside its strategy: the screw's and its planner's in `control.screw`).

A strategy's keys are written flat in `controller:` (`controller.r_over_h`), as they always
were; `ControllerConfig.sections` carries one section of each registered strategy (a key two
strategies declare alike, r/h, is given to both), so adding a strategy adds its keys to the
file without this module knowing them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from screwbench.control.admittance import AdmittanceGains
from screwbench.units import check_bounds, derived, param

Vec6 = tuple[float, float, float, float, float, float]
# What the keys allow: speeds up to 50 mm/s (the admittance loop is refused far below that: its
# gain grows with v_a, docs/controller.md).
MAX_SPEED_MM_S = 50.0
# K_e and B_e per admittance step up to 10 mm/N (deg/(N m)): 1000 times the paper's, the tool
# then yields centimetres to a newton; B_e >= 0 (a negative damping feeds energy in). F_ref up to
# 1 kN (N, N m): beyond what the IRB 1200 pushes and what an F/T sensor of its class reads.
# The admittance step up to 100 mm (longer than any hole here), its fixed time up to 100 s,
# the cell's resonance f_r up to 1 kHz (the tool's own modes are 0.4-1.9 kHz).
MAX_COMPLIANCE = 10.0
MAX_WRENCH = 1000.0
_PER_STEP = ("mm/N",) * 3 + ("deg/(N m)",) * 3
_PER_STEP_S = ("mm s/N",) * 3 + ("deg s/(N m)",) * 3


@dataclass(frozen=True, kw_only=True)
class StrategySection:
    """The base of a strategy's own keys (a frozen, keyword-only dataclass beside its strategy,
    `Strategy.section`), written flat in the file's `controller:` section."""

    def validate(self, prefix: str = "controller") -> None:
        """Raise `ConfigError` naming the first out-of-bounds key."""
        check_bounds(self, prefix)


S = TypeVar("S", bound=StrategySection)


_section_source: list[Callable[[], tuple[type[StrategySection], ...]]] = []


def read_sections_from(source: Callable[[], tuple[type[StrategySection], ...]]) -> None:
    """Where `strategy_sections` reads the registered strategies' sections: the strategies'
    registry gives it (`control.strategies`, imported with the package), so that this module,
    which the strategies import, imports none of them."""
    _section_source[:] = [source]


def strategy_sections() -> tuple[type[StrategySection], ...]:
    """The section class of every registered strategy, once each, in registration order."""
    return _section_source[0]() if _section_source else ()


def _default_sections() -> tuple[StrategySection, ...]:
    return tuple(cls() for cls in strategy_sections())


@dataclass(frozen=True, kw_only=True)
class ControllerConfig:
    """Eq. 41 admittance and the control strategy (e.g. Eq. 42's screw).

    `stiffness` is K_e = (k_x, k_y, k_z, k_thx, k_thy, k_thz), written in mm/N (translations)
    and deg/(N m) (rotations) per admittance step: the time T_s the tool takes to insert
    `admittance_step_mm` at v_a (0.5 mm: 500 ms at 1 mm/s), or a fixed `admittance_step_ms`
    if that is given. Every control period of `control_period_ms` applies the fraction
    period / T_s of it (docs/controller.md); `damping` is B_e in the same units times s;
    `reference_wrench` is F_ref (N, N m), tool frame.

    `strategy` is a name of `screwbench.control.STRATEGIES`. `sections` are the strategies'
    own keys (module docstring; the screw's: `control.screw.ScrewSection`), read as attributes
    of the controller (`controller.r_over_h`) or typed (`controller.section(ScrewSection)`).
    """

    strategy: str = "linear"
    insertion_speed_m_s: float = param(1.0, "mm/s", gt=0, le=MAX_SPEED_MM_S)
    stiffness: Vec6 = param(
        (0.006, 0.006, 0.01, 0.003, 0.003, 0.003), _PER_STEP, ge=0, le=MAX_COMPLIANCE
    )
    damping: Vec6 = param((0.0,) * 6, _PER_STEP_S, ge=0, le=MAX_COMPLIANCE)
    reference_wrench: Vec6 = param(
        (0.0, 0.0, -50.0, 0.0, 0.0, 0.0),
        ("N",) * 3 + ("N m",) * 3,
        ge=-MAX_WRENCH,
        le=MAX_WRENCH,
    )
    control_period_s: float = param(12.0, "ms", gt=0, le=1000)
    admittance_step_m: float = param(0.5, "mm", gt=0, le=100)
    admittance_step_s: float | None = param(None, "ms", gt=0, le=1e5)
    sections: tuple[StrategySection, ...] = derived(factory=_default_sections)

    # The file's `controller:` keys are this class's and its sections' (`scenario.conversion`).
    @classmethod
    def flat_members(cls) -> tuple[type[StrategySection], ...]:
        return strategy_sections()

    def __getattr__(self, name: str) -> Any:
        """A strategy's key (`controller.r_over_h`), from the first section that declares it."""
        if not name.startswith("_"):
            for section in self.__dict__.get("sections", ()):
                if name in section.__dataclass_fields__:
                    return getattr(section, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def section(self, cls: type[S]) -> S:
        """The section of class `cls` (a registered strategy's)."""
        for section in self.sections:
            if isinstance(section, cls):
                return section
        raise LookupError(f"no {cls.__name__} in the controller")  # a bug: not registered

    def replace(self, **changes: Any) -> ControllerConfig:
        """`dataclasses.replace` that also takes the sections' fields (every section that
        declares a field gets its new value)."""
        own = {f.name for f in dataclasses.fields(self)}
        mine = {k: v for k, v in changes.items() if k in own}
        rest = {k: v for k, v in changes.items() if k not in own}
        sections = []
        for section in self.sections:
            names = {f.name for f in dataclasses.fields(section)}
            given = {k: v for k, v in rest.items() if k in names}
            sections.append(dataclasses.replace(section, **given) if given else section)
        unknown = set(rest) - {f.name for s in self.sections for f in dataclasses.fields(s)}
        if unknown:
            raise TypeError(f"unknown controller fields {sorted(unknown)}")  # a bug
        return dataclasses.replace(self, **mine, sections=tuple(sections))

    def validate(self, prefix: str = "controller") -> None:
        """Raise `ConfigError` naming the first out-of-bounds key (the strategy's own checks:
        `control.strategies.validate_controller`)."""
        check_bounds(self, prefix)
        for section in self.sections:
            section.validate(prefix)

    @property
    def admittance_time_s(self) -> float:
        """T_s: the time to insert `admittance_step_mm` at v_a, or the fixed `admittance_step_ms`.

        Per unit of depth the admittance then corrects alike at every speed, so the moment the
        tilted hole needs (M ~ v_a T_s / k_theta, docs/controller.md) does not grow with v_a.
        """
        if self.admittance_step_s is not None:
            return self.admittance_step_s
        return self.admittance_step_m / self.insertion_speed_m_s

    def gains(self) -> AdmittanceGains:
        """The Eq. 41 gains (SI)."""
        return AdmittanceGains(
            stiffness=np.asarray(self.stiffness, float),
            damping=np.asarray(self.damping, float),
            reference_wrench=np.asarray(self.reference_wrench, float),
            period_s=self.control_period_s,
            insertion_speed_m_s=self.insertion_speed_m_s,
            step_s=self.admittance_time_s,
        )
