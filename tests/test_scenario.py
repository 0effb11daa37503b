"""Scenario files: shipped ones load; bad input names file, key path and problem."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS, SWEEP_FILES
from screwbench import build_cell, run_scenario
from screwbench.errors import ConfigError, ScenarioFileError
from screwbench.scenario import Scenario, load_scenario, scenario_from_dict


@pytest.mark.parametrize(
    "path",
    sorted(p for p in SCENARIOS.glob("*.yaml") if p.name not in SWEEP_FILES),
    ids=lambda p: p.name,
)
def test_shipped_scenarios_load(path):
    scenario = load_scenario(path)
    assert scenario.name
    scenario.cell_config().validate()


@pytest.mark.parametrize("name", sorted(SWEEP_FILES))
def test_shipped_sweep_files_load(name):
    from screwbench.studies.random_sweep import load_sweep_file, random_jobs

    spec = load_sweep_file(SCENARIOS / name)
    for job in random_jobs(spec)[:4]:
        load_scenario(spec.scenario, list(job.overrides))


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
        ({"cell": {"hole_diameter_mm": 29.9}}, "cell.hole_diameter_m", "clearance fit"),
        ({"run": {"window_mm": [28, 22]}}, "run.window_mm", "lo < hi"),
        ({"robot": "kuka"}, "robot", "unknown robot"),
        ({"run": {"seed": 1.5}}, "run.seed", "integer"),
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


def test_resolved_scenario_round_trips():
    s = load_scenario(SCENARIOS / "clearance_screw.yaml")
    assert scenario_from_dict(s.to_dict()) == s
    assert isinstance(s, Scenario)


@pytest.mark.parametrize(
    "text,value", [("1e0", 1.0), ("1.0e9", 1e9), ("-2E+1", -20.0), ("1.0e-3", 1e-3)]
)
def test_yaml_1_2_floats_are_numbers_in_files_and_overrides(tmp_path, text, value):
    # Before: PyYAML's YAML 1.1 rule read 1e0 and 1.0e9 as strings ("must be a number").
    path = tmp_path / "s.yaml"
    path.write_text(f"sensor:\n  force_noise_n: {text.lstrip('-')}\n")
    assert load_scenario(path).sensor.force_noise_n == abs(value)
    s = load_scenario(SCENARIOS / "table5.yaml", [f"misalignment.hole_offset_mm=[{text}, 0]"])
    assert s.misalignment.hole_offset_mm == (value, 0.0)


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


DRAWS = [
    "misalignment.hole_tilt_deg=0",
    "misalignment.draw_tilt_deg=[0.1, 0.5]",
    "misalignment.draw_offset_mm=[0, 0.3]",
    "misalignment.random_tilt_deg=0",
    "misalignment.random_offset_mm=0",
]


def test_the_fixture_error_is_drawn_per_seed_from_its_ranges():
    draws = [
        load_scenario(SCENARIOS / "table5.yaml", [*DRAWS, f"run.seed={seed}"]).hole_pose_error()
        for seed in range(300)
    ]
    offsets = np.array([np.hypot(*d[0]) for d in draws])
    tilts = np.degrees([d[1] for d in draws])
    azimuths = np.degrees([d[2] for d in draws])
    assert (
        tilts.min() >= 0.1 and tilts.max() <= 0.5 and offsets.min() >= 0 and offsets.max() <= 0.3e-3
    )
    # Uniform: each quarter of the ranges holds about a quarter of the draws.
    for values, lo, hi in ((tilts, 0.1, 0.5), (azimuths, 0.0, 360.0), (offsets, 0.0, 0.3e-3)):
        counts = np.histogram(values, bins=4, range=(lo, hi))[0]
        assert counts.min() > 50, counts
    again = load_scenario(SCENARIOS / "table5.yaml", [*DRAWS, "run.seed=7"]).hole_pose_error()
    assert again == draws[7]


def test_a_set_tilt_replaces_the_drawn_one_and_says_so():
    set_tilt = ["misalignment.hole_tilt_deg=0.7", "misalignment.hole_tilt_azimuth_deg=30"]
    for seed in range(3):
        s = load_scenario(SCENARIOS / "table5.yaml", [*set_tilt, f"run.seed={seed}"])
        _, tilt, azimuth = s.hole_pose_error()
        assert math.degrees(tilt) == pytest.approx(0.7) and math.degrees(azimuth) == pytest.approx(
            30
        )
    assert any("hole_tilt_deg is set" in n for n in s.notes)
    with pytest.raises(ScenarioFileError) as err:
        load_scenario(SCENARIOS / "table5.yaml", ["misalignment.draw_tilt_deg=[0.5, 0.1]"])
    assert err.value.param == "misalignment.draw_tilt_deg" and "lo <= hi" in err.value.problem


def test_the_summary_records_the_draw_the_cell_was_built_with():
    scenario = load_scenario(
        SCENARIOS / "table5.yaml", [*DRAWS, "run.seed=3", "run.depth_mm=1", "run.window_mm=[0, 1]"]
    )
    record = run_scenario(scenario).summary["hole_pose_error"]
    cell = build_cell(scenario.cell_config())
    # The hole's axis in the built cell is tilted by the recorded angle from the nominal one.
    z, z0 = cell.T_world_hole[:3, 2], cell.T_world_hole_nominal[:3, 2]
    assert math.degrees(math.acos(np.clip(z @ z0, -1, 1))) == pytest.approx(
        record["hole_tilt_deg"], abs=1e-6
    )
    offset = np.linalg.norm(cell.T_world_hole[:2, 3] - cell.T_world_hole_nominal[:2, 3])
    assert 1e3 * offset == pytest.approx(record["hole_offset_norm_mm"], abs=1e-5)
