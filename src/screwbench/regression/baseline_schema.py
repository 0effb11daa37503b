"""The schema of a baseline file (`regression.baseline`), checked as a whole before `check` writes
or simulates anything (`validate_content`): a checksum proves a file unedited, not sound (it is
a plain sha256 anyone can recompute), so a forged or damaged baseline is bad input naming the
key and its problem, never a traceback, a file outside the check's temp folder, or a pass.
"""

from __future__ import annotations

import math
import re
from typing import Any

from screwbench.errors import ConfigError
from screwbench.scenario.conversion import shown

# A run's name is a folder and a file name of the check's temp folder: no '/', '\', no leading
# '.', so neither '..' nor a hidden or absolute path (grid names: "r_over_h=1_rep0").
RUN_NAME = re.compile(r"[A-Za-z0-9_=+-][A-Za-z0-9_.=,+-]{0,199}")
POINT_NUMBERS = ("r_over_h", "mean_pct", "theory_pct", "linear_fz_n", "screw_fz_n")


class BaselineError(ConfigError):
    """A baseline file that cannot be used (missing, malformed, edited, incompatible)."""


def finite(value: Any) -> bool:
    """A number (not a bool) that is finite."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


MAX_TOLERANCE = 100.0  # % of a force, or pp of R'_Fz: beyond it a check can never fail


def tolerance(value: Any, where: str) -> float:
    """`value` as a tolerance: a finite number in (0, `MAX_TOLERANCE`].

    Raises:
        ConfigError: not one (naming `where`, a flag or a baseline key).
    """
    if not finite(value) or not 0 < value <= MAX_TOLERANCE:
        raise ConfigError(
            where,
            f"must be a number > 0 and <= {MAX_TOLERANCE:g} (a check that cannot fail checks "
            f"nothing), got {shown(value)}",
        )
    return float(value)


def validate_content(content: dict[str, Any], path: str) -> None:
    """Check a baseline's whole structure: its tolerances, runs and points.

    Raises:
        BaselineError: the first problem, naming `path` and the key.
    """

    def bad(key: str, problem: str) -> BaselineError:
        return BaselineError(f"{path}: {key}", problem)

    for key in ("tolerance_pct", "tolerance_pp"):
        try:
            tolerance(content.get(key), key)
        except ConfigError as exc:
            raise bad(key, exc.problem) from None
    runs = content["runs"]
    if not isinstance(runs, dict) or not runs:
        raise bad("runs", "must name at least one run")
    for name, run in runs.items():
        _check_run(name, run, bad)
    points = content["points"]
    if not isinstance(points, list) or not points:
        raise bad("points", "must list at least one grid point (a check of nothing cannot pass)")
    for i, point in enumerate(points):
        _check_point(f"points[{i}]", point, runs, bad)


def _check_run(name: Any, run: Any, bad) -> None:
    if not RUN_NAME.fullmatch(name):
        raise bad(
            f"runs.{shown(name)}",
            "not a run name: letters, digits and '_.=,+-', 1-200 of them, not starting with '.'",
        )
    if not isinstance(run, dict):
        raise bad(f"runs.{name}", f"must be a mapping, got {shown(run)}")
    scenario = run.get("scenario")
    if not isinstance(scenario, dict) or not isinstance(scenario.get("run"), dict):
        raise bad(f"runs.{name}.scenario", "must be a resolved scenario (a mapping)")
    seed = scenario["run"].get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise bad(f"runs.{name}.scenario.run.seed", f"must be an integer >= 0, got {shown(seed)}")
    print_ = run.get("fingerprint")
    if not isinstance(print_, dict) or not all(isinstance(v, str) for v in print_.values()):
        raise bad(f"runs.{name}.fingerprint", "must map its parts to text")
    fz = run.get("fz_window_n")
    if not finite(fz) or fz == 0:
        raise bad(f"runs.{name}.fz_window_n", f"must be a finite, non-zero force, got {shown(fz)}")


def _check_point(key: str, point: Any, runs: dict[str, Any], bad) -> None:
    if not isinstance(point, dict):
        raise bad(key, f"must be a mapping, got {shown(point)}")
    if not isinstance(point.get("point"), str) or not point["point"]:
        raise bad(f"{key}.point", "must be the grid point's name")
    for number in POINT_NUMBERS:
        if not finite(point.get(number)):
            raise bad(f"{key}.{number}", f"must be a finite number, got {shown(point.get(number))}")
    for which in ("linear_runs", "screw_runs"):
        names = point.get(which)
        if not isinstance(names, list) or not names:
            raise bad(f"{key}.{which}", "must list the point's runs")
        for name in names:
            if not isinstance(name, str) or name not in runs:
                raise bad(f"{key}.{which}", f"names {shown(name)}, which is not in runs")
    if len(point["linear_runs"]) != len(point["screw_runs"]):
        raise bad(key, "needs one linear run per screw run (a repeat's pair)")
    for lin, scr in zip(point["linear_runs"], point["screw_runs"], strict=True):
        seeds = [runs[n]["scenario"]["run"]["seed"] for n in (lin, scr)]
        if seeds[0] != seeds[1]:
            raise bad(key, f"pairs {lin} (seed {seeds[0]}) with {scr} (seed {seeds[1]})")
