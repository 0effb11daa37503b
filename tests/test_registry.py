"""Every registry and every entry, looped over (Menagerie-style): a new robot, fixture,
strategy, experiment, writer or shipped scenario is tested without editing a test."""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil
from typing import Any

import mujoco
import numpy as np
import pytest

import screwbench
from conftest import SCENARIOS, SHORT, SWEEP_FILES
from screwbench.cell import FIXTURES, build_cell
from screwbench.cell.fixtures import Fixture
from screwbench.control import STRATEGIES, Strategy, effective_r_over_h
from screwbench.errors import UnknownNameError
from screwbench.experiments import EXPERIMENTS, Experiment, run_scenario
from screwbench.outputs.run_folder import WRITERS, Writer, write_run
from screwbench.registry import Registry
from screwbench.robots import ROBOTS, RobotProfile
from screwbench.scenario import Scenario, load_scenario, scenario_from_dict
from screwbench.scenario.model import ExperimentSection

SHIPPED = sorted(p for p in SCENARIOS.glob("*.yaml") if p.name not in SWEEP_FILES)
CONTRACTS: dict[str, type] = {
    "robot": RobotProfile,
    "fixture": Fixture,
    "strategy": Strategy,
    "experiment": Experiment,
    "output writer": Writer,
}


def _registries() -> list[Registry[Any]]:
    """Every `Registry` defined anywhere in the package (found, not listed)."""
    found: dict[int, Registry[Any]] = {}
    for info in pkgutil.walk_packages(screwbench.__path__, "screwbench."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if isinstance(value, Registry):
                found[id(value)] = value
    return list(found.values())


REGISTRIES = _registries()


def test_every_registry_is_found_and_has_a_contract():
    assert {r.kind for r in REGISTRIES} == set(CONTRACTS)  # a new registry needs a contract


@pytest.mark.parametrize("registry", REGISTRIES, ids=lambda r: r.kind)
def test_every_entry_keeps_its_familys_contract(registry):
    assert len(registry) > 0
    for name in registry:
        assert isinstance(registry.get(name), CONTRACTS[registry.kind]), name


@pytest.mark.parametrize("registry", REGISTRIES, ids=lambda r: r.kind)
def test_an_unknown_name_lists_the_valid_ones_and_the_closest(registry):
    first = registry.names()[0]
    with pytest.raises(UnknownNameError) as err:
        registry.get(first + "x")
    assert err.value.choices == registry.names() and err.value.param == registry.param
    assert f"did you mean {first!r}?" in err.value.problem and "\n" not in str(err.value)


def _steps_without_warnings(scenario: Scenario, periods: int = 50) -> None:
    cell = build_cell(scenario.cell_config())
    m = cell.model
    data = cell.make_data()
    substeps = int(round(scenario.controller.control_period_s / m.opt.timestep))
    for _ in range(periods):
        mujoco.mj_step(m, data, nstep=substeps)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qacc))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_scenario_builds_and_steps_50_periods(path):
    _steps_without_warnings(load_scenario(path))


@pytest.mark.parametrize("robot", ROBOTS.names())
def test_every_robot_holds_the_table5_cell_for_50_periods(robot):
    assert ROBOTS.get(robot).name == robot
    _steps_without_warnings(load_scenario(SCENARIOS / "table5.yaml", [f"robot={robot}"]))


@pytest.mark.parametrize("name", EXPERIMENTS.names())
def test_every_experiment_has_a_shipped_scenario_and_its_section_loads(name):
    assert any(load_scenario(p).experiment == name for p in SHIPPED)
    section = EXPERIMENTS.get(name).section
    s = scenario_from_dict({"experiment": name})
    assert (s.section is None) == (section is None)
    if section is not None:  # its own dataclass, with defaults that validate
        assert dataclasses.is_dataclass(section) and issubclass(section, ExperimentSection)
        assert type(s.section) is section and name in s.to_dict()


@pytest.mark.parametrize("name", STRATEGIES.names())
def test_every_strategy_loads_and_its_motion_term_matches_its_twist(name):
    s = scenario_from_dict({"controller": {"strategy": name, "r_over_h": 1.5}})
    k = effective_r_over_h(s.controller)
    assert k in (0.0, 1.5)
    term = STRATEGIES.get(name).motion_term(s.controller, 0.015)
    assert (term is None) == (k == 0.0)
    if term is not None:  # a twist of pitch h = r / k turns dz / h over an increment dz
        turned = sum(abs(term.rotation(1e-5)) for _ in range(10))
        assert turned == pytest.approx(1e-4 * k / 0.015, rel=1e-9)


def test_every_fixture_is_reached_by_a_shipped_scenario():
    used = {load_scenario(p).cell_config().fixture for p in SHIPPED}
    assert used == set(FIXTURES.names())


@pytest.fixture(scope="module")
def short_run():
    return run_scenario(load_scenario(SCENARIOS / "clearance_screw.yaml", SHORT))


@pytest.mark.parametrize("name", WRITERS.names())
def test_every_writer_writes_the_files_it_names_and_runs_by_default(name, short_run, tmp_path):
    files = write_run(short_run, tmp_path / name, [name])
    assert files and all((tmp_path / name / f).stat().st_size > 0 for f in files)
    default = write_run(short_run, tmp_path / "all")  # every registered writer, unasked
    assert set(files) <= set(default)


# --- a new experiment: its module alone, registered; no other file touched ------------------


@dataclasses.dataclass(frozen=True, kw_only=True)
class _PushSection(ExperimentSection):
    """A push to a depth, as a new experiment declares its own keys."""

    depth_m: float = screwbench.units.param(1.0, "mm", gt=0)


class _Push(Experiment):
    """The clearance fit's loop to the section's depth, and one number of its own."""

    name = "push"
    section = _PushSection

    def run(self, scenario, progress=None):
        depth = scenario.section.depth_m * 1e3
        short = [f"run.depth_mm={depth}", f"run.window_mm=[0, {depth}]"]
        s = load_scenario(SCENARIOS / "clearance_linear.yaml", short)
        result = EXPERIMENTS.get("clearance").run(s, progress)
        result.summary = result.summary.with_extra(
            {"pushed_to_mm": result.summary.depth_reached_mm}
        )
        return result

    def result_line(self, scenario, summary):
        return f"pushed to {summary.extra['pushed_to_mm']:.2f} mm"


def test_a_new_experiment_registers_with_its_own_section(tmp_path):
    path = tmp_path / "push.yaml"
    path.write_text("experiment: push\npush:\n  depth_mm: 1.5\n")
    with EXPERIMENTS.registered("push", _Push()):
        s = load_scenario(path)
        assert isinstance(s.section, _PushSection) and s.section.depth_m == pytest.approx(1.5e-3)
        result = run_scenario(s)
        assert result.summary.extra["pushed_to_mm"] >= 1.5
        assert s.to_dict()["push"] == {"depth_mm": 1.5}
        with pytest.raises(screwbench.ConfigError, match="push.depth_mm: must be > 0"):
            load_scenario(path, ["push.depth_mm=-1"])
    with pytest.raises(screwbench.ConfigError, match="unknown experiment 'push'"):
        load_scenario(path)  # gone with its registration
