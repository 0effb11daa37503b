"""CI regression for users: record what R'_Fz was (`record_baseline`), and check that a change
did not move it (`check_baseline`).

A baseline is a grid of a clearance-fit scenario, each grid point run linear and screw with
`repeats` seeds. Per grid point (every combination of the non-r/h parameters, and each screw
r/h) it records the linear F_z, R'_Fz = F_z(screw) / mean F_z(linear) as `compare` forms it
(mean, standard deviation and the 95 % t-interval of the mean over the repeats), the resolved
scenario and fingerprint of every run, and the tolerance to check against:

    tolerance = max(TOLERANCE_FLOOR_PP, 3 x standard error of the mean R'_Fz)

The floor (1.0 pp) is the smallest move worth failing a pipeline for: the seeded runs are
deterministic (a check with nothing changed reproduces every digit), and below 1 pp a change of
R'_Fz is within what a change of random stream alone moves a 3-10 repeat mean by (0.3-0.6 pp
standard error for the Table 5 setup).

`check_baseline` re-runs exactly the recorded runs (their resolved scenarios, plus the
overrides given) and compares per grid point: exit 0 when every point is within tolerance, 1
when any moved beyond it or a run is invalid, 2 on bad input. The baseline file carries a
checksum: an edited or truncated file is bad input, not a silent pass.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from screwbench import theory
from screwbench.errors import (
    EXIT_FAILED,
    EXIT_OK,
    ConfigError,
    ScenarioFileError,
    ScrewbenchError,
    ScrewConstraintWarning,
)
from screwbench.outputs.folders import file_target, write_file
from screwbench.scenario import apply_override, load_scenario
from screwbench.studies.grid import grid_overrides, run_name
from screwbench.studies.jobs import Job, SweepInterruptedError, run_jobs, validate_jobs

FORMAT = 1  # the baseline file's format; a newer one is refused
SIGNATURE = r'\{\n "format": \d+,\n "screwbench_version": '  # how a baseline file begins
JUNIT_SUITE = "screwbench check"  # the test suite's name in a JUnit file we write
JUNIT_SIGNATURE = r"<\?xml [^>]*\?>\n<testsuites><testsuite name=\"screwbench check\""
TOLERANCE_FLOOR_PP = 1.0
_R = "controller.r_over_h"


class BaselineError(ConfigError):
    """A baseline file that cannot be used (missing, malformed, edited, incompatible)."""


class UnusableBaselineError(ScrewbenchError):
    """The recorded runs give no baseline a check could pass against (a run invalid or without
    R'_Fz); nothing is written."""

    exit_code = EXIT_FAILED

    def __init__(self, problems: list[str]) -> None:
        super().__init__(
            f"baseline not recorded: {'; '.join(problems)}; every run must be valid and reach "
            "the window (try the scenario with `screwbench run` first)"
        )


@dataclass(frozen=True, kw_only=True)
class PointResult:
    """One grid point of a check: the baseline's R'_Fz and now."""

    point: str
    r_over_h: float
    baseline_pct: float | None
    now_pct: float | None
    theory_pct: float
    tolerance_pp: float
    reason: str = ""  # why it failed, when it did

    @property
    def diff_pp(self) -> float | None:
        if self.baseline_pct is None or self.now_pct is None:
            return None
        return self.now_pct - self.baseline_pct

    @property
    def passed(self) -> bool:
        return not self.reason


@dataclass(frozen=True, kw_only=True)
class CheckResult:
    """What `check_baseline` found; `exit_code` is 0 (all within tolerance) or 1."""

    points: list[PointResult]
    wall_time_s: float
    notes: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(p.passed for p in self.points)

    @property
    def exit_code(self) -> int:
        return EXIT_OK if self.passed else EXIT_FAILED

    def table(self) -> str:
        """The check as one text table."""
        head = (
            f"{'grid point':<40} {'baseline %':>10} {'now %':>8} {'Eq. 9 %':>8} "
            f"{'diff pp':>8} {'tol pp':>6}  result"
        )
        lines = [head, "-" * len(head)]
        for p in self.points:
            lines.append(
                f"{p.point:<40} {_f(p.baseline_pct, '10.2f')} {_f(p.now_pct, '8.2f')} "
                f"{p.theory_pct:>8.2f} {_f(p.diff_pp, '+8.2f')} {p.tolerance_pp:>6.2f}  "
                + ("pass" if p.passed else "FAIL")
            )
        return "\n".join(lines)


def _f(value: float | None, spec: str) -> str:
    width = int("".join(c for c in spec.split(".")[0] if c.isdigit()) or 0)
    return format(value, spec) if value is not None else "-".rjust(width)


# --- recording ---------------------------------------------------------------------------


def record_baseline(
    scenario: str | Path,
    grid: dict[str, list[Any]] | None = None,
    *,
    repeats: int = 3,
    workers: int | None = None,
    out: str | Path = "baseline.json",
    tolerance_pp: float | None = None,
    monitor=None,
) -> dict[str, Any]:
    """Run the grid (linear and screw) and write the baseline file `out`; return its content.

    Args:
        scenario: a clearance-fit scenario file.
        grid: `--param` axes; r/h 0 (linear) is added to `controller.r_over_h` if missing, and
            without an r/h axis the scenario's own r/h is the screw point.
        repeats: seeds per grid point (the 95 % interval needs >= 2).
        workers: process-pool size.
        out: the baseline file (its folder must exist).
        tolerance_pp: the tolerance of every point (default: module docstring).

    Raises:
        ConfigError: bad input, before anything runs.
    """
    scenario, out = Path(scenario), Path(out)
    file_target(out, "--out", ours=SIGNATURE)
    if repeats < 1:
        raise ConfigError("--repeats", f"must be >= 1, got {repeats}")
    if tolerance_pp is not None and not tolerance_pp > 0:
        raise ConfigError("--tolerance-pp", f"must be > 0, got {tolerance_pp}")
    base = load_scenario(scenario)
    if base.experiment != "clearance":
        raise ConfigError("experiment", "a baseline records R'_Fz of a clearance fit")
    grid = dict(grid or {})
    ks = list(grid.get(_R, [base.controller.r_over_h]))
    grid[_R] = [0] + [k for k in ks if k != 0]
    if len(grid[_R]) < 2:
        raise ConfigError("--param", f"{_R} needs a screw value besides 0")
    jobs = [Job(name, tuple(ov)) for name, ov in grid_overrides(grid, repeats)]
    fingerprints = validate_jobs(scenario, jobs)
    with warnings.catch_warnings():  # shown once by validate_jobs
        warnings.simplefilter("ignore", ScrewConstraintWarning)
        resolved = {j.name: load_scenario(scenario, list(j.overrides)).to_dict() for j in jobs}
    start = time.perf_counter()
    rows = _run_in_temp(scenario, jobs, workers, monitor, fingerprints)
    points = _points(grid, repeats, rows, tolerance_pp)
    if any(p["reason"] for p in points):
        raise UnusableBaselineError(_unusable(points, rows))
    content = {
        "format": FORMAT,
        "screwbench_version": _version(),
        "scenario_file": str(scenario),
        "grid": grid,
        "repeats": repeats,
        "recorded_in_s": round(time.perf_counter() - start, 1),
        "points": points,
        "runs": {
            j.name: {"scenario": resolved[j.name], "fingerprint": fingerprints[j.name]}
            for j in jobs
        },  # fmt: skip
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


def _run_in_temp(scenario, jobs, workers, monitor, fingerprints=None) -> dict[str, dict]:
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
    return {r["name"]: r for r in rows}


def _point_names(grid: dict[str, list[Any]]) -> list[tuple[str, dict[str, Any]]]:
    """(label, values) of every grid point without the r/h axis."""
    others = [k for k in grid if k != _R]
    out = []
    for values in itertools.product(*(grid[k] for k in others)):
        point = dict(zip(others, values, strict=True))
        label = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in point.items())
        out.append((label, point))
    return out or [("", {})]


def _run_names(grid, repeats, point: dict[str, Any], k: float) -> list[str]:
    """The job names of one grid point and r/h (as `grid_overrides` names them)."""
    full = {key: (k if key == _R else point[key]) for key in grid}
    return [run_name(full, rep) for rep in range(repeats)]


def _points(grid, repeats, rows, tolerance_pp) -> list[dict[str, Any]]:
    """Per grid point and screw r/h: linear F_z, R'_Fz statistics, tolerance, run names."""
    points = []
    for label, point in _point_names(grid):
        linear_names = _run_names(grid, repeats, point, 0)
        linear = [rows[n] for n in linear_names]
        for k in grid[_R][1:]:
            screw_names = _run_names(grid, repeats, point, k)
            stats = ratio_stats(linear, [rows[n] for n in screw_names])
            sem = stats["std_pct"] / math.sqrt(repeats) if stats["std_pct"] is not None else 0.0
            points.append(
                {
                    "point": f"r/h={k}" + (f", {label}" if label else ""),
                    "r_over_h": float(k),
                    "values": point,
                    **stats,
                    "theory_pct": 100 * theory.axial_force_ratio(k),
                    "tolerance_pp": tolerance_pp or max(TOLERANCE_FLOOR_PP, 3.0 * sem),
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
    lin = [r["mean_fz_window_n"] for r in linear if r not in bad and _has_fz(r)]
    scr = [r["mean_fz_window_n"] for r in screw if r not in bad and _has_fz(r)]
    out: dict[str, Any] = {"linear_fz_n": float(np.mean(lin)) if lin else None}
    if not lin or not scr:
        return out | {"mean_pct": None, "std_pct": None, "ci95_pct": None,
                      "reason": reason or "no window F_z"}  # fmt: skip
    ratios = 100 * np.array(scr) / np.mean(lin)
    mean = float(ratios.mean())
    # The spread from each repeat's own screw / linear ratio: a repeat's runs share its draw
    # (fixture error, sensor bias), which cancels in the pair but not across repeats.
    paired = [
        100 * s["mean_fz_window_n"] / r["mean_fz_window_n"]
        for r, s in zip(linear, screw, strict=False)
        if r not in bad and s not in bad and _has_fz(r) and _has_fz(s) and r["mean_fz_window_n"]
    ]
    spread = np.array(paired) if len(paired) > 1 else ratios
    std = float(spread.std(ddof=1)) if len(spread) > 1 else None
    half = float(t.ppf(0.975, len(ratios) - 1) * std / math.sqrt(len(ratios))) if std else None
    ci = [mean - half, mean + half] if half is not None else None
    return out | {"mean_pct": mean, "std_pct": std, "ci95_pct": ci, "reason": reason}


def _not_valid(row: dict) -> bool:
    """A row that may not enter a ratio: its run failed or is outside the model's validity."""
    return row.get("status") == "failed" or row.get("valid") is False


def _has_fz(row: dict) -> bool:
    return row.get("mean_fz_window_n") is not None


# --- checking ----------------------------------------------------------------------------


def load_baseline(path: str | Path) -> dict[str, Any]:
    """Read and verify a baseline file.

    Raises:
        BaselineError: missing, not JSON, not a baseline, edited (checksum), or from an
            incompatible screwbench (the versions named).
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
    if content["format"] > FORMAT or mine.split(".")[0] != theirs.split(".")[0]:
        raise BaselineError(
            str(path),
            f"recorded by screwbench {theirs} (format {content['format']}); this is "
            f"screwbench {mine} (format {FORMAT}): record it again with `screwbench baseline`",
        )
    return content


def check_baseline(
    path: str | Path,
    overrides: list[str] | None = None,
    *,
    tolerance_pp: float | None = None,
    junit_xml: str | Path | None = None,
    workers: int | None = None,
    monitor=None,
) -> CheckResult:
    """Re-run what the baseline recorded (plus `overrides`) and compare every grid point.

    Raises:
        BaselineError, ConfigError: bad input (before anything runs).
    """
    content = load_baseline(path)
    if tolerance_pp is not None and not tolerance_pp > 0:
        raise ConfigError("--tolerance-pp", f"must be > 0, got {tolerance_pp}")
    if junit_xml is not None:
        file_target(Path(junit_xml), "--junit-xml", ours=JUNIT_SIGNATURE)
    start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="screwbench-check-"))
    try:
        jobs = _recorded_jobs(content, overrides or [], tmp)
        with warnings.catch_warnings():  # the recording showed them; overrides are checked
            warnings.simplefilter("ignore", ScrewConstraintWarning)
            try:
                fingerprints = validate_jobs(tmp, jobs)
            except ScenarioFileError as exc:  # name what the user gave, not our temp file
                keys = {o.partition("=")[0].strip() for o in overrides or []}
                where = "--set" if exc.param.split("[")[0] in keys else f"{path}: runs"
                raise ConfigError(f"{where}: {exc.param}", exc.problem) from None
        rows = _run_in_temp(tmp, jobs, workers, monitor, fingerprints)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    points = [_compare_point(p, rows, tolerance_pp) for p in content["points"]]
    notes = _changes(content, fingerprints)
    result = CheckResult(points=points, wall_time_s=time.perf_counter() - start, notes=notes)
    if junit_xml is not None:
        write_junit(result, Path(junit_xml))
    return result


def _recorded_jobs(content: dict[str, Any], overrides: list[str], folder: Path) -> list[Job]:
    """One job per recorded run: its resolved scenario written to `folder`, plus `overrides`
    (validated here like `--set`, before anything runs)."""
    jobs = []
    for name, run in content["runs"].items():
        tree = copy.deepcopy(run["scenario"])
        for assignment in overrides:
            apply_override(tree, assignment)
        file = folder / f"{name}.yaml"
        file.write_text(yaml.safe_dump(tree, sort_keys=False))
        jobs.append(Job(name, (), scenario=str(file)))
    return jobs


def _compare_point(recorded: dict, rows: dict[str, dict], tolerance_pp: float | None):
    stats = ratio_stats(
        [rows[n] for n in recorded["linear_runs"]], [rows[n] for n in recorded["screw_runs"]]
    )
    tol = tolerance_pp or recorded["tolerance_pp"]
    base, now = recorded["mean_pct"], stats["mean_pct"]
    problems = []
    if base is not None and now is not None and abs(now - base) > tol:
        problems.append(
            f"R'_Fz moved {now - base:+.2f} pp ({base:.2f} -> {now:.2f} %), "
            f"beyond the {tol:.2f} pp tolerance"
        )
    if base is None:
        problems.append(f"no R'_Fz in the baseline ({recorded.get('reason')})")
    if stats["reason"] or now is None:
        problems.append(f"not valid now ({stats['reason']})")
    reason = f"{recorded['point']}: " + "; ".join(problems) if problems else ""
    return PointResult(
        point=recorded["point"],
        r_over_h=recorded["r_over_h"],
        baseline_pct=base,
        now_pct=now,
        theory_pct=recorded["theory_pct"],
        tolerance_pp=tol,
        reason=reason,
    )


def _changes(content: dict[str, Any], now: dict[str, dict[str, str]]) -> list[str]:
    """What differs from the recorded runs' fingerprints (for the record, not a failure)."""
    from screwbench.provenance import what_changed

    found = {what_changed(content["runs"][n]["fingerprint"], fp) for n, fp in now.items()}
    return sorted(f for f in found if f)


def write_junit(result: CheckResult, path: Path) -> None:
    """A JUnit XML file (one testcase per grid point) that CI systems display as they are."""
    import xml.etree.ElementTree as ET

    failures = sum(not p.passed for p in result.points)
    suites = ET.Element("testsuites")
    suite = ET.SubElement(
        suites,
        "testsuite",
        name=JUNIT_SUITE,
        tests=str(len(result.points)),
        failures=str(failures),
        errors="0",
        time=f"{result.wall_time_s:.1f}",
    )
    for p in result.points:
        case = ET.SubElement(suite, "testcase", classname="screwbench.check", name=p.point)
        if not p.passed:
            failure = ET.SubElement(case, "failure", message=p.reason, type="RegressionError")
            failure.text = (
                f"baseline {p.baseline_pct} %, now {p.now_pct} %, Eq. 9 {p.theory_pct:.2f} %, "
                f"tolerance {p.tolerance_pp:.2f} pp"
            )
        else:
            out = ET.SubElement(case, "system-out")
            out.text = f"R'_Fz {p.now_pct:.2f} % (baseline {p.baseline_pct:.2f} %)"
    write_file(path, ET.tostring(suites, encoding="unicode", xml_declaration=True))


def _checksum(content: dict[str, Any]) -> str:
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def _version() -> str:
    from screwbench import __version__

    return __version__
