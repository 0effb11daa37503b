"""Logs that screwbench writes from hidden parameters, in the measured-log format (the
calibration's validation and the worked example of docs/calibration.md): a run of the
scenario with the hidden keys set and its sensor as the scenario gives it (noise, a zero left
after the tare and a drift drawn from `run.seed`, quantisation), written as CSV with the
strategy in its header."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import yaml

from screwbench.calibration.logs import LOG_COLUMNS
from screwbench.errors import OutsideValidityError
from screwbench.scenario import load_scenario
from screwbench.sim.result import COLUMN


def synthesize_log(
    scenario: str | Path, path: str | Path, hidden: Sequence[str], *, seed: int = 0
) -> Path:
    """Run `scenario` with the `hidden` overrides (and `run.seed`) and write its wrench log.

    Args:
        scenario: the scenario file.
        path: the CSV to write.
        hidden: `key=value` overrides: the cell the log comes from, the strategy included
            (the strategy goes into the header; nothing else does).
        seed: the run's seed (its sensor noise, bias and drift).

    Raises:
        OutsideValidityError: the run is outside the model's validity (nothing is written).
    """
    from screwbench.experiments import run_scenario

    run = load_scenario(scenario, [*hidden, f"run.seed={seed}"])
    result = run_scenario(run)
    if not result.summary.is_valid:  # not a measurement of any cell
        reasons = "; ".join(result.summary.invalid_reasons)
        raise OutsideValidityError(f"{path}: the run is outside the model's validity: {reasons}")
    controller = run.to_dict()["controller"]
    header = yaml.safe_dump(
        {"frame": "tool", "label": Path(path).stem, "controller": controller},
        sort_keys=False,
        default_flow_style=None,
    )
    columns = [COLUMN[c] for c in LOG_COLUMNS]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as f:
        f.write("".join(f"# {line}\n" for line in header.splitlines()))
        f.write(",".join(LOG_COLUMNS) + "\n")
        np.savetxt(f, result.table[:, columns], delimiter=",", fmt="%.9g")
    return path
