"""Building the simulated cell (`build_cell`): arm + wrist F/T sensor + peg, and a hole block
on a table (MjSpec), in named steps; the parts are built by `mount` (sensor, gripper, tool
springs), `peg` (the peg's geoms), `pairs` (fixture and contact pairs) and `servos` (home pose,
servo gains); the result is a `cell.handle.Cell`.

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

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.cell.fixtures import FIXTURES
from screwbench.cell.handle import Cell
from screwbench.cell.mount import add_sensor_and_peg
from screwbench.cell.pairs import PHYSICAL_SOLIMP, add_fixture, set_contact_impedance
from screwbench.cell.peg import PEG_BIT
from screwbench.cell.servos import home_pose, tune_servos
from screwbench.cell.workload import clear_unmatched_bits, skip_static_bodies
from screwbench.robots import RobotProfile, arm_builder, get_robot
from screwbench.robots.kinematics import ArmKinematics
from screwbench.robots.urdf_chain import SerialChain, load_chain

MODEL_PREFIX = "screwbench_"  # the cell's MJCF model name starts with it
MJCF_SIGNATURE = f'<mujoco model="{MODEL_PREFIX}'  # how a cell MJCF screwbench wrote begins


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
    geoms = add_sensor_and_peg(spec, arm.flange_body, cfg, part)
    T_world_hole_nominal, T_world_hole, stage_pairs = add_fixture(
        spec, cfg, profile, part, plate, geoms
    )
    kin, T_tool0_tool = _tool_kinematics(chain, cfg)
    q_home = home_pose(kin, cfg, profile, T_world_hole_nominal)
    # The arm's joints come first; the elastic bore's patch joints (if any) rest at 0.
    extra = len(spec.joints) - len(q_home)
    others = len(spec.actuators) - len(q_home)  # the grasp's torsion servo (no slip yet: 0)
    key = spec.add_key(
        name="home", qpos=np.r_[q_home, np.zeros(extra)], ctrl=np.r_[q_home, np.zeros(others)]
    )
    tune_servos(spec, arm, profile, q_home, cfg)
    if cfg.setpoint_ramp_s is not None:
        key.act = q_home  # the ramped set-point starts at home, at rest
        key.ctrl = np.zeros(len(q_home) + others)
    skip_static_bodies(spec)  # MuJoCo's sleep filter, no tree asleep (`cell.workload`)
    model = spec.compile()
    set_contact_impedance(model, cfg)  # the physical stiffness, for the compiled inertia
    clear_unmatched_bits(model)  # geoms that meet nothing leave the broad phase
    return Cell(
        config=cfg,
        profile=profile,
        chain=chain,
        spec=spec,
        model=model,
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
        if cfg.cone == "elliptic"
        else mujoco.mjtCone.mjCONE_PYRAMIDAL
    )
    opt.impratio = cfg.contact.impratio
    opt.noslip_iterations = cfg.contact.noslip_iterations
    if cfg.contact.noslip_mode == "primal":  # (MuJoCo 4.2: noslip inside the Newton solver)
        opt.enableflags |= mujoco.mjtEnableBit.mjENBL_PRIMALNOSLIP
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
    if not cfg.contact.native_ccd:
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_NATIVECCD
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
    plate.geom.solimp = list(cfg.contact.solimp or PHYSICAL_SOLIMP)
    part.geom.rgba = [0.75, 0.77, 0.8, 1.0]
    return part, plate


def _tool_kinematics(chain: SerialChain, cfg: CellConfig) -> tuple[ArmKinematics, np.ndarray]:
    """Pinocchio's model of the arm with the nominal tool frame (the tip of a straight peg)."""
    T_tool0_tool = np.eye(4)
    T_tool0_tool[2, 3] = cfg.sensor.thickness_m + cfg.peg_length_m
    return ArmKinematics(chain, T_tool0_tool), T_tool0_tool
