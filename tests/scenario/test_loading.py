"""Loading scenario files (`scenario.loading`): shipped ones load with today's meaning; bad
input names file, key path and problem; overrides are checked like the file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS, SHORT, SWEEP_FILES, run_cli
from screwbench.cell import build_cell
from screwbench.cell.stages import PEG_PARKING_GEOM
from screwbench.errors import ConfigError, ShadowedScenarioWarning
from screwbench.scenario import load_scenario, scenario_from_dict

SET_SHORT = [a for o in SHORT for a in ("--set", o)]
SHIPPED = sorted(p for p in SCENARIOS.glob("*.yaml") if p.name not in SWEEP_FILES)
# What every shipped scenario resolved to before the one parameter tree (commit cfb739c), in
# SI: the compiled model's numbers, the Eq. 41 gains, the sensor; per array its length, sum,
# sum of |x|, sum of x^2, min and max (`_resolved`).
BEFORE = json.loads((Path(__file__).parent / "resolved_before.json").read_text())
# (The contact's impedance, the tool's springs and servos, the mass scaling and the timestep
# changed on purpose with the physical contact and inertia: those fields are not compared.)
MODEL_FIELDS = ["body_mass", "body_inertia", "body_pos", "geom_size", "geom_pos", "geom_friction",
                "pair_friction", "sensor_interval", "key_qpos", "mesh_vert"]  # fmt: skip


def _stats(values) -> list[float]:
    v = np.asarray(values, float).ravel()
    if v.size == 1 and np.ndim(values) == 0:
        return [float(v[0])]
    if not v.size:
        return [0, 0.0, 0.0, 0.0, 0, 0]
    return [v.size, math.fsum(v), math.fsum(abs(v)), math.fsum(v * v), v.min(), v.max()]


# The elastic bore's patch mass changed on purpose (0.3 -> 0.003 kg: heavy patches chattered
# off a sliding peg, docs/experiments.md): those scenarios are compared at the old mass. So did
# the chamfered tip mesh's facets (512 -> 256, converged: docs/cell_parameters.md).
THEN = {
    "interference": ["interference.patch_mass_kg=0.3"],
    "clearance": ["cell.peg_tip_facets=512"],
}
# A geom added on purpose: the second parking box, where a switched-off pair points its peg side
# (cell/stages.py); the geoms' fields are compared without it.
ADDED_GEOMS = [PEG_PARKING_GEOM]


def _resolved(path: Path) -> dict[str, list[float]]:
    s = load_scenario(path)
    s = load_scenario(path, THEN.get(s.experiment, []))
    cell = build_cell(s.cell_config())
    m, g, sensor = cell.model, s.controller.gains(), cell.config.sensor
    added = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name) for name in ADDED_GEOMS]
    kept = np.setdiff1d(np.arange(m.ngeom), added)
    out = {
        f: _stats(getattr(m, f)[kept] if f.startswith("geom_") else getattr(m, f))
        for f in MODEL_FIELDS
    }
    out["gravity"] = _stats(m.opt.gravity)
    out["gains"] = _stats(
        [*g.stiffness, *g.damping, *g.reference_wrench, g.period_s, g.insertion_speed_m_s, g.step_s]
    )
    out["sensor"] = _stats(
        [sensor.seed, sensor.force_range_n, sensor.torque_range_nm, sensor.bias_sd_n,
         sensor.drift_sd_n_s]
    )  # fmt: skip
    out["noise"] = [sensor.force_noise_n]
    return out


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_scenario_resolves_to_what_it_meant_before(path):
    # One parameter tree, units in field metadata: the same file builds the same cell, gains
    # and sensor as the two trees and their hand mapping did (to 1e-12).
    now, before = _resolved(path), BEFORE[path.name]
    assert set(now) <= set(before)
    for key, values in before.items():
        if key not in now:
            continue
        np.testing.assert_allclose(now[key], values, rtol=1e-12, atol=1e-15, err_msg=key)


def test_a_changed_scenario_does_not_resolve_to_the_old_values():
    # The comparison above can fail: a 1 % larger hole moves the model's numbers.
    before = BEFORE["table5.yaml"]["geom_pos"]
    s = load_scenario(SCENARIOS / "table5.yaml", ["cell.hole_diameter_mm=30.3"])
    moved = _stats(build_cell(s.cell_config()).model.geom_pos)
    assert moved != pytest.approx(before, rel=1e-6)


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
    "text,value", [("1e0", 1.0), ("1.0e9", 1e9), ("-2E+1", -20.0), ("1.0e-3", 1e-3)]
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

    assert fine({}) == pytest.approx(0.125e-3)
    assert fine({"mouth_timestep_ms": None}) is None
    # a coarser run step than the default's mouth step: the mouth is not finer, no error
    assert fine({"timestep_ms": 0.1}) is None
    assert fine({"timestep_ms": 0.25, "mouth_timestep_ms": 0.0625}) == pytest.approx(62.5e-6)
