"""The simulated cell: arm + wrist F/T sensor + peg, and a hole block on a table (MjSpec).

Geometry (all SI; the hole frame has its origin on the hole axis at the bottom of the chamfer,
where the full-diameter bore starts, and z pointing into the hole = insertion direction):
- Peg: one capsule. Its cylinder is the peg side (the primitive pair capsule/box is the one
  whose friction follows Eq. 9 with an elliptic cone); its lower hemisphere is the peg's nose,
  a rounded lead-in of radius r. The tool frame sits at the end of the cylinder (the nose's
  equator): "depth" is that point's position along the hole axis below the chamfer bottom.
- Hole: `hole_facets` boxes whose inner faces are tangent to the bore circle (a regular polygon
  with the bore as inscribed circle), a ring of tilted boxes for the chamfer, an octagonal top
  plate and a floor. A round peg in that polygon can move c sec(phi) before touching, phi <=
  pi/N being the angle to the nearest face normal, so the radial clearance c is uniform to
  c (sec(pi/N) - 1) (0.1 um for N = 32), and a peg pushed between two faces wedges on both,
  raising friction by at most sec(pi/N) (0.5 % for N = 32).
- Sensor: a housing body (mass, thickness) on the flange; the peg body hangs below it and
  carries the force/torque site (see `screwbench.sensor` for frames and signs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from screwbench import arm_builder, fixtures
from screwbench.errors import ConfigError
from screwbench.fixtures import ElasticBore
from screwbench.kinematics import ArmKinematics
from screwbench.robots import RobotProfile, get_robot
from screwbench.sensor import SensorConfig, WrenchReader
from screwbench.urdf_chain import SerialChain, load_chain

ConeType = Literal["elliptic", "pyramidal"]
Fixture = Literal["bore", "plane"]

PEG_BIT = 4  # collision bit of the peg against the plate geoms (top plate, floor)


@dataclass(frozen=True)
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
    """

    cone: ConeType = "elliptic"
    timeconst_s: float | None = None
    dampratio: float = 1.0
    solimp: tuple[float, float, float, float, float] = (0.9, 0.999, 2e-6, 0.5, 2.0)
    friction_timeconst_s: float = 0.02
    impratio: float = 10.0
    margin_m: float = 0.0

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
        if not self.impratio > 0:
            raise ConfigError(f"{prefix}.impratio", "must be > 0")
        if not self.friction_timeconst_s > 0:
            raise ConfigError(f"{prefix}.friction_timeconst_s", "must be > 0")
        if not self.margin_m >= 0:
            raise ConfigError(f"{prefix}.margin_m", "must be >= 0")


@dataclass(frozen=True)
class CellConfig:
    """Parameters of the cell (SI units; the YAML layer converts from mm and deg).

    Attributes:
        robot: registered robot name (see `screwbench.robots`).
        peg_diameter_m: peg diameter (paper: 29.96 mm).
        peg_length_m: cylindrical length from the sensor face to the tool frame (the nose
            adds a hemisphere of the peg radius below it).
        peg_density_kg_m3: peg material density (aluminium 2700).
        hole_diameter_m: bore diameter (paper: 30.00 mm).
        hole_depth_m: bore depth below the chamfer (paper: 60 mm).
        hole_chamfer_m: radial size of the hole chamfer.
        hole_chamfer_angle_rad: chamfer angle from the hole axis.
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
        setpoint_filter_s: time constant of a first-order filter on the joint set-points (the
            robot controller's interpolator; a controller updating every few ms then moves the
            servos smoothly). None: set-points act at once.
        sensor: the F/T sensor.
        contact: the peg/hole contact model.
        gravity: whether gravity acts (m/s^2 along world -z).
        fixture: "bore" (a hole) or "plane" (the point-contact bench of Fig. 12).
        elastic: if given, the bore is an interference fit with this elastic interface
            (`screwbench.fixtures`); the peg may then be wider than the hole.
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
    hole_diameter_m: float = 0.030
    hole_depth_m: float = 0.060
    hole_chamfer_m: float = 0.001
    hole_chamfer_angle_rad: float = math.radians(45.0)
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
    setpoint_filter_s: float | None = None
    sensor: SensorConfig = field(default_factory=SensorConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    gravity: bool = True
    fixture: Fixture = "bore"
    elastic: ElasticBore | None = None
    peg_taper: tuple[float, float] | None = None
    plane_tilt_rad: float = math.radians(0.5)
    plane_contact_depth_m: float = 0.005

    def validate(self, prefix: str = "cell") -> None:
        """Raise `ConfigError` naming the first invalid field."""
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
        if self.fixture not in ("bore", "plane"):
            raise ConfigError(f"{prefix}.fixture", f"must be bore or plane, got {self.fixture!r}")
        if self.elastic is not None:
            self.elastic.validate(f"{prefix}.elastic")
        if self.peg_taper is not None:
            top, length = self.peg_taper
            if not (top > self.peg_diameter_m and 0 < length < self.peg_length_m):
                raise ConfigError(
                    f"{prefix}.peg_taper",
                    "needs a top diameter above the tip diameter and a length inside the peg",
                )
        if not 0 <= self.plane_tilt_rad < math.radians(10):
            raise ConfigError(f"{prefix}.plane_tilt_rad", "must lie in [0, 10) deg")
        if (
            self.fixture == "bore"
            and self.elastic is None
            and not self.hole_diameter_m > self.peg_diameter_m
        ):
            raise ConfigError(
                f"{prefix}.hole_diameter_m",
                f"{self.hole_diameter_m * 1e3:.3f} mm is not larger than the peg "
                f"({self.peg_diameter_m * 1e3:.3f} mm): a clearance fit needs hole > peg",
            )
        if not 0 < self.hole_chamfer_angle_rad < math.pi / 2:
            raise ConfigError(f"{prefix}.hole_chamfer_angle_rad", "must be in (0, 90) deg")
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
        if self.setpoint_filter_s is not None and not self.setpoint_filter_s > 0:
            raise ConfigError(f"{prefix}.setpoint_filter_s", "must be > 0 or null")
        if not self.approach_height_m >= 0:
            raise ConfigError(f"{prefix}.approach_height_m", "must be >= 0")
        self.sensor.validate(f"{prefix}.sensor")
        self.contact.validate(f"{prefix}.contact")

    @property
    def radial_clearance_m(self) -> float:
        """Nominal radial clearance (hole radius - peg radius)."""
        return 0.5 * (self.hole_diameter_m - self.peg_diameter_m)

    @property
    def nose_length_m(self) -> float:
        """How far the peg reaches beyond the tool frame: the capsule's hemispherical nose (a
        taper ends flat at the tool frame)."""
        return 0.0 if self.peg_taper is not None else 0.5 * self.peg_diameter_m

    @property
    def chamfer_depth_m(self) -> float:
        """Axial depth of the hole's chamfer: the mouth sits this far above depth 0."""
        return self.hole_chamfer_m / math.tan(self.hole_chamfer_angle_rad)


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """3x3 rotation of `angle` about unit `axis`."""
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, float), angle)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, quat)
    return R.reshape(3, 3)


def _pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _error_transform(offset: tuple[float, float], tilt: float, azimuth: float) -> np.ndarray:
    """Lateral offset then a tilt about the in-plane axis at `azimuth` (4x4)."""
    axis = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    return _pose(_rot(axis, tilt), np.array([offset[0], offset[1], 0.0]))


@dataclass
class Cell:
    """A compiled cell and everything a simulation or test needs to address it.

    Attributes:
        config: the parameters it was built from.
        profile, chain: the robot.
        spec: the MjSpec (for export: `spec.to_xml()`).
        model: the compiled MuJoCo model.
        kinematics: the Pinocchio model of the same arm with the nominal tool frame.
        q_home: joint positions with the tool above the hole (keyframe "home").
        T_world_hole: actual hole frame; T_world_hole_nominal: where the robot believes it is.
        T_tool0_tool: nominal tool frame in the flange frame.
    """

    config: CellConfig
    profile: RobotProfile
    chain: SerialChain
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    kinematics: ArmKinematics
    q_home: np.ndarray
    T_world_hole: np.ndarray
    T_world_hole_nominal: np.ndarray
    T_tool0_tool: np.ndarray
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    hole_geom_ids: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        m = self.model
        self.tool_site = m.site("tool").id
        self.peg_tip_site = m.site("peg_tip").id
        self.ft_site = m.site("ft_site").id
        self.peg_body = m.body("peg").id
        self.peg_geom = m.geom("peg").id
        hole_body = m.body("hole").id
        self.hole_geom_ids = np.flatnonzero(m.geom_bodyid == hole_body)
        self.qpos_adr = np.array([m.joint(n).qposadr[0] for n in self.joint_names])
        self.dof_adr = np.array([m.joint(n).dofadr[0] for n in self.joint_names])
        self.actuator_ids = np.array([m.actuator(n).id for n in self.actuator_names])
        self.force_adr = m.sensor("ft_force").adr[0]
        self.torque_adr = m.sensor("ft_torque").adr[0]
        # The builder adds the arm's joints and servos first and the torque sensor right after
        # the force sensor: slices, not index lists, address them (the run loop relies on it).
        assert self.torque_adr == self.force_adr + 3
        assert np.array_equal(self.qpos_adr, np.arange(6))
        assert np.array_equal(self.actuator_ids, np.arange(6))

    @property
    def radial_clearance_m(self) -> float:
        return self.config.radial_clearance_m

    def make_data(self) -> mujoco.MjData:
        """MjData at the home keyframe (servos holding home), forward dynamics computed."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("home").id)
        mujoco.mj_forward(self.model, data)
        return data

    def wrench_reader(self, sample_period_s: float | None = None) -> WrenchReader:
        """A reader of this cell's F/T sensor (tare model = the peg's true mass and COM)."""
        m = self.model
        T_site_tool = np.eye(4)
        T_site_tool[2, 3] = self.config.peg_length_m
        return WrenchReader(
            self.config.sensor,
            tool_mass_kg=float(m.body_subtreemass[self.peg_body]),
            tool_com_site_m=m.body_ipos[self.peg_body].copy(),
            T_site_tool=T_site_tool,
            sample_period_s=sample_period_s or m.opt.timestep,
            gravity_world=m.opt.gravity.copy(),
        )

    def read_wrench(self, data: mujoco.MjData, reader: WrenchReader) -> np.ndarray:
        """The environment's wrench on the peg (tool frame, at the tip) from `data`."""
        return reader.read_raw(
            data.sensordata[self.force_adr : self.force_adr + 6],
            data.site_xmat[self.ft_site].reshape(3, 3),
        )

    def T_world_site(self, data: mujoco.MjData, site: int) -> np.ndarray:
        """4x4 pose of a site in the world, from `data` (after mj_forward / mj_step)."""
        return _pose(data.site_xmat[site].reshape(3, 3), data.site_xpos[site])

    def depth_m(self, data: mujoco.MjData) -> float:
        """Position of the true peg tip along the actual hole axis, below the chamfer bottom."""
        offset = data.site_xpos[self.peg_tip_site] - self.T_world_hole[:3, 3]
        return float(offset @ self.T_world_hole[:3, 2])

    def T_world_tool_at_depth(self, depth_m: float, lateral_m=(0.0, 0.0)) -> np.ndarray:
        """Nominal tool pose on the nominal hole axis at `depth_m` (+ a lateral offset)."""
        return self.T_world_hole_nominal @ _pose(np.eye(3), np.r_[lateral_m, depth_m])


def _taper_vertices(cfg: CellConfig, T_err: np.ndarray, facets: int = 128) -> np.ndarray:
    """Vertices (peg body frame) of the tapered peg: tip ring, taper top ring, top ring.

    128 facets keep the radius within r (1 - cos(pi / 128)) = 4.6 um of the cone (0.3 % of a
    0.5 mm interference) however the peg turns.
    """
    assert cfg.peg_taper is not None
    top_d, length = cfg.peg_taper
    rings = [
        (cfg.peg_length_m, 0.5 * cfg.peg_diameter_m),
        (cfg.peg_length_m - length, 0.5 * top_d),
        (0.0, 0.5 * top_d),
    ]
    a = 2.0 * math.pi * np.arange(facets) / facets
    local = np.vstack(
        [np.column_stack([r * np.cos(a), r * np.sin(a), np.full(facets, z)]) for z, r in rings]
    )
    return local @ T_err[:3, :3].T + T_err[:3, 3]


def build_cell(config: CellConfig | None = None) -> Cell:
    """Build and compile the cell.

    Args:
        config: cell parameters (defaults: the paper's clearance-fit setup on an IRB 1200-5/0.9).

    Returns:
        The compiled cell with the matching Pinocchio model and the home pose.

    Raises:
        ConfigError: invalid parameter.
        RobotModelError: unusable robot description or a work point out of reach.
    """
    cfg = config or CellConfig()
    cfg.validate()
    profile = get_robot(cfg.robot)
    chain = load_chain(profile.urdf_path, profile.tool_link)

    spec = mujoco.MjSpec()
    spec.modelname = f"screwbench_{profile.name}"
    spec.compiler.degree = False
    opt = spec.option
    opt.timestep = cfg.timestep_s
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = (
        mujoco.mjtCone.mjCONE_ELLIPTIC
        if cfg.contact.cone == "elliptic"
        else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    opt.impratio = cfg.contact.impratio
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = 100
    opt.tolerance = 1e-10
    opt.gravity = [0, 0, -9.81] if cfg.gravity else [0, 0, 0]
    # The midphase BVH costs more than it prunes here: the peg's box overlaps most wall boxes.
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_MIDPHASE

    arm_builder.add_default_classes(spec)
    # Peg and hole collide only through explicit pairs (added below), which carry the
    # contact parameters, the friction solref among them.
    part = spec.add_default("part", spec.default)
    part.geom.contype = 0
    part.geom.conaffinity = 0
    part.geom.density = 0
    # The top plate and the floor are met head-on, never slid along: the default collision
    # pipeline (with its broad phase) handles them, with the pair's normal parameters.
    plate = spec.add_default("plate", part)
    plate.geom.contype = 0
    plate.geom.conaffinity = PEG_BIT
    plate.geom.condim = 3
    plate.geom.friction = [cfg.friction, 0.0, 0.0]
    plate.geom.solref = [cfg.contact.timeconst_s or 2 * cfg.timestep_s, cfg.contact.dampratio]
    plate.geom.solimp = list(cfg.contact.solimp)
    part.geom.rgba = [0.75, 0.77, 0.8, 1.0]
    arm = arm_builder.add_arm(spec, chain, profile)

    # Sensor housing on the flange; the peg body below it carries the F/T site.
    flange = spec.body(arm.flange_body)
    housing = flange.add_body(name="ft_sensor")
    housing.explicitinertial = True
    housing.mass = cfg.sensor.mass_kg
    housing.ipos = [0, 0, cfg.sensor.thickness_m / 2]
    r_h = 0.04
    housing.inertia = [cfg.sensor.mass_kg * (3 * r_h**2 + cfg.sensor.thickness_m**2) / 12] * 2 + [
        cfg.sensor.mass_kg * r_h**2 / 2
    ]
    housing.gravcomp = 1.0
    housing.add_geom(
        default=spec.find_default("visual"),
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[r_h, cfg.sensor.thickness_m / 2, 0],
        pos=[0, 0, cfg.sensor.thickness_m / 2],
        rgba=[0.2, 0.2, 0.2, 1],
    )
    peg = housing.add_body(name="peg", pos=[0, 0, cfg.sensor.thickness_m])
    peg.add_site(name="ft_site", size=[0.004, 0, 0], group=4)
    peg.add_site(name="tool", pos=[0, 0, cfg.peg_length_m], size=[0.002, 0, 0], group=4)
    T_err = _error_transform(cfg.peg_offset_m, cfg.peg_tilt_rad, cfg.peg_tilt_azimuth_rad)
    top = T_err[:3, 3]
    tip = top + cfg.peg_length_m * T_err[:3, 2]
    if cfg.peg_taper is None:
        peg.add_geom(
            name="peg",
            default=part,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[cfg.peg_diameter_m / 2 - cfg.contact.margin_m, 0, 0],
            fromto=[*top, *tip],
            density=cfg.peg_density_kg_m3,
            contype=PEG_BIT,
            rgba=[0.6, 0.65, 0.75, 1],
        )
    else:
        spec.add_mesh(name="peg_taper", uservert=_taper_vertices(cfg, T_err).ravel().tolist())
        peg.add_geom(
            name="peg",
            default=part,
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname="peg_taper",
            density=cfg.peg_density_kg_m3,
            contype=PEG_BIT,
            rgba=[0.3, 0.3, 0.32, 1],
        )
    peg.add_site(
        name="peg_tip",
        pos=tip,
        quat=arm_builder.mat_to_quat(T_err[:3, :3]),
        size=[0.002, 0, 0],
        group=4,
    )
    for name in ("force", "torque"):
        spec.add_sensor(
            name=f"ft_{name}",
            type=getattr(mujoco.mjtSensor, f"mjSENS_{name.upper()}"),
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname="ft_site",
        )

    # Hole block, nominally at the work point with its axis pointing down (world -z).
    T_world_hole_nominal = _pose(np.diag([1.0, -1.0, -1.0]), np.array(profile.work_point_m))
    T_world_hole = T_world_hole_nominal @ _error_transform(
        cfg.hole_offset_m, cfg.hole_tilt_rad, cfg.hole_tilt_azimuth_rad
    )
    hole = spec.worldbody.add_body(
        name="hole", pos=T_world_hole[:3, 3], quat=arm_builder.mat_to_quat(T_world_hole[:3, :3])
    )
    if cfg.fixture == "plane":
        partners = fixtures.add_plane(hole, cfg, part)
    elif cfg.elastic is not None:
        partners = fixtures.add_elastic_bore(hole, cfg, part, plate)
    else:
        partners = fixtures.add_rigid_bore(hole, cfg, part, plate)
    contact = cfg.contact
    solimp = list(cfg.elastic.solimp if cfg.elastic is not None else contact.solimp)
    for name in partners:
        spec.add_pair(
            name=f"peg-{name}",
            geomname1="peg",
            geomname2=name,
            condim=3,
            friction=[cfg.friction, cfg.friction, 0.0, 0.0, 0.0],
            solref=[contact.timeconst_s or 2 * cfg.timestep_s, contact.dampratio],
            solreffriction=[contact.friction_timeconst_s, 1.0],
            solimp=solimp,
            margin=contact.margin_m,
        )
    table_top = profile.work_point_m[2] - cfg.hole_depth_m - 0.01
    spec.worldbody.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.3, 0.3, 0.02],
        pos=[profile.work_point_m[0], profile.work_point_m[1], table_top - 0.02],
        contype=arm_builder.TABLE_CONTYPE,
        conaffinity=arm_builder.TABLE_CONAFFINITY,
        rgba=[0.35, 0.3, 0.25, 1],
    )

    # Pinocchio model with the nominal tool frame; home = the nose (for a capsule a hemisphere
    # of the peg radius below the tool frame) `approach_height_m` above the chamfer top.
    T_tool0_tool = np.eye(4)
    T_tool0_tool[2, 3] = cfg.sensor.thickness_m + cfg.peg_length_m
    kin = ArmKinematics(chain, T_tool0_tool)
    c_depth = cfg.chamfer_depth_m
    T_home = T_world_hole_nominal @ _pose(
        np.eye(3), np.array([0, 0, -(c_depth + cfg.nose_length_m + cfg.approach_height_m)])
    )
    q_home = kin.solve_ik(T_home, np.array(profile.ik_seed_rad))
    # The last joint turns the peg (Eq. 42): take its equivalent in [-pi, pi) so a continuous
    # screw in the positive sense has 3 pi of travel before the +-2 pi limit, not pi.
    q_home[5] = (q_home[5] + math.pi) % (2.0 * math.pi) - math.pi
    if np.any(q_home < kin.lower_rad) or np.any(q_home > kin.upper_rad):
        from screwbench.errors import RobotModelError

        raise RobotModelError(
            f"robot: home pose above the hole is outside {profile.name}'s joint limits"
        )
    # The arm's joints come first; the elastic bore's patch joints (if any) rest at 0.
    extra = len(spec.joints) - len(q_home)
    key = spec.add_key(name="home", qpos=np.r_[q_home, np.zeros(extra)], ctrl=q_home)

    # Servo gains from the joint inertia at home (armature included).
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[: len(q_home)] = q_home
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    kp, kv = arm_builder.servo_gains(
        np.diag(M)[: len(q_home)].copy(), profile.servo_hz, profile.servo_damping_ratio
    )
    arm_builder.set_servo_gains(spec, arm.actuator_names, kp, kv, cfg.setpoint_filter_s)
    if cfg.setpoint_filter_s is not None:
        key.act = q_home  # the filtered set-point starts at home too
    model = spec.compile()
    return Cell(
        cfg,
        profile,
        chain,
        spec,
        model,
        kin,
        q_home,
        T_world_hole,
        T_world_hole_nominal,
        T_tool0_tool,
        arm.joint_names,
        arm.actuator_names,
    )
