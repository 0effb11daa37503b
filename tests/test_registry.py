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
from screwbench.cell.config import FixtureSection
from screwbench.cell.fixtures import Fixture
from screwbench.control import STRATEGIES, Strategy, effective_r_over_h
from screwbench.control.config import StrategySection
from screwbench.control.motion_term import MotionTerm
from screwbench.errors import UnknownNameError
from screwbench.experiments import EXPERIMENTS, Experiment, run_scenario
from screwbench.outputs.run_folder import WRITERS, Writer, write_run
from screwbench.registry import Registry
from screwbench.robots import ROBOTS, RobotProfile
from screwbench.scenario import Scenario, load_scenario, scenario_from_dict
from screwbench.scenario.conversion import to_tree
from screwbench.scenario.model import ExperimentSection
from screwbench.units import file_fields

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
def test_every_entry_is_registered_under_the_name_it_carries(registry):
    for name in registry:  # (spelled once, in the class: `Registry.add` reads it)
        assert registry.get(name).name == name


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
    k = effective_r_over_h(s.controller)  # the strategy's own answer (a share of r/h, or 0)
    assert 0.0 <= k <= 1.5
    term = STRATEGIES.get(name).motion_term(s.controller, 0.015)
    assert (term is None) == (k == 0.0)
    if term is not None:  # a twist of pitch h = r / k turns dz / h over an increment dz
        turned = sum(abs(term.rotation(1e-5)) for _ in range(10))
        assert turned == pytest.approx(1e-4 * k / 0.015, rel=1e-9)


@pytest.mark.parametrize("name", STRATEGIES.names())
def test_every_strategys_section_is_its_own_and_its_keys_load_flat_in_controller(name):
    strategy = STRATEGIES.get(name)
    section = strategy.section
    if section is None:
        return
    assert dataclasses.is_dataclass(section) and issubclass(section, StrategySection)
    default = section()
    default.validate()  # its defaults are valid
    s = scenario_from_dict({"controller": {"strategy": name, **to_tree(default)}})
    assert s.controller.section(section) == default
    assert set(to_tree(default)) <= set(s.to_dict()["controller"])  # resolved, flat
    assert set(strategy.parameters) <= set(file_fields(section)) | set(
        file_fields(type(s.controller))
    )


def test_a_key_two_strategies_declare_they_declare_alike():
    declared: dict[str, tuple[Any, ...]] = {}
    for name in STRATEGIES:
        section = STRATEGIES.get(name).section
        if section is None:
            continue
        for key, f in file_fields(section).items():
            same = (f.default, f.type, dict(f.metadata))
            assert declared.setdefault(key, same) == same, f"{name}: {key}"


@pytest.mark.parametrize("name", FIXTURES.names())
def test_every_fixtures_section_is_its_own_and_a_cell_without_it_is_refused(name):
    fixture = FIXTURES.get(name)
    cell = next(c for c in (load_scenario(p).cell_config() for p in SHIPPED) if c.fixture == name)
    assert (cell.fixture_section is None) == (fixture.section is None)
    if fixture.section is not None:
        assert dataclasses.is_dataclass(fixture.section)
        assert issubclass(fixture.section, FixtureSection)
        assert type(cell.fixture_section) is fixture.section
    other = next(
        f.section() for f in FIXTURES.entries() if f.section not in (None, fixture.section)
    )
    with pytest.raises(screwbench.ConfigError, match="cell.fixture_section"):
        fixture.validate(dataclasses.replace(cell, fixture_section=other), "cell")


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
    with EXPERIMENTS.registered(_Push()):
        s = load_scenario(path)
        assert isinstance(s.section, _PushSection) and s.section.depth_m == pytest.approx(1.5e-3)
        result = run_scenario(s)
        assert result.summary.extra["pushed_to_mm"] >= 1.5
        assert s.to_dict()["push"] == {"depth_mm": 1.5}
        with pytest.raises(screwbench.ConfigError, match="push.depth_mm: must be > 0"):
            load_scenario(path, ["push.depth_mm=-1"])
    with pytest.raises(screwbench.ConfigError, match="unknown experiment 'push'"):
        load_scenario(path)  # gone with its registration


# --- a new strategy with a parameter of its own: its module alone, registered ---------------


@dataclasses.dataclass(frozen=True, kw_only=True)
class _HalfTwistSection(StrategySection):
    """The half twist's keys: the screw's r/h, and the share of it turned."""

    r_over_h: float = screwbench.control.strategy.r_over_h_param()
    twist_share: float = screwbench.units.param(0.5, gt=0, le=1)


class _HalfTwistTerm(MotionTerm):
    def __init__(self, r_over_h: float, radius_m: float) -> None:
        self.pitch_m = radius_m / r_over_h

    def rotation(self, dz_m: float) -> float:
        return dz_m / self.pitch_m


class _HalfTwist(Strategy):
    """A continuous twist at `twist_share` of r/h."""

    name = "half_twist"
    parameters = ("r_over_h", "twist_share")
    section = _HalfTwistSection

    def twist_r_over_h(self, controller):
        own = controller.section(_HalfTwistSection)
        return own.twist_share * own.r_over_h

    def motion_term(self, controller, radius_m):
        return _HalfTwistTerm(self.twist_r_over_h(controller), radius_m)


def test_a_new_strategy_registers_with_its_own_key(tmp_path):
    path = tmp_path / "half.yaml"
    path.write_text("controller:\n  strategy: half_twist\n  r_over_h: 2\n  twist_share: 0.25\n")
    with STRATEGIES.registered(_HalfTwist()):
        s = load_scenario(path)
        assert s.controller.twist_share == 0.25 and s.effective_r_over_h == pytest.approx(0.5)
        assert s.to_dict()["controller"]["twist_share"] == 0.25
        assert load_scenario(SCENARIOS / "table5.yaml").controller.twist_share == 0.5  # default
        with pytest.raises(screwbench.ConfigError, match="controller.twist_share: must be > 0"):
            load_scenario(path, ["controller.twist_share=0"])
        for test in (
            test_every_strategy_loads_and_its_motion_term_matches_its_twist,
            test_every_strategys_section_is_its_own_and_its_keys_load_flat_in_controller,
        ):
            test("half_twist")
        test_a_key_two_strategies_declare_they_declare_alike()
    with pytest.raises(screwbench.ConfigError, match="controller.twist_share: unknown key"):
        load_scenario(path)  # gone with its registration
