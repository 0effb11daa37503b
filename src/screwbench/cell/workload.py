"""What MuJoCo can leave out of a step without changing a result (issue 21: fast at the physical
settings): the static bodies' kinematics, collision bits no geom can match, and the arm's test
against the table while no link can reach it.

- Static bodies (`skip_static_bodies`). The hole block (129 geoms), the table and the parking
  geoms are welded to the world; MuJoCo recomputes their poses every step unless its sleep
  filter is on (`mjENBL_SLEEP`), which computes them at a reset and skips them after. Every
  moving tree (the arm, an elastic bore's patches) is set never to sleep (`mjSLEEP_NEVER`): no
  dynamics is ever frozen. What it assumes: no static body or geom is moved in the model after
  the data's reset (the cell moves none; a caller that does must `mj_resetData` again).
- Unmatched bits (`clear_unmatched_bits`). MuJoCo tests a geom pair when (contype_1 &
  conaffinity_2) | (contype_2 & conaffinity_1) is nonzero, and puts every geom with a nonzero
  contype or conaffinity into its broad phase. A bit that no geom carries on the other side
  matches nothing, so clearing it changes no contact: the chamfered peg meets the top plate and
  the floor through explicit pairs (`cell.peg`), and their conaffinity bit then only fed the
  broad phase.
- The arm and the table (`TableReach`). The arm's collision capsules meet the table through
  the broad phase every step although the links are 14-58 cm above it at home. Each control
  period `RunState.stage_contacts` asks whether any link could come within contact of the table
  before the next call: a lower bound on the gap (each arm geom's lowest point against the
  table's top face: a geom above that plane is at least that far from anything below it) less
  the geoms' margins, against `FLOOR_M` plus `MOTION_SAFETY` times how far the link moves in
  the period at its present velocity. While none can, the arm geoms' contype is 0; the check
  is repeated after as many periods as the slack allows, at most `RECHECK_PERIODS`. What it can
  miss: a link that gains ~0.2 m/s within 10 periods (0.12 s) from rest, which no insertion
  does (the controller moves the tool at mm/s); such a run would fail its health checks.

Measured (docs/performance.md): the sleep filter takes the kinematics from 3.3 to 1.4 us a step,
the arm's table test was 1.5-2.6 us of the narrow and broad phases; with the Stepper's sensors in
each period's last step only, a 12 mm Table 5 run steps 1.38x faster inside mj_step and runs
1.22-1.24x faster end to end (`python benchmarks/workload.py`), its results bit-identical
(`python tools/check_identical.py`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from screwbench.cell.reach import geom_support_m

FLOOR_M = 0.02  # a link nearer the table than this keeps its contacts on whatever its speed
MOTION_SAFETY = 3.0  # times how far the link's present velocity moves it in a period
RECHECK_PERIODS = 10  # the gap is measured again at least this often
_UP = (0.0, 0.0, 1.0)


def movable_roots(spec: mujoco.MjSpec) -> list[mujoco.MjsBody]:
    """The bodies that root a kinematic tree: the first body with a joint below a static chain."""
    roots: list[mujoco.MjsBody] = []

    def walk(body: mujoco.MjsBody) -> None:
        for child in body.bodies:
            if child.joints:
                roots.append(child)
            else:
                walk(child)

    walk(spec.worldbody)
    return roots


def skip_static_bodies(spec: mujoco.MjSpec) -> None:
    """Let MuJoCo skip the static bodies' kinematics: its sleep filter on, no tree ever asleep
    (module docstring)."""
    spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    for root in movable_roots(spec):
        root.sleep = mujoco.mjtSleepPolicy.mjSLEEP_NEVER


def clear_unmatched_bits(model: mujoco.MjModel) -> None:
    """Clear each geom's contype bits that no geom's conaffinity has, and the other way round:
    every pair MuJoCo tests is tested still, geoms that meet nothing leave its broad phase."""
    contype, conaffinity = model.geom_contype, model.geom_conaffinity
    types, affinities = int(np.bitwise_or.reduce(contype)), int(np.bitwise_or.reduce(conaffinity))
    contype &= affinities
    conaffinity &= types


def _extent_z(kind: int, size: Sequence[float], xmat: Sequence[float], rbound: float) -> float:
    """How far the geom reaches above (or below) its centre along the world's z (its bounding
    radius for a shape `geom_support_m` does not cover)."""
    support = geom_support_m(kind, size, xmat, _UP)
    return rbound if support is None else support


class TableReach:
    """Switches the arm's collision geoms off while none can reach the table (module docstring).

    Args:
        model: a run's model (its `geom_contype` is what is switched: a copy of the cell's,
            `cell.run_state`).
        arm_geoms: the arm's collision geoms.
        tables: the static geoms they meet (through their conaffinity).
    """

    def __init__(self, model: mujoco.MjModel, arm_geoms: np.ndarray, tables: np.ndarray) -> None:
        self.model = model
        self.arm_geoms = np.asarray(arm_geoms, dtype=int)
        self.tables = np.asarray(tables, dtype=int)
        self.contype = model.geom_contype[self.arm_geoms].copy()
        self._arm = [
            (
                int(g),
                int(model.geom_type[g]),
                model.geom_size[g].tolist(),
                float(model.geom_rbound[g]),
                float(model.geom_margin[g]),
                int(model.geom_bodyid[g]),
                int(model.body_rootid[model.geom_bodyid[g]]),
            )
            for g in self.arm_geoms
        ]
        self.acting = True
        self._wait = 0  # periods until the gap is measured again

    @classmethod
    def of(cls, model: mujoco.MjModel, arm_contype: int) -> TableReach | None:
        """The arm's geoms (contype `arm_contype`) and the static geoms they meet; None if the
        arm meets nothing or something that moves."""
        arm = np.flatnonzero(model.geom_contype & arm_contype)
        tables = np.flatnonzero(model.geom_conaffinity & arm_contype)
        if not len(arm) or not len(tables) or model.body_weldid[model.geom_bodyid[tables]].any():
            return None
        return cls(model, arm, tables)

    def gap_m(self, data: mujoco.MjData) -> float:
        """A lower bound on the distance between any arm geom and any table, less their margins
        (negative: contacts may form)."""
        m = self.model
        top = max(
            float(data.geom_xpos[t, 2])
            + _extent_z(
                int(m.geom_type[t]),
                m.geom_size[t].tolist(),
                data.geom_xmat[t].tolist(),
                float(m.geom_rbound[t]),
            )
            + float(m.geom_margin[t])
            for t in self.tables
        )
        low = min(
            float(data.geom_xpos[g, 2])
            - _extent_z(kind, size, data.geom_xmat[g].tolist(), rb)
            - margin
            for g, kind, size, rb, margin, _, _ in self._arm
        )
        return low - top

    def speed_m_s(self, data: mujoco.MjData) -> float:
        """A bound on how fast any point of an arm geom moves: its body's velocity at the geom's
        centre plus the angular velocity times the geom's bounding radius (plain floats: numpy's
        cross product of two 3-vectors costs ~70 us in the loop)."""
        fastest = 0.0
        for g, _, _, rb, _, body, root in self._arm:
            wx, wy, wz, vx, vy, vz = data.cvel[body].tolist()
            px, py, pz = (data.geom_xpos[g] - data.subtree_com[root]).tolist()
            ux, uy, uz = vx + wy * pz - wz * py, vy + wz * px - wx * pz, vz + wx * py - wy * px
            w = math.sqrt(wx * wx + wy * wy + wz * wz)
            fastest = max(fastest, math.sqrt(ux * ux + uy * uy + uz * uz) + w * rb)
        return fastest

    def update(self, data: mujoco.MjData, horizon_s: float | None) -> None:
        """Switch the arm's table test for the next `horizon_s` (None: on)."""
        if horizon_s is None:
            self._wait = 0
            self._write(True)
            return
        if self._wait > 0:
            self._wait -= 1
            return
        slack = self.gap_m(data) - FLOOR_M
        per_period = MOTION_SAFETY * self.speed_m_s(data) * horizon_s
        if slack <= per_period:
            self._write(True)
            return
        periods = slack / per_period if per_period > 0 else math.inf
        self._wait = int(min(RECHECK_PERIODS, periods)) - 1
        self._write(False)

    def _write(self, acting: bool) -> None:
        if acting != self.acting:
            self.model.geom_contype[self.arm_geoms] = self.contype if acting else 0
            self.acting = acting
