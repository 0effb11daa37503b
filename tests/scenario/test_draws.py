"""What a run draws from its seed (`scenario.draws`): the fixture error from its ranges, the set
value that replaces a draw, and the draw the built cell really has."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench.cell import build_cell
from screwbench.errors import ScenarioFileError
from screwbench.experiments import run_scenario
from screwbench.scenario import load_scenario
from screwbench.scenario.draws import hole_pose_error

DRAWS = [
    "misalignment.hole_tilt_deg=0",
    "misalignment.draw_tilt_deg=[0.1, 0.5]",
    "misalignment.draw_offset_mm=[0, 0.3]",
    "misalignment.random_tilt_deg=0",
    "misalignment.random_offset_mm=0",
]


def _error(overrides):
    s = load_scenario(SCENARIOS / "table5.yaml", overrides)
    return hole_pose_error(s.misalignment, s.run.seed)


def test_the_fixture_error_is_drawn_per_seed_from_its_ranges():
    draws = [_error([*DRAWS, f"run.seed={seed}"]) for seed in range(300)]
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
    assert _error([*DRAWS, "run.seed=7"]) == draws[7]


def test_a_set_tilt_replaces_the_drawn_one_and_says_so():
    set_tilt = ["misalignment.hole_tilt_deg=0.7", "misalignment.hole_tilt_azimuth_deg=30"]
    for seed in range(3):
        _, tilt, azimuth = _error([*set_tilt, f"run.seed={seed}"])
        assert math.degrees(tilt) == pytest.approx(0.7)
        assert math.degrees(azimuth) == pytest.approx(30)
    s = load_scenario(SCENARIOS / "table5.yaml", set_tilt)
    assert any("hole_tilt_deg is set" in n for n in s.notes)
    with pytest.raises(ScenarioFileError) as err:
        load_scenario(SCENARIOS / "table5.yaml", ["misalignment.draw_tilt_deg=[0.5, 0.1]"])
    assert err.value.param == "misalignment.draw_tilt_deg" and "lo <= hi" in err.value.problem


def test_the_summary_records_the_draw_the_cell_was_built_with():
    scenario = load_scenario(
        SCENARIOS / "table5.yaml", [*DRAWS, "run.seed=3", "run.depth_mm=1", "run.window_mm=[0, 1]"]
    )
    record = run_scenario(scenario).summary.hole_pose_error
    cell = build_cell(scenario.cell_config())
    # The hole's axis in the built cell is tilted by the recorded angle from the nominal one.
    z, z0 = cell.T_world_hole[:3, 2], cell.T_world_hole_nominal[:3, 2]
    assert math.degrees(math.acos(np.clip(z @ z0, -1, 1))) == pytest.approx(
        record["hole_tilt_deg"], abs=1e-6
    )
    offset = np.linalg.norm(cell.T_world_hole[:2, 3] - cell.T_world_hole_nominal[:2, 3])
    assert 1e3 * offset == pytest.approx(record["hole_offset_norm_mm"], abs=1e-5)
