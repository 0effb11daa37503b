"""`screwbench check`: re-run what a baseline recorded (`regression.baseline`) and say whether a
change moved R'_Fz or the forces at any grid point, each seed against itself (`check_baseline`,
a `CheckResult`), with a JUnit XML report CI systems show as they are (`write_junit`)."""

from __future__ import annotations

import copy
import shutil
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from screwbench.errors import (
    EXIT_ENGINE_CHANGED,
    EXIT_FAILED,
    EXIT_OK,
    ConfigError,
    ScenarioFileError,
    ScrewConstraintWarning,
)
from screwbench.jobs.job import Job
from screwbench.jobs.runner import validate_jobs
from screwbench.outputs.folders import file_target, write_file
from screwbench.provenance import engine_change, what_changed
from screwbench.regression.baseline import load_baseline, ratio_stats, run_in_temp, usable_fz
from screwbench.regression.baseline_schema import tolerance
from screwbench.scenario import apply_override

SEED_PP = "seed R' pp"  # a table header: the largest move of a seed's R'_Fz
JUNIT_SUITE = "screwbench check"  # the test suite's name in a JUnit file we write
JUNIT_SIGNATURE = r"<\?xml [^>]*\?>\n<testsuites><testsuite name=\"screwbench check\""


@dataclass(frozen=True, kw_only=True)
class Move:
    """The largest move of one quantity over a point's seeds: signed, and the seed it was at
    (`baseline` and `now` that seed's values)."""

    value: float
    seed: int
    baseline: float
    now: float


@dataclass(frozen=True, kw_only=True)
class PointResult:
    """One grid point of a check: R'_Fz and the mean F_z (linear, screw), at the baseline and
    now, and the largest per-seed moves the tolerances bound (`regression.baseline`)."""

    point: str
    r_over_h: float
    baseline_pct: float | None
    now_pct: float | None
    theory_pct: float
    tolerance_pp: float
    tolerance_pct: float
    linear_fz_n: tuple[float | None, float | None] = (None, None)  # (baseline, now)
    screw_fz_n: tuple[float | None, float | None] = (None, None)
    ratio_move_pp: Move | None = None  # the largest move of a seed's paired R'_Fz, pp
    linear_move_pct: Move | None = None  # the largest move of a seed's linear F_z, %
    screw_move_pct: Move | None = None
    reason: str = ""  # why it failed, when it did

    @property
    def diff_pp(self) -> float | None:
        """The move of the mean R'_Fz (for the reader; the tolerance bounds each seed's)."""
        if self.baseline_pct is None or self.now_pct is None:
            return None
        return self.now_pct - self.baseline_pct

    @property
    def passed(self) -> bool:
        return not self.reason


@dataclass(frozen=True, kw_only=True)
class CheckResult:
    """What `check_baseline` found. `exit_code`: 0 every point within tolerance, 1 a point
    moved or is not valid, `EXIT_ENGINE_CHANGED` (3) the baseline was recorded with another
    physics engine (`engine_change` says which: "MuJoCo 4.0.1 -> 4.1.0"): found before
    anything runs, so `points` is empty; record the baseline again."""

    points: list[PointResult]
    wall_time_s: float
    tolerance_pct: float
    tolerance_pp: float
    tolerance_source: str = "the baseline's"  # or "--tolerance-pct", ...: what set them
    notes: list[str] = field(default_factory=list)
    engine_change: str | None = None

    @property
    def passed(self) -> bool:
        return not self.engine_change and all(p.passed for p in self.points)

    @property
    def exit_code(self) -> int:
        if self.engine_change:
            return EXIT_ENGINE_CHANGED
        return EXIT_OK if self.passed else EXIT_FAILED

    def tolerances(self) -> str:
        """Which tolerances the check used, in words."""
        return (
            f"tolerance ({self.tolerance_source}): each seed's F_z within "
            f"{self.tolerance_pct:g} % of its baseline value, its paired R'_Fz within "
            f"{self.tolerance_pp:g} pp"
        )

    def table(self) -> str:
        """The check as one text table: per point R'_Fz (baseline, now, Eq. 9's) and the
        largest per-seed moves of R'_Fz (pp) and of the linear and screw F_z (%)."""
        width = max([len("grid point"), *(len(p.point) for p in self.points)])
        head = (
            f"{'grid point':<{width}} {'baseline %':>10} {'now %':>7} {'Eq. 9 %':>7} "
            f"{SEED_PP:>10} {'linear F_z N':>12} {'seed lin %':>10} {'screw F_z N':>11} "
            f"{'seed scr %':>10}  result"
        )
        lines = [self.tolerances(), head, "-" * len(head)]
        for p in self.points:
            lines.append(
                f"{p.point:<{width}} {_f(p.baseline_pct, '10.2f')} {_f(p.now_pct, '7.2f')} "
                f"{p.theory_pct:>7.2f} {_f(_v(p.ratio_move_pp), '+10.2f')} "
                f"{_f(p.linear_fz_n[1], '12.3f')} {_f(_v(p.linear_move_pct), '+10.2f')} "
                f"{_f(p.screw_fz_n[1], '11.3f')} {_f(_v(p.screw_move_pct), '+10.2f')}  "
                + ("pass" if p.passed else "FAIL")
            )
        lines.append("(seed ...: the largest move of one seed against itself in the baseline)")
        return "\n".join(lines)


def _v(move: Move | None) -> float | None:
    return None if move is None else move.value


def _n(value: float | None, spec: str) -> str:
    """A number for a message, or "n/a" (never "None")."""
    return "n/a" if value is None else format(value, spec)


def _f(value: float | None, spec: str) -> str:
    width = int("".join(c for c in spec.split(".")[0] if c.isdigit()) or 0)
    return format(value, spec) if value is not None else "-".rjust(width)


# --- checking ----------------------------------------------------------------------------


def check_baseline(
    path: str | Path,
    overrides: list[str] | None = None,
    *,
    tolerance_pct: float | None = None,
    tolerance_pp: float | None = None,
    junit_xml: str | Path | None = None,
    workers: int | None = None,
    monitor=None,
) -> CheckResult:
    """Re-run what the baseline recorded (plus `overrides`) and compare every grid point, seed
    by seed (`regression.baseline`'s tolerances; `tolerance_pct` and `tolerance_pp` replace the
    baseline's).

    Raises:
        BaselineError, ConfigError: bad input (before anything runs or is written).
    """
    content = load_baseline(path)
    pct, pp = content["tolerance_pct"], content["tolerance_pp"]
    given: list[str] = []
    if tolerance_pct is not None:
        pct, given = tolerance(tolerance_pct, "--tolerance-pct"), [*given, "--tolerance-pct"]
    if tolerance_pp is not None:
        pp, given = tolerance(tolerance_pp, "--tolerance-pp"), [*given, "--tolerance-pp"]
    source = " and ".join(given) + (", the other the baseline's" if len(given) == 1 else "")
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
        engine = _engine_change(content, fingerprints)
        rows = {} if engine else run_in_temp(tmp, jobs, workers, monitor, fingerprints)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    points = (
        [] if engine else [_compare_point(p, content, rows, pct, pp) for p in content["points"]]
    )
    result = CheckResult(
        points=points,
        wall_time_s=time.perf_counter() - start,
        tolerance_pct=pct,
        tolerance_pp=pp,
        tolerance_source=source or "the baseline's",
        notes=_changes(content, fingerprints),
        engine_change=engine,
    )
    if junit_xml is not None:
        write_junit(result, Path(junit_xml))
    return result


def _recorded_jobs(content: dict[str, Any], overrides: list[str], folder: Path) -> list[Job]:
    """One job per recorded run: its resolved scenario written to `folder`, plus `overrides`
    (validated here like `--set`, before anything runs). The names were checked to be file
    names (`baseline_schema`): nothing is written outside `folder`."""
    jobs = []
    for name, run in content["runs"].items():
        tree = copy.deepcopy(run["scenario"])
        for assignment in overrides:
            apply_override(tree, assignment)
        file = folder / f"{name}.yaml"
        file.write_text(yaml.safe_dump(tree, sort_keys=False))
        jobs.append(Job(name, (), scenario=str(file)))
    return jobs


def _compare_point(
    recorded: dict, content: dict[str, Any], rows: dict[str, dict], pct: float, pp: float
) -> PointResult:
    """One point, seed by seed: each seed's linear and screw F_z against its baseline value
    (% of it) and its paired R'_Fz = screw / linear (pp)."""
    runs = content["runs"]
    linear, screw = recorded["linear_runs"], recorded["screw_runs"]
    stats = ratio_stats([rows[n] for n in linear], [rows[n] for n in screw])
    lin_moves: list[Move] = []
    scr_moves: list[Move] = []
    ratio_moves: list[Move] = []
    invalid: list[str] = []
    for lin, scr in zip(linear, screw, strict=True):
        seed = int(runs[lin]["scenario"]["run"]["seed"])
        was = (runs[lin]["fz_window_n"], runs[scr]["fz_window_n"])
        now = (usable_fz(rows[lin]), usable_fz(rows[scr]))
        for name, value in zip((lin, scr), now, strict=True):
            if value is None:
                invalid.append(f"{name}: {rows[name].get('warnings') or rows[name].get('reason')}")
        for moves, w, n in ((lin_moves, was[0], now[0]), (scr_moves, was[1], now[1])):
            if n is not None:
                moves.append(Move(value=100 * (n / w - 1), seed=seed, baseline=w, now=n))
        if None not in now and now[0]:
            r_was, r_now = 100 * was[1] / was[0], 100 * now[1] / now[0]  # type: ignore[operator]
            ratio_moves.append(Move(value=r_now - r_was, seed=seed, baseline=r_was, now=r_now))
    worst = {
        k: max(m, key=lambda x: abs(x.value)) if m else None
        for k, m in (("ratio", ratio_moves), ("linear", lin_moves), ("screw", scr_moves))
    }
    problems = []
    if (r := worst["ratio"]) is not None and abs(r.value) > pp:
        problems.append(
            f"R'_Fz moved {r.value:+.2f} pp at seed {r.seed} ({r.baseline:.2f} -> {r.now:.2f} %), "
            f"beyond the {pp:g} pp tolerance"
        )
    for which in ("linear", "screw"):
        if (m := worst[which]) is not None and abs(m.value) > pct:
            problems.append(
                f"{which} F_z moved {m.value:+.2f} % at seed {m.seed} ({m.baseline:.3f} -> "
                f"{m.now:.3f} N), beyond the {pct:g} % tolerance"
            )
    if invalid:
        problems.append(f"not valid now ({'; '.join(dict.fromkeys(invalid))})")
    return PointResult(
        point=recorded["point"],
        r_over_h=recorded["r_over_h"],
        baseline_pct=recorded["mean_pct"],
        now_pct=stats["mean_pct"],
        theory_pct=recorded["theory_pct"],
        tolerance_pp=pp,
        tolerance_pct=pct,
        linear_fz_n=(recorded["linear_fz_n"], stats["linear_fz_n"]),
        screw_fz_n=(recorded["screw_fz_n"], stats["screw_fz_n"]),
        ratio_move_pp=worst["ratio"],
        linear_move_pct=worst["linear"],
        screw_move_pct=worst["screw"],
        reason=f"{recorded['point']}: " + "; ".join(problems) if problems else "",
    )


def _changes(content: dict[str, Any], now: dict[str, dict[str, str]]) -> list[str]:
    """What differs from the recorded runs' fingerprints (for the record, not a failure)."""
    found = {what_changed(content["runs"][n]["fingerprint"], fp) for n, fp in now.items()}
    return sorted(f for f in found if f)


def _engine_change(content: dict[str, Any], now: dict[str, dict[str, str]]) -> str | None:
    """How the physics engine differs from the one the baseline was recorded with, or None."""
    for name, fp in now.items():
        stored = content["runs"][name]["fingerprint"].get("engine", "")
        if change := engine_change(stored, fp.get("engine", "")):
            return change
    return None


def write_junit(result: CheckResult, path: Path) -> None:
    """A JUnit XML file (one testcase per grid point) that CI systems display as they are."""
    import xml.etree.ElementTree as ET

    failures = sum(not p.passed for p in result.points)
    suites = ET.Element("testsuites")
    suite = ET.SubElement(
        suites,
        "testsuite",
        name=JUNIT_SUITE,
        tests=str(len(result.points) + bool(result.engine_change)),
        failures=str(failures),
        errors=str(int(bool(result.engine_change))),
        time=f"{result.wall_time_s:.1f}",
    )
    for p in result.points:
        case = ET.SubElement(suite, "testcase", classname="screwbench.check", name=p.point)
        numbers = (
            f"R'_Fz baseline {_n(p.baseline_pct, '.2f')} %, now {_n(p.now_pct, '.2f')} %, "
            f"Eq. 9 {p.theory_pct:.2f} %; mean linear F_z {_n(p.linear_fz_n[0], '.3f')} -> "
            f"{_n(p.linear_fz_n[1], '.3f')} N, screw F_z {_n(p.screw_fz_n[0], '.3f')} -> "
            f"{_n(p.screw_fz_n[1], '.3f')} N; the largest move of a seed: R'_Fz "
            f"{_n(_v(p.ratio_move_pp), '+.2f')} pp, linear F_z {_n(_v(p.linear_move_pct), '+.2f')} "
            f"%, screw F_z {_n(_v(p.screw_move_pct), '+.2f')} %; {result.tolerances()}"
        )
        if not p.passed:
            failure = ET.SubElement(case, "failure", message=p.reason, type="RegressionError")
            failure.text = numbers
        else:
            ET.SubElement(case, "system-out").text = numbers
    if result.engine_change:  # an error, not a pass: the numbers come from two engines
        message = f"the baseline was recorded with another physics engine: {result.engine_change}"
        case = ET.SubElement(suite, "testcase", classname="screwbench.check", name="engine")
        ET.SubElement(case, "error", message=message, type="EngineChangedError").text = (
            "record the baseline again with this engine (screwbench baseline ...), or install "
            "the versions it names (pip install -c constraints.txt)"
        )
    write_file(path, ET.tostring(suites, encoding="unicode", xml_declaration=True))
