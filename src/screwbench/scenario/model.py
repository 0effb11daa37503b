"""A scenario (`Scenario`): the whole file as one frozen, validated tree, and the cell it builds.

A scenario has the sections `cell` (`CellConfig`), `misalignment`, `controller`
(`ControllerConfig`), `sensor` (`SensorConfig`) and `run`, plus `name`, `robot` and
`experiment`; the experiment's own parameters are its section (`ExperimentSection`, named in the
file after the experiment), carried here generically. `cell_config` composes the cell a run
builds: the `cell` section with what the other sections decide (the robot, the drawn fixture
error, the timestep, the controller's period, the sensor with the run's seed) and what the
experiment puts in it. Loading (YAML, overrides, the experiment's section class) is
`screwbench.scenario.loading`, above the experiments.
"""

from __future__ import annotations

import dataclasses
import re
from abc import ABC
from dataclasses import dataclass, field
from typing import Any

from screwbench.cell import CellConfig, SensorConfig
from screwbench.cell import validate as validate_cell
from screwbench.cell.error_control import ErrorControlConfig
from screwbench.cell.fixtures import FIXTURES
from screwbench.control import ControllerConfig, effective_r_over_h, validate_controller
from screwbench.errors import ConfigError
from screwbench.json_types import JsonObject, JsonValue
from screwbench.robots import ROBOTS
from screwbench.scenario import draws
from screwbench.scenario.conversion import shown, to_tree
from screwbench.scenario.sections import Misalignment, RunConfig
from screwbench.units import check_bounds, derived, whole_steps


class ExperimentSection(ABC):  # noqa: B024 (a base type with defaults, nothing abstract)
    """The base of an experiment's own section (a frozen, keyword-only dataclass beside its
    experiment, named in the file after the experiment: `point_contact:`, `interference:`).

    The scenario carries it generically; `screwbench.scenario.loading` finds its class through
    the experiment's registry entry (`Experiment.section`).
    """

    def validate(self, scenario: Scenario, prefix: str) -> None:
        """Raise `ConfigError` naming the first invalid key (bounds, and what the section
        needs of the rest of the scenario)."""
        check_bounds(self, prefix)

    def cell_presets(self) -> dict[str, JsonValue]:
        """The `cell` keys this experiment sets (file keys, file units): they are the resolved
        scenario's `cell` values, and a scenario that sets one itself is refused
        (`cell_with_presets`)."""
        return {}

    def apply_to_cell(self, cell: CellConfig, scenario: Scenario) -> CellConfig:
        """The cell as this experiment builds it (its fixture and what it derives from the
        cell's keys: never a key of `cell`, which `cell_presets` sets visibly), for `scenario`
        (whose other sections it may read: the run's depth, the controller)."""
        return cell


def cell_with_presets(
    tree: dict[str, Any], section: ExperimentSection | None, experiment: str
) -> dict[str, Any]:
    """A scenario's file tree with the `cell` keys its experiment presets
    (`ExperimentSection.cell_presets`) put in its `cell` section.

    Raises:
        ConfigError: the tree's `cell` sets a preset key to another value (the key named; the
            same value, as a resolved scenario restates it, is accepted).
    """
    presets = {} if section is None else section.cell_presets()
    cell = tree.get("cell") or {}
    if not presets or not isinstance(cell, dict):
        return tree  # (a `cell` that is no mapping is refused by the conversion)
    for key, value in presets.items():
        if key in cell and cell[key] != value:
            raise ConfigError(
                f"cell.{key}",
                f"is set by experiment {experiment!r} (to {shown(value)}), got "
                f"{shown(cell[key])}: remove it from the scenario",
            )
    return {**tree, "cell": {**cell, **presets}}


NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,99}")  # a scenario's name: a folder name


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A whole scenario file (module docstring).

    `experiment` picks the paper's experiment, a name of `screwbench.experiments.EXPERIMENTS`:
    "clearance" (Section V.C, the insertion loop into a rigid bore), "interference" (Section
    V.B, the same loop into an elastic fit, section `interference`) or "point_contact"
    (Section V.A, section `point_contact`). `section` is that experiment's section (None for an
    experiment without one); `notes` what loading found worth saying that is not a warning
    (recorded in summary.json).
    """

    name: str = "scenario"
    robot: str = "irb1200_5_09"
    experiment: str = "clearance"
    cell: CellConfig = field(default_factory=CellConfig)
    misalignment: Misalignment = field(default_factory=Misalignment)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    run: RunConfig = field(default_factory=RunConfig)
    section: ExperimentSection | None = derived(None)
    notes: tuple[str, ...] = derived((), compare=False)

    def validate(self) -> None:
        """Raise `ConfigError` naming the first out-of-range value (key path)."""
        if not NAME.fullmatch(self.name):
            raise ConfigError(
                "name",
                f"{shown(self.name)} is not a folder name: letters, digits, '_', '-' and '.', "
                "1-100 of them, not starting with '.' (runs go to runs/<name>)",
            )
        ROBOTS.check(self.robot)
        # every section's own keys first (a key out of its bounds is named as such, not by a
        # check across sections that its value upset), then what the sections need of each other
        validate_controller(self.controller)
        self.run.validate()
        self.misalignment.validate()  # (before the draws `cell_config` makes)
        self.sensor.validate()
        if self.section is not None:  # (before the cell: its presets are in the cell)
            self.section.validate(self, self.experiment)
        check_bounds(self.cell, "cell")
        if self.section is not None:
            self._validate_presets(self.section)
        self._validate_timing()
        validate_cell(self.cell_config())

    def _validate_presets(self, section: ExperimentSection) -> None:
        """The cell holds what the experiment presets (a scenario built in code, or changed with
        `dataclasses.replace`, may not hold what a loaded one does)."""
        cell = to_tree(self.cell)
        for key, value in section.cell_presets().items():
            if cell[key] != value:
                raise ConfigError(
                    f"cell.{key}",
                    f"experiment {self.experiment!r} runs with {shown(value)}, got "
                    f"{shown(cell[key])} (`ExperimentSection.cell_presets`)",
                )

    def _validate_timing(self) -> None:
        c, r = self.controller, self.run
        if not whole_steps(c.control_period_s, r.timestep_s):
            raise ConfigError(
                "controller.control_period_ms",
                f"must be a multiple of run.timestep_ms ({r.timestep_s * 1e3:g})",
            )
        fine = r.mouth_timestep_s  # (not finer than the step: the step throughout)
        if fine is not None and fine < r.timestep_s and not whole_steps(r.timestep_s, fine):
            raise ConfigError(
                "run.mouth_timestep_ms",
                f"must divide run.timestep_ms ({r.timestep_s * 1e3:g}) into whole steps, got "
                f"{fine * 1e3:g} (null: the step throughout)",
            )
        nose = 0.0 if self.cell.peg_chamfer_m is not None else 0.5 * self.diameters_m()[1]
        if r.depth_m > self.cell.hole_depth_m - nose - 0.5e-3:
            raise ConfigError("run.depth_mm", "the peg would hit the hole floor")
        cell = self.cell_config()  # (the experiment's peg: a taper, a round nose)
        needed = r.depth_m + cell.chamfer_depth_m
        if cell.free_length_m < needed:
            raise ConfigError(
                "cell.peg_length_mm",
                f"{cell.peg_length_m * 1e3:g} mm leaves {cell.free_length_m * 1e3:.3g} mm of peg "
                f"below the gripper's fingers; run.depth_mm {r.depth_m * 1e3:g} needs "
                f"{needed * 1e3:.3g} mm (the depth and the hole's chamfer): the fingers would "
                "enter the hole",
            )

    @property
    def effective_r_over_h(self) -> float:
        """The r/h of the twist this scenario's strategy drives (0: none, linear insertion)."""
        return effective_r_over_h(self.controller)

    @property
    def is_clearance_fit(self) -> bool:
        """Whether the peg goes into a rigid bore with clearance (what Eq. 28-32 plan for)."""
        return FIXTURES.get(self.cell_config().fixture).clearance_fit

    def diameters_m(self) -> tuple[float, float]:
        """(hole, peg) diameters of the run: the file's, or those its seed draws in the zones of
        an ISO fit (`cell.fit`, `draws.fit_diameters_m`)."""
        return draws.fit_diameters_m(self.cell, self.run.seed)

    def cell_config(self) -> CellConfig:
        """The cell a run builds (module docstring; validated by `cell.validate`)."""
        m, seed = self.misalignment, self.run.seed
        hole_offset, hole_tilt, hole_azimuth = draws.hole_pose_error(m, seed)
        hole_diameter, peg_diameter = self.diameters_m()
        cell = dataclasses.replace(
            self.cell,
            robot=self.robot,
            hole_diameter_m=hole_diameter,
            peg_diameter_m=peg_diameter,
            hole_offset_m=hole_offset,
            hole_tilt_rad=hole_tilt,
            hole_tilt_azimuth_rad=hole_azimuth,
            peg_offset_m=draws.peg_offset_m(m, seed),
            peg_tilt_rad=m.peg_tilt_rad,
            peg_tilt_azimuth_rad=m.peg_tilt_azimuth_rad,
            approach_height_m=self.run.approach_m,
            timestep_s=self.run.timestep_s,
            mouth_timestep_s=_finer(self.run.mouth_timestep_s, self.run.timestep_s),
            prune_pairs=self.run.prune_pairs,
            error_control=ErrorControlConfig(
                trip_m=self.run.error_trip_m,
                max_halvings=self.run.error_max_halvings,
                stall_halvings=self.run.error_stall_halvings,
                loads_at_rest=self.cell.cone == "elliptic",
                trip_settled=self.run.error_trip_settled,
            )
            if self.run.error_control
            else None,
            setpoint_ramp_s=self.controller.control_period_s,
            sensor=dataclasses.replace(self.sensor, seed=seed),
        )
        return cell if self.section is None else self.section.apply_to_cell(cell, self)

    def hole_pose_error_record(self) -> JsonObject:
        """`hole_pose_error` in the scenario's units, for summary.json (what this run drew)."""
        return draws.pose_error_record(self.misalignment, self.run.seed)

    def to_dict(self) -> dict[str, Any]:
        """The resolved scenario as plain YAML/JSON data: its file keys, in file units (the
        experiment's section under the experiment's name)."""
        tree = to_tree(self)
        if self.section is not None:
            tree[self.experiment] = to_tree(self.section)
        return tree


def _finer(fine_s: float | None, step_s: float) -> float | None:
    """The mouth's step if it is finer than the run's (None: the run's step throughout)."""
    return fine_s if fine_s is not None and fine_s < step_s else None
