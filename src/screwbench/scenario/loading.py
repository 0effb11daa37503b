"""Loading a scenario: YAML file -> `--set` overrides -> the experiment's section class ->
`Scenario`, validated, with the reciprocation planner's hook.

This module sits above the experiments: the file's `experiment:` names an entry of
`screwbench.experiments.EXPERIMENTS`, whose `section` class reads the file's section of the
same name. Unknown keys, wrong types, unknown names and out-of-range values raise `ConfigError`
naming the key path (and the closest valid name); `load_scenario` adds the file name.
`--set key.path=value` overrides are applied to the YAML tree before validation, so they are
checked like the file itself.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from screwbench.errors import (
    ConfigError,
    ScenarioFileError,
    ScrewConstraintWarning,
    ShadowedScenarioWarning,
)
from screwbench.json_types import JsonValue
from screwbench.scenario.calibrated import apply_calibrated, parse_key, set_key
from screwbench.scenario.conversion import from_tree, shown, to_tree
from screwbench.scenario.model import Scenario, cell_with_presets
from screwbench.scenario.planning import apply_plan
from screwbench.scenario.yaml_io import DuplicateKeyError, load_yaml, yaml_problem

DEFAULT_EXPERIMENT = "clearance"


def apply_override(tree: dict[str, Any], assignment: str) -> None:
    """Apply one `key.path=value` or `key.path[i]=value` override (value parsed as YAML) to a
    scenario tree; a key is parsed as `--fit` parses it (`calibrated.parse_key`), and a
    component replaces that item of the vector the tree gives or, where it gives none, of the
    vector's default."""
    key, sep, raw = assignment.partition("=")
    if not sep or not key.strip():
        raise ConfigError("--set", f"expected key.path=value, got {shown(assignment)}")
    try:
        parsed = parse_key(key, "--set")
    except ConfigError:
        raise ConfigError("--set", f"expected key.path=value, got {shown(assignment)}") from None
    try:
        value = load_yaml(raw)
    except DuplicateKeyError as exc:
        raise ConfigError(parsed.name, f"value gives {exc.path} twice") from None
    except yaml.YAMLError as exc:
        problem = f"value {shown(raw)} is not valid YAML: {yaml_problem(exc)[1]}"
        raise ConfigError(parsed.name, problem) from exc
    set_key(tree, parsed, value, default=lambda k: _default(tree, k))


def _default(tree: dict[str, Any], key: str) -> Any:
    """The value a scenario whose file data is `tree` has for `key` when the file does not set
    it (the dataclasses' defaults; None for a key that is not one)."""
    from screwbench.experiments import EXPERIMENTS

    name = tree.get("experiment", DEFAULT_EXPERIMENT)
    section, _, rest = key.partition(".")
    node: Any = to_tree(Scenario())
    if isinstance(name, str) and section == name and name in EXPERIMENTS:
        cls = EXPERIMENTS.get(name).section
        node, key = ({} if cls is None else to_tree(cls())), rest
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def scenario_from_dict(tree: dict[str, Any]) -> Scenario:
    """Build and validate a scenario from a YAML tree (module docstring), with the planner's
    hook applied (`scenario.planning.apply_plan`) and a note for every drawn range a set value
    replaces."""
    from screwbench.experiments import EXPERIMENTS

    if not isinstance(tree, dict):
        raise ConfigError("<root>", "must be a mapping of sections")
    tree, drawn = apply_calibrated(dict(tree))
    name = tree.get("experiment", DEFAULT_EXPERIMENT)
    if not isinstance(name, str):
        raise ConfigError("experiment", f"must be a string, got {shown(name)}")
    section_cls = EXPERIMENTS.get(name).section
    for other in EXPERIMENTS:
        if other != name and other in tree:
            raise ConfigError(
                other, f"is the section of experiment {other!r}; this scenario runs {name!r}"
            )
    raw_section = tree.pop(name, None) if section_cls is not None else None
    section = None
    if section_cls is not None:
        section = from_tree(section_cls, {} if raw_section is None else raw_section, name)
    scenario = from_tree(Scenario, cell_with_presets(tree, section, name), "", section=section)
    scenario.validate()
    scenario = apply_plan(scenario)
    replaced = [
        f"misalignment: {set_key} is set, so the {draw_key} range is not drawn"
        for set_key, draw_key in scenario.misalignment.overridden_draws()
    ]
    if scenario.cell.fit is not None and "peg_diameter_mm" in (tree.get("cell") or {}):
        replaced.append(
            f"cell: fit {scenario.cell.fit} is set, so peg_diameter_mm is not used: each run "
            "draws the peg and the hole in the fit's zones about hole_diameter_mm"
        )
    if replaced or drawn:
        scenario = dataclasses.replace(scenario, notes=(*scenario.notes, *replaced, *drawn))
    return scenario


def load_scenario(
    path: str | Path, overrides: list[str] | Mapping[str, JsonValue] | None = None
) -> Scenario:
    """Read, override and validate a scenario file.

    Args:
        path: the scenario YAML.
        overrides: `key.path=value` strings (as `--set` takes them) or a {key.path: value}
            mapping, applied to the file's tree before validation.

    A bare file name that is not a file here is looked up among the shipped scenarios
    (`table5.yaml` works from any folder); a local file of a shipped scenario's name wins, and
    a `ShadowedScenarioWarning` says so.

    Raises:
        ScenarioFileError: file missing, empty, not YAML, or any field invalid (message names
            the file, the key path and the problem on one line).
    """
    path = resolve_scenario_path(path)
    if isinstance(overrides, Mapping):
        overrides = [f"{k}={json.dumps(v)}" for k, v in overrides.items()]
    text = ""
    try:
        text = path.read_text()
        tree = load_yaml(text)
    except (FileNotFoundError, IsADirectoryError):
        raise ScenarioFileError(path, ConfigError("<file>", "not found")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioFileError(path, ConfigError("<file>", f"cannot read it ({exc})")) from None
    except DuplicateKeyError as exc:
        problem = f"given twice (lines {exc.first_line} and {exc.second_line})"
        raise ScenarioFileError(path, ConfigError(exc.path, problem)) from None
    except yaml.YAMLError as exc:
        where, why = yaml_problem(exc, text)
        problem = f"not valid YAML{f' at {where}' if where else ''}: {why}"
        raise ScenarioFileError(path, ConfigError("<file>", problem)) from None
    if tree is None:
        raise ScenarioFileError(path, ConfigError("<file>", "is empty (a scenario is a mapping)"))
    if not isinstance(tree, dict):
        raise ScenarioFileError(path, ConfigError("<root>", "must be a mapping of sections"))
    try:
        for assignment in overrides or []:
            apply_override(tree, assignment)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ScrewConstraintWarning)
            scenario = scenario_from_dict(tree)
    except ConfigError as exc:
        raise ScenarioFileError(path, exc) from None
    for w in caught:  # re-issued with the file's name
        warnings.warn(w.category(f"{path}: {w.message}"), stacklevel=2)
    return scenario


def resolve_scenario_path(path: str | Path) -> Path:
    """The file `path` names: itself, or for a bare name that is not a file here the shipped
    scenario of that name (module docstring of `load_scenario`)."""
    path = Path(path)
    if path.parent != Path(".") or path.suffix not in (".yaml", ".yml"):
        return path
    try:
        shipped = shipped_scenarios() / path.name
    except ConfigError:
        return path
    if not path.is_file():
        return shipped if shipped.is_file() else path
    if shipped.is_file() and shipped.resolve() != path.resolve():
        warnings.warn(
            ShadowedScenarioWarning(
                f"{path}: the local file is used; a shipped scenario of that name is {shipped}"
            ),
            stacklevel=3,
        )
    return path


def shipped_scenarios() -> Path:
    """The scenarios/ folder shipped with screwbench: inside the installed package (the wheel
    carries it; importlib.resources), or at the top of a source checkout (editable install).

    Raises:
        ConfigError: neither exists (a broken install).
    """
    from importlib.resources import files

    packaged = files("screwbench") / "scenarios"
    if packaged.is_dir():
        return Path(str(packaged))
    checkout = Path(__file__).resolve().parents[3] / "scenarios"
    if (checkout / "table5.yaml").is_file():
        return checkout
    raise ConfigError("scenarios", "the shipped scenarios are missing; reinstall screwbench")
