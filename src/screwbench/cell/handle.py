"""The built cell (`Cell`): the compiled model and everything a simulation or a test needs to
address it (sites, bodies, geoms, joints, servos, sensors, the plan of the contact stages), the
servos' set-points, the tool's stiffness at the tip and the F/T sensor's reader. `cell.build`
makes it; nothing writes its model after that: a run switches its own copy
(`cell.run_state.RunState`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.cell.frames import pose
from screwbench.cell.mount import GRIP_ACTUATOR
from screwbench.cell.reach import PairReach, PartnerBounds, PegCore, ReachGeometry
from screwbench.cell.sensor import WrenchReader
from screwbench.cell.stages import ContactStages, StageGeometry
from screwbench.cell.tool import tip_compliance, tool_spring
from screwbench.robots import RobotProfile
from screwbench.robots.kinematics import ArmKinematics
from screwbench.robots.urdf_chain import SerialChain


def site_to_tool(config: CellConfig) -> np.ndarray:
    """T_site_tool, the tool frame (origin at the nominal peg tip) in the F/T sensor's site
    frame (the peg's top face): along the peg axis by its length."""
    T_site_tool = np.eye(4)
    T_site_tool[2, 3] = config.peg_length_m
    return T_site_tool


@dataclass(kw_only=True)
class Cell:
    """A compiled cell and everything a simulation or test needs to address it. Its `model` is
    never written once built: runs of one cell (in turn, interleaved or in threads) each step a
    `cell.run_state.RunState`, their own copy of it.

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
        self._stage_plan = self._plan_stages()  # what each run's contact stages are made of
        hole_body = m.body("hole").id
        self.hole_geom_ids = np.flatnonzero(m.geom_bodyid == hole_body)
        self.qpos_adr = np.array([m.joint(n).qposadr[0] for n in self.joint_names])
        self.dof_adr = np.array([m.joint(n).dofadr[0] for n in self.joint_names])
        self.actuator_ids = np.array([m.actuator(n).id for n in self.actuator_names])
        grip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, GRIP_ACTUATOR)
        self.grip_actuator = int(grip) if grip >= 0 else None
        if self.grip_actuator is not None:
            joint = int(m.actuator_trnid[self.grip_actuator, 0])
            self._grip_qadr = int(m.jnt_qposadr[joint])
            self._grip_limit = float(m.actuator_forcerange[self.grip_actuator, 1])
            self._grip_kp = float(m.actuator_gainprm[self.grip_actuator, 0])
        self.force_adr = m.sensor("ft_force").adr[0]
        self.torque_adr = m.sensor("ft_torque").adr[0]
        # The builder adds the arm's joints and servos first and the torque sensor right after
        # the force sensor: slices, not index lists, address them (the run loop relies on it).
        assert self.torque_adr == self.force_adr + 3
        assert np.array_equal(self.qpos_adr, np.arange(6))
        assert np.array_equal(self.actuator_ids, np.arange(6))

    def _plan_stages(
        self,
    ) -> tuple[dict[str, np.ndarray], StageGeometry, ReachGeometry | None] | None:
        """The staged pairs of a chamfered peg in a bore (`screwbench.cell.stages`) by group,
        the stages' geometry and, with `prune_pairs`, the pairs' distance bounds
        (`cell.reach`): fixed at build, shared by every run."""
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
        staged = np.concatenate([ids["mouth"], ids["capsule"], ids["cylinder"]])
        return ids, geometry, self._reach(staged) if cfg.prune_pairs else None

    def _reach(self, pairs: np.ndarray) -> ReachGeometry:
        """The distance bounds of `pairs` (`cell.reach`)."""
        m = self.model
        peg_geoms = m.pair_geom1[pairs]
        cores = {g: PegCore.of(m, [g], self.peg_tip_site) for g in set(peg_geoms.tolist())}
        return ReachGeometry(
            [cores[g] for g in peg_geoms.tolist()],
            PartnerBounds.of(m, m.pair_geom2[pairs], self.T_world_hole),
            self.T_world_hole,
            m.pair_margin[pairs],
        )

    def contact_stages(self, model: mujoco.MjModel, data: mujoco.MjData) -> ContactStages | None:
        """A run's contact stages (None without staged pairs): they switch the pairs of `model`,
        the run's copy of this cell's model, for the peg in `data` (`cell.run_state`)."""
        if self._stage_plan is None:
            return None
        ids, geometry, reach = self._stage_plan
        return ContactStages(
            model,
            data,
            geometry,
            **ids,
            tip_site=self.peg_tip_site,
            T_world_hole=self.T_world_hole,
            reach=None if reach is None else PairReach(reach, model, data, self.peg_tip_site),
        )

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
        source = data.ctrl if self.config.setpoint_ramp_s is None else data.act
        targets: np.ndarray = source[self.actuator_ids].copy()
        return targets

    def follow_grip_slip(self, data: mujoco.MjData) -> None:
        """Where the grasp's torsion is at its friction torque, the peg has turned in the
        fingers: move the torsion servo's set-point (the slip) so that the grasp holds that
        torque from where the peg now is (`cell.mount`: an elastic-perfectly-plastic grasp)."""
        a = self.grip_actuator
        if a is None:
            return
        torque = float(data.actuator_force[a])
        if abs(torque) >= self._grip_limit * (1.0 - 1e-9):
            q = float(data.qpos[self._grip_qadr])
            data.ctrl[a] = q + math.copysign(self._grip_limit, torque) / self._grip_kp

    def grip_slip_rad(self, data: mujoco.MjData) -> float:
        """How far the peg has turned in the fingers (0 without a slipping grasp)."""
        return 0.0 if self.grip_actuator is None else float(data.ctrl[self.grip_actuator])

    def make_data(self) -> mujoco.MjData:
        """MjData of this cell's own model at the home keyframe (servos holding home), forward
        dynamics computed: for reading the cell at home. Its staged pairs all act (nothing
        switches them): whoever steps the cell or places the peg in contact uses a run's state
        instead (`cell.run_state.RunState`: its own model, the stages switched)."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("home").id)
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
        C: np.ndarray = J @ np.diag(1.0 / kq) @ J.T
        if not self.config.tool.rigid:
            K, z_c = tool_spring(self.config)
            C = C + tip_compliance(K, z_c, self.config.peg_length_m)
        if frame == "local":
            return C
        R = self.kinematics.T_world_tool(q)[:3, :3]
        R6 = np.zeros((6, 6))
        R6[:3, :3] = R6[3:, 3:] = R
        world: np.ndarray = R6 @ C @ R6.T
        return world

    def wrench_reader(self, sample_period_s: float | None = None) -> WrenchReader:
        """A reader of this cell's F/T sensor (tare model = the true load below the gauges)."""
        m = self.model
        mass, com = self._tool_load()
        return WrenchReader(
            self.config.sensor,
            tool_mass_kg=mass,
            tool_com_site_m=com,
            T_site_tool=site_to_tool(self.config),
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
        return pose(data.site_xmat[site].reshape(3, 3), data.site_xpos[site])

    def depth_m(self, data: mujoco.MjData) -> float:
        """Position of the true peg tip along the actual hole axis, below the chamfer bottom."""
        offset = data.site_xpos[self.peg_tip_site] - self.T_world_hole[:3, 3]
        return float(offset @ self.T_world_hole[:3, 2])

    def T_world_tool_at_depth(
        self, depth_m: float, lateral_m: Sequence[float] = (0.0, 0.0)
    ) -> np.ndarray:
        """Nominal tool pose on the nominal hole axis at `depth_m` (+ a lateral offset)."""
        T: np.ndarray = self.T_world_hole_nominal @ pose(np.eye(3), np.r_[lateral_m, depth_m])
        return T
