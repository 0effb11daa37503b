"""Loading scenario files (`scenario.loading`): shipped ones load with today's meaning; bad
input names file, key path and problem; overrides are checked like the file."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from conftest import SCENARIOS, SHORT, SWEEP_FILES, run_cli
from screwbench.cell import build_cell
from screwbench.errors import ConfigError, ShadowedScenarioWarning
from screwbench.scenario import Scenario, load_scenario, scenario_from_dict

SET_SHORT = [a for o in SHORT for a in ("--set", o)]
SHIPPED = sorted(p for p in SCENARIOS.glob("*.yaml") if p.name not in SWEEP_FILES)
# What every shipped scenario means, key by key: its file keys with every default resolved (file
# units), the cell a run of it builds (SI: what the other sections and the experiment put in
# it) and the Eq. 41 gains. A default or a scenario changed on purpose is a changed line of this
# file: rewrite it with `SCREWBENCH_WRITE_REFERENCE=1 .venv/bin/pytest -n 0
# tests/scenario/test_loading.py -k reference` and review its diff.
REFERENCE = Path(__file__).parent / "resolved_reference.json"


def _flat(value: Any, prefix: str, out: dict[str, Any]) -> dict[str, Any]:
    """`value` as {key path: number, string, bool, None or list of numbers}."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        for key, item in value.items():
            _flat(item, f"{prefix}.{key}" if prefix else str(key), out)
    elif isinstance(value, (tuple, list, np.ndarray)):
        out[prefix] = [float(v) for v in value]
    else:
        out[prefix] = value
    return out


def resolved(scenario: Scenario) -> dict[str, Any]:
    """What a scenario means (the `REFERENCE` comment), flat."""
    gains = dataclasses.asdict(scenario.controller.gains())
    return {
        **_flat(scenario.to_dict(), "file", {}),
        **_flat(scenario.cell_config(), "built_cell", {}),
        **_flat(gains, "gains", {}),
    }


def differences(now: dict[str, Any], reference: dict[str, Any]) -> list[str]:
    """Each key whose value differs from the reference (numbers to 1e-12), is new or gone."""
    out = []
    for key in sorted(set(now) | set(reference)):
        if key not in reference:
            out.append(f"{key}: new, {now[key]!r}")
        elif key not in now:
            out.append(f"{key}: gone (reference {reference[key]!r})")
        elif not _same(now[key], reference[key]):
            out.append(f"{key}: {now[key]!r}, reference {reference[key]!r}")
    return out


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)):
        return a == b
    return isinstance(b, (int, float)) and math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-15)


def _reference() -> dict[str, dict[str, Any]]:
    if os.environ.get("SCREWBENCH_WRITE_REFERENCE"):  # one key a line: its diff reads as such
        tables = [
            f"{json.dumps(p.name)}: {{\n"
            + ",\n".join(
                f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in resolved(load_scenario(p)).items()
            )
            + "\n }"
            for p in SHIPPED
        ]
        REFERENCE.write_text("{\n " + ",\n ".join(tables) + "\n}\n")
    return json.loads(REFERENCE.read_text())


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_scenario_resolves_to_its_reference(path):
    # A changed default, unit, derived field or experiment's cell changes what a shipped
    # scenario means: it fails here naming the key, its value and the reference's.
    diff = differences(resolved(load_scenario(path)), _reference()[path.name])
    assert not diff, (
        f"{path.name} no longer resolves to its reference (if on purpose, rewrite it: see "
        "REFERENCE):\n" + "\n".join(diff)
    )


def test_the_reference_fails_on_a_changed_default(monkeypatch):
    # The comparison above can fail, and names what moved: a default changed in the code (the
    # tip's facets) and a value of the file (the hole).
    from screwbench.cell import CellConfig

    reference = _reference()["table5.yaml"]
    defaults = {**CellConfig.__init__.__kwdefaults__, "peg_tip_facets": 512}
    monkeypatch.setattr(CellConfig.__init__, "__kwdefaults__", defaults)
    diff = differences(resolved(load_scenario(SCENARIOS / "table5.yaml")), reference)
    assert diff == [
        "built_cell.peg_tip_facets: 512, reference 256",
        "file.cell.peg_tip_facets: 512, reference 256",
    ]
    monkeypatch.undo()
    moved = load_scenario(SCENARIOS / "table5.yaml", ["cell.hole_diameter_mm=30.3"])
    diff = differences(resolved(moved), reference)
    named = [d.split(":")[0] for d in diff]
    assert named == ["built_cell.hole_diameter_m", "file.cell.hole_diameter_mm"]


def _peg_volume_m3(cfg) -> float:
    r, length = 0.5 * cfg.peg_diameter_m, cfg.peg_length_m
    if cfg.peg_taper is not None:  # a frustum from the tip, then a cylinder of the top diameter
        top, taper = 0.5 * cfg.peg_taper[0], cfg.peg_taper[1]
        frustum = math.pi * taper * (r * r + r * top + top * top) / 3
        return frustum + math.pi * top * top * (length - taper)
    if cfg.peg_chamfer_m is None:  # a capsule: its cylinder and the two half-spheres
        r -= cfg.contact.margin_m
        return math.pi * r * r * length + 4 / 3 * math.pi * r**3
    return math.pi * r * r * length  # (the chamfer removes 0.02 % of it)


CHANGED = ["cell.hole_diameter_mm=30.2", "cell.peg_diameter_mm=29.5", "cell.hole_facets=64",
           "cell.hole_depth_mm=50", "cell.friction=0.3", "cell.friction_anisotropy=1.2",
           "cell.peg_length_mm=90", "cell.peg_density_kg_m3=7800", "run.timestep_ms=0.25",
           "cell.gravity=false"]  # fmt: skip


@pytest.mark.parametrize(
    "path,changes",
    [*((p, []) for p in SHIPPED), (SCENARIOS / "table5.yaml", CHANGED)],
    ids=[*(p.name for p in SHIPPED), "table5.yaml-changed"],
)
def test_the_compiled_model_follows_the_parameters(path, changes):
    # What the parameters mean in the model, from their definitions (not a copy of the model):
    # the step, gravity, the peg's mass and radius, the bore's facets tangent to its diameter
    # down to its depth, and every pair's friction mu or mu * anisotropy (the lay's direction).
    cfg = load_scenario(path, changes).cell_config()
    m = build_cell(cfg).model
    assert m.opt.timestep == cfg.timestep_s
    assert np.linalg.norm(m.opt.gravity) == pytest.approx(9.81 if cfg.gravity else 0.0)
    peg = m.body("peg").id
    volume = _peg_volume_m3(cfg)
    assert m.body_mass[peg] == pytest.approx(cfg.peg_density_kg_m3 * volume, rel=1e-3)
    if cfg.peg_taper is None:
        radius = cfg.peg_diameter_m / 2 - cfg.contact.margin_m
        assert m.geom_size[m.geom("peg").id][0] == pytest.approx(radius, rel=1e-12)
    mu, a = cfg.friction, cfg.friction_anisotropy
    coefficients = {round(float(c) / mu, 12) for c in m.pair_friction[:, :2].ravel()}
    assert coefficients == {1.0, round(a, 12)}  # across the lay and along it
    if cfg.fixture != "rigid_bore":
        return
    walls = [i for i in range(m.ngeom) if (m.geom(i).name or "").startswith("wall_")]
    assert len(walls) == cfg.hole_facets
    for i in walls:
        inner = np.linalg.norm(m.geom_pos[i][:2]) - m.geom_size[i][0]
        assert inner == pytest.approx(0.5 * cfg.hole_diameter_m, abs=1e-12)
        assert m.geom_pos[i][2] + m.geom_size[i][2] == pytest.approx(cfg.hole_depth_m, abs=1e-12)


@pytest.mark.parametrize("name", sorted(SWEEP_FILES))
def test_shipped_sweep_files_make_scenarios_that_load(name):
    from screwbench.studies.random_sweep import load_sweep_file, random_jobs

    spec = load_sweep_file(SCENARIOS / name)
    jobs = random_jobs(spec)[:4]
    loaded = [load_scenario(spec.scenario, list(job.overrides)) for job in jobs]
    # every job's draw reaches its scenario (the first random key differs between samples)
    key = next(iter(spec.random))
    assert len({str(s.to_dict()) for s in loaded}) == len(jobs), key


def test_units_are_converted_at_the_boundary():
    s = scenario_from_dict(
        {"cell": {"peg_diameter_mm": 29.96}, "misalignment": {"hole_tilt_deg": 0.5}}
    )
    cfg = s.cell_config()
    assert cfg.peg_diameter_m == pytest.approx(0.02996)
    assert cfg.hole_tilt_rad == pytest.approx(0.5 * 3.141592653589793 / 180)


@pytest.mark.parametrize(
    "tree,path,problem",
    [
        ({"cell": {"peg_diametre_mm": 30}}, "cell.peg_diametre_mm", "unknown key"),
        ({"controller": {"r_over_h": "one"}}, "controller.r_over_h", "must be a number"),
        ({"controller": {"strategy": "spiral"}}, "controller.strategy", "must be one of"),
        ({"controller": {"stiffness": [1, 2, 3]}}, "controller.stiffness", "list of 6"),
        ({"controller": {"insertion_speed_mm_s": 0}}, "controller.insertion_speed_mm_s", "> 0"),
        ({"cell": {"hole_diameter_mm": 29.9}}, "cell.hole_diameter_mm", "clearance fit"),
        ({"run": {"window_mm": [28, 22]}}, "run.window_mm", "lo < hi"),
        ({"robot": "kuka"}, "robot", "unknown robot"),
        ({"run": {"seed": 1.5}}, "run.seed", "integer"),
        ({"run": {"mouth_timestep_ms": 0.3}}, "run.mouth_timestep_ms", "whole steps"),
        ({"run": {"mouth_timestep_ms": 0}}, "run.mouth_timestep_ms", "> 0"),
    ],
)
def test_bad_values_name_the_key_path(tree, path, problem):
    with pytest.raises(ConfigError) as err:
        scenario_from_dict(tree)
    assert err.value.param == path
    assert problem in err.value.problem


def test_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("controller:\n  r_over_h: -1\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(bad)
    message = str(err.value)
    assert message.startswith(f"{bad}: controller.r_over_h: ") and "\n" not in message
    with pytest.raises(ConfigError, match="not found"):
        load_scenario(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("cell: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML at line"):
        load_scenario(broken)


def test_set_overrides_are_validated_like_the_file():
    scenario = load_scenario(
        SCENARIOS / "table5.yaml", ["controller.strategy=screw", "controller.r_over_h=1.5"]
    )
    assert scenario.controller.strategy == "screw" and scenario.controller.r_over_h == 1.5
    with pytest.raises(ConfigError, match="controller.r_over_h"):
        load_scenario(SCENARIOS / "table5.yaml", ["controller.r_over_h=-2"])


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_resolved_scenario_round_trips(path):
    s = load_scenario(path)
    again = scenario_from_dict(s.to_dict())
    assert again == s and again.to_dict() == s.to_dict()
    assert s.to_dict()["cell"]["peg_diameter_mm"] == load_scenario(path).cell.peg_diameter_m * 1e3


@pytest.mark.parametrize(
    "text,value", [("1e0", 1.0), ("1.0e2", 1e2), ("-2E+1", -20.0), ("1.0e-3", 1e-3)]
)
def test_yaml_1_2_floats_are_numbers_in_files_and_overrides(tmp_path, text, value):
    # Before: PyYAML's YAML 1.1 rule read 1e0 and 1.0e9 as strings ("must be a number").
    path = tmp_path / "s.yaml"
    path.write_text(f"sensor:\n  force_noise_n: {text.lstrip('-')}\n")
    assert load_scenario(path).sensor.force_noise_n == abs(value)
    s = load_scenario(
        SCENARIOS / "table5.yaml", [f"controller.reference_wrench=[0,0,{text},0,0,0]"]
    )
    assert s.controller.reference_wrench[2] == value


def test_an_empty_or_shapeless_file_is_refused(tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing here\n")
    with pytest.raises(ConfigError, match="empty.yaml: <file>: is empty"):
        load_scenario(empty)
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="<root>: must be a mapping"):
        load_scenario(listed)


@pytest.mark.parametrize("assignment", ["=", "=3", "controller.=1", "novalue"])
def test_an_override_without_a_key_names_the_flag(assignment):
    with pytest.raises(ConfigError) as err:
        load_scenario(SCENARIOS / "table5.yaml", [assignment])
    assert err.value.param == "--set" and repr(assignment) in err.value.problem


def test_overrides_may_be_a_mapping():
    s = load_scenario(
        SCENARIOS / "table5.yaml", {"controller.strategy": "screw", "cell.friction": 0.2}
    )
    assert s.controller.strategy == "screw" and s.cell.friction == 0.2


def test_an_experiment_section_belongs_to_its_experiment():
    # The file's section is read by the experiment's own class (`Experiment.section`); another
    # experiment's section is refused, naming whose it is.
    s = scenario_from_dict({"experiment": "point_contact", "point_contact": {"stage_mm": 0.2}})
    assert s.section is not None and s.section.stage_m == pytest.approx(0.2e-3)
    with pytest.raises(ConfigError) as err:
        scenario_from_dict({"experiment": "clearance", "point_contact": {"stage_mm": 0.2}})
    assert err.value.param == "point_contact" and "experiment 'point_contact'" in err.value.problem
    with pytest.raises(ConfigError) as err:
        scenario_from_dict({"experiment": "point_contact", "point_contact": {"stage": 0.2}})
    assert err.value.param == "point_contact.stage" and "stage_mm" in err.value.problem


@pytest.mark.parametrize(
    "tree,param,guess",
    [
        ({"robot": "irb120"}, "robot", "irb1200_5_09"),
        ({"controller": {"strategy": "scerw"}}, "controller.strategy", "screw"),
        ({"experiment": "clearence"}, "experiment", "clearance"),
        ({"cell": {"peg_diametre_mm": 30}}, "cell.peg_diametre_mm", "peg_diameter_mm"),
        ({"cell": {"contact": {"impratios": 3}}}, "cell.contact.impratios", "impratio"),
    ],
)
def test_unknown_names_suggest_the_closest(tree, param, guess):
    with pytest.raises(ConfigError) as err:
        scenario_from_dict(tree)
    assert err.value.param == param
    assert f"did you mean {guess!r}?" in err.value.problem
    assert "\n" not in str(err.value)


def test_a_shipped_scenario_is_found_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shipped = load_scenario("table5.yaml")
    assert shipped.name == "table5" and shipped.cell.friction == 0.15
    result = run_cli("run", "table5.yaml", *SET_SHORT, "--out", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out" / "summary.json").is_file()


def test_a_local_file_of_a_shipped_name_wins_and_says_so(tmp_path, monkeypatch):
    text = (SCENARIOS / "table5.yaml").read_text().replace("friction: 0.15", "friction: 0.2")
    (tmp_path / "table5.yaml").write_text(text)
    monkeypatch.chdir(tmp_path)
    with pytest.warns(ShadowedScenarioWarning, match="the local file is used"):
        local = load_scenario("table5.yaml")
    assert local.cell.friction == 0.2
    result = run_cli("run", "table5.yaml", *SET_SHORT, "--out", "out", cwd=tmp_path)
    assert result.returncode == 0 and "the local file is used" in result.stderr


def test_the_mouth_step_is_the_run_step_when_null_or_not_finer():
    def fine(run):
        return scenario_from_dict({"run": run}).cell_config().mouth_timestep_s

    assert fine({}) is None  # the default: the run's step throughout (error control refines)
    assert fine({"mouth_timestep_ms": 0.125}) == pytest.approx(0.125e-3)
    # a coarser mouth step than the run's: the mouth is not finer, no error
    assert fine({"timestep_ms": 0.1, "mouth_timestep_ms": 0.125}) is None
    assert fine({"timestep_ms": 0.25, "mouth_timestep_ms": 0.0625}) == pytest.approx(62.5e-6)


def test_set_takes_a_component_of_a_vector_key():
    # `--set key[i]` was refused ("unknown key") while `--fit key[i]` took it. table5.yaml
    # gives no sensor bias: the component goes into the default vector; a later component
    # goes into what an earlier override set.
    table5 = SCENARIOS / "table5.yaml"
    assert "bias_n" not in table5.read_text()
    s = load_scenario(table5, ["sensor.bias_n[2]=0.5"])
    assert s.sensor.bias_n == (0.0, 0.0, 0.5)
    s = load_scenario(
        table5, ["controller.stiffness=[1, 1, 1, 1, 1, 1]", "controller.stiffness[2]=0.5"]
    )
    assert s.to_dict()["controller"]["stiffness"] == [1, 1, 0.5, 1, 1, 1]
    s = load_scenario(table5, ["misalignment.hole_offset_mm[1]=0.2"])
    assert s.misalignment.hole_offset_m == pytest.approx((0.0, 0.2e-3))


@pytest.mark.parametrize("name", ["sensor.bias_n[2]", "misalignment.hole_offset_mm[1]",
                                  "cell.friction"])  # fmt: skip
def test_set_and_fit_read_a_key_alike(name):
    # One parser for both: what `--fit NAME` varies is what `--set NAME=value` sets.
    from screwbench.calibration.keys import overrides, parse_fit

    table5 = SCENARIOS / "table5.yaml"
    tree = load_scenario(table5).to_dict()
    fitted = load_scenario(table5, overrides(parse_fit([f"{name}=-1:1"], tree), [0.25], tree))
    assert load_scenario(table5, [f"{name}=0.25"]) == fitted != load_scenario(table5)


@pytest.mark.parametrize(
    "assignment,param,problem",
    [
        ("sensor.bias_n[3]=1", "sensor.bias_n[3]", "has 3 components (0-2)"),
        ("cell.friction[0]=1", "cell.friction[0]", "not a vector"),
        ("cell.contact.solimp[0]=0.5", "cell.contact.solimp[0]", "is null"),
        ("controller.stiffness[2]=-1", "controller.stiffness[2]", "must be >= 0"),
        ("cell.friction.x=1", "cell.friction.x", "cell.friction is not a section"),
        ("cell.friction[=1", "--set", "expected key.path=value"),
    ],
)
def test_a_wrong_component_names_the_key(assignment, param, problem):
    with pytest.raises(ConfigError) as err:
        load_scenario(SCENARIOS / "table5.yaml", [assignment])
    assert err.value.param == param and problem in err.value.problem
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "text,line",
    [
        ("cell:\n  friction: 0.15\n\thole_depth_mm: 60\n", 3),  # the parser names the tab
        ("cell:\n\tfriction: 0.15\n", 2),  # it says only "cannot start any token"
    ],
)
def test_a_tab_in_the_indentation_is_named(tmp_path, text, line):
    # Before: "not valid YAML at line 3" and nothing about why.
    path = tmp_path / "tabs.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    message = str(err.value)
    assert f"not valid YAML at line {line}, column 1: a tab in the indentation" in message
    assert "spaces" in message and "\n" not in message


def test_other_yaml_errors_give_the_parser_s_problem(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("cell: [1, 2\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(broken)
    assert "not valid YAML at line 2, column 1: did not find expected ',' or ']'" in str(err.value)
    with pytest.raises(ConfigError) as err:
        load_scenario(SCENARIOS / "table5.yaml", ["cell.friction=[1"])
    assert err.value.param == "cell.friction"
    assert err.value.problem == "value '[1' is not valid YAML: did not find expected ',' or ']'"


# --- what an experiment presets in the cell: shown, and refused where the user set it -------


def test_an_experiments_cell_presets_are_the_resolved_cell_and_the_cell_that_runs():
    scenario = load_scenario(SCENARIOS / "interference_straight.yaml")
    cell, built = scenario.to_dict()["cell"], scenario.cell_config()
    assert scenario.section is not None
    for key, value in scenario.section.cell_presets().items():
        assert cell[key] == value, key  # the resolved scenario says what runs
    assert built.peg_chamfer_m is None and built.friction_anisotropy == 1.0
    assert built.peg_density_kg_m3 == pytest.approx(scenario.section.density_kg_m3)


@pytest.mark.parametrize(
    ("file", "key", "value"),
    [
        ("interference_straight.yaml", "cell.friction_anisotropy", "0.9"),
        ("interference_taper.yaml", "cell.peg_density_kg_m3", "2700"),
        ("point_contact.yaml", "cell.peg_chamfer_mm", "0.5"),
    ],
)
def test_a_cell_key_the_experiment_presets_is_refused_naming_it(file, key, value, tmp_path):
    with pytest.raises(ConfigError, match=rf"{key}: is set by experiment '\w+'") as err:
        load_scenario(SCENARIOS / file, [f"{key}={value}"])
    assert err.value.param == key
    result = run_cli("run", str(SCENARIOS / file), "--set", f"{key}={value}", cwd=tmp_path)
    assert result.returncode == 2 and key in result.stderr


def test_a_resolved_scenario_restating_a_preset_reloads(tmp_path):
    scenario = load_scenario(SCENARIOS / "interference_taper.yaml")
    assert scenario_from_dict(scenario.to_dict()) == scenario


def test_a_scenario_changed_in_code_away_from_a_preset_is_refused():
    scenario = load_scenario(SCENARIOS / "point_contact.yaml")
    chamfered = dataclasses.replace(
        scenario, cell=dataclasses.replace(scenario.cell, peg_chamfer_m=0.5e-3)
    )
    with pytest.raises(ConfigError, match="cell.peg_chamfer_mm: experiment 'point_contact'"):
        chamfered.validate()
