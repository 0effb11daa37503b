"""The contact stages (`cell.stages`) at the mouth: a hole offset within the chamfers crosses them
with a force peak; beyond them the peg lands on the top face and has missed."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, run_scenario
from screwbench.sim.result import DEPTH, FX, FZ, PENETRATION

TABLE5 = SCENARIOS / "table5.yaml"
# The hole square to the arm (nothing drawn), only the set offset; 4 mm deep.
SHORT = [
    "run.depth_mm=4",
    "run.window_mm=[1,3]",
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_peg_offset_mm=null",
]


@pytest.fixture(scope="module")
def offset_runs():
    return {
        off: run_scenario(load_scenario(TABLE5, [f"misalignment.hole_offset_mm=[{off},0]", *SHORT]))
        for off in (0.0, 0.5, 3.0)
    }


def test_a_half_millimetre_offset_crosses_the_chamfers_with_a_force_peak(offset_runs):
    run = offset_runs[0.5]
    assert run.status == "inserted"
    t = run.table
    crossing = (t[:, DEPTH] > -0.2) & (t[:, DEPTH] < 0.8)  # peg chamfer on the hole's edge
    beyond = t[:, DEPTH] > 2.0
    peak = t[crossing, FZ].min()
    # The chamfers push the peg aside: a lateral force and a push-back while they cross, then
    # the lateral admittance removes the offset and the bore is nearly free.
    assert peak < -20.0 and np.abs(t[crossing, FX]).max() > 20.0
    assert np.abs(t[beyond, FZ]).mean() < 0.1 * abs(peak)
    depth_at_peak = t[crossing, DEPTH][np.argmin(t[crossing, FZ])]
    assert 0.0 < depth_at_peak < 0.6  # on the peg's 0.5 mm chamfer, above its side
    # The centred peg sees no such peak.
    centred = offset_runs[0.0].table
    assert centred[(centred[:, DEPTH] > -0.2) & (centred[:, DEPTH] < 0.8), FZ].min() > -2.0


def test_a_three_millimetre_offset_lands_on_the_top_face_and_is_missed(offset_runs):
    run = offset_runs[3.0]
    assert run.status == "missed" and "top face" in run.reason
    assert run.summary.depth_reached_mm < -0.95  # the top face is 1 mm above depth 0
    pen_um = 1e3 * run.table[:, PENETRATION]
    touch = np.flatnonzero(pen_um > 0)[0]
    # Pressed at -93 N it stays below 2 um; the landing's first sample is deeper by what a 2 ms
    # step travels at v_a = 1 mm/s before the contact is found (measured: 2.16 um, then 0.8).
    assert pen_um[touch + 5 :].max() < 2.0
    assert pen_um[touch] < 1e6 * 1e-3 * 2e-3 + 0.5  # v_a dt in um, + the static 0.5
