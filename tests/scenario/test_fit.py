"""`cell.fit`: an ISO 286 fit draws each run's hole and peg diameters inside their zones, the
summary records them, and a draw without clearance is refused, not simulated."""

from __future__ import annotations

import pytest

from conftest import SCENARIOS, SHORT, one_line_error, run_cli
from screwbench import load_scenario
from screwbench.errors import ScrewbenchError
from screwbench.sim.summary import RunSummary

TABLE5 = SCENARIOS / "table5.yaml"


def test_each_seed_draws_diameters_inside_the_fits_zones():
    # ISO 286-2 on 30 mm: H7 +21/0 um, g6 -7/-20 um (radial clearance 3.5-20.5 um).
    drawn = set()
    for seed in range(20):
        cell = load_scenario(TABLE5, ["cell.fit=H7/g6", f"run.seed={seed}"]).cell_config()
        hole_um, peg_um = 1e6 * cell.hole_diameter_m - 30e3, 1e6 * cell.peg_diameter_m - 30e3
        assert 0 <= hole_um <= 21 and -20 <= peg_um <= -7
        assert 3.5 <= 1e6 * cell.radial_clearance_m <= 20.5
        drawn.add(round(hole_um, 6))
    assert len(drawn) == 20  # a draw per seed
    again = load_scenario(TABLE5, ["cell.fit=H7/g6", "run.seed=3"]).cell_config()
    first = load_scenario(TABLE5, ["cell.fit=H7/g6", "run.seed=3"]).cell_config()
    assert again.peg_diameter_m == first.peg_diameter_m


def test_a_transition_draw_is_refused_naming_the_fit():
    refused = 0
    for seed in range(10):
        try:  # refused as the scenario loads: nothing is simulated
            cell = load_scenario(TABLE5, ["cell.fit=H7/k6", f"run.seed={seed}"]).cell_config()
        except ScrewbenchError as exc:
            assert "transition fit" in str(exc) and "cell.fit" in str(exc)
            refused += 1
        else:
            assert cell.hole_diameter_m > cell.peg_diameter_m
    assert 0 < refused < 10  # H7/k6 on 30 mm: -15 to +19 um of diametral clearance


def test_a_bad_fit_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    result = run_cli("run", str(TABLE5), "--set", "cell.fit=H7/q6", "--out", str(out), cwd=tmp_path)
    err = one_line_error(result)
    assert "cell.fit" in err and "'q'" in err
    assert not out.exists()


def test_a_run_records_the_diameters_it_drew(tmp_path):
    from screwbench import run_scenario

    scenario = load_scenario(TABLE5, ["cell.fit=H7/g6", "run.seed=2", *SHORT])
    cell = scenario.cell_config()
    summary = run_scenario(scenario).summary
    assert summary.hole_diameter_mm == pytest.approx(1e3 * cell.hole_diameter_m, abs=1e-9)
    assert summary.peg_diameter_mm == pytest.approx(1e3 * cell.peg_diameter_m, abs=1e-9)
    assert summary.peg_diameter_mm != 29.96  # drawn, not the file's


@pytest.mark.parametrize("fit", ["H7/g6", "H7/f7"])
def test_a_fit_names_its_zones_in_the_resolved_scenario(fit):
    scenario = load_scenario(TABLE5, [f"cell.fit={fit}"])
    assert scenario.to_dict()["cell"]["fit"] == fit


def test_the_screw_plans_for_the_diameters_the_run_draws():
    # Eq. 28-32 plan with the run's clearance: a 20 mm H7/f7 part (20-62 um diametral) from a
    # file whose own peg is 29.96 mm plans for the drawn pair, not a negative clearance.
    from screwbench.scenario.planning import plan_inputs

    overrides = ["cell.fit=H7/f7", "cell.hole_diameter_mm=20", "controller.strategy=screw"]
    scenario = load_scenario(TABLE5, [*overrides, "run.seed=5"])
    cell = scenario.cell_config()
    inputs = plan_inputs(scenario, 1.0)
    assert inputs.clearance_m == pytest.approx(cell.hole_diameter_m - cell.peg_diameter_m)
    assert inputs.radius_m == pytest.approx(0.5 * cell.peg_diameter_m)
    assert 20e-6 <= inputs.clearance_m <= 62e-6  # ISO 286: H7 +21/0, f7 -20/-41 um on 20 mm


def _summaries(*trees):
    return [RunSummary.from_json_dict({"status": "inserted", **tree}) for tree in trees]


def test_the_twist_turns_about_the_peg_the_run_draws():
    # Eq. 42's pitch h = r / (r/h) uses the peg's radius: at 50 mm the drawn peg's, not the
    # file's 29.96 mm (a run labelled r/h 1 would turn at r/h 1.67), and such a part is not
    # the paper's (its Table 5 values are not put beside it).
    from screwbench.experiments.clearance import _papers_part, screw_radius_m

    overrides = ["cell.fit=H7/g6", "cell.hole_diameter_mm=50", "controller.strategy=screw"]
    scenario = load_scenario(TABLE5, [*overrides, "run.seed=1"])
    assert screw_radius_m(scenario) == pytest.approx(0.5 * scenario.cell_config().peg_diameter_m)
    assert 24.98e-3 <= screw_radius_m(scenario) <= 24.9955e-3  # g6 on 50 mm: -9/-25 um
    paper = {"scenario": {"cell": {"peg_diameter_mm": 29.96, "hole_diameter_mm": 30.0}}}
    assert _papers_part(_summaries(paper))
    fitted = {"scenario": {"cell": {**paper["scenario"]["cell"], "fit": "H7/g6"}}}
    assert not _papers_part(_summaries(fitted))
    drawn = {**paper, "peg_diameter_mm": 29.9871, "hole_diameter_mm": 30.005}
    assert not _papers_part(_summaries(drawn))


def test_a_peg_diameter_the_fit_replaces_is_noted():
    # table5.yaml sets peg_diameter_mm 29.96: with a fit the run draws its own, and says so
    notes = load_scenario(TABLE5, ["cell.fit=H7/g6"]).notes
    assert any("peg_diameter_mm is not used" in n for n in notes)
    assert not any("peg_diameter_mm" in n for n in load_scenario(TABLE5).notes)
