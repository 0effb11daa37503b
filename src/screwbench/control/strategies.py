"""The control strategies a scenario can name (`STRATEGIES`), and what studies ask of a run's
strategy: the r/h of its twist, the key its rows are grouped by, the strategy a grid value of
r/h means.

Registered: `linear` (Eq. 41 alone, the reference of every ratio: `strategy.REFERENCE`),
`screw` (Eq. 42's reciprocating term, `control.screw`) and `spin` (a continuous twist,
`control.spin`). The contract is `control.strategy.Strategy`; to add one, a module with its
class (its `name`, its `StrategySection` of keys) and one line below (with its import): the
registry test covers it as it does these.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from screwbench.control.config import ControllerConfig, StrategySection, read_sections_from
from screwbench.control.screw import Screw
from screwbench.control.spin import Spin
from screwbench.control.strategy import REFERENCE, Linear, Strategy
from screwbench.registry import Registry

STRATEGIES: Registry[Strategy] = Registry("strategy", "controller.strategy")
STRATEGIES.add(Linear())
STRATEGIES.add(Screw())
STRATEGIES.add(Spin())


def _sections() -> tuple[type[StrategySection], ...]:
    """The section class of every registered strategy, once each, in registration order (a
    strategy registered later, e.g. by a test, included)."""
    found: list[type[StrategySection]] = []
    for strategy in STRATEGIES.entries():
        if strategy.section is not None and strategy.section not in found:
            found.append(strategy.section)
    return tuple(found)


read_sections_from(_sections)

StrategyKey = tuple[Any, ...]  # (name, value of each of its parameters)


def validate_controller(controller: ControllerConfig, prefix: str = "controller") -> None:
    """The controller's bounds, its strategy's name and the strategy's own checks.

    Raises:
        ConfigError: naming the first invalid key.
    """
    STRATEGIES.check(controller.strategy)
    controller.validate(prefix)
    STRATEGIES.get(controller.strategy).validate(controller)


def effective_r_over_h(controller: ControllerConfig) -> float:
    """The r/h of the twist a controller's strategy drives (0: none, e.g. linear)."""
    return STRATEGIES.get(controller.strategy).twist_r_over_h(controller)


def strategy_key(controller: Mapping[str, Any]) -> StrategyKey:
    """The identity of a run's strategy from its resolved `controller` section (file keys, as
    summary.json records it): the name and its parameters' values (lists as tuples: a key is
    hashable). Comparisons group by it."""
    strategy = STRATEGIES.get(controller["strategy"])
    values = (controller.get(p) for p in strategy.parameters)
    return (strategy.name, *(tuple(v) if isinstance(v, list) else v for v in values))


def key_label(key: StrategyKey) -> str:
    """A strategy key in words ("linear", "screw r/h 1")."""
    strategy = STRATEGIES.get(key[0])
    return strategy.label(dict(zip(strategy.parameters, key[1:], strict=True)))


def is_reference(key: StrategyKey) -> bool:
    """Whether a strategy key is the reference every ratio divides by (linear insertion)."""
    return bool(key[0] == REFERENCE)


def strategy_for(r_over_h: float, twisting: str = Screw.name) -> str:
    """The strategy a grid value of r/h means: 0 is the reference (linear), any other value
    the `twisting` strategy (screw, or spin)."""
    return REFERENCE if r_over_h == 0 else twisting
