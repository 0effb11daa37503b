"""The `calibrated:` section a calibration writes (`screwbench calibrate`, docs/calibration.md):
the fitted keys, their values and covariance; with `draw: true` every run draws the keys from
that normal distribution (its own stream of `run.seed`, clipped to the fit's bounds), so a
sweep's repeats carry the fit's uncertainty into its bands.

    calibrated:
      keys: [cell.friction, misalignment.hole_tilt_deg, sensor.bias_n[2]]
      value: [0.152, 0.31, 0.42]
      covariance: [[...], [...], [...]]
      bounds: [[0.02, 0.8], [0, 2], [-3, 3]]
      draw: true
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from screwbench.errors import ConfigError

SECTION = "calibrated"
_STREAM = 0xCA11B  # the draw's stream of run.seed (the fixture and the sensor draw their own)
# A scenario key in its file unit, or one component of a vector key: `sensor.bias_n[2]`.
KEY_PATTERN = re.compile(r"^([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\[(\d)\])?$")


def apply_calibrated(tree: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """The scenario tree without its `calibrated:` section, with the section's draw applied,
    and a note of what was drawn (none without the section or with `draw: false`).

    Raises:
        ConfigError: a malformed section (naming `calibrated.<field>`).
    """
    if SECTION not in tree:
        return tree, []
    tree = dict(tree)
    section = tree.pop(SECTION)
    if not isinstance(section, dict):
        raise ConfigError(SECTION, "must be a mapping (keys, value, covariance, bounds, draw)")
    unknown = set(section) - {"keys", "value", "covariance", "bounds", "draw"}
    if unknown:
        raise ConfigError(f"{SECTION}.{sorted(unknown)[0]}", "unknown field")
    keys = section.get("keys") or []
    if not isinstance(keys, list) or not all(
        isinstance(k, str) and KEY_PATTERN.match(k) for k in keys
    ):
        raise ConfigError(f"{SECTION}.keys", "must be a list of scenario keys (key or key[i])")
    n = len(keys)
    value = _array(section.get("value", []), (n,), "value")
    covariance = _array(section.get("covariance", [[0.0] * n] * n), (n, n), "covariance")
    bounds = _array(section.get("bounds", [[-np.inf, np.inf]] * n), (n, 2), "bounds")
    draw = section.get("draw", False)
    if not isinstance(draw, bool):
        raise ConfigError(f"{SECTION}.draw", f"must be true or false, got {draw!r}")
    if not draw or n == 0:
        return tree, []
    if not np.allclose(covariance, covariance.T) or np.linalg.eigvalsh(
        covariance
    ).min() < -1e-12 * (1.0 + np.abs(covariance).max()):
        raise ConfigError(f"{SECTION}.covariance", "must be symmetric positive semi-definite")
    seed = (tree.get("run") or {}).get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("run.seed", f"must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([seed, _STREAM])
    drawn = rng.multivariate_normal(value, covariance, method="eigh")
    drawn = np.clip(drawn, bounds[:, 0], bounds[:, 1])
    for key, v in zip(keys, drawn, strict=True):
        _set(tree, key, float(v))
    shown = ", ".join(f"{k} {v:.6g}" for k, v in zip(keys, drawn, strict=True))
    return tree, [f"calibrated: drew {shown} (run.seed {seed})"]


def _array(raw: Any, shape: tuple[int, ...], field: str) -> np.ndarray:
    try:
        array = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        array = np.zeros(0)
    if array.shape != shape or np.isnan(array).any():
        raise ConfigError(f"{SECTION}.{field}", f"must be numbers of shape {shape}")
    return array


def _set(tree: dict[str, Any], key: str, value: float) -> None:
    match = KEY_PATTERN.match(key)
    assert match is not None
    parts, index = match.group(1).split("."), match.group(2)
    node = tree
    for part in parts[:-1]:
        child = node.get(part)
        node[part] = child = dict(child) if isinstance(child, dict) else {}
        node = child
    if index is None:
        node[parts[-1]] = value
        return
    vector = node.get(parts[-1])
    if not isinstance(vector, list | tuple) or int(index) >= len(vector):
        raise ConfigError(f"{SECTION}.keys", f"{key}: the scenario gives no such component")
    vector = list(vector)
    vector[int(index)] = value
    node[parts[-1]] = vector
