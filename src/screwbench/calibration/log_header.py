"""A measured log's header (`find_header`, `check_header`): finding it (the CSV's `#` lines, a
side file `<stem>.yaml`, a run folder's summary.json), loading its YAML and checking its keys;
and writing its controller's values back as override text (`yaml_value`). The header's format
is `logs`' module docstring.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import yaml

from screwbench.calibration.log_table import MeasuredLogError
from screwbench.errors import did_you_mean
from screwbench.json_types import JsonObject
from screwbench.scenario.yaml_io import DuplicateKeyError, load_yaml

HEADER_KEYS = ("frame", "controller", "label", "notes")
FRAMES = ("tool",)

_NO_HEADER = (
    "no header: give the strategy in '# controller:' lines, a side file {stem}.yaml, or a "
    "summary.json beside it"
)
_WRONG_FRAME = (
    "frame {frame!r} is not supported: the wrench must be the environment's wrench on the peg "
    "in the tool frame (origin at the nominal peg tip, z the insertion direction, moments about "
    "the tip, friction against insertion giving fz < 0); convert it and give 'frame: tool'"
)


def find_header(path: Path, comments: str | None) -> tuple[Any, Path, str]:
    """Find and load a log's header, the first of (`logs`' module docstring): the CSV's
    leading `#` lines, the side file `<stem>.yaml`, the summary.json beside the log.

    Args:
        path: the log file.
        comments: the YAML text of the CSV's leading `#` lines, None if it has none (or the
            log is Parquet).

    Returns:
        The header data (as loaded, not yet checked), the file it came from and the default
        label (the log's stem, or the run folder's name for a summary.json header).

    Raises:
        MeasuredLogError: no header, or one that cannot be read or parsed.
    """
    if comments is not None:
        return _load_header(comments, path), path, path.stem
    side = path.with_suffix(".yaml")
    if side.is_file():
        try:
            text = side.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            problem = getattr(exc, "strerror", None) or "not UTF-8 text"
            raise MeasuredLogError(side, "file", f"cannot be read ({problem})") from None
        return _load_header(text, side), side, path.stem
    summary = path.parent / "summary.json"
    if summary.is_file():
        return _header_of_summary(summary), summary, path.resolve().parent.name
    raise MeasuredLogError(path, "header", _NO_HEADER.format(stem=path.stem))


def _load_header(text: str, source: Path) -> Any:
    try:
        return load_yaml(text)
    except DuplicateKeyError as exc:
        raise MeasuredLogError(
            source,
            f"header key {exc.path}",
            f"given twice (lines {exc.first_line} and {exc.second_line})",
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"header line {mark.line + 1}" if mark is not None else "header"
        problem = getattr(exc, "problem", None) or "cannot be parsed"
        raise MeasuredLogError(source, where, f"not valid YAML ({problem})") from None


def _header_of_summary(summary: Path) -> JsonObject:
    """A run folder's header: its scenario's controller, in the tool frame."""
    try:
        content = json.loads(summary.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MeasuredLogError(summary, "file", f"not a readable JSON file ({exc})") from None
    scenario = content.get("scenario") if isinstance(content, dict) else None
    controller = scenario.get("controller") if isinstance(scenario, dict) else None
    if not isinstance(controller, dict):
        raise MeasuredLogError(
            summary, "scenario.controller", "missing: not a screwbench run's summary.json"
        )
    return {"frame": "tool", "controller": controller}


def check_header(header: Any, source: Path, label: str) -> tuple[JsonObject, str]:
    """Check a header's keys (`HEADER_KEYS`, `frame` one of `FRAMES`, `controller` a mapping
    with a `strategy`, `label` text).

    Args:
        header: the header data, as `find_header` loaded it.
        source: the file it came from (named by the errors).
        label: the default label, used when the header gives none.

    Returns:
        The controller mapping (a copy, in order) and the label.

    Raises:
        MeasuredLogError: for the first key that is wrong.
    """
    if not isinstance(header, dict):
        raise MeasuredLogError(
            source, "header", f"must be a mapping of {', '.join(HEADER_KEYS)} (YAML)"
        )
    for key in header:
        if key not in HEADER_KEYS:
            guess = did_you_mean(str(key), HEADER_KEYS)
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise MeasuredLogError(
                source,
                f"header key {key}",
                f"unknown header key {key!r}{hint} (must be one of {', '.join(HEADER_KEYS)})",
            )
    frame = header.get("frame", "tool")
    if frame not in FRAMES:
        raise MeasuredLogError(source, "header key frame", _WRONG_FRAME.format(frame=frame))
    controller = header.get("controller")
    if not isinstance(controller, dict):
        problem = "missing" if controller is None else "must be a mapping"
        raise MeasuredLogError(
            source,
            "header key controller",
            f"{problem}: the strategy and its parameters as scenario keys "
            "(controller: {strategy: screw, r_over_h: 1.0})",
        )
    for key in controller:
        if not isinstance(key, str):
            raise MeasuredLogError(source, f"header key controller.{key}", "must be a name")
    strategy = controller.get("strategy")
    if not isinstance(strategy, str) or not strategy:
        problem = "missing" if strategy is None else "must be the strategy's name"
        raise MeasuredLogError(source, "header key controller.strategy", problem)
    if "label" in header:
        label = header["label"]
        if not isinstance(label, str) or not label.strip():
            raise MeasuredLogError(source, "header key label", f"must be text, got {label!r}")
    return dict(controller), label


def yaml_value(value: Any) -> str:
    """Write a header value as an override's YAML text.

    Args:
        value: a value of the header's controller (as YAML loaded it).

    Returns:
        Its plain YAML text (`null`, `true`, a number, a flow list or mapping); for text, a list
        or a mapping whose plain text does not read back as `value`, its JSON (JSON is YAML: a
        quoted string reads back).
    """
    text = _plain(value)
    if isinstance(value, str | list | dict):
        try:
            same = load_yaml(text) == value
        except yaml.YAMLError:
            same = False
        if not same:
            return json.dumps(value, default=str)  # (JSON is YAML: a quoted string reads back)
    return text


def _plain(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else ".inf" if value > 0 else "-.inf"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_plain(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_plain(v)}" for k, v in value.items()) + "}"
    return str(value)
