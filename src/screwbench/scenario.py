"""Scenario files: YAML -> frozen, validated dataclasses (units in the key names).

A scenario has the sections `cell`, `misalignment`, `controller`, `sensor` and `run`, plus
`name`, `robot` and `experiment`; an experiment's own parameters live in the section named
after it (`point_contact`, `interference`), which validates itself and says what the
experiment changes in the cell (`cell_fields`). Unknown keys, wrong types, unknown names and
out-of-range values raise `ConfigError` naming the key path (and the closest valid name);
`load_scenario` adds the file name. `--set key.path=value` overrides are applied to the YAML
tree before validation, so they are checked like the file itself.

To add an experiment: its section here (with `validate` and `cell_fields`), its name in
`Scenario.experiment`, and its module in `screwbench.experiments`.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import re
import types
import typing
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from screwbench import planner, theory
from screwbench.cell import CellConfig, ContactConfig, ElasticBore, SensorConfig
from screwbench.cell import validate as validate_cell
from screwbench.cell.config import ToolCompliance
from screwbench.control import STRATEGIES, AdmittanceGains
from screwbench.errors import (
    ConfigError,
    ScenarioFileError,
    ScrewConstraintWarning,
    did_you_mean,
)
from screwbench.robots import ROBOTS

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Vec6 = tuple[float, float, float, float, float, float]


@dataclass(frozen=True, kw_only=True)
class CellSection:
    """Peg and hole (mm). Paper, Section V.C: 29.96 mm aluminium peg, 30.00 mm hole.

    `peg_chamfer_mm` is the radial size of the peg's tip chamfer (45 deg; the paper gives none:
    0.5 mm is an assumption, a machined peg's usual lead); null: a round nose (the elastic peg of
    the interference fit, the point-contact bench). `hole_edge_radius_mm` breaks the edge between
    hole chamfer and bore (assumption, 0.1-0.3 mm). `friction` is mu across the turning lay
    (axially, what a linear insertion measures); `friction_anisotropy` is mu along the lay
    (circumferentially) over it (`ContactConfig.anisotropy`; docs/experiments.md says how its
    default was calibrated). `tool_torsion_scale` scales the sensor's and the grasp's torsional
    stiffness about the tool axis (`ToolCompliance`; 1: the sourced values; the report's
    twist-loss ablation sets 100).
    """

    peg_diameter_mm: float = 29.96
    peg_length_mm: float = 80.0
    peg_chamfer_mm: float | None = 0.5
    hole_diameter_mm: float = 30.0
    hole_depth_mm: float = 60.0
    hole_chamfer_mm: float = 1.0
    hole_chamfer_angle_deg: float = 45.0
    hole_edge_radius_mm: float = 0.2
    hole_facets: int = 32
    friction: float = 0.15
    friction_anisotropy: float = 0.96  # calibrated: Table 1's median k'/k (docs/experiments.md)
    tool_torsion_scale: float = 1.0
    cone: Literal["elliptic", "pyramidal"] = "elliptic"


@dataclass(frozen=True, kw_only=True)
class MisalignmentSection:
    """Pose errors that the controller does not know (mm, deg).

    `peg_offset_mm` is the peg mounted off-centre in the gripper: the offset d between the peg
    axis and the tool axis the arm turns it about (Eq. 26-29's axis offset, d = its norm).
    `draw_tilt_deg: [lo, hi]` draws the hole tilt per `run.seed` instead of setting it: its
    magnitude uniform in [lo, hi], its azimuth uniform over 0-360 deg (the direction of a
    fixture error is unknown); `draw_offset_mm: [lo, hi]` likewise draws the hole offset's
    magnitude and direction, and `draw_peg_offset_mm: [lo, hi]` the peg's offset in the gripper
    (the axis offset d of Eq. 26-27). The draw is recorded in summary.json (`hole_pose_error`);
    the ranges a real cell's fixturing spans are in docs/cell_parameters.md.
    `random_tilt_deg` and `random_offset_mm` are standard deviations of a hole tilt (random
    direction) and a hole offset (each axis) drawn from `run.seed` and added to the above: the
    run-to-run scatter of a real cell's fixturing (Table 5's 10 repeats).
    """

    hole_offset_mm: Vec2 = (0.0, 0.0)
    hole_tilt_deg: float = 0.0
    hole_tilt_azimuth_deg: float = 0.0
    draw_tilt_deg: Vec2 | None = None
    draw_offset_mm: Vec2 | None = None
    draw_peg_offset_mm: Vec2 | None = None
    peg_offset_mm: Vec2 = (0.0, 0.0)
    peg_tilt_deg: float = 0.0
    peg_tilt_azimuth_deg: float = 0.0
    random_tilt_deg: float = 0.0
    random_offset_mm: float = 0.0

    def validate(self) -> None:
        """Raise `ConfigError` naming the first invalid field."""
        for name in ("random_tilt_deg", "random_offset_mm"):
            if getattr(self, name) < 0:
                raise ConfigError(f"misalignment.{name}", "must be >= 0 (a standard deviation)")
        for name in DRAWN:
            span = getattr(self, name)
            if span is not None and not 0 <= span[0] <= span[1]:
                raise ConfigError(
                    f"misalignment.{name}", f"must be [lo, hi] with 0 <= lo <= hi, got {list(span)}"
                )

    def overridden_draws(self) -> list[str]:
        """The draws a set (non-zero) value replaces: `draw_tilt_deg` under a set
        `hole_tilt_deg`, and so on (a set value wins; summary.json notes it)."""
        return [d for d, what in DRAWN.items() if getattr(self, d) is not None and self._set(what)]

    def drawn(self, name: str) -> bool:
        """Whether the range `name` (a key of `DRAWN`) is drawn: given, and not overridden."""
        return getattr(self, name) is not None and not self._set(DRAWN[name])

    def _set(self, what: str) -> bool:
        value = getattr(self, what)
        return any(value) if isinstance(value, tuple) else value != 0


# A drawn range -> the value that, when set (non-zero), replaces the draw.
DRAWN = {
    "draw_tilt_deg": "hole_tilt_deg",
    "draw_offset_mm": "hole_offset_mm",
    "draw_peg_offset_mm": "peg_offset_mm",
}


@dataclass(frozen=True, kw_only=True)
class ControllerSection:
    """Eq. 41 admittance and Eq. 42 screw term.

    `stiffness` is K_e = (k_x, k_y, k_z, k_thx, k_thy, k_thz) in mm/N (translations) and
    deg/(N m) (rotations) per admittance step: the time T_s the tool takes to insert
    `admittance_step_mm` at v_a (0.5 mm: 500 ms at 1 mm/s), or a fixed `admittance_step_ms` if
    that is given. Every control period of `control_period_ms` applies the fraction period / T_s
    of it (docs/controller.md);
    `damping` is B_e in the same units times s; `reference_wrench` is F_ref (N, N m), tool
    frame. `screw: auto` lets the reciprocation planner (Eq. 28-32, `screwbench.planner`) choose
    the strategy's r/h and motion step from `resonance_hz` (f_r) and the factors `k_m`, `k_i`,
    `k_f`; explicit screw parameters that violate Eq. 28-32 load with a warning.
    `screw_increment` is the dz that Eq. 42 turns by: the "programmed" increment of the same
    step, v_a T (the SPEC's reading: the paper revises the dthz of the Delta P whose dz Eq. 41
    commands, so a held-up peg keeps turning, the arm supplying M_z), or the "actual" insertion
    of the last period (turns only as far as the peg goes in; position control, K_e = 0, always
    turns by the programmed increment).
    `strategy` is a name of `screwbench.control.STRATEGIES`.
    """

    strategy: str = "linear"
    r_over_h: float = 1.0
    insertion_speed_mm_s: float = 1.0
    motion_step_mm: float = 1.0
    stiffness: Vec6 = (0.006, 0.006, 0.01, 0.003, 0.003, 0.003)
    damping: Vec6 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    reference_wrench: Vec6 = (0.0, 0.0, -50.0, 0.0, 0.0, 0.0)
    control_period_ms: float = 12.0
    admittance_step_mm: float = 0.5
    admittance_step_ms: float | None = None
    screw: Literal["manual", "auto"] = "manual"
    screw_increment: Literal["programmed", "actual"] = "programmed"
    resonance_hz: float = 20.0
    k_m: float = 0.3
    k_i: float = 0.3
    k_f: float = 0.7

    @property
    def admittance_step_s(self) -> float:
        """T_s: the time to insert `admittance_step_mm` at v_a, or the fixed `admittance_step_ms`.

        Per unit of depth the admittance then corrects alike at every speed, so the moment the
        tilted hole needs (M ~ v_a T_s / k_theta, docs/controller.md) does not grow with v_a.
        """
        if self.admittance_step_ms is not None:
            return self.admittance_step_ms * 1e-3
        return self.admittance_step_mm / self.insertion_speed_mm_s

    def gains(self) -> AdmittanceGains:
        """The Eq. 41 gains in SI."""
        return AdmittanceGains.from_paper_units(
            stiffness_mm_deg=self.stiffness,
            damping_mm_deg=self.damping,
            reference_wrench=self.reference_wrench,
            period_s=self.control_period_ms * 1e-3,
            insertion_speed_m_s=self.insertion_speed_mm_s * 1e-3,
            step_s=self.admittance_step_s,
        )

    @property
    def effective_r_over_h(self) -> float:
        """The r/h the strategy really runs at (0 for linear insertion)."""
        return STRATEGIES.get(self.strategy).effective_r_over_h(self.r_over_h)


@dataclass(frozen=True, kw_only=True)
class SensorSection:
    """The wrist F/T sensor (the paper's "ABB Sensor 165": 165 N, 15 N m, ~0.9 kg, 33 mm).

    `bias_*` is a zero offset the controller does not know. The defaults of the rest are an
    ABB/ATI-class sensor read by the robot controller (docs/cell_parameters.md has every
    source): a new sample every 4 ms (the IRC5's 4.032 ms cycle reads a 7 kHz stream), 4 ms old
    (0.3 ms in the sensor, a cycle on the way), quantised to full scale / 5200 (a Gamma's
    range-to-resolution ratio: 0.032 N, 0.0029 N m), a zero left after the tare of one step
    (drawn per run), and a drift of ~0.06 N over a 30 s run (drawn per run).
    """

    mass_kg: float = 0.9
    thickness_mm: float = 33.0
    force_range_n: float = 165.0
    torque_range_nm: float = 15.0
    force_noise_n: float = 0.0
    torque_noise_nm: float = 0.0
    cutoff_hz: float | None = None
    bias_n: Vec3 = (0.0, 0.0, 0.0)
    bias_nm: Vec3 = (0.0, 0.0, 0.0)
    tool_mass_error_kg: float = 0.0
    sample_rate_hz: float | None = 250.0
    latency_ms: float = 4.0
    force_lsb_n: float = 0.032
    torque_lsb_nm: float = 0.0029
    bias_sd_n: float = 0.03
    bias_sd_nm: float = 0.003
    drift_sd_n_s: float = 0.002
    drift_sd_nm_s: float = 1e-4


@dataclass(frozen=True, kw_only=True)
class RunSection:
    """What to simulate and how long.

    `depth_mm` is the peg-tip depth below the chamfer bottom at which the run ends; `window_mm`
    the depth range of the summary means; `jam_time_s` how long the depth may stall while the
    axial force holds at the reference before the run is called jammed. Stalled means slower than
    `jam_speed_fraction` of v_a: a peg creeping at 3 % of v_a against a 100 N push is stuck (it
    takes minutes for the last millimetre, where the time limit would call it jammed anyway).
    """

    depth_mm: float = 30.0
    window_mm: Vec2 = (22.0, 28.0)
    timestep_ms: float = 2.0
    seed: int = 0
    jam_time_s: float = 2.0
    jam_speed_fraction: float = 0.1
    approach_mm: float = 1.0
    max_time_s: float | None = None


@dataclass(frozen=True, kw_only=True)
class PointContactSection:
    """The point-contact bench (Fig. 12, Tables 1-2): the peg's edge slides along a plane at
    beta0 to its axis, first linearly, then with the screw twist of `controller.r_over_h`.

    `normal_force_n` is the push the servos are set up for (the achieved N is measured);
    `stage_mm` the slide of each stage at `controller.insertion_speed_mm_s`; the first
    `discard_fraction` of each stage is transient and left out of the means.
    """

    plane_tilt_deg: float = 0.5
    normal_force_n: float = 20.0
    stage_mm: float = 0.3
    settle_s: float = 0.5
    discard_fraction: float = 0.3
    contact_depth_mm: float = 5.0

    def validate(self, cell: CellSection, prefix: str = "point_contact") -> None:
        """Raise `ConfigError` naming the first out-of-range key."""
        for name in ("normal_force_n", "stage_mm", "settle_s"):
            _positive(f"{prefix}.{name}", getattr(self, name))
        if not 0 <= self.discard_fraction < 0.9:
            raise ConfigError(f"{prefix}.discard_fraction", "must lie in [0, 0.9)")

    def cell_fields(self, cell: CellSection) -> dict[str, Any]:
        """What the bench changes in the cell: a tilted plane instead of the hole."""
        return {
            "fixture": "plane",
            "peg_chamfer_m": None,  # the bench slides the round peg's edge (Fig. 12)
            "plane_tilt_rad": math.radians(self.plane_tilt_deg),
            "plane_contact_depth_m": self.contact_depth_mm * 1e-3,
        }


@dataclass(frozen=True, kw_only=True)
class InterferenceSection:
    """The elastic peg of an interference fit (Eq. 33-39, Tables 3-4; `screwbench.fixtures`).

    The peg's modulus is `youngs_modulus_mpa` if given, else converted from `shore_a` (Gent).
    `taper_top_diameter_mm` makes the peg a cone from `cell.peg_diameter_mm` at the tip to
    that diameter over `taper_length_mm` (the paper's 29-34 mm peg); null: a straight peg.
    """

    shore_a: float = 65.0
    youngs_modulus_mpa: float | None = None
    poisson_ratio: float = 0.49
    density_kg_m3: float = 1150.0
    taper_top_diameter_mm: float | None = None
    taper_length_mm: float = 40.0
    ring_pitch_mm: float = 1.0
    patches_per_ring: int = 12
    patch_mass_kg: float = 0.3
    damping_ratio: float = 1.0

    @property
    def youngs_modulus_pa(self) -> float:
        if self.youngs_modulus_mpa is not None:
            return self.youngs_modulus_mpa * 1e6
        return theory.shore_a_to_youngs_modulus(self.shore_a)

    def elastic_bore(self) -> ElasticBore:
        """The section as the cell's elastic bore (SI)."""
        return ElasticBore(
            youngs_modulus_pa=self.youngs_modulus_pa,
            poisson_ratio=self.poisson_ratio,
            ring_pitch_m=self.ring_pitch_mm * 1e-3,
            patches_per_ring=self.patches_per_ring,
            patch_mass_kg=self.patch_mass_kg,
            damping_ratio=self.damping_ratio,
        )

    def validate(self, cell: CellSection, prefix: str = "interference") -> None:
        """Raise `ConfigError` naming the first out-of-range key."""
        if self.youngs_modulus_mpa is None and not 20 <= self.shore_a <= 80:
            raise ConfigError(
                f"{prefix}.shore_a",
                f"the Shore A -> E conversion holds for 20-80, got {self.shore_a}",
            )
        if self.youngs_modulus_mpa is not None:  # the keys in units: before ElasticBore's SI
            _positive(f"{prefix}.youngs_modulus_mpa", self.youngs_modulus_mpa)
        for name in ("density_kg_m3", "taper_length_mm", "ring_pitch_mm"):
            _positive(f"{prefix}.{name}", getattr(self, name))
        # The rest under the section's own keys (poisson_ratio, patches_per_ring, ...).
        self.elastic_bore().validate(prefix)
        if self.taper_top_diameter_mm is not None and not (
            self.taper_top_diameter_mm > cell.peg_diameter_mm
            and self.taper_length_mm < cell.peg_length_mm
        ):
            raise ConfigError(
                f"{prefix}.taper_top_diameter_mm",
                "must exceed cell.peg_diameter_mm (the tip), over a taper_length_mm inside the peg",
            )

    def cell_fields(self, cell: CellSection) -> dict[str, Any]:
        """What the interference fit changes in the cell: the elastic bore and the peg."""
        taper = None
        if self.taper_top_diameter_mm is not None:
            taper = (self.taper_top_diameter_mm * 1e-3, self.taper_length_mm * 1e-3)
        return {
            "fixture": "elastic_bore",
            "peg_chamfer_m": None,  # Eq. 35-37's lead-in is the round nose's
            # a moulded rubber peg has no turning lay: isotropic friction (assumption)
            "contact": ContactConfig(cone=cell.cone, anisotropy=1.0),
            "elastic": self.elastic_bore(),
            "peg_taper": taper,
            "peg_density_kg_m3": self.density_kg_m3,
        }


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """A whole scenario file.

    `experiment` picks the paper's experiment: "clearance" (Section V.C, the insertion loop
    into a rigid bore), "interference" (Section V.B, the same loop into an elastic fit, section
    `interference`) or "point_contact" (Section V.A, section `point_contact`).
    """

    name: str = "scenario"
    robot: str = "irb1200_5_09"
    experiment: Literal["clearance", "interference", "point_contact"] = "clearance"
    cell: CellSection = field(default_factory=CellSection)
    misalignment: MisalignmentSection = field(default_factory=MisalignmentSection)
    controller: ControllerSection = field(default_factory=ControllerSection)
    sensor: SensorSection = field(default_factory=SensorSection)
    run: RunSection = field(default_factory=RunSection)
    point_contact: PointContactSection = field(default_factory=PointContactSection)
    interference: InterferenceSection = field(default_factory=InterferenceSection)
    # Not a YAML key: what loading found worth saying that is not a warning (module docstring
    # of `scenario_from_dict`); recorded in summary.json.
    notes: tuple[str, ...] = field(default=(), compare=False, metadata={"yaml": False})

    def validate(self) -> None:
        """Raise `ConfigError` naming the first out-of-range value (key path)."""
        ROBOTS.check(self.robot)
        self._validate_controller()
        self._validate_run()
        self.misalignment.validate()
        _positive("cell.tool_torsion_scale", self.cell.tool_torsion_scale)
        # Every experiment section validates itself, whichever experiment runs.
        for section in self._experiment_sections():
            getattr(self, section).validate(self.cell, section)
        validate_cell(self.cell_config())

    def _validate_controller(self) -> None:
        c = self.controller
        STRATEGIES.check(c.strategy)
        _positive("controller.insertion_speed_mm_s", c.insertion_speed_mm_s)
        _positive("controller.motion_step_mm", c.motion_step_mm)
        _positive("controller.control_period_ms", c.control_period_ms)
        _positive("controller.admittance_step_mm", c.admittance_step_mm)
        if c.admittance_step_ms is not None:
            _positive("controller.admittance_step_ms", c.admittance_step_ms)
        if c.r_over_h < 0:
            raise ConfigError("controller.r_over_h", f"must be >= 0, got {c.r_over_h}")
        STRATEGIES.get(c.strategy).validate(c.r_over_h)
        for i, k in enumerate(c.stiffness):
            if k < 0:
                raise ConfigError(f"controller.stiffness[{i}]", f"must be >= 0, got {k}")

    def _validate_run(self) -> None:
        c, r = self.controller, self.run
        _positive("run.depth_mm", r.depth_mm)
        _positive("run.timestep_ms", r.timestep_ms)
        _positive("run.jam_time_s", r.jam_time_s)
        if not 0 < r.jam_speed_fraction < 1:
            raise ConfigError("run.jam_speed_fraction", "must lie in (0, 1)")
        if not 0 <= r.window_mm[0] < r.window_mm[1] <= r.depth_mm:
            raise ConfigError(
                "run.window_mm",
                f"must satisfy 0 <= lo < hi <= run.depth_mm, got {list(r.window_mm)}",
            )
        if c.control_period_ms < r.timestep_ms or not _is_multiple(
            c.control_period_ms, r.timestep_ms
        ):
            raise ConfigError(
                "controller.control_period_ms",
                f"must be a multiple of run.timestep_ms ({r.timestep_ms})",
            )
        nose = 0.0 if self.cell.peg_chamfer_mm is not None else 0.5 * self.cell.peg_diameter_mm
        if r.depth_mm > self.cell.hole_depth_mm - nose - 0.5:
            raise ConfigError("run.depth_mm", "the peg would hit the hole floor")

    @classmethod
    def _experiment_sections(cls) -> list[str]:
        """The fields that are experiment sections: those named like an experiment."""
        names = typing.get_args(_type_hints(cls)["experiment"])
        return [f.name for f in dataclasses.fields(cls) if f.name in names]

    @property
    def experiment_section(self) -> PointContactSection | InterferenceSection | None:
        """The section of the experiment this scenario runs (None: it has no parameters)."""
        return getattr(self, self.experiment, None)

    @property
    def is_clearance_fit(self) -> bool:
        """Whether the peg goes into a rigid bore with clearance (what Eq. 28-32 plan for)."""
        return self.cell_config().fixture == "rigid_bore"

    def cell_config(self) -> CellConfig:
        """The cell in SI units (validated by `CellConfig.validate`)."""
        c, m, s = self.cell, self.misalignment, self.sensor
        hole_offset, hole_tilt, hole_azimuth = self.hole_pose_error()
        fields = dict(
            robot=self.robot,
            peg_diameter_m=c.peg_diameter_mm * 1e-3,
            peg_length_m=c.peg_length_mm * 1e-3,
            hole_diameter_m=c.hole_diameter_mm * 1e-3,
            hole_depth_m=c.hole_depth_mm * 1e-3,
            hole_chamfer_m=c.hole_chamfer_mm * 1e-3,
            hole_chamfer_angle_rad=math.radians(c.hole_chamfer_angle_deg),
            hole_edge_radius_m=c.hole_edge_radius_mm * 1e-3,
            peg_chamfer_m=None if c.peg_chamfer_mm is None else c.peg_chamfer_mm * 1e-3,
            hole_facets=c.hole_facets,
            friction=c.friction,
            contact=ContactConfig(cone=c.cone, anisotropy=c.friction_anisotropy),
            tool=_scaled_torsion(ToolCompliance(), c.tool_torsion_scale),
            hole_offset_m=hole_offset,
            hole_tilt_rad=hole_tilt,
            hole_tilt_azimuth_rad=hole_azimuth,
            peg_offset_m=self.peg_offset_m(),
            peg_tilt_rad=math.radians(m.peg_tilt_deg),
            peg_tilt_azimuth_rad=math.radians(m.peg_tilt_azimuth_deg),
            approach_height_m=self.run.approach_mm * 1e-3,
            timestep_s=self.run.timestep_ms * 1e-3,
            setpoint_ramp_s=self.controller.control_period_ms * 1e-3,
            sensor=SensorConfig(
                mass_kg=s.mass_kg,
                thickness_m=s.thickness_mm * 1e-3,
                force_range_n=s.force_range_n,
                torque_range_nm=s.torque_range_nm,
                force_noise_std_n=s.force_noise_n,
                torque_noise_std_nm=s.torque_noise_nm,
                cutoff_hz=s.cutoff_hz,
                seed=self.run.seed,
                tool_mass_error_kg=s.tool_mass_error_kg,
                bias=(*s.bias_n, *s.bias_nm),
                sample_rate_hz=s.sample_rate_hz,
                latency_s=s.latency_ms * 1e-3,
                force_lsb_n=s.force_lsb_n,
                torque_lsb_nm=s.torque_lsb_nm,
                bias_sd_n=s.bias_sd_n,
                bias_sd_nm=s.bias_sd_nm,
                drift_sd_n_s=s.drift_sd_n_s,
                drift_sd_nm_s=s.drift_sd_nm_s,
            ),
        )
        fields.update(self._experiment_cell())  # the experiment has the last word
        return CellConfig(**fields)

    def hole_pose_error(self) -> tuple[tuple[float, float], float, float]:
        """Hole offset (m), tilt and tilt azimuth (rad) of this run: the set values or the
        drawn ones (`draw_tilt_deg`, `draw_offset_mm`), plus the seeded scatter (a tilt vector
        is that plus a random one of std `random_tilt_deg`)."""
        m = self.misalignment
        offset = np.array(m.hole_offset_mm) * 1e-3
        azimuth = math.radians(m.hole_tilt_azimuth_deg)
        tilt = math.radians(m.hole_tilt_deg)
        if m.draw_tilt_deg is not None or m.draw_offset_mm is not None:
            draw = np.random.default_rng([self.run.seed, 0xD2A3])  # its own stream
            tilt_draw = math.radians(draw.uniform(*(m.draw_tilt_deg or (0.0, 0.0))))
            azimuth_draw = draw.uniform(0.0, 2 * math.pi)
            if m.drawn("draw_tilt_deg"):
                tilt, azimuth = tilt_draw, azimuth_draw
            if m.drawn("draw_offset_mm"):
                size, direction = (
                    draw.uniform(*m.draw_offset_mm) * 1e-3,
                    draw.uniform(0, 2 * math.pi),
                )
                offset = size * np.array([math.cos(direction), math.sin(direction)])
        tilt_vec = tilt * np.array([math.cos(azimuth), math.sin(azimuth)])
        if m.random_tilt_deg > 0 or m.random_offset_mm > 0:
            rng = np.random.default_rng([self.run.seed, 0x5C3E])  # apart from the sensor's
            offset = offset + rng.normal(0.0, m.random_offset_mm * 1e-3, 2)
            tilt_vec = tilt_vec + rng.normal(0.0, math.radians(m.random_tilt_deg), 2)
        tilt = float(np.hypot(*tilt_vec))
        azimuth = (
            float(math.atan2(tilt_vec[1], tilt_vec[0])) % (2 * math.pi) if tilt > 0 else azimuth
        )
        return (float(offset[0]), float(offset[1])), tilt, azimuth

    def peg_offset_m(self) -> tuple[float, float]:
        """The peg's offset in the gripper (m): set, or drawn per seed (`draw_peg_offset_mm`)."""
        m = self.misalignment
        if not m.drawn("draw_peg_offset_mm"):
            return (m.peg_offset_mm[0] * 1e-3, m.peg_offset_mm[1] * 1e-3)
        draw = np.random.default_rng([self.run.seed, 0xA0F5])  # its own stream
        size, direction = draw.uniform(*m.draw_peg_offset_mm) * 1e-3, draw.uniform(0, 2 * math.pi)
        return (size * math.cos(direction), size * math.sin(direction))

    def hole_pose_error_record(self) -> dict[str, Any]:
        """`hole_pose_error` in the scenario's units, for summary.json (what this run drew)."""
        (x, y), tilt, azimuth = self.hole_pose_error()
        return {
            "hole_offset_mm": [round(x * 1e3, 6), round(y * 1e3, 6)],
            "hole_offset_norm_mm": round(math.hypot(x, y) * 1e3, 6),
            "hole_tilt_deg": round(math.degrees(tilt), 6),
            "hole_tilt_azimuth_deg": round(math.degrees(azimuth), 4),
            "peg_offset_mm": [round(v * 1e3, 6) for v in self.peg_offset_m()],
        }

    def _experiment_cell(self) -> dict[str, Any]:
        """The cell fields the experiment changes (fixture, elastic bore, taper)."""
        section = self.experiment_section
        return {} if section is None else section.cell_fields(self.cell)

    def to_dict(self) -> dict[str, Any]:
        """The resolved scenario as plain YAML/JSON data (its YAML keys only)."""
        tree = _plain(dataclasses.asdict(self))
        return {
            f.name: tree[f.name] for f in dataclasses.fields(self) if f.metadata.get("yaml", True)
        }


def _scaled_torsion(tool: ToolCompliance, scale: float) -> ToolCompliance:
    """`tool` with the sensor's and the grasp's torsion about the tool axis times `scale`."""
    if scale == 1.0:
        return tool
    sensor, grip = list(tool.sensor_stiffness), list(tool.grip_stiffness)
    sensor[5] *= scale
    grip[5] *= scale
    return dataclasses.replace(tool, sensor_stiffness=tuple(sensor), grip_stiffness=tuple(grip))


def _positive(path: str, value: float) -> None:
    if not value > 0:
        raise ConfigError(path, f"must be > 0, got {value}")


def _is_multiple(a: float, b: float) -> bool:
    n = round(a / b)
    return n >= 1 and abs(n * b - a) <= 1e-9 * a


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # libyaml's parser: ~10x faster
    """PyYAML's safe loader with YAML 1.2's floats: `1e0`, `1.0e-3`, `-2E+1` are numbers
    (YAML 1.1, PyYAML's rule, wants a dot and a signed exponent and reads them as strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def load_yaml(text: str) -> Any:
    """YAML text -> data: safe, with YAML 1.2's floats (`_Loader`)."""
    return yaml.load(text, Loader=_Loader)


_safe_load = load_yaml


@functools.cache
def _type_hints(cls: type) -> dict[str, Any]:
    """The resolved annotations of a section's fields, in field order (resolving them is slow:
    a 450-run sweep validates 450 scenarios before it starts)."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if f.metadata.get("yaml", True)}


def _convert(tp: Any, value: Any, path: str) -> Any:
    """`value` checked against (and converted to) the annotation `tp`."""
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(path or "<root>", f"must be a mapping, got {type(value).__name__}")
        hints = _type_hints(tp)
        kwargs = {}
        for key, item in value.items():
            sub = f"{path}.{key}" if path else str(key)
            if key not in hints:
                guess = did_you_mean(str(key), hints)
                hint = f"; did you mean {guess!r}?" if guess else ""
                raise ConfigError(sub, f"unknown key{hint} (expected one of {', '.join(hints)})")
            kwargs[key] = _convert(hints[key], item, sub)
        return tp(**kwargs)
    if origin is Literal:
        choices = typing.get_args(tp)
        if value not in choices:
            guess = did_you_mean(str(value), map(str, choices))
            hint = f"; did you mean {guess!r}?" if guess else ""
            raise ConfigError(
                path, f"must be one of {', '.join(map(str, choices))}, got {value!r}{hint}"
            )
        return value
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _convert(inner, value, path)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise ConfigError(path, f"must be a list of {len(args)} numbers, got {value!r}")
        return tuple(
            _convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=True))
        )
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(path, f"must be finite, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"must be an integer, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"must be a string, got {value!r}")
        return value
    raise TypeError(f"unsupported annotation {tp!r} at {path}")  # a bug, not bad input


def apply_override(tree: dict[str, Any], assignment: str) -> None:
    """Apply one `key.path=value` override (value parsed as YAML) to a scenario tree."""
    key, sep, raw = assignment.partition("=")
    parts = key.strip().split(".")
    if not sep or not all(p.strip() for p in parts):
        raise ConfigError("--set", f"expected key.path=value, got {assignment!r}")
    node = tree
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(key, "is not a section")
    try:
        node[parts[-1]] = _safe_load(raw)
    except yaml.YAMLError as exc:
        raise ConfigError(key, f"value is not valid YAML: {raw!r}") from exc


def scenario_from_dict(tree: dict[str, Any]) -> Scenario:
    """Build and validate a scenario from a YAML tree.

    With `controller.screw: auto` the planner's choice replaces strategy, r/h and motion step;
    explicit screw parameters are checked against Eq. 28-32. A violation of Eq. 28 (mating
    precision) or Eq. 30 (resonance) is issued as a `ScrewConstraintWarning`. Eq. 32 says how
    much friction reduction the user asks for (k_f): its violation is a warning only when
    `controller.k_f` differs from the default; against the default (0.7, ours, not the paper's,
    whose own Table 5 runs r/h 0.6 and 1) it is a note, kept in `Scenario.notes` and
    summary.json, so a resolved scenario reloads as quietly as it loaded.
    """
    scenario = _convert(Scenario, tree, "")
    scenario.validate()
    c = scenario.controller
    if c.screw == "auto" and not scenario.is_clearance_fit:
        raise ConfigError("controller.screw", "auto plans clearance fits only (Eq. 28-32)")
    if c.screw == "auto":
        result = planner.plan(plan_inputs(scenario, r_over_h=None))
        if not result.feasible:
            raise ConfigError("controller.screw", "auto: no feasible stroke: " + result.violated[0])
        c = dataclasses.replace(
            c, strategy="screw", r_over_h=result.r_over_h, motion_step_mm=result.motion_step_mm
        )
        scenario = dataclasses.replace(scenario, controller=c)
        scenario.validate()
    elif c.effective_r_over_h > 0 and scenario.is_clearance_fit:
        inputs = plan_inputs(scenario, c.r_over_h)
        user_k_f = c.k_f != ControllerSection.k_f
        notes = []
        for problem in planner.check(inputs, c.r_over_h, c.motion_step_mm * 1e-3):
            if problem.startswith("Eq. 32") and not user_k_f:
                notes.append(f"controller: {problem}")
            else:
                warnings.warn(ScrewConstraintWarning(f"controller: {problem}"), stacklevel=2)
        scenario = dataclasses.replace(scenario, notes=tuple(notes))
    replaced = [
        f"misalignment: {DRAWN[d]} is set, so the {d} range is not drawn"
        for d in scenario.misalignment.overridden_draws()
    ]
    if replaced:
        scenario = dataclasses.replace(scenario, notes=(*scenario.notes, *replaced))
    return scenario


def plan_inputs(scenario: Scenario, r_over_h: float | None) -> planner.PlanInputs:
    """The planner's inputs for a scenario's cell, misalignment and controller."""
    c, cell, m = scenario.controller, scenario.cell, scenario.misalignment
    inputs = planner.PlanInputs(
        clearance_m=(cell.hole_diameter_mm - cell.peg_diameter_mm) * 1e-3,
        # a drawn offset is unknown to the planner: it plans for the largest the range allows
        axis_offset_m=(
            m.draw_peg_offset_mm[1]
            if m.drawn("draw_peg_offset_mm")
            else math.hypot(*m.peg_offset_mm)
        )
        * 1e-3,
        resonance_hz=c.resonance_hz,
        radius_m=0.5e-3 * cell.peg_diameter_mm,
        speed_m_s=c.insertion_speed_mm_s * 1e-3,
        k_m=c.k_m,
        k_i=c.k_i,
        k_f=c.k_f,
        r_over_h=r_over_h,
        preferred_motion_step_m=c.motion_step_mm * 1e-3,
    )
    try:
        inputs.validate()
    except ConfigError as exc:  # the only inputs a validated scenario can get wrong
        raise ConfigError(f"controller.{exc.param}", exc.problem) from None
    return inputs


def load_scenario(
    path: str | Path, overrides: list[str] | dict[str, Any] | None = None
) -> Scenario:
    """Read, override and validate a scenario file.

    Args:
        path: the scenario YAML.
        overrides: `key.path=value` strings (as `--set` takes them) or a {key.path: value}
            mapping, applied to the file's tree before validation.

    Raises:
        ScenarioFileError: file missing, empty, not YAML, or any field invalid (message names
            the file, the key path and the problem on one line).
    """
    path = Path(path)
    if isinstance(overrides, dict):
        overrides = [f"{k}={json.dumps(v)}" for k, v in overrides.items()]
    try:
        tree = _safe_load(path.read_text())
    except (FileNotFoundError, IsADirectoryError):
        raise ScenarioFileError(path, ConfigError("<file>", "not found")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioFileError(path, ConfigError("<file>", f"cannot read it ({exc})")) from None
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        where = f" at line {line + 1}" if line is not None else ""
        raise ScenarioFileError(path, ConfigError("<file>", f"not valid YAML{where}")) from None
    if tree is None:
        raise ScenarioFileError(path, ConfigError("<file>", "is empty (a scenario is a mapping)"))
    if not isinstance(tree, dict):
        raise ScenarioFileError(path, ConfigError("<root>", "must be a mapping of sections"))
    try:
        for assignment in overrides or []:
            apply_override(tree, assignment)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ScrewConstraintWarning)
            scenario = scenario_from_dict(tree)
    except ConfigError as exc:
        raise ScenarioFileError(path, exc) from None
    for w in caught:  # re-issued with the file's name
        warnings.warn(w.category(f"{path}: {w.message}"), stacklevel=2)
    return scenario


def shipped_scenarios() -> Path:
    """The scenarios/ folder shipped with screwbench: inside the installed package (the wheel
    carries it; importlib.resources), or at the top of a source checkout (editable install).

    Raises:
        ConfigError: neither exists (a broken install).
    """
    from importlib.resources import files

    packaged = files("screwbench") / "scenarios"
    if packaged.is_dir():
        return Path(str(packaged))
    checkout = Path(__file__).resolve().parents[2] / "scenarios"
    if (checkout / "table5.yaml").is_file():
        return checkout
    raise ConfigError("scenarios", "the shipped scenarios are missing; reinstall screwbench")
