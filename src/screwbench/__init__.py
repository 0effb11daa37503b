"""screwbench: a headless MuJoCo testbench for screw insertion in peg-in-hole assembly.

The public API::

    import screwbench as sb
    scenario = sb.load_scenario("scenarios/table5.yaml", ["controller.strategy=screw"])
    result = sb.run_scenario(scenario)
    result.summary.mean_fz_window_n

`docs/architecture.md` says which module does what.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from screwbench.errors import (
    ConfigError,
    RobotModelError,
    RunsFailedError,
    ScenarioFileError,
    ScrewbenchError,
    ScrewConstraintWarning,
    UnknownNameError,
)
from screwbench.version import __version__

if TYPE_CHECKING:
    from screwbench.api import run_scenario, sweep
    from screwbench.cell import (
        Cell,
        CellConfig,
        ContactConfig,
        SensorConfig,
        WrenchReader,
        build_cell,
    )
    from screwbench.experiments import EXPERIMENTS
    from screwbench.regression.baseline import record_baseline as baseline
    from screwbench.regression.check import check_baseline as check
    from screwbench.scenario import Scenario, load_scenario
    from screwbench.sim.result import RunResult

# Imported when first used: `import screwbench` (and the command line, before it can handle a
# Ctrl-C) does not wait for MuJoCo, Pinocchio and the URDF stack.
_LAZY = {
    "Cell": ("screwbench.cell", "Cell"),
    "CellConfig": ("screwbench.cell", "CellConfig"),
    "ContactConfig": ("screwbench.cell", "ContactConfig"),
    "SensorConfig": ("screwbench.cell", "SensorConfig"),
    "WrenchReader": ("screwbench.cell", "WrenchReader"),
    "build_cell": ("screwbench.cell", "build_cell"),
    "EXPERIMENTS": ("screwbench.experiments", "EXPERIMENTS"),
    "run_scenario": ("screwbench.api", "run_scenario"),
    "Scenario": ("screwbench.scenario", "Scenario"),
    "load_scenario": ("screwbench.scenario", "load_scenario"),
    "RunResult": ("screwbench.sim.result", "RunResult"),
    "check": ("screwbench.regression.check", "check_baseline"),
    "baseline": ("screwbench.regression.baseline", "record_baseline"),
    "sweep": ("screwbench.api", "sweep"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'screwbench' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "__version__",
    "EXPERIMENTS",
    "Cell",
    "CellConfig",
    "ConfigError",
    "ContactConfig",
    "RobotModelError",
    "RunResult",
    "RunsFailedError",
    "Scenario",
    "ScenarioFileError",
    "ScrewConstraintWarning",
    "ScrewbenchError",
    "SensorConfig",
    "UnknownNameError",
    "WrenchReader",
    "baseline",
    "build_cell",
    "check",
    "load_scenario",
    "run_scenario",
    "sweep",
]
