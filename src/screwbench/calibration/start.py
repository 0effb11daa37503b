"""Where the fit starts: each key at the scenario's value moved inside its bounds (`start_of`),
the hole's tilt azimuth where the measured moment points (`azimuth_start`), a sensor bias
where the logs' free-space readings put it (`bias_start`).

A least squares started 90 deg or more away from the azimuth stops in another local minimum
(measured: started at 0 deg for a hidden 40 deg, it ended at 96 deg with a 2 N force bias
making up the difference), and a tilt of 0 touches nothing: a fit started there sees no
gradient.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import cast

import numpy as np

from screwbench.calibration.evaluator import Evaluator
from screwbench.calibration.keys import FitKey
from screwbench.json_types import JsonObject, as_float

AZIMUTH = "misalignment.hole_tilt_azimuth_deg"
# A sensor bias key's channel in a bin's row (fx, fy, fz, mx, my, mz; `residual.CHANNELS`).
BIAS_CHANNEL_OFFSET = {"sensor.bias_n": 0, "sensor.bias_nm": 3}
# A fitted key set to zero whose scenario draws it starts at its drawn range's middle.
_DRAWN_START = {"misalignment.hole_tilt_deg": "draw_tilt_deg"}
START_INSIDE = 0.05  # a start on a bound is moved this fraction of the bounds inside
# Below this mean moment (N m per bin) the measured (mx, my) points nowhere.
MOMENT_FLOOR_NM = 0.01


def start_of(key: FitKey, tree: JsonObject) -> FitKey:
    """`key` with its start: the scenario's value (`tree`: with the user's `--set`), its drawn
    range's middle if it is zero and drawn (`_DRAWN_START`), `START_INSIDE` of the bounds
    inside them."""
    initial = key.initial
    misalignment = tree.get("misalignment")
    drawn = None
    if isinstance(misalignment, dict):
        drawn = misalignment.get(_DRAWN_START.get(key.name, ""))
    if initial == 0.0 and isinstance(drawn, list) and drawn:
        low, high = (as_float(v, key.name) for v in drawn[:2])
        initial = 0.5 * (low + high)
    margin = START_INSIDE * key.span
    initial = min(max(initial, key.lo + margin), key.hi - margin)
    return dataclasses.replace(key, initial=initial)


def moment_angle_deg(bins: Sequence[np.ndarray]) -> float | None:
    """The direction of the moment (mx, my) summed over every log's bins (deg), or None if
    it is too small to point anywhere (`MOMENT_FLOOR_NM`). A tilted bore bears on the peg at
    its tip and at the mouth: the couple's axis turns with the tilt's azimuth."""
    moment = np.concatenate([b[:, 3:5] for b in bins])
    total = moment.sum(axis=0)
    if np.linalg.norm(total) < MOMENT_FLOOR_NM * len(moment):
        return None
    return float(np.degrees(np.arctan2(total[1], total[0])))


def azimuth_start(
    keys: list[FitKey],
    evaluate: Evaluator,
    measured: list[np.ndarray],
    progress: Callable[[str], None] | None,
) -> list[FitKey]:
    """`keys` with the azimuth (if fitted) started where the tilt's moment points as measured
    (`moment_angle_deg`: it turns with the azimuth, one for one); two runs per log (the start
    and the start + 90 deg) give its offset and sense."""
    index = next((i for i, k in enumerate(keys) if k.name == AZIMUTH), None)
    wanted = moment_angle_deg(measured)
    if index is None or wanted is None:
        return keys
    start = np.array([k.initial for k in keys])
    quarter = start.copy()
    up = start[index] + 90.0 <= keys[index].hi
    quarter[index] = start[index] + 90.0 if up else start[index] - 90.0
    sims = evaluate([start, quarter])
    at_start, at_quarter = moment_angle_deg(sims[0]), moment_angle_deg(sims[1])
    if at_start is None or at_quarter is None:
        return keys
    sense = np.sign(wrap_deg(at_quarter - at_start) * (quarter[index] - start[index])) or 1.0
    azimuth = wrap_deg(start[index] + sense * wrap_deg(wanted - at_start))
    k = keys[index]
    for turn in (0.0, 360.0, -360.0):  # the same direction inside bounds such as 0:360
        if k.lo <= azimuth + turn <= k.hi:
            azimuth += turn
            break
    azimuth = min(max(azimuth, k.lo), k.hi)
    if progress is not None:
        progress(f"{AZIMUTH} starts at {azimuth:.1f} deg (the direction of the measured moment)")
    return [*keys[:index], dataclasses.replace(k, initial=azimuth), *keys[index + 1 :]]


def bias_start(
    keys: list[FitKey],
    evaluate: Evaluator,
    measured: list[np.ndarray],
    has_free_space: Sequence[bool],
    A_tool_raw: np.ndarray,
    progress: Callable[[str], None] | None,
    at: Sequence[float] | None = None,
) -> tuple[list[FitKey], list[bool]]:
    """`keys` with the fitted sensor biases (`sensor.bias_n[i]`, `sensor.bias_nm[i]`: offsets of
    the raw channels, site frame) started where the logs' free-space readings put them: their
    values at `at` plus the least squares of ``A db = d``, d the mean over the logs of the
    measured minus the simulated free-space bin (`has_free_space`: whether a log's first bin
    row is one, `residual.free_space_span`) and A the biases' columns of `A_tool_raw`
    (`cell.sensor.raw_to_tool`: a raw force bias shows with its sign flipped and as a moment
    about the tip). Before contact the reading is the bias and the carried tool's load, which
    the tare removes in both, and no fitted key but a bias moves it (the peg touches nothing;
    Eq. 41 in z bounds only a push past F_ref) unless another `sensor.` key is fitted (the
    tare's mass error): then nothing is started. One run per log at `at` (default the start;
    fit.py gives the azimuth start's first point, whose runs are cached).

    Returns:
        The keys, and per key whether it was started so: the coarse stage holds it there
        (`solve.STAGES`, with what was measured: free there, the coarse stage took a 0.49 N
        start to 2.7 N). A start the bounds cut is not held: it is put `START_INSIDE` of them
        inside, with a warning.
    """
    biases = [i for i, k in enumerate(keys) if k.key in BIAS_CHANNEL_OFFSET and k.index is not None]
    tare = [k for k in keys if k.key.startswith("sensor.") and k.key not in BIAS_CHANNEL_OFFSET]
    with_free = [j for j, f in enumerate(has_free_space) if f]
    held = [False] * len(keys)
    if not biases or not with_free or tare:
        return keys, held
    point = np.array([k.initial for k in keys] if at is None else at, dtype=float)
    (sims,) = evaluate([point])
    difference = np.mean([measured[j][0] - sims[j][0] for j in with_free], axis=0)
    channels = [BIAS_CHANNEL_OFFSET[keys[i].key] + cast(int, keys[i].index) for i in biases]
    shift = np.linalg.lstsq(A_tool_raw[:, channels], difference, rcond=None)[0]
    keys = list(keys)
    for i, db in zip(biases, shift, strict=True):
        k = keys[i]
        wanted = float(point[i] + db)
        margin = START_INSIDE * k.span
        value = min(max(wanted, k.lo + margin), k.hi - margin)
        held[i] = value == wanted
        keys[i] = dataclasses.replace(k, initial=value)
        if progress is None:
            continue
        if held[i]:
            progress(f"{k.name} starts at {value:.4g} (the logs' free-space reading)")
        else:
            progress(
                f"warning: the logs' free-space reading puts {k.name} at {wanted:.4g}, outside "
                f"its bounds {k.lo:g}:{k.hi:g}: it starts at {value:.4g} (widen --fit "
                f"{k.name}=LO:HI)"
            )
    return keys, held


def wrap_deg(angle_deg: float) -> float:
    """`angle_deg` in [-180, 180)."""
    return float((angle_deg + 180.0) % 360.0 - 180.0)
