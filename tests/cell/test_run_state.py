"""A run's state apart from the built cell (`cell.run_state`): two runs of one shared cell,
stepped interleaved period by period or at once in two threads, each give the result they give
alone on a cell of their own, bit for bit; and a run leaves the cell's compiled model as built
(the pairs, the step, the contact's impedance, the arm's table test)."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import load_scenario
from screwbench.cell import Cell, RunState, build_cell
from screwbench.cell.stepping import Stepper
from screwbench.experiments import insertion_setup
from screwbench.experiments.clearance import screw_radius_m
from screwbench.scenario.model import Scenario
from screwbench.sim.result import RunResult

# 3 mm through the mouth at its own finer step, under error control, with the pairs pruned
# (all on by default but the mouth step): a linear run and a screw run of the same drawn cell.
COMMON = ["run.depth_mm=3", "run.window_mm=[0,3]", "run.seed=1", "run.mouth_timestep_ms=0.125"]
RUNS = {
    "linear": COMMON,
    "screw": [*COMMON, "controller.strategy=screw", "controller.r_over_h=2"],
}
KEYS = ("mean_fz_window_n", "max_penetration_mm", "refined_periods", "mj_steps", "sim_time_s")
# What a run switches, in the compiled model (`cell.run_state`'s docstring).
SWITCHED = (
    "pair_geom1",
    "pair_geom2",
    "geom_contype",
    "pair_solref",
    "pair_solimp",
    "geom_solref",
    "geom_solimp",
)


def _scenarios() -> dict[str, Scenario]:
    scenarios = {k: load_scenario(SCENARIOS / "table5.yaml", v) for k, v in RUNS.items()}
    configs = {s.cell_config() for s in scenarios.values()}
    assert len(configs) == 1  # one cell serves both
    return scenarios


def _run(scenario: Scenario) -> RunResult:
    """The insertion run of `scenario` (on the cell `insertion_setup.build_cell` gives)."""
    return insertion_setup.run_insertion_scenario(
        scenario, None, screw_radius_m=screw_radius_m(scenario)
    )


def _snapshot(cell: Cell) -> dict[str, np.ndarray]:
    m = cell.model
    out = {name: getattr(m, name).copy() for name in SWITCHED}
    out["timestep"] = np.array(m.opt.timestep)
    out["disableflags"] = np.array(m.opt.disableflags)
    return out


class _Turns:
    """A round robin of threads over control periods: each steps one period, then the next
    still running does (`Stepper.advance` waits for its turn)."""

    def __init__(self, n: int) -> None:
        self.cond = threading.Condition()
        self.running, self.turn = list(range(n)), 0
        self.index: dict[int, int] = {}  # thread ident -> its place

    def advance(self, original: Callable[[Stepper], str]) -> Callable[[Stepper], str]:
        def advance(stepper: Stepper) -> str:
            i = self.index[threading.get_ident()]
            with self.cond:
                self.cond.wait_for(lambda: self.running[self.turn] == i)
            try:
                return original(stepper)
            finally:
                with self.cond:
                    self.turn = (self.running.index(i) + 1) % len(self.running)
                    self.cond.notify_all()

        return advance

    def finish(self, i: int) -> None:
        with self.cond:
            k = self.running.index(i)
            self.running.remove(i)
            self.turn = k % len(self.running) if self.running else 0
            self.cond.notify_all()


def _in_threads(
    cell: Cell, scenarios: dict[str, Scenario], turns: _Turns | None
) -> dict[str, RunResult]:
    """Both runs on `cell` at once, one thread each (with `turns`, period by period in turn)."""
    results: dict[str, RunResult] = {}
    errors: list[BaseException] = []

    def work(i: int, name: str) -> None:
        try:
            if turns is not None:
                turns.index[threading.get_ident()] = i
            results[name] = _run(scenarios[name])
        except BaseException as exc:  # noqa: BLE001 (re-raised in the main thread)
            errors.append(exc)
        finally:
            if turns is not None:
                turns.finish(i)

    threads = [threading.Thread(target=work, args=(i, n)) for i, n in enumerate(scenarios)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return results


@pytest.fixture(scope="module")
def alone() -> dict[str, RunResult]:
    """Each run alone, on a cell of its own."""
    return {name: _run(scenario) for name, scenario in _scenarios().items()}


def _assert_same(got: dict[str, RunResult], alone: dict[str, RunResult]) -> None:
    for name, result in alone.items():
        assert got[name].status == result.status
        assert np.array_equal(got[name].table, result.table), name
        got_tree, alone_tree = got[name].summary.to_json_dict(), result.summary.to_json_dict()
        assert [got_tree[k] for k in KEYS] == [alone_tree[k] for k in KEYS], name


def test_the_runs_exercise_what_a_run_switches(alone):
    """(What the other tests rely on: the two runs differ, and they refine the step and prune
    the pairs, so that a run sharing the cell's model would see the other's switches.)"""
    linear, screw = alone["linear"], alone["screw"]
    assert not np.array_equal(linear.table[:50], screw.table[:50])
    refined = [r.summary.to_json_dict()["refined_periods"] for r in (linear, screw)]
    assert sum(int(n) for n in refined if isinstance(n, int)) > 0
    assert all(int(r.summary.to_json_dict()["mj_steps"] or 0) > 0 for r in alone.values())


def test_two_runs_of_one_cell_stepped_in_turn_each_give_their_own_result(alone, monkeypatch):
    scenarios = _scenarios()
    cell = build_cell(next(iter(scenarios.values())).cell_config())
    before = _snapshot(cell)
    turns = _Turns(len(scenarios))
    monkeypatch.setattr(Stepper, "advance", turns.advance(Stepper.advance))
    monkeypatch.setattr(insertion_setup, "build_cell", lambda config: cell)
    _assert_same(_in_threads(cell, scenarios, turns), alone)
    after = _snapshot(cell)
    for name, value in before.items():  # the cell's model as it was built
        assert np.array_equal(after[name], value), name


def test_two_runs_of_one_cell_in_two_threads_each_give_their_own_result(alone, monkeypatch):
    scenarios = _scenarios()
    cell = build_cell(next(iter(scenarios.values())).cell_config())
    monkeypatch.setattr(insertion_setup, "build_cell", lambda config: cell)
    _assert_same(_in_threads(cell, scenarios, None), alone)


def test_a_run_leaves_the_cells_compiled_model_as_built(alone, monkeypatch):
    scenario = _scenarios()["linear"]
    cell = build_cell(scenario.cell_config())
    built = _snapshot(cell)
    monkeypatch.setattr(insertion_setup, "build_cell", lambda config: cell)
    result = _run(scenario)
    assert np.array_equal(result.table, alone["linear"].table)
    after = _snapshot(cell)
    for name, value in built.items():
        assert np.array_equal(after[name], value), name
    # while a run's own model is switched: the mouth's step, its pairs parked at home
    run = RunState(cell)
    assert run.model is not cell.model and run.stages is not None
    assert run.model.opt.timestep == cell.config.timestep_s  # (home is above the mouth)
    assert not np.array_equal(run.model.pair_geom1, cell.model.pair_geom1)
    assert np.array_equal(_snapshot(cell)["pair_geom1"], built["pair_geom1"])


def test_a_run_at_the_mouth_step_has_the_contact_of_a_run_at_that_step():
    # (about 1 s) The mouth's finer step (`run.mouth_timestep_ms`) gives the pairs the contact
    # a run at that step uniformly has (its time constant, the integrator's row factor at that
    # step: the same static stiffness): an independent computation, the impedance a cell
    # compiled at a uniform 0.125 ms gives its pairs. Out of the mouth, the base step's again.
    from screwbench.cell.frames import pose
    from screwbench.cell.probe import place_tool

    table5 = SCENARIOS / "table5.yaml"
    cell = build_cell(load_scenario(table5, ["run.mouth_timestep_ms=0.125"]).cell_config())
    uniform = build_cell(load_scenario(table5, ["run.timestep_ms=0.125"]).cell_config())
    run = RunState(cell)
    for depth_m, step_s, reference in ((0.3e-3, 0.125e-3, uniform), (10e-3, 0.5e-3, cell)):
        place_tool(run, cell.T_world_hole @ pose(np.eye(3), np.array([0.0, 0.0, depth_m])))
        run.stage_contacts()
        assert run.model.opt.timestep == step_s
        for name in ("pair_solref", "pair_solimp", "geom_solref", "geom_solimp"):
            np.testing.assert_allclose(
                getattr(run.model, name), getattr(reference.model, name), rtol=1e-12
            )
