"""Compare runs: the comparison table of their experiment (for clearance fits R'_Fz against
Eq. 9 and the paper's Table 5), written as comparison.json / .csv with its figures."""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from screwbench.errors import ConfigError
from screwbench.experiments import EXPERIMENTS, Experiment
from screwbench.experiments.base import ComparisonRow, run_controller, run_r_over_h, run_speed
from screwbench.outputs.plots import scenario_value, setting_differences
from screwbench.sim.summary import RunSummary


@dataclass(frozen=True)
class RunRecord:
    """One run folder as compare sees it."""

    path: Path
    summary: RunSummary

    @property
    def strategy(self) -> str:
        return str(run_controller(self.summary)["strategy"])

    @property
    def r_over_h(self) -> float:
        return run_r_over_h(self.summary)

    @property
    def speed(self) -> float:
        return run_speed(self.summary)

    @property
    def experiment(self) -> str:
        return self.summary.experiment


def load_run(path: Path) -> RunRecord:
    """Read a run folder (its summary.json).

    Raises:
        ConfigError: not a run folder.
    """
    summary_path = Path(path) / "summary.json"
    if not summary_path.is_file():
        raise ConfigError(str(path), "not a run folder (no summary.json)")
    try:
        summary = json.loads(summary_path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(
            str(summary_path), f"unreadable ({type(exc).__name__}): run it again"
        ) from None
    if not isinstance(summary, dict) or "scenario" not in summary or "status" not in summary:
        raise ConfigError(str(summary_path), "not a run's summary (no scenario or status)")
    return RunRecord(Path(path), RunSummary.from_json_dict(summary))


def experiment_of(runs: list[RunRecord]) -> Experiment:
    """The one experiment the runs share (from their summaries).

    Raises:
        ConfigError: runs of different experiments.
    """
    kinds = {r.experiment for r in runs}
    if len(kinds) != 1:
        raise ConfigError("compare", f"runs of different experiments: {sorted(kinds)}")
    return EXPERIMENTS.get(kinds.pop())


def comparison_rows(runs: list[RunRecord]) -> list[ComparisonRow]:
    """The rows of the runs' experiment (`Experiment.comparison_rows`)."""
    return experiment_of(runs).comparison_rows([r.summary for r in runs])


@dataclass(frozen=True)
class Comparison:
    """A written comparison: its rows, its text table and the files written."""

    rows: list[ComparisonRow]
    text: str
    files: list[str]


def check_comparable(runs: Sequence[RunRecord]) -> None:
    """Refuse runs whose settings differ beyond their strategy, speed and seed
    (`outputs.plots.setting_differences`): R'_Fz divides one cell's screw F_z by the same
    cell's linear F_z, so a ratio across cells would be a number of nothing.

    Raises:
        ConfigError: naming the keys that differ (the first two), their values and a run
            folder with each.
    """
    differ = setting_differences([r.summary for r in runs])
    if not differ:
        return
    parts = []
    for key, values in list(differ.items())[:2]:
        firsts = [next(r for r in runs if scenario_value(r.summary, key) == v) for v in values]
        shown = [f"{v} ({r.path.name})" for v, r in zip(values, firsts, strict=True)]
        parts.append(f"{key} " + " vs ".join(shown[:3]) + (" vs ..." if len(shown) > 3 else ""))
    more = f" and {len(differ) - 2} more keys" if len(differ) > 2 else ""
    raise ConfigError(
        "compare",
        f"the runs are of different cells or settings: {'; '.join(parts)}{more} "
        "(R'_Fz divides runs of one setting: compare each setting's runs apart)",
    )


def write_comparison(
    runs: list[RunRecord], out_dir: Path, group_by: Sequence[str] = ()
) -> Comparison:
    """comparison.json, comparison.csv and the experiment's comparison figures in `out_dir`.

    `group_by`: scenario keys (a grid's axes beyond strategy, r/h and speed) whose values each
    get their own rows, the key's value in a column of its own, instead of being pooled.

    Raises:
        ConfigError: runs of one group differ beyond their strategy (`check_comparable`).
    """
    experiment = experiment_of(runs)
    groups: dict[str, list[RunRecord]] = {}
    for run in runs:
        point = {k: scenario_value(run.summary, k) for k in group_by}
        groups.setdefault(json.dumps(point), []).append(run)
    for members in groups.values():  # before anything is written
        check_comparable(members)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows: list[ComparisonRow] = []
    texts = []
    for key, members in groups.items():
        axes: ComparisonRow = json.loads(key)
        group_rows = [
            {**axes, **row} for row in experiment.comparison_rows([m.summary for m in members])
        ]
        rows += group_rows
        header = ", ".join(f"{k} = {v}" for k, v in axes.items())
        table = experiment.format_comparison(group_rows)
        texts.append(f"{header}\n{table}" if header else table)
    (out_dir / "comparison.json").write_text(json.dumps(rows, indent=2) + "\n")
    with open(out_dir / "comparison.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow(
                {k: (";".join(map(str, v)) if isinstance(v, list) else v) for k, v in r.items()}
            )
    figures = experiment.comparison_figures([(r.path, r.summary) for r in runs], out_dir)
    return Comparison(rows, "\n\n".join(texts), ["comparison.json", "comparison.csv", *figures])
