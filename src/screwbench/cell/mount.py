"""What hangs on the flange: the F/T sensor's housing, the gripper (below the gauges, carrying
the force/torque site), the peg on the tool's springs (`cell.tool`: six joints about the
equivalent elastic centre), and the sensor's sampling and latency in MuJoCo's sensor history."""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.cell.frames import error_transform
from screwbench.cell.peg import PegGeoms, add_peg_geoms
from screwbench.cell.tool import tool_spring
from screwbench.robots import arm_builder


def add_sensor_and_peg(
    spec: mujoco.MjSpec, flange_body: str, cfg: CellConfig, part: mujoco.MjsDefault
) -> PegGeoms:
    """The sensor's flange side on the flange; below its gauges the `gripper` body (the
    sensor's tool side and the gripper) carries the F/T site; the peg hangs from it on the
    tool's springs (`cell.tool`: six joints about the equivalent elastic centre)."""
    t, tool, r_h = cfg.sensor.thickness_m, cfg.tool, 0.04
    sensor_tool_kg = tool.sensor_tool_fraction * cfg.sensor.mass_kg
    housing = spec.body(flange_body).add_body(name="ft_sensor")
    set_inertia(housing, cfg.sensor.mass_kg - sensor_tool_kg, [0, 0, t / 4], r_h, t / 2)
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
    set_inertia(gripper, mass, [0, 0, com], 0.035, 0.04)
    gripper.add_site(name="ft_site", size=[0.004, 0, 0], group=4)
    peg = gripper.add_body(name="peg")
    if not tool.rigid:
        _add_tool_springs(spec, peg, cfg)
    peg.add_site(name="tool", pos=[0, 0, cfg.peg_length_m], size=[0.002, 0, 0], group=4)
    T_err = error_transform(cfg.peg_offset_m, cfg.peg_tilt_rad, cfg.peg_tilt_azimuth_rad)
    tip, geoms = add_peg_geoms(spec, peg, cfg, part, T_err)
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
    s, dt = cfg.sensor, min(cfg.timestep_s, cfg.mouth_timestep_s or cfg.timestep_s)
    if s.sample_rate_hz is None and s.latency_s == 0:
        return
    interval = 0.0 if s.sample_rate_hz is None else 1.0 / s.sample_rate_hz
    sensor.interval = [interval, 0.0]
    sensor.delay = s.latency_s
    sensor.nsample = int(math.ceil((s.latency_s + interval) / dt)) + 2


def _add_tool_springs(spec: mujoco.MjSpec, peg: mujoco.MjsBody, cfg: CellConfig) -> None:
    """Three slides and three hinges (about z*) with the series stiffness; mass-scaled to
    `QuasiStatic.tool_hz` with its damping ratio, or light damping at the physical inertia."""
    K, z_c = tool_spring(cfg)
    qs = cfg.quasi_static
    mode_hz = [qs.tool_hz] * 5 + [qs.tool_torsion_hz]  # x, y, z, rx, ry; rz (the peg axis)
    armature = np.array(
        [k / (2 * math.pi * f) ** 2 if f else 0.0 for k, f in zip(K, mode_hz, strict=True)]
    )
    zeta = qs.tool_damping_ratio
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
        joint.armature = float(armature[i])
        if i == 5 and cfg.tool.grip_torque_nm is not None:  # torsion: elastic, then slip
            _add_grip_slip(spec, joint.name, float(K[i]), cfg.tool.grip_torque_nm)
        else:
            joint.stiffness = [float(K[i]), 0.0, 0.0]
        scaled = mode_hz[i] is not None
        damping = 2 * zeta * math.sqrt(K[i] * armature[i]) if scaled else cfg.tool.damping_s * K[i]
        joint.damping = [float(damping), 0.0, 0.0]


GRIP_ACTUATOR = "grip_torsion"


def _add_grip_slip(spec: mujoco.MjSpec, joint: str, stiffness: float, torque_nm: float) -> None:
    """The torsion of sensor and grasp as an elastic-perfectly-plastic element: a position
    servo of the series stiffness on the torsion joint, its torque clamped at the grasp's
    friction torque (MuJoCo clamps it every step, exactly: beyond it the peg turns in the
    fingers); its set-point is the slip so far (`Cell.follow_grip_slip`, every period)."""
    act = spec.add_actuator(name=GRIP_ACTUATOR, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_position(kp=stiffness, kv=0.0)
    act.forcerange = [-torque_nm, torque_nm]
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def set_inertia(
    body: mujoco.MjsBody, mass: float, com: Sequence[float], radius: float, height: float
) -> None:
    """A solid cylinder's inertia (about the body's axis) for `mass` at `com`."""
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.inertia = [mass * (3 * radius**2 + height**2) / 12] * 2 + [mass * radius**2 / 2]
