"""The simulated cell: arm + wrist F/T sensor + peg, and what the peg meets.

- `config`: the parameters (`CellConfig` with `ToolCompliance`, `QuasiStatic`), `contact`
  (`ContactConfig`, the per-pair friction), `elastic` (`ElasticBore`), `sensor`
  (`SensorConfig` and the reader `WrenchReader`: the one place frames and signs of the wrench
  are defined): plain data;
- `build`: `build_cell`, the MjSpec assembly in named steps (`mount`, `peg`, `pairs`,
  `servos`), and the `handle.Cell` it returns, whose model nothing writes after;
- `run_state`: `RunState`, one run's own copy of the model, its MjData and the switches that
  write the copy (contact stages, the arm's table test); `stepping.Stepper` steps it;
- `fixtures`: the `FIXTURES` registry (rigid bore, elastic bore, tilted plane); `stages`: which
  peg geoms meet which fixture geoms, from where the peg is;
- `probe`: static measurements of a built cell (clearance, penetration, kinematic agreement);
  `check`: the measurements `screwbench cell --check` prints (`CellCheck`).
"""

from __future__ import annotations

from screwbench.cell.build import build_cell, validate
from screwbench.cell.config import CellConfig, ConeType, QuasiStatic, ToolCompliance
from screwbench.cell.contact import ContactConfig
from screwbench.cell.elastic import ElasticBore
from screwbench.cell.fixtures import FIXTURES
from screwbench.cell.handle import Cell
from screwbench.cell.peg import PEG_BIT
from screwbench.cell.run_state import RunState
from screwbench.cell.sensor import SensorConfig, WrenchReader

__all__ = [
    "FIXTURES",
    "PEG_BIT",
    "Cell",
    "CellConfig",
    "ConeType",
    "ContactConfig",
    "ElasticBore",
    "QuasiStatic",
    "RunState",
    "SensorConfig",
    "ToolCompliance",
    "WrenchReader",
    "build_cell",
    "validate",
]
