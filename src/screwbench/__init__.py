"""screwbench: a headless MuJoCo testbench for screw insertion in peg-in-hole assembly."""

from screwbench.cell import Cell, CellConfig, ContactConfig, build_cell
from screwbench.errors import ConfigError, RobotModelError, ScrewbenchError
from screwbench.sensor import SensorConfig, WrenchReader

__all__ = [
    "Cell",
    "CellConfig",
    "ConfigError",
    "ContactConfig",
    "RobotModelError",
    "ScrewbenchError",
    "SensorConfig",
    "WrenchReader",
    "build_cell",
]
__version__ = "0.1.0"
