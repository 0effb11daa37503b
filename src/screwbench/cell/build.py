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
  carries the force/torque site (see `screwbench.cell.sensor` for frames and signs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.cell.fixtures import FIXTURES
from screwbench.cell.sensor import WrenchReader
from screwbench.cell.stages import PARKING_GEOM, PARKING_POS_M, ContactStages, StageGeometry
from screwbench.cell.tool import series_spring, tip_compliance
from screwbench.errors import RobotModelError
from screwbench.robots import RobotProfile, arm_builder, get_robot
from screwbench.robots.kinematics import ArmKinematics
from screwbench.robots.urdf_chain import SerialChain, load_chain

PEG_BIT = 4  # collision bit of the peg against the plate geoms (top plate, floor)

MODEL_PREFIX = "screwbench_"  # the cell's MJCF model name starts with it
MJCF_SIGNATURE = f'<mujoco model="{MODEL_PREFIX}'  # how a cell MJCF screwbench wrote begins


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


@dataclass(kw_only=True)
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
    stage_pairs: dict[str, Any] | None = None
    hole_geom_ids: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        m = self.model
        self.tool_site = m.site("tool").id
        self.peg_tip_site = m.site("peg_tip").id
        self.ft_site = m.site("ft_site").id
        self.peg_body = m.body("peg").id
        self.peg_geom = m.geom("peg").id
        self.peg_geoms = np.flatnonzero(m.geom_bodyid == self.peg_body)
        self.stages = self._contact_stages()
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

    def _contact_stages(self) -> ContactStages | None:
        """The staged pairs of a chamfered peg in a bore (`screwbench.cell.stages`)."""
        if self.stage_pairs is None:
            return None
        cfg, m = self.config, self.model
        ids = {
            k: np.array([m.pair(n).id for n in self.stage_pairs[k]], dtype=int)
            for k in ("mouth", "capsule", "cylinder")
        }
        geometry = StageGeometry.of(
            rim_above_tip_m=cfg.peg_rim_height_m,
            radius_m=0.5 * cfg.peg_diameter_m,
            bore_top_m=self.stage_pairs["bore_top_m"],
            top_face_m=-cfg.chamfer_depth_m,
            radial_clearance_m=cfg.radial_clearance_m,
        )
        return ContactStages(
            m, geometry, **ids, tip_site=self.peg_tip_site, T_world_hole=self.T_world_hole
        )

    def stage_contacts(self, data: mujoco.MjData) -> None:
        """Switch the staged pairs for the peg's pose in `data` (no-op without stages)."""
        if self.stages is not None:
            self.stages.update(data)

    @property
    def radial_clearance_m(self) -> float:
        return self.config.radial_clearance_m

    def set_joint_targets(self, data: mujoco.MjData, q_target: np.ndarray) -> None:
        """Command the arm's joints to `q_target`: at once, or (with `setpoint_ramp_s`) along
        a ramp from the current set-point that arrives after `setpoint_ramp_s`."""
        ramp = self.config.setpoint_ramp_s
        if ramp is None:
            data.ctrl[self.actuator_ids] = q_target
        else:
            data.ctrl[self.actuator_ids] = (q_target - data.act[self.actuator_ids]) / ramp

    def hold_joints(self, data: mujoco.MjData, q: np.ndarray) -> None:
        """Put the arm at `q` at rest with the servos holding it there (set-point = q)."""
        data.qpos[self.qpos_adr] = q
        data.qvel[:] = 0
        if self.config.setpoint_ramp_s is None:
            data.ctrl[self.actuator_ids] = q
        else:
            data.act[self.actuator_ids] = q
            data.ctrl[self.actuator_ids] = 0.0

    def joint_targets(self, data: mujoco.MjData) -> np.ndarray:
        """The servos' current set-points (the ramp's state with `setpoint_ramp_s`)."""
        if self.config.setpoint_ramp_s is None:
            return data.ctrl[self.actuator_ids].copy()
        return data.act[self.actuator_ids].copy()

    def make_data(self) -> mujoco.MjData:
        """MjData at the home keyframe (servos holding home), forward dynamics computed, the
        contact stages set for it."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("home").id)
        mujoco.mj_kinematics(self.model, data)
        self.stage_contacts(data)
        mujoco.mj_forward(self.model, data)
        return data

    def _tool_load(self) -> tuple[float, np.ndarray]:
        """Mass below the sensor's gauges (its tool side, the gripper, the peg) and its centre
        of mass in the site frame, at rest: the sensor's tool-load model."""
        m = self.model
        data = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, data, m.key("home").id)
        mujoco.mj_kinematics(m, data)
        mujoco.mj_comPos(m, data)
        body = int(m.site_bodyid[self.ft_site])
        R = data.site_xmat[self.ft_site].reshape(3, 3)
        com = R.T @ (data.subtree_com[body] - data.site_xpos[self.ft_site])
        return float(m.body_subtreemass[body]), com

    def tcp_stiffness(self, q: np.ndarray | None = None) -> np.ndarray:
        """6x6 stiffness at the tool point, tool frame, of the joints and the tool's springs in
        series: (J K_q^-1 J^T + C_tool)^-1 (Pinocchio's LOCAL Jacobian at q, default home)."""
        return np.linalg.inv(self.tcp_compliance(q))

    def tcp_compliance(self, q: np.ndarray | None = None, frame: str = "local") -> np.ndarray:
        """6x6 compliance at the tool point, J K_q^-1 J^T + C_tool, in the tool frame
        ("local") or world-aligned ("world_aligned")."""
        q = self.q_home if q is None else q
        J = self.kinematics.tool_jacobian(q, "local")
        kq = self.model.actuator_gainprm[self.actuator_ids, 0]
        C = J @ np.diag(1.0 / kq) @ J.T
        if not self.config.tool.rigid:
            K, z_c = tool_spring(self.config)
            C = C + tip_compliance(K, z_c, self.config.peg_length_m)
        if frame == "local":
            return C
        R = self.kinematics.T_world_tool(q)[:3, :3]
        R6 = np.zeros((6, 6))
        R6[:3, :3] = R6[3:, 3:] = R
        return R6 @ C @ R6.T

    def wrench_reader(self, sample_period_s: float | None = None) -> WrenchReader:
        """A reader of this cell's F/T sensor (tare model = the true load below the gauges)."""
        m = self.model
        T_site_tool = np.eye(4)
        T_site_tool[2, 3] = self.config.peg_length_m
        mass, com = self._tool_load()
        return WrenchReader(
            self.config.sensor,
            tool_mass_kg=mass,
            tool_com_site_m=com,
            T_site_tool=T_site_tool,
            sample_period_s=sample_period_s or m.opt.timestep,
            gravity_world=m.opt.gravity.copy(),
        )

    def read_wrench(self, data: mujoco.MjData, reader: WrenchReader) -> np.ndarray:
        """The environment's wrench on the peg (tool frame, at the tip) from `data`."""
        return reader.read_raw(
            data.sensordata[self.force_adr : self.force_adr + 6],
            data.site_xmat[self.ft_site].reshape(3, 3),
            data.time,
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


def validate(cfg: CellConfig) -> None:
    """Check a cell configuration as `build_cell` would, without building it: its own fields,
    then what its fixture needs of it.

    Raises:
        ConfigError: naming the first invalid field (also for an unknown fixture).
    """
    cfg.validate()
    FIXTURES.get(cfg.fixture).validate(cfg, "cell")


def build_cell(config: CellConfig | None = None) -> Cell:
    """Build and compile the cell, in the steps named below.

    Args:
        config: cell parameters (defaults: the paper's clearance-fit setup on an IRB 1200-5/0.9).

    Returns:
        The compiled cell with the matching Pinocchio model and the home pose.

    Raises:
        ConfigError: invalid parameter.
        RobotModelError: unusable robot description or a work point out of reach.
    """
    cfg = config or CellConfig()
    validate(cfg)
    profile = get_robot(cfg.robot)
    chain = load_chain(profile.urdf_path, profile.tool_link)
    spec = _new_spec(cfg, profile)
    part, plate = _add_part_classes(spec, cfg)
    arm = arm_builder.add_arm(spec, chain, profile)
    geoms = _add_sensor_and_peg(spec, arm.flange_body, cfg, part)
    T_world_hole_nominal, T_world_hole, stage_pairs = _add_fixture(
        spec, cfg, profile, part, plate, geoms
    )
    kin, T_tool0_tool = _tool_kinematics(chain, cfg)
    q_home = _home_pose(kin, cfg, profile, T_world_hole_nominal)
    # The arm's joints come first; the elastic bore's patch joints (if any) rest at 0.
    extra = len(spec.joints) - len(q_home)
    key = spec.add_key(name="home", qpos=np.r_[q_home, np.zeros(extra)], ctrl=q_home)
    _tune_servos(spec, arm, profile, q_home, cfg)
    if cfg.setpoint_ramp_s is not None:
        key.act = q_home  # the ramped set-point starts at home, at rest
        key.ctrl = np.zeros(len(q_home))
    return Cell(
        config=cfg,
        profile=profile,
        chain=chain,
        spec=spec,
        model=spec.compile(),
        kinematics=kin,
        q_home=q_home,
        T_world_hole=T_world_hole,
        T_world_hole_nominal=T_world_hole_nominal,
        T_tool0_tool=T_tool0_tool,
        joint_names=arm.joint_names,
        actuator_names=arm.actuator_names,
        stage_pairs=stage_pairs,
    )


def _new_spec(cfg: CellConfig, profile: RobotProfile) -> mujoco.MjSpec:
    """An empty MjSpec with the solver options the contact model needs (docs/contact_model.md)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"{MODEL_PREFIX}{profile.name}"
    spec.compiler.degree = False
    opt = spec.option
    opt.timestep = cfg.timestep_s
    # Backward Euler on every spring and damper (joints, actuators): the tool's springs and
    # the stiff joints have natural frequencies far above 1 / dt (100-800 Hz at dt = 2 ms),
    # which implicitfast (explicit in stiffness) integrates stably only with dt-scale damping
    # and then chatters in contact (docs/controller.md, "the arm").
    opt.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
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
    # Convex collisions (cylinder and mesh pairs) to the nanometre: at the default 1e-6 the
    # cylinder's distance is up to 0.36 um off and its contact count flips between 2 and 6
    # from step to step, which skews the friction (Eq. 9 up to 89 % off); no measurable cost.
    opt.ccd_tolerance = 1e-10
    arm_builder.add_default_classes(spec)
    return spec


def _add_part_classes(
    spec: mujoco.MjSpec, cfg: CellConfig
) -> tuple[mujoco.MjsDefault, mujoco.MjsDefault]:
    """Default classes of the peg and the fixture ("part") and of what is met head-on ("plate")."""
    # Peg and hole collide only through explicit pairs (added with the fixture), which carry the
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
    return part, plate


def _add_sensor_and_peg(
    spec: mujoco.MjSpec, flange_body: str, cfg: CellConfig, part: mujoco.MjsDefault
) -> PegGeoms:
    """The sensor's flange side on the flange; below its gauges the `gripper` body (the
    sensor's tool side and the gripper) carries the F/T site; the peg hangs from it on the
    tool's springs (`cell.tool`: six joints about the equivalent elastic centre)."""
    t, tool, r_h = cfg.sensor.thickness_m, cfg.tool, 0.04
    sensor_tool_kg = tool.sensor_tool_fraction * cfg.sensor.mass_kg
    housing = spec.body(flange_body).add_body(name="ft_sensor")
    _set_inertia(housing, cfg.sensor.mass_kg - sensor_tool_kg, [0, 0, t / 4], r_h, t / 2)
    housing.gravcomp = 1.0  # carried by the arm's model-based controller like the links
    housing.add_geom(
        default=spec.find_default("visual"),
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[r_h, t / 2, 0],
        pos=[0, 0, t / 2],
        rgba=[0.2, 0.2, 0.2, 1],
    )
    # Below the gauges: what the sensor weighs (its tool side, the gripper, the peg).
    gripper = housing.add_body(name="gripper", pos=[0, 0, t])
    mass = sensor_tool_kg + tool.gripper_kg
    com = (sensor_tool_kg * (-0.25 * t) + tool.gripper_kg * tool.gripper_com_m) / max(mass, 1e-9)
    _set_inertia(gripper, mass, [0, 0, com], 0.035, 0.04)
    gripper.add_site(name="ft_site", size=[0.004, 0, 0], group=4)
    peg = gripper.add_body(name="peg")
    if not tool.rigid:
        _add_tool_springs(peg, cfg)
    peg.add_site(name="tool", pos=[0, 0, cfg.peg_length_m], size=[0.002, 0, 0], group=4)
    T_err = _error_transform(cfg.peg_offset_m, cfg.peg_tilt_rad, cfg.peg_tilt_azimuth_rad)
    tip, geoms = _add_peg_geoms(spec, peg, cfg, part, T_err)
    peg.add_site(
        name="peg_tip",
        pos=tip,
        quat=arm_builder.mat_to_quat(T_err[:3, :3]),
        size=[0.002, 0, 0],
        group=4,
    )
    for name in ("force", "torque"):
        sensor = spec.add_sensor(
            name=f"ft_{name}",
            type=getattr(mujoco.mjtSensor, f"mjSENS_{name.upper()}"),
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            objname="ft_site",
        )
        _sample_and_delay(sensor, cfg)
    return geoms


def _sample_and_delay(sensor: mujoco.MjsSensor, cfg: CellConfig) -> None:
    """The sensor's sample-and-hold rate and latency, in MuJoCo's sensor history (zero-order
    hold: the controller gets the last sample taken `latency_s` ago)."""
    s, dt = cfg.sensor, cfg.timestep_s
    if s.sample_rate_hz is None and s.latency_s == 0:
        return
    interval = 0.0 if s.sample_rate_hz is None else 1.0 / s.sample_rate_hz
    sensor.interval = [interval, 0.0]
    sensor.delay = s.latency_s
    sensor.nsample = int(math.ceil((s.latency_s + interval) / dt)) + 2


def tool_spring(cfg: CellConfig) -> tuple[np.ndarray, float]:
    """(K*, z*): the sensor and the grasp in series as one spring about z* on the tool axis
    (peg frame: z from the sensor face towards the tip; `cell.tool.series_spring`)."""
    tool = cfg.tool
    z_sensor = -0.5 * cfg.sensor.thickness_m  # the sensor's mid-plane, above its tool face
    return series_spring(
        np.array(tool.sensor_stiffness), z_sensor, np.array(tool.grip_stiffness), tool.grip_centre_m
    )


def _add_tool_springs(peg: mujoco.MjsBody, cfg: CellConfig) -> None:
    """Three slides and three hinges (about z*) with the series stiffness; mass-scaled to
    `QuasiStatic.tool_hz` with its damping ratio, or light damping at the physical inertia."""
    K, z_c = tool_spring(cfg)
    scaled = cfg.quasi_static.tool_hz
    armature = K / (2 * math.pi * scaled) ** 2 if scaled else np.zeros(6)
    zeta = cfg.quasi_static.tool_damping_ratio
    axes = ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0])
    for i, (kind, axis) in enumerate(
        [(mujoco.mjtJoint.mjJNT_SLIDE, a) for a in axes]
        + [(mujoco.mjtJoint.mjJNT_HINGE, a) for a in axes]
    ):
        joint = peg.add_joint(
            name=f"tool_{'xyz'[i % 3]}{'t' if i < 3 else 'r'}",
            type=kind,
            axis=axis,
            pos=[0, 0, z_c],
        )
        joint.stiffness = [float(K[i]), 0.0, 0.0]
        joint.armature = float(armature[i])
        damping = 2 * zeta * math.sqrt(K[i] * armature[i]) if scaled else cfg.tool.damping_s * K[i]
        joint.damping = [float(damping), 0.0, 0.0]


def _set_inertia(body: mujoco.MjsBody, mass: float, com, radius: float, height: float) -> None:
    """A solid cylinder's inertia (about the body's axis) for `mass` at `com`."""
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.inertia = [mass * (3 * radius**2 + height**2) / 12] * 2 + [mass * radius**2 / 2]


@dataclass(frozen=True)
class PegGeoms:
    """The peg's collision geoms: `side` (a capsule: the whole peg when round-nosed), and for a
    chamfered peg `side_exact` (the same side as a cylinder) and `tip` (a convex mesh)."""

    side: str
    side_exact: str | None = None
    tip: str | None = None


def _add_peg_geoms(
    spec: mujoco.MjSpec,
    peg: mujoco.MjsBody,
    cfg: CellConfig,
    part: mujoco.MjsDefault,
    T_err: np.ndarray,
) -> tuple[np.ndarray, PegGeoms]:
    """The peg's collision geoms, mounted with the gripper error `T_err`; returns the true tip
    position in the peg body frame and the geoms' names."""
    top = T_err[:3, 3]
    tip = top + cfg.peg_length_m * T_err[:3, 2]
    radius = cfg.peg_diameter_m / 2 - cfg.contact.margin_m
    side = dict(default=part, size=[radius, 0, 0], contype=PEG_BIT, rgba=[0.6, 0.65, 0.75, 1])
    if cfg.peg_taper is not None:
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
        return tip, PegGeoms(side="peg")
    if cfg.peg_chamfer_m is None:  # a round nose: the capsule is the whole peg
        kind = mujoco.mjtGeom.mjGEOM_CAPSULE
        peg.add_geom(
            name="peg", type=kind, fromto=[*top, *tip], density=cfg.peg_density_kg_m3, **side
        )
        return tip, PegGeoms(side="peg")
    rim = top + (cfg.peg_length_m - cfg.peg_rim_height_m) * T_err[:3, 2]
    side.update(contype=0, density=0.0)  # the side meets walls through pairs only
    for name, kind in (
        ("peg", mujoco.mjtGeom.mjGEOM_CAPSULE),
        ("peg_side", mujoco.mjtGeom.mjGEOM_CYLINDER),
    ):
        peg.add_geom(name=name, type=kind, fromto=[*top, *rim], **side)
    spec.add_mesh(name="peg_tip", uservert=_tip_vertices(cfg, T_err).ravel().tolist())
    peg.add_geom(
        name="peg_tip",
        default=part,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname="peg_tip",
        density=0.0,
        contype=0,  # all through pairs, the top plate and the floor too (`_add_fixture`)
        rgba=[0.45, 0.5, 0.6, 1],
    )
    _set_solid_cylinder_inertia(peg, cfg, T_err)
    return tip, PegGeoms(side="peg", side_exact="peg_side", tip="peg_tip")


TIP_SIDE_M = 0.05e-3  # how far above the rim the tip mesh reaches (the cylinder takes over)
TIP_FACETS = 512  # faces of the tip mesh: circumscribed, its vertices r (sec(pi / 512) - 1)
# = 0.28 um outside the peg where the round meets the side


def _tip_profile(cfg: CellConfig) -> list[tuple[float, float]]:
    """(height above the end face, radius) of the chamfered tip: end face, 45 deg chamfer, the
    broken edge as a round in 8 segments, then the side up to `TIP_SIDE_M`."""
    r, c, a = 0.5 * cfg.peg_diameter_m, cfg.peg_chamfer_m, cfg.peg_chamfer_angle_rad
    b = cfg.peg_edge_round_m
    profile = [(0.0, r - c)]
    if b > 0:  # a round of radius b tangent to the chamfer and to the side
        t = b * math.tan(0.5 * a)  # tangent length from the sharp corner
        centre_h, centre_r = cfg.peg_chamfer_length_m + t, r - b
        for j in range(9):
            phi = -a * (1 - j / 8)  # from the chamfer's normal to the side's
            profile.append((centre_h + b * math.sin(phi), centre_r + b * math.cos(phi)))
    else:
        profile.append((cfg.peg_chamfer_length_m, r))
    profile.append((profile[-1][0] + TIP_SIDE_M, r))
    return profile


def _tip_vertices(cfg: CellConfig, T_err: np.ndarray) -> np.ndarray:
    """Vertices (peg body frame) of the tip mesh: rings of `_tip_profile`, circumscribed."""
    n, L = TIP_FACETS, cfg.peg_length_m
    angles = math.pi / n + 2.0 * math.pi * np.arange(n) / n
    sec = 1.0 / math.cos(math.pi / n)
    rings = [
        np.column_stack([rr * sec * np.cos(angles), rr * sec * np.sin(angles), np.full(n, L - h)])
        for h, rr in _tip_profile(cfg)
    ]
    return np.vstack(rings) @ T_err[:3, :3].T + T_err[:3, 3]


def _set_solid_cylinder_inertia(peg: mujoco.MjsBody, cfg: CellConfig, T_err: np.ndarray) -> None:
    """The chamfered peg's mass and inertia: a solid cylinder of its length (the chamfer removes
    0.02 % of it), on its axis as mounted with `T_err`."""
    r, L = 0.5 * cfg.peg_diameter_m, cfg.peg_length_m
    mass = _six_digits(cfg.peg_density_kg_m3 * math.pi * r * r * L)  # as the MJCF export writes
    peg.explicitinertial = True
    peg.mass = mass
    peg.ipos = T_err[:3, 3] + 0.5 * L * T_err[:3, 2]
    peg.iquat = arm_builder.mat_to_quat(T_err[:3, :3])
    peg.inertia = [
        _six_digits(v) for v in (mass * (3 * r * r + L * L) / 12,) * 2 + (0.5 * mass * r * r,)
    ]


def _six_digits(value: float) -> float:
    return float(f"{value:.6g}")


def _add_fixture(
    spec: mujoco.MjSpec,
    cfg: CellConfig,
    profile: RobotProfile,
    part: mujoco.MjsDefault,
    plate: mujoco.MjsDefault,
    peg: PegGeoms,
) -> tuple[np.ndarray, np.ndarray, dict[str, Any] | None]:
    """The hole body (nominally at the work point, axis down) with the fixture, the peg's
    contact pairs and the table; returns (T_world_hole_nominal, T_world_hole, the staged pairs
    of a chamfered peg in a bore or None: `cell.stages`)."""
    T_world_hole_nominal = _pose(np.diag([1.0, -1.0, -1.0]), np.array(profile.work_point_m))
    T_world_hole = T_world_hole_nominal @ _error_transform(
        cfg.hole_offset_m, cfg.hole_tilt_rad, cfg.hole_tilt_azimuth_rad
    )
    hole = spec.worldbody.add_body(
        name="hole", pos=T_world_hole[:3, 3], quat=arm_builder.mat_to_quat(T_world_hole[:3, :3])
    )
    fixture = FIXTURES.get(cfg.fixture)
    found = fixture.build(hole, cfg, part, plate)
    solimp = list(fixture.pair_solimp(cfg))
    tip = peg.tip or peg.side  # a round-nosed peg meets the mouth with its side
    # The tip meets the top plate and the floor through pairs (the broad phase would hand its
    # mesh to the convex narrow phase against every plate facet: 50 us a step); a round-nosed
    # peg meets them in the broad phase, as the plate class says.
    plates = found.top if peg.tip is not None else []
    R_world_hole = T_world_hole[:3, :3]
    lay = {g: (R_world_hole @ n, R_world_hole @ d) for g, (n, d) in found.lay.items()}

    def pairs(peg_geom: str | None, partners: list[str]) -> list[str]:
        return _add_pairs(spec, cfg, solimp, peg_geom, partners, lay)

    groups = {
        "capsule": pairs(peg.side, found.walls),
        "cylinder": pairs(peg.side_exact, found.walls),
        # At the mouth the exact side (the cylinder, from the rim up) meets the bore's rounded
        # edge; the tip mesh (chamfer and edge round) meets the chamfer, that edge, the top.
        "mouth": pairs(tip, found.mouth + plates)
        + pairs(peg.side_exact, [g for g in found.mouth if g in found.rim]),
    }
    if peg.tip is not None:
        pairs(peg.tip, found.floor)
    staged = None
    if peg.tip is not None and found.bore_top_m is not None:
        staged = {**groups, "bore_top_m": found.bore_top_m}
        spec.worldbody.add_geom(  # where the stages point the pairs they switch off
            name=PARKING_GEOM,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[1e-3] * 3,
            pos=PARKING_POS_M,
            contype=0,
            conaffinity=0,
            group=5,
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
    return T_world_hole_nominal, T_world_hole, staged


def _add_pairs(
    spec: mujoco.MjSpec,
    cfg: CellConfig,
    solimp: list[float],
    peg_geom: str | None,
    partners: list[str],
    lay: dict[str, tuple[np.ndarray, np.ndarray]],
) -> list[str]:
    """Explicit pairs of `peg_geom` with each partner, with the contact model's parameters
    (pairs are the one place MuJoCo takes a separate friction solref and two tangential
    coefficients: `ContactConfig.pair_friction`, from the world normal and lay of `lay`);
    returns their names."""
    if peg_geom is None:
        return []
    contact, names = cfg.contact, []
    for name in partners:
        names.append(f"{peg_geom}-{name}")
        spec.add_pair(
            name=names[-1],
            geomname1=peg_geom,
            geomname2=name,
            condim=3,
            friction=contact.pair_friction(cfg.friction, *lay.get(name, (None, None))),
            solref=[contact.timeconst_s or 2 * cfg.timestep_s, contact.dampratio],
            solreffriction=[contact.friction_timeconst_s, 1.0],
            solimp=solimp,
            margin=contact.margin_m,
        )
    return names


def _tool_kinematics(chain: SerialChain, cfg: CellConfig) -> tuple[ArmKinematics, np.ndarray]:
    """Pinocchio's model of the arm with the nominal tool frame (the tip of a straight peg)."""
    T_tool0_tool = np.eye(4)
    T_tool0_tool[2, 3] = cfg.sensor.thickness_m + cfg.peg_length_m
    return ArmKinematics(chain, T_tool0_tool), T_tool0_tool


def _home_pose(
    kin: ArmKinematics, cfg: CellConfig, profile: RobotProfile, T_world_hole_nominal: np.ndarray
) -> np.ndarray:
    """Joint positions with the nose (for a capsule a hemisphere of the peg radius below the
    tool frame) `approach_height_m` above the chamfer top of the nominal hole."""
    T_home = T_world_hole_nominal @ _pose(
        np.eye(3),
        np.array([0, 0, -(cfg.chamfer_depth_m + cfg.nose_length_m + cfg.approach_height_m)]),
    )
    q_home = kin.solve_ik(T_home, np.array(profile.ik_seed_rad))
    # The last joint turns the peg (Eq. 42): take its equivalent in [-pi, pi) so a continuous
    # screw in the positive sense has 3 pi of travel before the +-2 pi limit, not pi.
    q_home[5] = (q_home[5] + math.pi) % (2.0 * math.pi) - math.pi
    if np.any(q_home < kin.lower_rad) or np.any(q_home > kin.upper_rad):
        raise RobotModelError(
            f"robot: home pose above the hole is outside {profile.name}'s joint limits"
        )
    return q_home


def _tune_servos(
    spec: mujoco.MjSpec,
    arm: arm_builder.ArmHandles,
    profile: RobotProfile,
    q_home: np.ndarray,
    cfg: CellConfig,
) -> None:
    """Joint gains from the joints' stiffness and the inertia at home (armature included:
    compile once to get it), after mass scaling each joint's mode to `QuasiStatic.arm_hz`."""
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[: len(q_home)] = q_home
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    inertia = np.diag(M)[: len(q_home)].copy()
    stiffness = np.array(profile.joint_stiffness_nm_rad)
    if cfg.quasi_static.arm_hz:
        added = np.maximum(0.0, stiffness / (2 * math.pi * cfg.quasi_static.arm_hz) ** 2 - inertia)
        for name, extra in zip(arm.joint_names, added, strict=True):
            spec.joint(name).armature += float(extra)
        inertia += added
    kp, kv = arm_builder.joint_gains(inertia, stiffness, profile.joint_damping_ratio)
    arm_builder.set_servo_gains(
        spec, arm.actuator_names, kp, kv, ramped=cfg.setpoint_ramp_s is not None
    )
