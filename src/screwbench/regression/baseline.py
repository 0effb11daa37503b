"""CI regression for users: record what R'_Fz and the forces were (`record_baseline`), and check
that a change did not move them (`check_baseline`).

A baseline is a grid of a clearance-fit scenario, each grid point run linear and screw with
`repeats` seeds. It records every run's resolved scenario, fingerprint and window F_z (its
seed's value), and per grid point (every combination of the non-r/h parameters, and each screw
r/h) the linear and screw mean F_z and R'_Fz = F_z(screw) / mean F_z(linear) as `compare` forms
it (mean, standard deviation and the 95 % t-interval of the mean over the repeats), for the
reader; and the two tolerances a check uses:

- `tolerance_pct` (default `TOLERANCE_PCT`, 1 %): how far each seed's linear and screw F_z may
  move, in percent of that seed's baseline force;
- `tolerance_pp` (default `TOLERANCE_PP`, 0.5 pp): how far each seed's paired R'_Fz
  (its screw F_z / its linear F_z) may move, in percentage points.

A check re-runs the baseline's own seeds, so it compares each seed with itself: the
seed-to-seed scatter (34 % of the force at 3 repeats) does not enter, and an unchanged physics
reproduces every digit on this machine. On another machine with the same versions only float
rounding differs; a 7e-7 relative change of the friction, a far larger disturbance than
rounding, moved no seed's F_z by more than 0.005 % (docs/ci_check.md): 1 % is 200 times that,
and a 1 % friction change fails it. Per seed, not on the mean: a change that moves some seeds
one way and others the other cannot hide in an average.

`regression.check` re-runs exactly the recorded runs (their resolved scenarios, plus the
overrides given) and compares per grid point: exit 0 when every seed is within tolerance, 1
when any moved beyond it or a run is invalid, 2 on bad input, 3 when the physics engine is not
the baseline's. The baseline file carries a checksum and its whole schema is checked before
anything runs (`load_baseline`, `baseline_schema`): an edited, truncated or forged file is bad
input, not a silent pass.

A grid point is every combination of the grid's axes beyond r/h and the strategy, and each
strategy with its parameters (`control.strategy_key`) other than the reference (linear), whose
runs at that point every R'_Fz divides by.
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from screwbench import theory
from screwbench.control import is_reference, key_label, strategy_key
from screwbench.control.strategies import StrategyKey
from screwbench.errors import EXIT_FAILED, ConfigError, ScrewbenchError, ScrewConstraintWarning
from screwbench.experiments.base import key_r_over_h, strategy_order
from screwbench.jobs.job import Job
from screwbench.jobs.runner import SweepInterruptedError, run_jobs, validate_jobs
from screwbench.jobs.size import check_size
from screwbench.jobs.store import Row, row_number, row_text
from screwbench.outputs.folders import file_target, write_file
from screwbench.outputs.plots import tree_value
from screwbench.provenance import versions
from screwbench.regression.baseline_schema import BaselineError, tolerance, validate_content
from screwbench.scenario import load_scenario
from screwbench.studies.grid import R_OVER_H, STRATEGY, grid_overrides, grid_size
from screwbench.version import __version__

FORMAT = 3  # the baseline file's format; another one is refused (3: per-seed F_z)
SIGNATURE = r'\{\n "format": \d+,\n "screwbench_version": '  # how a baseline file begins
TOLERANCE_PCT = 1.0  # per seed, % of its baseline F_z (module docstring)
TOLERANCE_PP = 0.5  # per seed, pp of its paired R'_Fz


class UnusableBaselineError(ScrewbenchError):
    """The recorded runs give no baseline a check could pass against (a run invalid or without
    R'_Fz); nothing is written."""

    exit_code = EXIT_FAILED

    def __init__(self, problems: list[str]) -> None:
        super().__init__(
            f"baseline not recorded: {'; '.join(problems)}; every run must be valid and reach "
            "the window (try the scenario with `screwbench run` first)"
        )


# --- recording ---------------------------------------------------------------------------


def record_baseline(
    scenario: str | Path,
    grid: dict[str, list[Any]] | None = None,
    *,
    repeats: int = 3,
    workers: int | None = None,
    out: str | Path = "baseline.json",
    tolerance_pct: float | None = None,
    tolerance_pp: float | None = None,
    monitor=None,
    yes: bool = False,
) -> dict[str, Any]:
    """Run the grid (linear and screw) and write the baseline file `out`; return its content.

    Args:
        scenario: a clearance-fit scenario file.
        grid: `--param` axes; r/h 0 (linear) is added to `controller.r_over_h` if missing, and
            without an r/h axis the scenario's own r/h is the screw point.
        repeats: seeds per grid point (the 95 % interval needs >= 2).
        workers: process-pool size.
        out: the baseline file (its folder must exist).
        tolerance_pct: the tolerance on each seed's F_z, % of its baseline force (default
            `TOLERANCE_PCT`; module docstring).
        tolerance_pp: the tolerance on each seed's paired R'_Fz, pp (default `TOLERANCE_PP`).

    Raises:
        ConfigError: bad input, before anything runs.
    """
    scenario, out = Path(scenario), Path(out)
    file_target(out, "--out", ours=SIGNATURE)
    if repeats < 1:
        raise ConfigError("--repeats", f"must be >= 1, got {repeats}")
    pct = TOLERANCE_PCT if tolerance_pct is None else tolerance(tolerance_pct, "--tolerance-pct")
    pp = TOLERANCE_PP if tolerance_pp is None else tolerance(tolerance_pp, "--tolerance-pp")
    base = load_scenario(scenario)
    if base.experiment != "clearance":
        raise ConfigError("experiment", "a baseline records R'_Fz of a clearance fit")
    grid = dict(grid or {})
    ks = list(grid.get(R_OVER_H, [base.controller.r_over_h]))
    grid[R_OVER_H] = [0] + [k for k in ks if k != 0]
    if len(grid[R_OVER_H]) < 2:
        raise ConfigError("--param", f"{R_OVER_H} needs a screw value besides 0")
    check_size(grid_size(grid) * repeats, yes)
    jobs = [Job(name, tuple(ov)) for name, ov in grid_overrides(grid, repeats)]
    fingerprints = validate_jobs(scenario, jobs, monitor)
    with warnings.catch_warnings():  # shown once by validate_jobs
        warnings.simplefilter("ignore", ScrewConstraintWarning)
        resolved = {j.name: load_scenario(scenario, list(j.overrides)).to_dict() for j in jobs}
    start = time.perf_counter()
    rows = run_in_temp(scenario, jobs, workers, monitor, fingerprints)
    points = _points(grid, resolved, rows)
    if any(p["reason"] for p in points):
        raise UnusableBaselineError(_unusable(points, rows))
    content = {
        "format": FORMAT,
        "screwbench_version": _version(),
        "versions": versions(),
        "scenario_file": str(scenario),
        "grid": grid,
        "repeats": repeats,
        "recorded_in_s": round(time.perf_counter() - start, 1),
        "tolerance_pct": pct,
        "tolerance_pp": pp,
        "points": points,
        "runs": {
            j.name: {
                "scenario": resolved[j.name],
                "fingerprint": fingerprints[j.name],
                "fz_window_n": rows[j.name]["mean_fz_window_n"],  # this seed's value
            }
            for j in jobs
        },
    }
    content["checksum"] = _checksum(content)
    write_file(out, json.dumps(content, indent=1) + "\n")
    return content


def _unusable(points: list[dict[str, Any]], rows: dict[str, dict]) -> list[str]:
    """What keeps the first two unusable points from a baseline (one line for the CLI)."""
    bad_points = [p for p in points if p["reason"]]
    problems = []
    for p in bad_points[:2]:
        names = p["linear_runs"] + p["screw_runs"]
        bad = sum(_not_valid(rows[n]) for n in names)
        first = p["reason"].split("; ")[0]
        problems.append(f"{p['point']}: {bad} of {len(names)} runs not valid (first: {first})")
    if len(bad_points) > 2:
        problems.append(f"and {len(bad_points) - 2} more points")
    return problems


def run_in_temp(scenario, jobs, workers, monitor, fingerprints=None) -> dict[str, dict]:
    """Run the jobs in a sweep folder of our own in the system's temp folder (removed)."""
    tmp = Path(tempfile.mkdtemp(prefix="screwbench-baseline-"))
    try:
        rows = run_jobs(
            scenario,
            jobs,
            tmp / "sweep",
            workers=workers,
            writers=None,
            monitor=monitor,
            fingerprints=fingerprints,
        )
    except SweepInterruptedError:  # its rows were in the folder removed below: none is kept
        raise KeyboardInterrupt from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {row_text(r, "name"): r for r in rows}


def _groups(
    grid: dict[str, list[Any]], resolved: dict[str, dict[str, Any]]
) -> dict[str, dict[StrategyKey, list[str]]]:
    """The runs by grid point (the values of the axes beyond r/h and the strategy) and strategy
    key, in run order (repeats in seed order), from the runs' resolved scenarios."""
    others = [k for k in grid if k not in (R_OVER_H, STRATEGY)]
    groups: dict[str, dict[StrategyKey, list[str]]] = {}
    for name, tree in resolved.items():
        values = json.dumps([tree_value(tree, k) for k in others])
        key = strategy_key(tree["controller"])
        groups.setdefault(values, {}).setdefault(key, []).append(name)
    return groups


def _points(grid, resolved, rows) -> list[dict[str, Any]]:
    """Per grid point and strategy (the reference's runs apart): linear F_z, R'_Fz statistics,
    run names (repeats in seed order: a point's i-th linear and screw runs share a seed)."""
    others = [k for k in grid if k not in (R_OVER_H, STRATEGY)]
    points = []
    for encoded, by_key in _groups(grid, resolved).items():
        values = json.loads(encoded)
        label = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in zip(others, values, strict=True))
        linear_names = next(names for key, names in by_key.items() if is_reference(key))
        linear = [rows[n] for n in linear_names]
        for key in sorted((k for k in by_key if not is_reference(k)), key=strategy_order):
            screw_names = by_key[key]
            k = key_r_over_h(key)
            stats = ratio_stats(linear, [rows[n] for n in screw_names])
            points.append(
                {
                    "point": key_label(key) + (f", {label}" if label else ""),
                    "strategy": key[0],
                    "r_over_h": float(k),
                    "values": dict(zip(others, values, strict=True)),
                    **stats,
                    "theory_pct": 100 * theory.axial_force_ratio(k),
                    "linear_runs": linear_names,
                    "screw_runs": screw_names,
                }
            )
    return points


def ratio_stats(linear: list[dict], screw: list[dict]) -> dict[str, Any]:
    """R'_Fz of a grid point from its rows, as `compare` forms it (invalid runs never enter):
    mean F_z(screw_i) / mean F_z(linear) in %, with the std and 95 % t-interval of the repeats'
    paired ratios F_z(screw_i) / F_z(linear_i) (runs listed in repeat order); `reason` when
    there is no ratio or a run is not valid."""
    from scipy.stats import t

    bad = [r for r in linear + screw if _not_valid(r)]
    reason = "; ".join(
        dict.fromkeys(f"{r['name']}: {r.get('warnings') or r.get('reason')}" for r in bad)
    )
    lin = [f for r in linear if r not in bad and (f := _fz(r)) is not None]
    scr = [f for r in screw if r not in bad and (f := _fz(r)) is not None]
    out: dict[str, Any] = {
        "linear_fz_n": float(np.mean(lin)) if lin else None,
        "linear_fz_sd_n": float(np.std(lin, ddof=1)) if len(lin) > 1 else None,
        "screw_fz_n": float(np.mean(scr)) if scr else None,
        "screw_fz_sd_n": float(np.std(scr, ddof=1)) if len(scr) > 1 else None,
    }
    if not lin or not scr:
        return out | {"mean_pct": None, "std_pct": None, "ci95_pct": None,
                      "reason": reason or "no window F_z"}  # fmt: skip
    ratios = 100 * np.array(scr) / np.mean(lin)
    mean = float(ratios.mean())
    # The spread from each repeat's own screw / linear ratio: a repeat's runs share its draw
    # (fixture error, sensor bias), which cancels in the pair but not across repeats.
    paired = [
        100 * f_screw / f_linear
        for r, s in zip(linear, screw, strict=False)
        if r not in bad
        and s not in bad
        and (f_screw := _fz(s)) is not None
        and (f_linear := _fz(r))  # (not None, not zero)
    ]
    spread = np.array(paired) if len(paired) > 1 else ratios
    std = float(spread.std(ddof=1)) if len(spread) > 1 else None
    half = float(t.ppf(0.975, len(ratios) - 1) * std / math.sqrt(len(ratios))) if std else None
    ci = [mean - half, mean + half] if half is not None else None
    return out | {"mean_pct": mean, "std_pct": std, "ci95_pct": ci, "reason": reason}


def _not_valid(row: dict) -> bool:
    """A row that may not enter a ratio: its run failed or is outside the model's validity."""
    return row.get("status") == "failed" or row.get("valid") is False


def usable_fz(row: dict) -> float | None:
    """A row's window F_z, or None when the run may not enter a ratio or has none."""
    return None if _not_valid(row) else _fz(row)


def _fz(row: Row) -> float | None:
    """A row's window F_z (`InsertionSummary.mean_fz_window_n`, a results column)."""
    return row_number(row, "mean_fz_window_n")


def load_baseline(path: str | Path) -> dict[str, Any]:
    """Read and verify a baseline file.

    Raises:
        BaselineError: missing, not JSON, not a baseline, edited (checksum), from an
            incompatible screwbench (the versions named), or forged or damaged in a way its
            checksum does not show (`baseline_schema.validate_content`: the key named).
    """
    path = Path(path)
    try:
        content = json.loads(path.read_text())
    except FileNotFoundError:
        raise BaselineError(str(path), "not found") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise BaselineError(str(path), f"not a baseline file ({type(exc).__name__})") from None
    keys = ("format", "screwbench_version", "points", "runs", "checksum")
    if not isinstance(content, dict) or any(k not in content for k in keys):
        raise BaselineError(str(path), f"not a baseline file (needs {', '.join(keys)})")
    if content["checksum"] != _checksum({k: v for k, v in content.items() if k != "checksum"}):
        raise BaselineError(str(path), "checksum mismatch: edited or damaged; record it again")
    mine, theirs = _version(), str(content["screwbench_version"])
    if content["format"] == 2:
        raise BaselineError(
            str(path),
            "made before baselines kept each seed's F_z (format 2), which a check compares: "
            "record it again with `screwbench baseline`",
        )
    if content["format"] != FORMAT or mine.split(".")[0] != theirs.split(".")[0]:
        raise BaselineError(
            str(path),
            f"recorded by screwbench {theirs} (format {content['format']}); this is "
            f"screwbench {mine} (format {FORMAT}): record it again with `screwbench baseline`",
        )
    validate_content(content, str(path))
    return content


def _checksum(content: dict[str, Any]) -> str:
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _version() -> str:
    return __version__
