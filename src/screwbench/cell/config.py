"""Parameters of the cell (SI): `CellConfig`, the scenario section `cell`, with the tool's
springs (`ToolCompliance`) and the chain's mass scaling (`QuasiStatic`).

Every field is declared once (`screwbench.units.param`: SI name and value, the unit a file
writes it in, its bounds); the scenario file's `cell:` section is this dataclass. Fields made
with `derived()` are not keys: the scenario sets them from its other sections (the robot, the
drawn fixture error, the run's timestep, the controller's period, the sensor with the run's
seed, and what the experiment puts in the cell: its fixture, with the fixture's own
parameters, a `FixtureSection` beside the fixture's class). `screwbench.cell.build` turns a
`CellConfig` into a MuJoCo model; nothing here imports it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from screwbench.cell.contact import ContactConfig
from screwbench.cell.error_control import ErrorControlConfig
from screwbench.cell.sensor import SensorConfig
from screwbench.errors import ConfigError
from screwbench.iso286 import fit_limits
from screwbench.units import check_bounds, derived, param, whole_steps

ConeType = Literal["elliptic", "pyramidal"]
Vec6 = tuple[float, float, float, float, float, float]
# Bounds of the keys (file units): generous, finite, each beyond what a cell of this kind has.
# Pegs and holes of 1-500 mm (the paper's are 30 mm), lengths up to 1 m (the arm reaches
# 0.9 m), chamfers and edge rounds up to a quarter of the widest peg (`CellConfig.validate`
# then checks them against this peg's).
MIN_DIAMETER_MM = 1.0
MAX_DIAMETER_MM = 500.0
MAX_LENGTH_MM = 1000.0
MAX_DENSITY_KG_M3 = 25000.0  # above osmium's 22 590, the densest element
MAX_FRICTION = 2.0  # dry pairs 0.05-1.2; rubber and clean metals reach 1-2
MAX_STIFFNESS = 1e12  # N/m and N m/rad: five orders above the sensor's (a rigid link)
MAX_MODE_HZ = 1e4  # the tool's physical modes are 0.4-1.9 kHz; nothing above is resolved
MAX_TOOL_KG = 10.0  # the IRB 1200's payload is 5-7 kg
MAX_TOOL_MM = 500.0  # the gripper's reach below the sensor face


@dataclass(frozen=True, kw_only=True)
class FixtureSection:
    """The base of a fixture's own parameters (a frozen, keyword-only dataclass beside its
    fixture, `Fixture.section`: the elastic bore's `cell.elastic.ElasticBore`, the plane's
    `cell.fixtures.PlaneSection`), carried by the cell as `CellConfig.fixture_section`."""

    def validate(self, prefix: str) -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)


@dataclass(frozen=True, kw_only=True)
class QuasiStatic:
    """Mass scaling of the compliance chain: inertia (MuJoCo armature, which has no weight)
    added so that no mode of the arm or the tool lies above a few tens of hertz.

    Why: every stiffness of the chain comes from a source, and with the physical inertias the
    gripper/sensor modes sit at 0.4-1.9 kHz and the wrist's at 100-130 Hz, far above what
    dt = 2 ms resolves and above the contact itself (MuJoCo's contact time constant is 2 dt:
    a ~40 Hz response). Backward Euler then puts the peg at its spring equilibrium every step,
    and when that equilibrium jumps (a slip on the hole's edge, a wedge letting go) the peg
    jumps with it through walls whose contacts were not detected yet (docs/contact_model.md).
    Scaling the mass of modes that do not matter to a quasi-static process is the standard
    cure of explicit finite-element practice ("mass scaling"); it keeps every static
    stiffness (K_tcp, the friction reallocation, the tare) exact. A numerical device: each
    value is a scenario key (`cell.quasi_static.*`; null: the physical inertias).

    Attributes:
        tool_hz: the tool's six modes (peg on the gripper/sensor springs) sit here; None: the
            physical inertias.
        tool_damping_ratio: their damping ratio (the scaled modes would otherwise ring after
            every slip; a physical structural damping of 2-5 % does not matter once scaled).
        tool_torsion_hz: the tool's torsion mode about the peg axis (the one a screw's twist
            and its reversals drive) sits here; None: the physical inertia.
        arm_hz: each arm joint's local mode (its stiffness against the inertia it sees at
            home) is brought down to this at most, joint 6 excepted; None: the physical
            inertias.
        axis6_hz: the same for joint 6, the axis that turns the peg; None: its physical
            inertia.
    """

    tool_hz: float | None = param(None, "Hz", gt=0, le=MAX_MODE_HZ)
    tool_torsion_hz: float | None = param(None, "Hz", gt=0, le=MAX_MODE_HZ)
    tool_damping_ratio: float = param(0.5, ge=0, le=10)
    arm_hz: float | None = param(None, "Hz", gt=0, le=MAX_MODE_HZ)
    axis6_hz: float | None = param(None, "Hz", gt=0, le=MAX_MODE_HZ)

    def validate(self, prefix: str = "cell.quasi_static") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)


@dataclass(frozen=True, kw_only=True)
class ToolCompliance:
    """The F/T sensor and the gripper between the flange and the peg, as springs (`cell.tool`;
    every number's source or range: docs/cell_parameters.md).

    Attributes:
        sensor_stiffness: (x, y, z in N/m; rx, ry, rz in N m/rad) about the sensor's mid-plane.
            The paper's "ABB Sensor 165" publishes none; the figures commonly quoted for an ATI
            Gamma-class sensor (9.1e6 / 1.8e7 N/m, 1.1e4 / 1.6e4 N m/rad, unverified here),
            rounded; range x0.5-2.
        sensor_tool_fraction: the share of the sensor's mass below its gauges (assumption).
        gripper_kg: the gripper's mass (a small parallel gripper: 0.5-1 kg, assumption).
        gripper_com_m: its centre of mass below the sensor face (assumption).
        grip_centre_m: where the fingers hold the peg, below the sensor face (assumption).
        grip_length_m: the fingers' pads along the peg (assumption): below them, the peg is
            free to go into the hole.
        grip_stiffness: the grasp at the grip centre: lateral 5e6 N/m (1e6-1e7: two aluminium
            fingers of 10 x 20 mm, 40 mm long, 3 E I / L^3 each, in series with jaw guides and
            contacts), axial 1e6 N/m (3e5-3e6, the contacts' shear: assumption), tilt 6e3
            N m/rad (2e3-2e4: the fingers' end rotation, E I / L each), torsion 3e3 N m/rad
            (1e3-1e4: 2 k_finger r^2).
        grip_torque_nm: the torque about the peg axis at which the peg turns in the fingers:
            a two-finger grasp holds T = 2 mu_g N_jaw r (both jaws' contact lines at the peg's
            radius r slide when it turns): metal jaws mu_g 0.15-0.3 on aluminium, 100-200 N
            per jaw, r = 15 mm give 0.45-1.8 N m (assumption: 0.9 N m, mu_g 0.2 at 150 N);
            None: the grasp never slips (a spring without a friction limit).
        damping_s: damping = damping_s x stiffness per axis (light: zeta ~0.03 at the physical
            0.5 kHz modes), used only without mass scaling (`QuasiStatic.tool_hz` None).
        rigid: no springs: the peg fixed to the flange (the cell before the compliance chain).
    """

    sensor_stiffness: Vec6 = param((1e7, 1e7, 2e7, 1e4, 1e4, 1.5e4), gt=0, le=MAX_STIFFNESS)
    sensor_tool_fraction: float = param(0.45, ge=0, le=1)
    gripper_kg: float = param(0.7, ge=0, le=MAX_TOOL_KG)
    gripper_com_m: float = param(20.0, "mm", ge=-MAX_TOOL_MM, le=MAX_TOOL_MM)
    grip_centre_m: float = param(20.0, "mm", ge=0, le=MAX_TOOL_MM)
    grip_length_m: float = param(20.0, "mm", ge=0, le=MAX_TOOL_MM)
    grip_stiffness: Vec6 = param((5e6, 5e6, 1e6, 6e3, 6e3, 3e3), gt=0, le=MAX_STIFFNESS)
    grip_torque_nm: float | None = param(0.9, "N m", gt=0, le=1000)
    damping_s: float = param(2e-5, "s", ge=0, le=1)
    rigid: bool = False

    def validate(self, prefix: str = "cell.tool") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)  # (finite: every stiffness is bounded)


@dataclass(frozen=True, kw_only=True)
class CellConfig:
    """The cell: peg, hole, contact, tool (SI; a scenario's `cell:` section in file units).

    Attributes:
        peg_diameter_m: peg diameter (paper: 29.96 mm).
        peg_length_m: length from the sensor face to the tool frame, the peg's end face (with
            a round nose, `peg_chamfer_m` None, the tool frame is the nose's equator and the
            nose adds a hemisphere of the peg radius below it).
        peg_chamfer_m: radial size of the chamfer at the peg's tip (0.5 mm x 45 deg: an
            assumption, a machined peg's usual lead); None: a round (hemispherical) nose, the
            elastic peg of the interference fit and the point-contact bench.
        peg_chamfer_angle_rad: the tip chamfer's angle to the axis.
        peg_edge_round_m: radius of the broken edge between tip chamfer and side (a machined
            edge is never sharp; assumption 0.1 mm, range 0.05-0.2 mm).
        peg_density_kg_m3: peg material density (aluminium 2700).
        peg_tip_facets: faces around the axis of the chamfered tip's convex mesh (circumscribed:
            its vertices r (sec(pi / n) - 1) outside the round, 1.1 um at 256); a numerical
            device, chosen for speed where it is converged: the mouth stage's narrow phase
            grows with it (a mouth crossing steps 1.5x faster at 256 than at 512), and 256
            against 1024 moves R'_Fz by 0.01 pp, the linear F_z by 0 and the chamfer peak by
            1.7 % (`python benchmarks/convergence.py --device "tip mesh facets (256)"`).
        hole_diameter_m: bore diameter (paper: 30.00 mm).
        fit: an ISO 286 fit of the hole and the peg ("H7/g6"; `screwbench.iso286`), or None.
            With a fit, `hole_diameter_mm` is the nominal size and each run draws the hole's
            and the peg's diameters inside their tolerance zones (uniform in each zone: the
            distribution is a stated unknown; `Scenario.diameters_m`); a draw
            without clearance (a transition fit) is refused, not simulated as clearance.
        hole_depth_m: bore depth below the chamfer (paper: 60 mm).
        hole_chamfer_m: radial size of the hole chamfer.
        hole_chamfer_angle_rad: chamfer angle from the hole axis.
        hole_edge_radius_m: radius of the broken edge between the hole chamfer and the bore
            (assumption 0.2 mm, range 0.1-0.3 mm; 0: sharp).
        hole_facets: number of flat wall faces approximating the bore (multiple of 8); the
            collision cost grows with it.
        friction: Coulomb friction coefficient mu across the turning lay (axially, what a
            linear insertion measures; aluminium on aluminium: 0.15).
        friction_anisotropy: mu along the surfaces' circumferential lay over mu across it, both
            as machined by turning (1: isotropic; `cell.contact.pair_friction`; calibrated
            against Table 1's median k'/k, docs/experiments.md).
        tool_torsion_scale: scales the sensor's and the grasp's torsional stiffness about the
            tool axis (1: the sourced values; the report's twist-loss ablation sets 100).
        cone: MuJoCo's friction cone; "elliptic" is the one that reproduces Eq. 9.
        gravity: whether gravity acts (m/s^2 along world -z).
        tool: the sensor and the gripper as springs between flange and peg.
        quasi_static: the mass scaling of the arm and the tool (a numerical device).
        contact: the contact model's solver numbers (numerical devices).

    Set by the scenario (not file keys of `cell`):
        robot: registered robot name (see `screwbench.robots`).
        hole_offset_m, hole_tilt_rad, hole_tilt_azimuth_rad: the hole's pose error (offset in
            its own x, y; tilt about the in-plane axis at the azimuth).
        peg_offset_m, peg_tilt_rad, peg_tilt_azimuth_rad: the peg's pose in the gripper
            (sensor frame x, y).
        approach_height_m: height of the peg's nose above the chamfer top at home.
        timestep_s: MuJoCo timestep.
        mouth_timestep_s: MuJoCo timestep while the tip crosses the mouth (the mouth stage's
            pairs act, `cell.stages`); None: `timestep_s` throughout.
        prune_pairs: a `Stepper` evaluates only the staged pairs the peg can reach within the
            control period (`cell.reach`; bit-identical results, fewer narrow-phase calls).
        error_control: the insertion loop's error control on the contact
            (`cell.error_control`); None: the step as the stages set it throughout.
        setpoint_ramp_s: the robot controller's interpolator: each new joint target is
            reached along a straight ramp of this duration (MuJoCo integrator dynamics on the
            servos' set-points, `Cell.set_joint_targets`). None: set-points act at once.
        sensor: the F/T sensor (a cell built directly has an ideal one).
        fixture: what the peg meets, a name of `screwbench.cell.fixtures.FIXTURES`:
            "rigid_bore" (a hole), "elastic_bore" (an interference fit: the peg may then be
            wider than the hole) or "plane" (the point-contact bench of Fig. 12).
        fixture_section: the fixture's own parameters (its `Fixture.section`: the elastic
            bore's interface, the plane's tilt and contact depth; None for the rigid bore,
            whose parameters are the hole's keys).
        peg_taper: (top diameter, taper length) in m: the peg is a cone from
            `peg_diameter_m` at its tip to the top diameter over the taper length, then a
            cylinder up to the sensor (the paper's 29-34 mm rubber peg); None: a capsule.
    """

    peg_diameter_m: float = param(29.96, "mm", ge=MIN_DIAMETER_MM, le=MAX_DIAMETER_MM)
    peg_length_m: float = param(80.0, "mm", gt=0, le=MAX_LENGTH_MM)
    peg_chamfer_m: float | None = param(0.5, "mm", gt=0, le=MAX_DIAMETER_MM / 4)
    peg_chamfer_angle_rad: float = param(45.0, "deg", gt=0, lt=90)
    peg_edge_round_m: float = param(0.1, "mm", ge=0, le=MAX_DIAMETER_MM / 4)
    peg_density_kg_m3: float = param(2700.0, "kg/m^3", gt=0, le=MAX_DENSITY_KG_M3)
    peg_tip_facets: int = param(256, ge=16, le=4096)
    hole_diameter_m: float = param(30.0, "mm", ge=MIN_DIAMETER_MM, le=MAX_DIAMETER_MM)
    hole_depth_m: float = param(60.0, "mm", gt=0, le=MAX_LENGTH_MM)
    hole_chamfer_m: float = param(1.0, "mm", gt=0, le=MAX_DIAMETER_MM / 4)
    hole_chamfer_angle_rad: float = param(45.0, "deg", gt=0, lt=90)
    hole_edge_radius_m: float = param(0.2, "mm", ge=0, le=MAX_DIAMETER_MM / 4)
    hole_facets: int = param(32, ge=16, le=1024)
    friction: float = param(0.15, ge=0, le=MAX_FRICTION)
    fit: str | None = None
    friction_anisotropy: float = param(0.96, ge=0.5, le=2.0)
    tool_torsion_scale: float = param(1.0, gt=0, le=1e4)
    cone: ConeType = "elliptic"
    gravity: bool = True
    tool: ToolCompliance = param(factory=ToolCompliance)
    quasi_static: QuasiStatic = param(factory=QuasiStatic)
    contact: ContactConfig = param(factory=ContactConfig)
    robot: str = derived("irb1200_5_09")
    hole_offset_m: tuple[float, float] = derived((0.0, 0.0))
    hole_tilt_rad: float = derived(0.0)
    hole_tilt_azimuth_rad: float = derived(0.0)
    peg_offset_m: tuple[float, float] = derived((0.0, 0.0))
    peg_tilt_rad: float = derived(0.0)
    peg_tilt_azimuth_rad: float = derived(0.0)
    approach_height_m: float = derived(0.005)
    timestep_s: float = derived(0.0005)  # converged (docs/robustness.md)
    mouth_timestep_s: float | None = derived(None)
    prune_pairs: bool = derived(True)
    error_control: ErrorControlConfig | None = derived(None)
    setpoint_ramp_s: float | None = derived(None)
    sensor: SensorConfig = derived(factory=SensorConfig.ideal)
    fixture: str = derived("rigid_bore")
    fixture_section: FixtureSection | None = derived(None)
    peg_taper: tuple[float, float] | None = derived(None)

    def validate(self, prefix: str = "cell") -> None:
        """Raise `ConfigError` naming the first invalid field, by its file key (what the
        fixture needs of the cell is checked by the fixture, `screwbench.cell.fixtures`)."""
        check_bounds(self, prefix)
        if self.fit is not None:
            fit_limits(self.fit, 1e3 * self.hole_diameter_m, param=f"{prefix}.fit")
        if not self.hole_edge_radius_m < self.hole_chamfer_m:
            raise ConfigError(
                f"{prefix}.hole_edge_radius_mm", "must lie in [0, the hole chamfer's size)"
            )
        if self.peg_chamfer_m is not None:
            if not self.peg_chamfer_m < 0.25 * self.peg_diameter_m:
                raise ConfigError(
                    f"{prefix}.peg_chamfer_mm", "must lie in (0, a quarter of the peg)"
                )
            if not self.peg_edge_round_m < self.peg_chamfer_m:
                raise ConfigError(f"{prefix}.peg_edge_round_mm", "must lie in [0, the chamfer)")
        if self.hole_facets % 8 != 0:
            raise ConfigError(
                f"{prefix}.hole_facets",
                f"must be an integer multiple of 8, >= 16; got {self.hole_facets}",
            )
        self._validate_derived(prefix)
        self.sensor.validate("sensor")
        self.tool.validate(f"{prefix}.tool")
        self.quasi_static.validate(f"{prefix}.quasi_static")
        self.contact.validate(f"{prefix}.contact")

    def _validate_derived(self, prefix: str) -> None:
        """What a scenario checks in its own sections, for a cell built directly (SI names)."""
        if not (self.timestep_s > 0 and math.isfinite(self.timestep_s)):
            raise ConfigError(f"{prefix}.timestep_s", f"must be > 0, got {self.timestep_s}")
        fine = self.mouth_timestep_s
        if fine is not None and not whole_steps(self.timestep_s, fine):
            raise ConfigError(
                f"{prefix}.mouth_timestep_s",
                f"must divide timestep_s ({self.timestep_s:g}) into whole steps, got {fine}",
            )
        if self.peg_taper is not None:
            top, length = self.peg_taper
            if not (top > self.peg_diameter_m and 0 < length < self.peg_length_m):
                raise ConfigError(
                    f"{prefix}.peg_taper",
                    "needs a top diameter above the tip diameter and a length inside the peg",
                )
        if self.setpoint_ramp_s is not None and not self.setpoint_ramp_s > 0:
            raise ConfigError(f"{prefix}.setpoint_ramp_s", "must be > 0 or null")
        if not self.approach_height_m >= 0:
            raise ConfigError(f"{prefix}.approach_height_m", "must be >= 0")

    @property
    def free_length_m(self) -> float:
        """The length of peg below the gripper's fingers: what can go into the hole."""
        return self.peg_length_m - self.tool.grip_centre_m - 0.5 * self.tool.grip_length_m

    @property
    def radial_clearance_m(self) -> float:
        """Nominal radial clearance (hole radius - peg radius)."""
        return 0.5 * (self.hole_diameter_m - self.peg_diameter_m)

    @property
    def nose_length_m(self) -> float:
        """How far the peg reaches beyond the tool frame: a round nose's hemisphere (a chamfered
        or tapered peg ends flat at the tool frame)."""
        if self.peg_taper is not None or self.peg_chamfer_m is not None:
            return 0.0
        return 0.5 * self.peg_diameter_m

    @property
    def peg_chamfer_length_m(self) -> float:
        """Axial length of the tip chamfer: the rim (chamfer start) sits this far above the end
        face (0 for a round nose)."""
        if self.peg_chamfer_m is None:
            return 0.0
        return self.peg_chamfer_m / math.tan(self.peg_chamfer_angle_rad)

    @property
    def peg_rim_height_m(self) -> float:
        """Where the straight side starts above the end face: the chamfer, then the edge
        round's tangent length b tan(a / 2) (0 for a round nose)."""
        if self.peg_chamfer_m is None:
            return 0.0
        return self.peg_chamfer_length_m + self.peg_edge_round_m * math.tan(
            0.5 * self.peg_chamfer_angle_rad
        )

    @property
    def chamfer_depth_m(self) -> float:
        """Axial depth of the hole's chamfer: the mouth sits this far above depth 0."""
        return self.hole_chamfer_m / math.tan(self.hole_chamfer_angle_rad)
