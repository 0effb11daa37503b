"""Randomised sweeps: a sweep YAML with seeded distributions (`load_sweep_file`), its jobs
(`random_jobs`), and the success rate per misalignment level with its Wilson interval
(`success_rates`, `level_edges`, `plot_success`)."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
import yaml

from screwbench.errors import ConfigError, ScenarioFileError
from screwbench.jobs import Job, run_jobs, validate_jobs
from screwbench.jobs.size import check_size
from screwbench.jobs.store import Row, row_number, row_text
from screwbench.json_types import JsonValue
from screwbench.outputs.folders import check_folder
from screwbench.scenario import load_yaml
from screwbench.scenario.yaml_io import DuplicateKeyError
from screwbench.sim.summary import RunSummary
from screwbench.sim.validity import passed_through


@dataclass(frozen=True, kw_only=True)
class SweepFile:
    """A sweep YAML: base scenario, strategies, random parameters, number of samples."""

    scenario: Path
    samples: int
    seed: int
    random: dict[str, Any]  # key -> distribution, or a list of them (a vector)
    strategies: dict[str, list[str]]
    levels: dict[str, Any] | None
    overrides: list[str] = field(default_factory=list)

    @property
    def runs(self) -> int:
        """How many runs the file makes: every sample with every strategy."""
        return self.samples * len(self.strategies)


def load_sweep_file(path: str | Path) -> SweepFile:
    """Read a sweep YAML.

    Format::

        scenario: table5.yaml          # relative to this file
        samples: 100                   # random draws (each run with every strategy)
        seed: 0
        set: [controller.motion_step_mm=0.5]   # overrides for every run (optional)
        strategies:                    # name -> overrides
          linear: [controller.strategy=linear]
          screw: [controller.strategy=screw, controller.r_over_h=1]
        random:                        # key path -> {uniform: [lo, hi]} | {normal: [mean, sd]}
          misalignment.hole_tilt_deg: {uniform: [0.1, 1.0]}
          cell.friction: {normal: [0.15, 0.02]}
          misalignment.hole_offset_mm: [{normal: [0, 0.1]}, {normal: [0, 0.1]}]   # a vector

    Raises:
        ConfigError: naming the file and the field.
    """
    path = Path(path)
    try:
        tree = load_yaml(path.read_text()) or {}
    except DuplicateKeyError as exc:
        problem = f"given twice (lines {exc.first_line} and {exc.second_line})"
        raise ConfigError(f"{path}: {exc.path}", problem) from None
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(str(path), f"cannot read sweep file ({type(exc).__name__})") from None
    known = {"scenario", "samples", "seed", "set", "random", "strategies", "levels"}
    for key in tree:
        if key not in known:
            raise ConfigError(f"{path}: {key}", f"unknown key; one of {sorted(known)}")
    if "scenario" not in tree:
        raise ConfigError(f"{path}: scenario", "missing")
    samples = tree.get("samples", 10)
    if not isinstance(samples, int) or samples < 1:
        raise ConfigError(f"{path}: samples", f"must be a positive integer, got {samples!r}")
    random = tree.get("random", {}) or {}
    _check_random(path, random)
    strategies = tree.get("strategies") or {"linear": ["controller.strategy=linear"]}
    common = tree.get("set") or []
    for name, items in [("set", common)] + [(f"strategies.{k}", v) for k, v in strategies.items()]:
        if not (isinstance(items, list) and all(isinstance(o, str) and "=" in o for o in items)):
            raise ConfigError(f"{path}: {name}", "must be a list of KEY.PATH=VALUE overrides")
        if any(o.split("=", 1)[0].strip() == "run.seed" for o in items):
            raise ConfigError(f"{path}: {name}: run.seed", SAMPLE_SEED)
    if "run.seed" in random:
        raise ConfigError(f"{path}: random.run.seed", SAMPLE_SEED)
    return SweepFile(
        scenario=(path.parent / tree["scenario"]).resolve(),
        samples=samples,
        seed=int(tree.get("seed", 0)),
        random=random,
        strategies={k: list(v) for k, v in strategies.items()},
        levels=tree.get("levels"),
        overrides=list(common),
    )


def _check_random(path: Path, random: dict[str, Any]) -> None:
    """Each `random:` entry is a distribution, or a list of them for a vector key."""
    for key, spec in random.items():
        for part in spec if isinstance(spec, list) and spec else [spec]:
            if not (
                isinstance(part, dict) and len(part) == 1 and next(iter(part)) in DISTRIBUTIONS
            ):
                raise ConfigError(
                    f"{path}: random.{key}",
                    f"must be one of {list(DISTRIBUTIONS)} (or a list of them for a vector)",
                )
            ((kind, args),) = part.items()
            if not (
                isinstance(args, list)
                and len(args) == 2
                and all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
            ):
                raise ConfigError(
                    f"{path}: random.{key}", f"{kind} needs two numbers, got {args!r}"
                )
            if kind == "uniform" and not args[0] < args[1]:
                raise ConfigError(f"{path}: random.{key}", f"uniform needs lo < hi, got {args}")
            if kind == "normal" and not args[1] >= 0:
                raise ConfigError(f"{path}: random.{key}", f"normal needs sd >= 0, got {args}")


DISTRIBUTIONS = ("uniform", "normal")
# A sweep file's run.seed would be overridden by the sample's (or override it for every sample)
SAMPLE_SEED = "sample i runs run.seed = i (its draws of the scenario); leave run.seed out"


def _draw(rng: np.random.Generator, spec: dict[str, list[float]]) -> float:
    """One value of `{uniform: [lo, hi]}` or `{normal: [mean, sd]}`, to 6 significant digits."""
    ((kind, (a, b)),) = spec.items()
    value = rng.uniform(a, b) if kind == "uniform" else rng.normal(a, b)
    return float(f"{value:.6g}")


def _source_of(sweep: SweepFile, param: str) -> str | None:
    """Where in the sweep file the key `param` comes from ("random.cell.friction", "set",
    "strategies.screw"), or None if the sweep file does not set it."""
    key = param.split("[")[0]
    if key in sweep.random:
        return f"random.{param}"
    if any(o.split("=", 1)[0].strip() == key for o in sweep.overrides):
        return f"set: {param}"
    for name, items in sweep.strategies.items():
        if any(o.split("=", 1)[0].strip() == key for o in items):
            return f"strategies.{name}: {param}"
    return None


def random_jobs(sweep: SweepFile) -> list[Job]:
    """One job per sample and strategy; the draws depend only on (seed, sample index), in the
    order the keys are listed. A vector key's components are the columns `key[0]`, `key[1]`..."""
    jobs = []
    for i in range(sweep.samples):
        rng = np.random.default_rng([sweep.seed, i])
        draw: dict[str, float | list[float]] = {}
        columns: dict[str, float] = {}
        for key, spec in sweep.random.items():
            if isinstance(spec, list):
                parts = [_draw(rng, part) for part in spec]
                draw[key] = parts
                columns.update({f"{key}[{j}]": v for j, v in enumerate(parts)})
            else:
                draw[key] = columns[key] = _draw(rng, spec)
        overrides = sweep.overrides + [f"{k}={v}" for k, v in draw.items()] + [f"run.seed={i}"]
        for name, extra in sweep.strategies.items():
            params: dict[str, JsonValue] = {"sample": i, "variant": name, **columns}
            jobs.append(Job(f"{name}_{i:05d}", tuple(overrides + extra), params))
    return jobs


def row_passed_through(row: Row) -> bool:
    """Whether a results row's run passed through a wall (`sim.validity.passed_through`)."""
    summary = row.get("summary")
    if not isinstance(summary, str):
        return False
    return passed_through(RunSummary.from_json_dict(json.loads(summary)).invalid_reasons)


class SuccessBin(TypedDict):
    """One bin of a variant's success rate (`success_rates`)."""

    lo: float
    hi: float
    runs: int
    passed_through: int
    success_rate: float
    ci95: list[float]
    mean_depth_mm: float
    mean_fz_n: float


def success_rates(rows: Sequence[Row], key: str, edges: np.ndarray) -> dict[str, list[SuccessBin]]:
    """Per variant and bin of `key`: runs (without those whose contact passed through a wall:
    not results, `passed_through`), success rate (status inserted) with its 95 % Wilson
    interval (`ci95`, scipy's binomtest), mean depth, mean F_z of the inserted runs."""
    from scipy.stats import binomtest

    out: dict[str, list[SuccessBin]] = {}
    for variant in sorted({row_text(r, "variant") for r in rows}):
        bins: list[SuccessBin] = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            in_bin = [r for r in rows if row_text(r, "variant") == variant
                      and lo <= _level(r, key) < hi]  # fmt: skip
            sel = [r for r in in_bin if not row_passed_through(r)]  # not results (sim.validity)
            ok = [r for r in sel if r["status"] == "inserted"]
            fz = [v for r in ok if (v := row_number(r, "mean_fz_window_n")) is not None]
            ci = binomtest(len(ok), len(sel)).proportion_ci(method="wilson") if sel else None
            bins.append(
                {
                    "lo": float(lo),
                    "hi": float(hi),
                    "runs": len(sel),
                    "passed_through": len(in_bin) - len(sel),
                    "success_rate": len(ok) / len(sel) if sel else math.nan,
                    "ci95": [float(ci.low), float(ci.high)] if ci else [math.nan, math.nan],
                    "mean_depth_mm": float(
                        np.mean([row_number(r, "depth_reached_mm") or 0 for r in sel])
                    )
                    if sel
                    else math.nan,
                    "mean_fz_n": float(np.mean(fz)) if fz else math.nan,
                }
            )
        out[variant] = bins
    return out


def _level(row: Row, key: str) -> float:
    """The row's drawn value of the level key (`levels.key`)."""
    value = row_number(row, key)
    if value is None:
        raise ValueError(f"a results row without its {key}")  # a bug: every job draws it
    return value


def level_key_and_edges(sweep: SweepFile, rows: Sequence[Row]) -> tuple[str, np.ndarray] | None:
    """The key the success rate is binned by (`levels.key`, else the first scalar random key)
    and its bin edges (`levels.edges`, else 4 equal bins over the drawn range); None if the
    sweep draws no scalar."""
    levels = sweep.levels or {}
    scalars = (k for k, v in sweep.random.items() if not isinstance(v, list))
    key = levels.get("key") or next(scalars, None)
    if key is None:
        return None
    values = [_level(r, key) for r in rows]
    edges = np.asarray(levels.get("edges") or np.linspace(min(values), max(values) + 1e-12, 5))
    return key, edges


def plot_success(rates: dict[str, list[SuccessBin]], key: str, path: Path) -> None:
    """Success rate per level and variant with its 95 % Wilson interval (success_rate.png)."""
    from screwbench.outputs.plots import plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    width = min(b["hi"] - b["lo"] for bins in rates.values() for b in bins)
    for i, (variant, bins) in enumerate(rates.items()):
        # Variants side by side within each bin, so their intervals do not hide each other.
        shift = (i - 0.5 * (len(rates) - 1)) * 0.08 * width
        mid = np.array([0.5 * (b["lo"] + b["hi"]) + shift for b in bins])
        rate = np.array([100 * b["success_rate"] for b in bins])
        ci = 100 * np.array([b["ci95"] for b in bins]).T
        ax.errorbar(
            mid, rate, yerr=[rate - ci[0], ci[1] - rate], fmt="o-", capsize=3, label=variant
        )
    ax.set_xlabel(key)
    ax.set_ylabel("inserted (%), 95 % Wilson interval")
    ax.set_ylim(-5, 105)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


@dataclass(frozen=True, kw_only=True)
class SweepFileResult:
    """What `run_sweep_file` wrote: the rows, and the success rates if the file bins a level."""

    rows: list[Row]
    key: str | None
    rates: dict[str, list[SuccessBin]] | None
    files: list[str]


def run_sweep_file(
    path: str | Path,
    out_dir: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    progress=None,
    monitor=None,
    samples: int | None = None,
    overrides: list[str] | None = None,
    yes: bool = False,
) -> SweepFileResult:
    """Run a sweep YAML (every job validated first) into `out_dir`: results.csv/.parquet, and
    success_rates.json and success_rate.png binned by its level key. `samples` overrides the
    file's number of draws (the first N of them: draws depend only on the seed and index);
    `overrides` are set in every run after the file's own `set:` (e.g. a reference step)."""
    spec, out_dir = load_sweep_file(path), Path(out_dir)
    if samples is not None:
        spec = dataclasses.replace(spec, samples=samples)
    if overrides:
        spec = dataclasses.replace(spec, overrides=[*spec.overrides, *overrides])
    check_size(spec.runs, yes, flag=f"{path}: samples")
    check_folder(out_dir, "sweep")
    jobs = random_jobs(spec)
    try:
        fingerprints = validate_jobs(spec.scenario, jobs, monitor)  # every run, before any runs
    except ScenarioFileError as exc:  # name the sweep file when one of its keys is the cause
        source = _source_of(spec, exc.param)
        if source is None:
            raise
        raise ConfigError(f"{path}: {source}", exc.problem) from None
    rows = run_jobs(
        spec.scenario,
        jobs,
        out_dir,
        workers=workers,
        scheduler=scheduler,
        dask_local=dask_local,
        writers=None,
        progress=progress,
        monitor=monitor,
        fingerprints=fingerprints,
    )
    files = ["results.csv", "results.parquet"]
    binning = level_key_and_edges(spec, rows)
    if binning is None:
        return SweepFileResult(rows=rows, key=None, rates=None, files=files)
    key, edges = binning
    rates = success_rates(rows, key, edges)
    (out_dir / "success_rates.json").write_text(json.dumps({"key": key, "bins": rates}, indent=2))
    plot_success(rates, key, out_dir / "success_rate.png")
    files += ["success_rates.json", "success_rate.png"]
    return SweepFileResult(rows=rows, key=key, rates=rates, files=files)
