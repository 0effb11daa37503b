"""The logs of one calibration, checked together before anything runs: each file given once
(`check_files_once`), a distinct label per log (`distinct_labels`; its runs' names are made of
it, `job_tags`), and per log its contact (`contact_of`): F_z against the insertion in contact
(the tool frame) and a contact inside the compared window (`check_contacts`).

The format is docs/calibration.md, "The measured-log format"; its "Checks" say what is refused.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from screwbench.calibration.keys import FitKey
from screwbench.calibration.log_table import MeasuredLogError
from screwbench.calibration.logs import MeasuredLog
from screwbench.calibration.residual import CONTACT_FORCE_N, departures
from screwbench.errors import ConfigError

# In contact the environment pushes the peg against the insertion (tool frame: fz_n < 0): the
# bore's friction on the contact force, the chamfer's and the bottom's normal force. A log whose
# F_z in contact averages more than this fraction of its contact force above its free-space
# reading reads the other way: its sign is flipped, or it is in another frame. CHOSEN: the
# fitted friction's lower bound (`keys.DEFAULT_FIT`). Measured on screwbench's own logs
# (`synthesize_log`, Table 5's cell, linear and screw r/h 1 and 2): -0.99 to -1.00 where they
# jam or wedge (16 mm deep at 0.25 ms, tilt 0.3 deg, mu 0.18; 9 mm, tilt 0.6 deg, mu 0.2), and
# -0.19, -0.13 and -0.08 in the light side contact before the wedge (the same to 4.3 mm).
SIGN_FRACTION = 0.02
SENSOR_KEYS = "sensor."  # keys a log without contact still measures (its free-space reading)


def check_files_once(paths: Sequence[str | Path]) -> None:
    """Refuse a log given twice (the same file by another path or a link too).

    Raises:
        ConfigError: naming `--measured` and the file.
    """
    seen: dict[Path, str] = {}
    for p in paths:
        resolved = Path(p).expanduser().resolve()
        twin = seen.get(resolved) or next(
            (s for r, s in seen.items() if _same_file(r, resolved)), None
        )
        if twin is not None:
            also = "" if str(twin) == str(p) else f" (as {twin} and {p})"
            raise ConfigError(
                "--measured",
                f"{p} is given twice{also}: give each log once (a log counted twice weighs "
                "twice in the fit)",
            )
        seen[resolved] = str(p)


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:  # (a missing file: `read_log` says so)
        return False


def distinct_labels(logs: Sequence[MeasuredLog]) -> list[MeasuredLog]:
    """The logs, those sharing a label (two `trial.csv` in different folders) labelled apart
    by the parts of their paths that differ: "trial (a)", "trial (b)"."""
    paths = [log.path.expanduser().resolve().parts for log in logs]
    labelled = list(logs)
    for label in {log.label for log in logs}:
        same = [i for i, log in enumerate(logs) if log.label == label]
        if len(same) < 2:
            continue
        parts = [paths[i] for i in same]
        head = _common(parts)
        tail = _common([p[head:][::-1] for p in parts])
        apart = ["/".join(p[head : len(p) - tail]) for p in parts]
        if not all(apart) or len(set(apart)) < len(apart):
            apart = [str(Path(*p)) for p in parts]
        for i, where in zip(same, apart, strict=True):
            labelled[i] = replace(logs[i], label=f"{label} ({where})")
    return labelled


def _common(parts: list[tuple[str, ...]]) -> int:
    """How many leading parts all of `parts` share."""
    n = 0
    while all(len(p) > n for p in parts) and len({p[n] for p in parts}) == 1:
        n += 1
    return n


def job_tags(logs: Sequence[MeasuredLog]) -> list[str]:
    """Each log's part of its runs' names: its label as a folder name (letters, digits, `.`,
    `_`, `-`), its position appended where two would be the same."""
    tags = [re.sub(r"[^A-Za-z0-9._-]+", "_", log.label).strip("._") or "log" for log in logs]
    return [f"{tag}-{i + 1}" if tags.count(tag) > 1 else tag for i, tag in enumerate(tags)]


@dataclass(frozen=True, kw_only=True)
class Contact:
    """A log's contact, read from its forces' departure from the free-space reading.

    Attributes:
        reference_n: the reading the forces depart from (fx, fy, fz; N): the free-space
            approach's, or zero for a log without one (the sensor tared).
        first_mm: the depth of the first sample in contact, or None.
        in_window: whether a sample in contact lies in the compared window.
        deepest_mm: the log's deepest depth.
        mean_fz_n: F_z less the reference, averaged over the samples in contact (NaN: none).
        mean_force_n: the force's norm less the reference, averaged likewise.
    """

    reference_n: np.ndarray
    first_mm: float | None
    in_window: bool
    deepest_mm: float
    mean_fz_n: float
    mean_force_n: float


def contact_of(
    log: MeasuredLog, free: tuple[float, float] | None, window_mm: tuple[float, float]
) -> Contact:
    """The log's contact (`residual.departures`: the force's norm more than 0.5 N or 10x the
    noise off the first samples' reading when the log has a free-space span `free`, else off
    zero)."""
    reference, touching = departures(log.wrench, at_start=free is not None)
    depth = np.maximum.accumulate(log.depth_mm)
    inside = (depth >= window_mm[0]) & (depth <= window_mm[1])
    force = log.wrench[touching, :3] - reference
    return Contact(
        reference_n=reference,
        first_mm=float(depth[int(np.argmax(touching))]) if touching.any() else None,
        in_window=bool(np.any(touching & inside)),
        deepest_mm=float(depth[-1]),
        mean_fz_n=float(force[:, 2].mean()) if len(force) else math.nan,
        mean_force_n=float(np.linalg.norm(force, axis=1).mean()) if len(force) else math.nan,
    )


def check_contacts(
    logs: Sequence[MeasuredLog],
    contacts: Sequence[Contact],
    windows_mm: Sequence[tuple[float, float]],
    keys: Sequence[FitKey],
) -> list[str]:
    """Refuse a log whose F_z in contact points along the insertion, and logs of which none
    touches in its window when a key other than the sensor's is fitted; the warnings for the
    logs without contact when others have it.

    Raises:
        MeasuredLogError: the F_z sign, naming the log; no contact in any log, naming the
            first.
    """
    for log, c in zip(logs, contacts, strict=True):
        if c.first_mm is not None and c.mean_fz_n > SIGN_FRACTION * c.mean_force_n:
            raise MeasuredLogError(
                log.path,
                "column fz_n",
                f"in contact (from {c.first_mm:g} mm) F_z averages {c.mean_fz_n:+.3g} N off "
                f"its free-space reading ({c.reference_n[2]:.3g} N), of a contact force of "
                f"{c.mean_force_n:.3g} N: the hole pushes the peg "
                "along the insertion, where friction and the bore push against it (tool frame: "
                "fz_n < 0); flip the sign of fz_n, or check the log's frame (z the insertion "
                "direction, docs/calibration.md)",
            )
    bare = [
        (log, c, w) for log, c, w in zip(logs, contacts, windows_mm, strict=True) if not c.in_window
    ]
    if not bare:
        return []
    if len(bare) == len(logs) and any(not k.name.startswith(SENSOR_KEYS) for k in keys):
        log, c, w = bare[0]
        others = f" (nor do the other {len(bare) - 1} logs)" if len(bare) > 1 else ""
        raise MeasuredLogError(
            log.path,
            "column fz_n",
            f"no contact in the window [{w[0]:g}, {w[1]:g}] mm{others}: the forces stay "
            f"within {CONTACT_FORCE_N:g} N (or 10x the noise) of the free-space reading down "
            f"to {c.deepest_mm:g} mm, the log ends before the peg touches; a log without "
            "contact can not constrain friction or the fixture: give one that reaches contact "
            "(or fit only sensor.* keys)",
        )
    return [
        f"{log.label}: no contact in its window [{w[0]:g}, {w[1]:g}] mm (the log ends at "
        f"{c.deepest_mm:g} mm, before the peg touches): it measures the sensor's zero and that "
        "the peg has not touched, not friction"
        for log, c, w in bare
    ]
