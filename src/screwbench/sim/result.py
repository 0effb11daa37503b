"""What a run produces: `RunResult`, with its time-series table (`COLUMNS`, read by the named
slices of `sim.columns`, re-exported here, never by column numbers)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from screwbench.sim.columns import (
    COLUMN,
    COLUMNS,
    CONTACT_NORMAL,
    DELTA_P,
    DEPTH,
    DTHZ,
    DZ,
    FORCE,
    FX,
    FY,
    FZ,
    GRIP_SLIP,
    MOMENT,
    MX,
    MY,
    MZ,
    PENETRATION,
    TIME,
    WRENCH,
    Q,
)

if TYPE_CHECKING:
    import pandas as pd

    from screwbench.cell import Cell
    from screwbench.scenario.model import Scenario
    from screwbench.sim.summary import RunSummary

__all__ = [
    "COLUMNS",
    "COLUMN",
    "TIME",
    "DEPTH",
    "Q",
    "WRENCH",
    "FORCE",
    "MOMENT",
    "FX",
    "FY",
    "FZ",
    "MX",
    "MY",
    "MZ",
    "DELTA_P",
    "DZ",
    "DTHZ",
    "PENETRATION",
    "CONTACT_NORMAL",
    "GRIP_SLIP",
    "RunResult",
]


@dataclass(kw_only=True)
class RunResult:
    """What a run produced.

    Attributes:
        scenario: the resolved scenario.
        status: "inserted", "jammed", "missed" (landed beside the hole), "completed" or
            "aborted".
        reason: why the run ended, in words.
        table: one row per control period, columns `COLUMNS` (SI except where named).
        summary: the summary (`sim.summary`; summary.json is its `to_json_dict`).
        cell: the cell it ran in (the recording replays poses from the joint columns).
    """

    scenario: Scenario
    status: str
    reason: str
    table: np.ndarray
    summary: RunSummary
    cell: Cell = field(repr=False)

    def to_dataframe(self) -> pd.DataFrame:
        """The time series as a pandas DataFrame, one column per `COLUMNS` entry."""
        import pandas as pd  # a declared dependency, imported only for this

        return pd.DataFrame(self.table, columns=COLUMNS)
