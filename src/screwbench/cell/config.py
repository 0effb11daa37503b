"""Parameters of the cell (SI): `CellConfig`, its contact model `ContactConfig` and the elastic
interface of an interference fit `ElasticBore`.

These are plain, validated data: `screwbench.cell.build` turns them into a MuJoCo model, and
`screwbench.cell.fixtures` reads them to build what the peg meets. Nothing here imports either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from screwbench.cell.sensor import SensorConfig
from screwbench.errors import ConfigError

ConeType = Literal["elliptic", "pyramidal"]


@dataclass(frozen=True, kw_only=True)
class ContactConfig:
    """Contact model of the peg/hole pair (explicit MuJoCo pairs); the derivation of the
    defaults is in docs/contact_model.md.

    Attributes:
        cone: friction cone; "elliptic" is the one that reproduces Eq. 9 (pyramidal does not).
        timeconst_s: normal solref time constant; None means 2 timesteps, the stiffest value
            MuJoCo accepts.
        dampratio: normal solref damping ratio.
        solimp: (d0, dwidth, width_m, midpoint, power). d ramps from 0.9 at touch to 0.999 at
            2 um: soft enough near touch that the equilibrium penetration (~0.6 um at 10 N)
            dwarfs MuJoCo's lift of sliding contacts, stiff beyond so that 100 N press only
            ~1.4 um in (7 % of the 20 um radial clearance). A uniformly stiff d = 0.9999 leaves
            ~0.01 um of equilibrium penetration; the lift then separates the peg from the wall,
            it flies free for a step and lands ~F dt^2 / m deep (~10 um at 20 N, 1 ms): chatter.
        friction_timeconst_s: solref time constant of the friction rows. MuJoCo's friction
            points along the residual (2 / tau_f) v_slip + (unconstrained acceleration): a fast
            reference keeps it on the slip when the slip turns (Eq. 42 reversals), a slow one
            keeps the lift of sliding contacts small. 20 ms does both at 5-60 N, 1 mm/s.
        impratio: friction-to-normal impedance ratio; large enough that sliding friction
            saturates at exactly mu N.
        margin_m: contact margin (0: contacts act on touch).
        anisotropy: mu along the surfaces' circumferential lay over mu across it (axially),
            both as machined by turning (1: isotropic). The elliptic cone takes two
            tangential coefficients per pair, along the contact frame's two tangents, and
            which tangent is which depends on the normal's world direction
            (`pair_friction`); each pair gets the order that puts mu * anisotropy along the
            lay. Under sliding the friction then follows the orthotropic law f_t / f_a =
            anisotropy^2 v_t / v_a (measured within 1 %). `cell.friction` is the axial mu.
    """

    cone: ConeType = "elliptic"
    timeconst_s: float | None = None
    dampratio: float = 1.0
    solimp: tuple[float, float, float, float, float] = (0.5, 0.999, 1e-6, 0.5, 2.0)
    friction_timeconst_s: float = 0.02
    impratio: float = 10.0
    margin_m: float = 0.0
    anisotropy: float = 1.0

    def validate(self, prefix: str = "cell.contact") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        if self.cone not in ("elliptic", "pyramidal"):
            raise ConfigError(f"{prefix}.cone", f"must be elliptic or pyramidal, got {self.cone!r}")
        if self.timeconst_s is not None and not self.timeconst_s > 0:
            raise ConfigError(f"{prefix}.timeconst_s", "must be > 0 or null")
        if not self.dampratio > 0:
            raise ConfigError(f"{prefix}.dampratio", "must be > 0")
        d0, dw, width, mid, power = self.solimp
        if not (0 < d0 < 1 and 0 < dw < 1 and width > 0 and 0 < mid < 1 and power >= 1):
            raise ConfigError(f"{prefix}.solimp", f"invalid impedance {self.solimp}")
        if not 0.5 <= self.anisotropy <= 2.0:
            raise ConfigError(f"{prefix}.anisotropy", "must lie in [0.5, 2] (mu_lay / mu_across)")
        if not self.impratio > 0:
            raise ConfigError(f"{prefix}.impratio", "must be > 0")
        if not self.friction_timeconst_s > 0:
            raise ConfigError(f"{prefix}.friction_timeconst_s", "must be > 0")
        if not self.margin_m >= 0:
            raise ConfigError(f"{prefix}.margin_m", "must be >= 0")

    def pair_friction(
        self, mu: float, normal_world: np.ndarray | None, lay_world: np.ndarray | None
    ) -> list[float]:
        """A pair's friction (MuJoCo's five coefficients) with mu * anisotropy along the lay.

        MuJoCo builds the frame of a contact from its normal n alone (`mju_makeFrame`,
        engine_util_spatial.c): the first tangent is world y made orthogonal to n when
        |n_y| < 0.5, otherwise world z made orthogonal to n. On a vertical bore that is the
        circumferential direction on some facets and the axial one on others, so the order of
        the two coefficients is chosen per pair from the normal its contacts will have.

        Args:
            mu: the friction coefficient across the lay.
            normal_world: the contact normal the pair's geoms meet with (either sign), or None
                for a surface without a lay (isotropic).
            lay_world: the direction of the lay at that contact.
        """
        a = self.anisotropy
        if a == 1.0 or normal_world is None or lay_world is None:
            return [mu, mu, 0.0, 0.0, 0.0]
        n = normal_world / np.linalg.norm(normal_world)
        t1 = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.5 else np.array([0.0, 0.0, 1.0])
        t1 = t1 - (t1 @ n) * n
        along_lay = abs(t1 @ lay_world) / (np.linalg.norm(t1) * np.linalg.norm(lay_world))
        first, second = (mu * a, mu) if along_lay >= math.sqrt(0.5) else (mu, mu * a)
        return [first, second, 0.0, 0.0, 0.0]


@dataclass(frozen=True, kw_only=True)
class ElasticBore:
    """The lumped elastic interface of an interference fit (module docstring).

    Attributes:
        youngs_modulus_pa: E_p of the peg material (65 Shore A rubber: 4.43 MPa, Gent).
        poisson_ratio: nu_p (rubber: 0.49).
        ring_pitch_m: axial spacing of the patch rings.
        patches_per_ring: patches around the bore.
        patch_radius_m: radius of the patch spheres.
        patch_mass_kg: numerical mass of one patch.
        damping_ratio: damping of each patch's spring-mass.
        solimp: impedance of the peg/patch contacts. Softer at touch (d = 0.5) than the rigid
            bore's: ~1 N on a patch sinks it 3-5 um (2-3 % of a 0.15 mm interference, in series
            with the patch spring) and that equilibrium penetration outweighs the lift of a
            sliding contact; with the rigid bore's d = 0.9 at touch a quarter of the patches
            chattered off the peg, F_z fluctuated by +-6 N instead of +-1 N, and the friction
            of the patches at +-90 deg turned up to a third of the way round the bore.
    """

    youngs_modulus_pa: float = 4.43e6
    poisson_ratio: float = 0.49
    ring_pitch_m: float = 1e-3
    patches_per_ring: int = 12
    patch_radius_m: float = 2e-3
    patch_mass_kg: float = 0.3
    damping_ratio: float = 1.0
    solimp: tuple[float, float, float, float, float] = (0.5, 0.95, 1e-5, 0.5, 2.0)

    def validate(self, prefix: str = "cell.elastic") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        for name in ("youngs_modulus_pa", "ring_pitch_m", "patch_radius_m", "patch_mass_kg"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"{prefix}.{name}", f"must be > 0, got {getattr(self, name)}")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise ConfigError(f"{prefix}.poisson_ratio", "must lie in [0, 0.5)")
        if not (isinstance(self.patches_per_ring, int) and self.patches_per_ring >= 6):
            raise ConfigError(f"{prefix}.patches_per_ring", "must be an integer >= 6")
        if not self.damping_ratio >= 0:
            raise ConfigError(f"{prefix}.damping_ratio", "must be >= 0")

    @property
    def effective_modulus_pa(self) -> float:
        """E_e = E_p / (1 - nu_p) (Eq. 38)."""
        return self.youngs_modulus_pa / (1.0 - self.poisson_ratio)

    @property
    def patch_stiffness_n_m(self) -> float:
        """Radial stiffness of one patch, K = 2 pi E_e pitch / n (Eq. 33, 38)."""
        return 2.0 * math.pi * self.effective_modulus_pa * self.ring_pitch_m / self.patches_per_ring


@dataclass(frozen=True, kw_only=True)
class QuasiStatic:
    """Mass scaling of the compliance chain: inertia (MuJoCo armature, which has no weight)
    added so that no mode of the arm or the tool lies above a few tens of hertz.

    Why: every stiffness of the chain comes from a source, and with the physical inertias the
    gripper/sensor modes sit at 0.4-1.9 kHz and the wrist's at 100-130 Hz, far above what
    dt = 2 ms resolves and above the contact itself (MuJoCo's contact time constant is 2 dt:
    a ~40 Hz response). Backward Euler then puts the peg at its spring equilibrium every step,
    and when that equilibrium jumps (a slip on the hole's edge, a wedge letting go) the peg
    jumps with it through walls whose contacts were not detected yet: measured 10-700 um of
    penetration and protective stops in 5 of 36 robustness runs (docs/contact_model.md).
    Scaling the mass of modes that do not matter to a quasi-static process is the standard
    cure of explicit finite-element practice ("mass scaling"); it keeps every static
    stiffness (K_tcp, the friction reallocation, the tare) exact. It is valid while inertia
    forces stay small against the contact forces: at the scaled modes a 1 mm/s insertion with
    1 Hz reversals puts m (2 pi f)^2 x ~ 1e-3 of the spring force into inertia.

    Attributes:
        tool_hz: the tool's six modes (peg on the gripper/sensor springs) sit here; None: the
            physical inertias.
        tool_damping_ratio: their damping ratio (the scaled modes would otherwise ring after
            every slip; a physical structural damping of 2-5 % does not matter once scaled).
        arm_hz: each arm joint's local mode (its stiffness against the inertia it sees at
            home) is brought down to this at most; None: the physical inertias.
    """

    tool_hz: float | None = 20.0
    tool_damping_ratio: float = 0.5
    arm_hz: float | None = 25.0

    def validate(self, prefix: str = "cell.quasi_static") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        for name in ("tool_hz", "arm_hz"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ConfigError(f"{prefix}.{name}", "must be > 0 or null")
        if not self.tool_damping_ratio >= 0:
            raise ConfigError(f"{prefix}.tool_damping_ratio", "must be >= 0")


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
        grip_stiffness: the grasp at the grip centre: lateral 5e6 N/m (1e6-1e7: two aluminium
            fingers of 10 x 20 mm, 40 mm long, 3 E I / L^3 each, in series with jaw guides and
            contacts), axial 1e6 N/m (3e5-3e6, the contacts' shear: assumption), tilt 6e3
            N m/rad (2e3-2e4: the fingers' end rotation, E I / L each), torsion 3e3 N m/rad
            (1e3-1e4: 2 k_finger r^2).
        damping_s: damping = damping_s x stiffness per axis (light: zeta ~0.03 at the physical
            0.5 kHz modes), used only without mass scaling (`QuasiStatic.tool_hz` None).
        rigid: no springs: the peg fixed to the flange (the cell before the compliance chain).
    """

    sensor_stiffness: tuple[float, float, float, float, float, float] = (
        1e7,
        1e7,
        2e7,
        1e4,
        1e4,
        1.5e4,
    )
    sensor_tool_fraction: float = 0.45
    gripper_kg: float = 0.7
    gripper_com_m: float = 0.02
    grip_centre_m: float = 0.02
    grip_stiffness: tuple[float, float, float, float, float, float] = (5e6, 5e6, 1e6, 6e3, 6e3, 3e3)
    damping_s: float = 2e-5
    rigid: bool = False

    def validate(self, prefix: str = "cell.tool") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        for name in ("sensor_stiffness", "grip_stiffness"):
            if not all(k > 0 and math.isfinite(k) for k in getattr(self, name)):
                raise ConfigError(f"{prefix}.{name}", "every stiffness must be > 0")
        if not 0 <= self.sensor_tool_fraction <= 1:
            raise ConfigError(f"{prefix}.sensor_tool_fraction", "must lie in [0, 1]")
        for name in ("gripper_kg", "damping_s"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"{prefix}.{name}", "must be >= 0")


@dataclass(frozen=True, kw_only=True)
class CellConfig:
    """Parameters of the cell (SI units; the YAML layer converts from mm and deg).

    Attributes:
        robot: registered robot name (see `screwbench.robots`).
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
        hole_diameter_m: bore diameter (paper: 30.00 mm).
        hole_depth_m: bore depth below the chamfer (paper: 60 mm).
        hole_chamfer_m: radial size of the hole chamfer.
        hole_chamfer_angle_rad: chamfer angle from the hole axis.
        hole_edge_radius_m: radius of the broken edge between the hole chamfer and the bore
            (assumption 0.2 mm, range 0.1-0.3 mm; 0: sharp).
        hole_facets: number of flat wall faces approximating the bore (multiple of 8); the
            collision cost grows with it.
        friction: Coulomb friction coefficient mu (aluminium on aluminium: 0.15).
        hole_offset_m: hole position error in its own x, y.
        hole_tilt_rad: hole axis tilt.
        hole_tilt_azimuth_rad: direction (in the hole's x-y plane) of the tilt's rotation axis.
        peg_offset_m: peg-in-gripper lateral offset (sensor frame x, y).
        peg_tilt_rad: peg-in-gripper tilt.
        peg_tilt_azimuth_rad: direction of the peg tilt's rotation axis.
        approach_height_m: height of the peg's nose above the chamfer top at home.
        timestep_s: MuJoCo timestep.
        setpoint_ramp_s: the robot controller's interpolator: each new joint target is
            reached along a straight ramp of this duration (MuJoCo integrator dynamics on the
            servos' set-points, `Cell.set_joint_targets`), so a controller updating every
            period moves the servos at a constant rate instead of in steps or exponentials
            (docs/contact_model.md, finding 3). None: set-points act at once.
        sensor: the F/T sensor.
        tool: the sensor and the gripper as springs between flange and peg.
        contact: the peg/hole contact model.
        gravity: whether gravity acts (m/s^2 along world -z).
        fixture: what the peg meets, a name of `screwbench.cell.fixtures.FIXTURES`:
            "rigid_bore" (a hole), "elastic_bore" (an interference fit, with `elastic`) or
            "plane" (the point-contact bench of Fig. 12).
        elastic: the elastic interface of the "elastic_bore" fixture; the peg may then be
            wider than the hole.
        peg_taper: (top diameter, taper length) in m: the peg is a cone from
            `peg_diameter_m` at its tip to the top diameter over the taper length, then a
            cylinder up to the sensor (the paper's 29-34 mm rubber peg); None: a capsule.
        plane_tilt_rad: beta0 of the plane fixture (angle between plane and peg axis).
        plane_contact_depth_m: where along the nominal axis the plane meets the peg's edge.
    """

    robot: str = "irb1200_5_09"
    peg_diameter_m: float = 0.02996
    peg_length_m: float = 0.08
    peg_density_kg_m3: float = 2700.0
    peg_chamfer_m: float | None = 0.5e-3
    peg_chamfer_angle_rad: float = math.radians(45.0)
    peg_edge_round_m: float = 0.1e-3
    hole_diameter_m: float = 0.030
    hole_depth_m: float = 0.060
    hole_chamfer_m: float = 0.001
    hole_chamfer_angle_rad: float = math.radians(45.0)
    hole_edge_radius_m: float = 0.2e-3
    hole_facets: int = 32
    friction: float = 0.15
    hole_offset_m: tuple[float, float] = (0.0, 0.0)
    hole_tilt_rad: float = 0.0
    hole_tilt_azimuth_rad: float = 0.0
    peg_offset_m: tuple[float, float] = (0.0, 0.0)
    peg_tilt_rad: float = 0.0
    peg_tilt_azimuth_rad: float = 0.0
    approach_height_m: float = 0.005
    timestep_s: float = 0.001
    setpoint_ramp_s: float | None = None
    sensor: SensorConfig = field(default_factory=SensorConfig)
    tool: ToolCompliance = field(default_factory=ToolCompliance)
    quasi_static: QuasiStatic = field(default_factory=QuasiStatic)
    contact: ContactConfig = field(default_factory=ContactConfig)
    gravity: bool = True
    fixture: str = "rigid_bore"
    elastic: ElasticBore | None = None
    peg_taper: tuple[float, float] | None = None
    plane_tilt_rad: float = math.radians(0.5)
    plane_contact_depth_m: float = 0.005

    def validate(self, prefix: str = "cell") -> None:
        """Raise `ConfigError` naming the first invalid field (what the fixture needs of the
        cell is checked by the fixture, `screwbench.cell.fixtures`)."""
        for name in (
            "peg_diameter_m",
            "peg_length_m",
            "peg_density_kg_m3",
            "hole_diameter_m",
            "hole_depth_m",
            "hole_chamfer_m",
            "timestep_s",
        ):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and math.isfinite(value)):
                raise ConfigError(f"{prefix}.{name}", f"must be a positive number, got {value}")
        if self.peg_taper is not None:
            top, length = self.peg_taper
            if not (top > self.peg_diameter_m and 0 < length < self.peg_length_m):
                raise ConfigError(
                    f"{prefix}.peg_taper",
                    "needs a top diameter above the tip diameter and a length inside the peg",
                )
        if not 0 < self.hole_chamfer_angle_rad < math.pi / 2:
            raise ConfigError(f"{prefix}.hole_chamfer_angle_rad", "must be in (0, 90) deg")
        if not 0 <= self.hole_edge_radius_m < self.hole_chamfer_m:
            raise ConfigError(
                f"{prefix}.hole_edge_radius_m", "must lie in [0, the hole chamfer's size)"
            )
        if self.peg_chamfer_m is not None:
            if not 0 < self.peg_chamfer_m < 0.25 * self.peg_diameter_m:
                raise ConfigError(
                    f"{prefix}.peg_chamfer_m", "must lie in (0, a quarter of the peg)"
                )
            if not 0 < self.peg_chamfer_angle_rad < math.pi / 2:
                raise ConfigError(f"{prefix}.peg_chamfer_angle_rad", "must be in (0, 90) deg")
            if not 0 <= self.peg_edge_round_m < self.peg_chamfer_m:
                raise ConfigError(f"{prefix}.peg_edge_round_m", "must lie in [0, the chamfer)")
        if not (
            isinstance(self.hole_facets, int)
            and self.hole_facets >= 16
            and self.hole_facets % 8 == 0
        ):
            raise ConfigError(
                f"{prefix}.hole_facets",
                f"must be an integer multiple of 8, >= 16; got {self.hole_facets}",
            )
        if not self.friction >= 0:
            raise ConfigError(f"{prefix}.friction", f"must be >= 0, got {self.friction}")
        if self.setpoint_ramp_s is not None and not self.setpoint_ramp_s > 0:
            raise ConfigError(f"{prefix}.setpoint_ramp_s", "must be > 0 or null")
        if not self.approach_height_m >= 0:
            raise ConfigError(f"{prefix}.approach_height_m", "must be >= 0")
        self.sensor.validate(f"{prefix}.sensor")
        self.tool.validate(f"{prefix}.tool")
        self.quasi_static.validate(f"{prefix}.quasi_static")
        self.contact.validate(f"{prefix}.contact")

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
