"""The contract of an experiment (`Experiment`) and what experiments share.

An experiment is one of the paper's Section V set-ups. It gives:
- `run(scenario, progress)`: the simulation, returning a `RunResult` with its summary;
- `preflight(scenario)`: refuse what must not run (an unstable loop), before anything runs;
- `validity(result)`: (warnings, invalid reasons) of a finished run;
- `figures(result, folder)`: its per-run plots, returning the file names it wrote;
- `result_line(scenario, summary)`: the numbers `screwbench run` prints;
- `comparison_rows(summaries)` and `format_comparison(rows)`: what `screwbench compare` and
  sweeps tabulate for runs of this experiment (one row per strategy with its parameters, and
  speed; repeats averaged);
- `comparison_figures(runs, folder)`: the plots of a comparison, returning the file names;
- `section`: the class of its own scenario section (an `ExperimentSection` dataclass, named in
  the file after the experiment), or None.

To add an experiment: its module (the `Experiment` subclass, its section class beside it), one
line in `screwbench.experiments`, and a shipped scenario. The runs it is given are their
summaries (`sim.summary.RunSummary`: studies, not experiments, read folders). Defaults
below suit an experiment whose comparison is a table of summary keys averaged per strategy
(`comparison_keys`).
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import ClassVar

import numpy as np

from screwbench.control import STRATEGIES, ControllerConfig, key_label, strategy_key
from screwbench.control.strategies import StrategyKey
from screwbench.json_types import JsonObject, JsonValue, as_float, as_object
from screwbench.scenario.conversion import from_tree
from screwbench.scenario.model import ExperimentSection, Scenario
from screwbench.sim.result import RunResult
from screwbench.sim.summary import InsertionSummary, RunSummary

Progress = Callable[[float], None]
# A row of a comparison (comparison.json): its columns by name, JSON values.
ComparisonRow = dict[str, JsonValue]


def run_controller(summary: RunSummary) -> JsonObject:
    """The controller section of the scenario a run resolved (its file keys and units)."""
    return as_object(summary.scenario["controller"], "scenario.controller")


def run_strategy(summary: RunSummary) -> StrategyKey:
    """A run's strategy and its parameters, from its summary (`control.strategy_key`)."""
    return strategy_key(run_controller(summary))


def run_r_over_h(summary: RunSummary) -> float:
    """The r/h of the twist a run drove (0 for linear insertion), from its summary."""
    return key_r_over_h(run_strategy(summary))


@functools.lru_cache(maxsize=256)
def key_r_over_h(key: StrategyKey) -> float:
    """The r/h of the twist a strategy with these parameters drives (Eq. 9's k; 0 for none):
    the strategy's own answer (`Strategy.twist_r_over_h`) for a controller section with them."""
    strategy = STRATEGIES.get(str(key[0]))
    tree = {"strategy": key[0], **dict(zip(strategy.parameters, key[1:], strict=True))}
    return strategy.twist_r_over_h(from_tree(ControllerConfig, tree, "controller"))


def run_speed(summary: RunSummary) -> float:
    """The insertion speed v_a of a run (mm/s, the controller's set value), from its summary."""
    return as_float(run_controller(summary)["insertion_speed_mm_s"], "insertion_speed_mm_s")


def run_seed(summary: RunSummary) -> int:
    """The seed of a run's draws, from its summary."""
    run = as_object(summary.scenario["run"], "scenario.run")
    return int(as_float(run["seed"], "run.seed"))


def insertion_summary(summary: RunSummary) -> InsertionSummary:
    """The summary as an insertion's (clearance and interference fits)."""
    if not isinstance(summary, InsertionSummary):
        raise TypeError(f"{type(summary).__name__} is not an insertion's summary")  # a bug
    return summary


def window_fz(summary: RunSummary) -> float | None:
    """A run's window F_z if it may enter a ratio (valid, an insertion, reached the window),
    else None."""
    if not summary.is_valid or not isinstance(summary, InsertionSummary):
        return None
    return summary.mean_fz_window_n


def has_window_fz(summary: RunSummary) -> bool:
    """Whether a run's window F_z may enter a ratio: it is valid and reached the window."""
    return window_fz(summary) is not None


def paired_by_seed(
    screw: Iterable[InsertionSummary], linear: Iterable[InsertionSummary]
) -> list[tuple[InsertionSummary, InsertionSummary]]:
    """The (linear, screw) summaries of the repeats both have usable, in seed order.

    A repeat's runs share its draws (misalignment, fixture errors, sensor bias), so the
    screw / linear ratio of a repeat is the paper's per-experiment ratio. Repeats whose linear
    F_z is zero have no ratio and are left out.
    """

    def by_seed(group: Iterable[InsertionSummary]) -> dict[int, InsertionSummary]:
        return {run_seed(s): s for s in group if has_window_fz(s)}

    lin, scr = by_seed(linear), by_seed(screw)
    common = sorted(i for i in set(lin) & set(scr) if lin[i].mean_fz_window_n != 0)
    return [(lin[i], scr[i]) for i in common]


def fz_ratio(linear: InsertionSummary, screw: InsertionSummary) -> float:
    """screw / linear window F_z of a pair from `paired_by_seed` (both have it, linear's not
    zero)."""
    lin, scr = linear.mean_fz_window_n, screw.mean_fz_window_n
    if lin is None or scr is None or lin == 0:
        raise ValueError("a pair without window F_z (not from paired_by_seed)")  # a bug
    return scr / lin


def mean_of(values: Iterable[float | None]) -> float | None:
    """Mean of the values that are not None (None if there are none)."""
    kept = [v for v in values if v is not None]
    return float(np.mean(kept)) if kept else None


def number(value: float | None, fmt: str) -> str:
    """`value` formatted, or "-" when it is None."""
    return "-" if value is None else format(value, fmt)


def summary_value(summary: RunSummary, key: str) -> float | None:
    """A number of a summary by name: a field, or one of its experiment's `extra` keys (the
    interference fit's f_a, M_t, h_W); None when it is missing or not a number."""
    value = getattr(summary, key) if key in summary.json_keys() else summary.extra.get(key)
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None


def summary_number(summary: RunSummary, key: str, fmt: str) -> str:
    """The summary's number `key` (a field, or an experiment's extra key) formatted, or "-"
    when it is missing or None."""
    return number(summary_value(summary, key), fmt)


class Experiment(ABC):
    """Base of the experiments (module docstring): the defaults, and what each must give."""

    name: ClassVar[str] = ""
    section: ClassVar[type[ExperimentSection] | None] = None
    comparison_keys: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def run(self, scenario: Scenario, progress: Progress | None = None) -> RunResult:
        """Simulate the scenario; the result's summary has this experiment's fields."""

    def preflight(self, scenario: Scenario) -> None:
        """Raise `ConfigError` for a scenario this experiment must not run (checked before
        anything is simulated, for every job of a sweep)."""

    def validity(self, result: RunResult) -> tuple[list[str], list[str]]:
        """(warnings, invalid reasons) of a finished run (`sim.validity`)."""
        return [], []

    def figures(self, result: RunResult, folder: Path) -> list[str]:
        """Write the run's plots into `folder`; return their file names."""
        return []

    @abstractmethod
    def result_line(self, scenario: Scenario, summary: RunSummary) -> str:
        """The numbers `screwbench run` prints for a run."""

    def comparison_rows(self, summaries: Sequence[RunSummary]) -> list[ComparisonRow]:
        """Runs grouped by strategy and its parameters: their `comparison_keys` averaged
        (plus `derived_columns`)."""
        groups: dict[StrategyKey, list[RunSummary]] = {}
        for s in summaries:
            groups.setdefault(run_strategy(s), []).append(s)
        rows = []
        for key, members in sorted(groups.items(), key=lambda kv: strategy_order(kv[0])):
            k = key_r_over_h(key)
            row: ComparisonRow = {
                "strategy": str(key[0]),
                "r_over_h": k,
                "label": key_label(key),
                "runs": len(members),
                "statuses": list(sorted({m.status for m in members})),
            }
            for name in self.comparison_keys:
                row[name] = mean_of(summary_value(m, name) for m in members)
            row.update(self.derived_columns(k, row))
            rows.append(row)
        return rows

    def derived_columns(self, r_over_h: float, row: ComparisonRow) -> ComparisonRow:
        """Columns computed from a comparison row's means (e.g. a ratio to theory in %)."""
        return {}

    def format_comparison(self, rows: list[ComparisonRow]) -> str:
        """The comparison as a fixed-width text table, one column per row key."""
        keys = ["strategy", "r_over_h", "runs"] + [
            k for k in rows[0] if k not in ("strategy", "r_over_h", "runs", "statuses", "label")
        ]
        width = {k: max(len(k), 9) for k in keys}
        lines = [" ".join(f"{k:>{width[k]}}" for k in keys)]
        lines.append("-" * len(lines[0]))
        for r in rows:
            cells = []
            for k in keys:
                v = r[k]
                text = "-" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))
                cells.append(f"{text:>{width[k]}}")
            lines.append(" ".join(cells))
        return "\n".join(lines)

    def comparison_figures(self, runs: list[tuple[Path, RunSummary]], folder: Path) -> list[str]:
        """Write the comparison's plots into `folder` (runs: (run folder, summary)); return
        their file names."""
        return []


def strategy_order(key: StrategyKey) -> tuple[float, str, str]:
    """The order comparisons list strategies in: the twist's r/h (linear first), then the
    strategy's name and parameters."""
    return (key_r_over_h(key), str(key[0]), repr(key[1:]))
