"""Which peg/fixture pairs act, from where the peg is: the contact stages of a chamfered peg.

A chamfered peg is three collision geoms over one body (`screwbench.cell.build`): its side as a
capsule (the analytic capsule/box pair that reproduces Eq. 9 to 1 % and the clearance to 1 nm),
the same side as a cylinder primitive (exact at any tilt; its convex-collision pair with a box
costs ~3x the capsule's), and the tip (chamfer, edge round, the first millimetres of side) as a
convex mesh. The capsule's hemisphere below the tip is not the peg: it is a phantom. Staging the
pairs by depth and tilt keeps every contact on the real geometry:

- mouth: tip <-> hole chamfer, bore edge round and top plate, until the side takes over (the
  two never act together: the tip mesh's side and the side geoms would carry the same contact
  twice, and their few-micrometre difference of shape showed as 3 um of penetration);
- side: capsule or cylinder <-> walls, once the lowest point of the rim is `RIM_INSIDE_M`
  below the walls' top, where the edge round has brought the side back inside the bore
  radius. Earlier the hemisphere would meet the walls while the real tip still crosses the
  chamfer (measured: 0.9-3.3 mm early at 0.05-0.5 mm of offset; switched on with the rim
  0.1 mm above the walls, a peg pressed onto the edge round took a 5.9 um kick), and the tip
  pairs carry the contact instead;
- capsule or cylinder: the hemisphere reaches r (1 - cos theta) beyond the real rim at a tilt
  theta to the bore (0.6 um at 0.5 deg, 2.3 um at 1 deg, 15 um at 2.6 deg); the capsule acts while
  that is below `PHANTOM_FRACTION` of the radial clearance, the cylinder beyond.

A pair is switched off by pointing both its geoms at parking geoms, static boxes ~17 m from the
cell (10 m along each axis) and 20 m apart (`PARKING_GEOM`, `PEG_PARKING_GEOM`): MuJoCo's sleep
filter (on in every cell: `cell.workload`) drops a pair of two bodies that are not awake before
anything else (`filterCollisionPair` in engine_collision_driver.c), and without it the
bounding-sphere test still drops it before the narrow phase (a negative margin does not: the
narrow phase runs and reports the contact). Parking the peg's side as well saves the parked
pairs' margin and sphere tests (192 of 193 in free space): the narrow-phase timer went from 2.4
to 1.0 us a free step.

Within the stage's groups, a caller that says when it will next call (`Stepper`: every control
period) gets only the pairs the peg can reach before then (`cell.reach`: the facets beside the
peg). `ContactStages.update` writes the pairs only when the set changes, into the run's own
model (`cell.run_state`: the cell's compiled model keeps every pair as built).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench.cell.reach import PairReach

APPROACH_M = 0.3e-3  # a tip this far above the top face meets nothing: every pair is off
RIM_INSIDE_M = 0.02e-3
RIM_OFFSET_SLACK_M = 5e-6  # a rim this far beyond the clearance off the axis is still inside
SEATED_M = 0.3e-3  # a rim this far below the walls' top is in the bore whatever its offset
PHANTOM_FRACTION = 0.05
RESELECT_PERIODS = 10  # a selection of reachable pairs is redone at least this often
PARKING_GEOM = "pair_parking"  # where switched-off pairs point (added by `cell.build`)
PARKING_POS_M = (10.0, 10.0, 10.0)
PEG_PARKING_GEOM = "pair_parking_peg"  # where switched-off pairs point their peg side
PEG_PARKING_POS_M = (-10.0, 10.0, 10.0)  # 20 m from `PARKING_POS_M`: never within a margin


@dataclass(frozen=True, kw_only=True)
class StageGeometry:
    """What the stages need to know of the peg and the bore (SI, hole frame).

    Attributes:
        rim_above_tip_m: axial distance from the end face up to the rim (the chamfer start).
        radius_m: the peg's radius.
        bore_top_m: where the walls start (z, below the chamfer bottom).
        top_face_m: the hole's top face (z, negative: above the chamfer bottom).
        radial_clearance_m: the bore's radial clearance (a rim further off the axis is not
            inside the bore).
        max_capsule_tilt_rad: the largest tilt at which the capsule's phantom stays below
            `PHANTOM_FRACTION` of the radial clearance.
    """

    rim_above_tip_m: float
    radius_m: float
    bore_top_m: float
    top_face_m: float
    radial_clearance_m: float
    max_capsule_tilt_rad: float

    @classmethod
    def of(
        cls,
        *,
        rim_above_tip_m: float,
        radius_m: float,
        bore_top_m: float,
        top_face_m: float,
        radial_clearance_m: float,
    ) -> StageGeometry:
        """The geometry, with the capsule's largest tilt from the clearance."""
        phantom = PHANTOM_FRACTION * radial_clearance_m
        return cls(
            rim_above_tip_m=rim_above_tip_m,
            radius_m=radius_m,
            bore_top_m=bore_top_m,
            top_face_m=top_face_m,
            radial_clearance_m=radial_clearance_m,
            max_capsule_tilt_rad=math.acos(1.0 - phantom / radius_m),
        )


class PairSwitch:
    """Switches a run's pairs on and off by pointing them at the parking geoms, and within the
    pairs a subclass's rule lets act (`candidates`: `ContactStages`' stage groups), keeps only
    those the peg can reach before the next call (`cell.reach`).

    Args:
        model: the run's model (its `pair_geom1` and `pair_geom2` are what is switched: a
            copy of the cell's, `cell.run_state`).
        data: the run's MjData (where the peg is).
        pair_ids: the pairs it switches.
        reach: the pairs' reach in this run (None: no pruning).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        pair_ids: np.ndarray,
        reach: PairReach | None = None,
    ) -> None:
        self.model, self.data, self.reach = model, data, reach
        self.pair_ids = np.asarray(pair_ids, dtype=int)
        self.pegs = model.pair_geom1[self.pair_ids].copy()
        self.partners = model.pair_geom2[self.pair_ids].copy()
        self.parking = model.geom(PARKING_GEOM).id
        self.peg_parking = model.geom(PEG_PARKING_GEOM).id
        self.active: tuple[bool, bool, bool] | None = None  # a stage, for subclasses with one
        self.acting = np.ones(len(self.pair_ids), dtype=bool)  # per pair of `pair_ids`
        self.pruned = False  # whether a candidate is off as out of the peg's reach
        self._candidates = self.acting
        self._written: np.ndarray | None = None
        self._periods = 0  # updates since the last selection

    def update(self, horizon_s: float | None = None) -> None:
        """Switch the pairs for the peg's pose (after mj_forward / mj_step); with `horizon_s`
        (the time until the next call) only those the peg can reach by then."""
        raise NotImplementedError

    def _switch(self, horizon_s: float | None, candidates: np.ndarray, new: bool) -> None:
        """Let `candidates` act, or with `horizon_s` those of them the peg can reach. The last
        selection stays valid while the peg is well within its budget (`outran` catches the
        rest); it is made afresh for `new` candidates, past half the budget, or every
        `RESELECT_PERIODS` to drop pairs the peg has left behind."""
        if horizon_s is None or self.reach is None or not self._any(candidates):
            self._candidates, self.pruned = candidates, False
            self._write(candidates)
            return
        self._periods += 1
        if new or not self.pruned or self._periods >= RESELECT_PERIODS or self.reach.outran(0.5):
            acting = self.reach.select(horizon_s, candidates)
            self._candidates, self.pruned = candidates, bool((candidates & ~acting).any())
            self._periods = 0
            self._write(acting)

    def _any(self, candidates: np.ndarray) -> bool:
        """Whether any pair is a candidate (a subclass with fixed masks may cache it)."""
        return bool(candidates.any())

    def act_all(self) -> None:
        """Every candidate of the last update on."""
        self.pruned = False
        self._write(self._candidates)

    def _write(self, acting: np.ndarray) -> None:
        self.acting = acting
        if self._written is not None and np.array_equal(acting, self._written):
            return
        self.model.pair_geom1[self.pair_ids] = np.where(acting, self.pegs, self.peg_parking)
        self.model.pair_geom2[self.pair_ids] = np.where(acting, self.partners, self.parking)
        self._written = acting


class ContactStages(PairSwitch):
    """The pair groups of a chamfered peg and the rule that switches them (module docstring).

    Args:
        model, data: the run's (`PairSwitch`).
        geometry: peg and bore dimensions.
        mouth, capsule, cylinder: pair ids of the three groups.
        tip_site, T_world_hole: where the peg's end face is, and the bore's frame.
        reach: the pairs' reach in this run, in the order mouth, capsule, cylinder.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        geometry: StageGeometry,
        *,
        mouth: np.ndarray,
        capsule: np.ndarray,
        cylinder: np.ndarray,
        tip_site: int,
        T_world_hole: np.ndarray,
        reach: PairReach | None = None,
    ) -> None:
        super().__init__(model, data, np.concatenate([mouth, capsule, cylinder]), reach)
        self.geometry = geometry
        self.groups = {"mouth": mouth, "capsule": capsule, "cylinder": cylinder}
        self._group_of = np.repeat(np.arange(3), [len(mouth), len(capsule), len(cylinder)])
        self.tip_site = tip_site
        self.hole_origin, self.hole_axis = T_world_hole[:3, 3].copy(), T_world_hole[:3, 2].copy()
        self._origin, self._axis = self.hole_origin.tolist(), self.hole_axis.tolist()
        self._masks: dict[tuple[bool, bool, bool], np.ndarray] = {}
        self._mask_any: dict[int, bool] = {}  # by id of a mask of `_masks`: whether any acts
        # the peg's axis and tip: persistent views into `data` (MuJoCo never reallocates them)
        self._axis_view = data.site_xmat[tip_site][2::3]
        self._tip_view = data.site_xpos[tip_site]

    def stage(
        self, depth_m: float, cos_tilt: float, rim_offset_m: float = 0.0
    ) -> tuple[bool, bool, bool]:
        """(mouth, capsule, cylinder) active for the rim centre at `depth_m` below the hole
        frame, `rim_offset_m` off the bore axis, and a tilt of the peg axis to the bore with
        cosine `cos_tilt`."""
        g = self.geometry
        sin_tilt = math.sqrt(max(0.0, 1.0 - cos_tilt * cos_tilt))
        lowest_tip = depth_m + g.rim_above_tip_m * cos_tilt + g.radius_m * sin_tilt
        if lowest_tip < g.top_face_m - APPROACH_M:  # still approaching: nothing within reach
            return False, False, False
        highest = depth_m - g.radius_m * sin_tilt
        inside = highest > g.bore_top_m + RIM_INSIDE_M
        # Just past the walls' top a rim off the axis by more than the clearance still rides
        # the edge round (the capsule's phantom would meet the walls 30 um deep); deeper in
        # the walls always act.
        riding = rim_offset_m > g.radial_clearance_m + RIM_OFFSET_SLACK_M
        side = inside and (not riding or highest > g.bore_top_m + SEATED_M)
        capsule = cos_tilt >= math.cos(g.max_capsule_tilt_rad)
        return not side, side and capsule, side and not capsule

    def update(self, horizon_s: float | None = None) -> None:
        """Switch the pairs for the peg's pose (after mj_forward / mj_step): the stage's
        groups, and with `horizon_s` (the time until the next call) within them only the pairs
        the peg can reach before then (`cell.reach`)."""
        # Plain floats on persistent views: this runs every control period.
        u = self._axis_view.tolist()  # the peg's axis, pointing into the hole
        p = self._tip_view.tolist()
        o, a, h = self._origin, self._axis, self.geometry.rim_above_tip_m
        rim = [p[i] - h * u[i] - o[i] for i in range(3)]
        depth = rim[0] * a[0] + rim[1] * a[1] + rim[2] * a[2]
        offset = math.sqrt(max(0.0, rim[0] ** 2 + rim[1] ** 2 + rim[2] ** 2 - depth * depth))
        active = self.stage(depth, u[0] * a[0] + u[1] * a[1] + u[2] * a[2], offset)
        groups = self._groups(active)
        new, self.active = active != self.active, active
        self._switch(horizon_s, groups, new)

    def _groups(self, active: tuple[bool, bool, bool] | None) -> np.ndarray:
        """Per pair of `pair_ids`: whether its group acts in the stage `active`."""
        key = active or (False, False, False)
        if (mask := self._masks.get(key)) is None:
            mask = self._masks[key] = np.asarray(key)[self._group_of]
            mask.flags.writeable = False
            self._mask_any[id(mask)] = bool(mask.any())
        return mask

    def _any(self, candidates: np.ndarray) -> bool:
        known = self._mask_any.get(id(candidates))
        return bool(candidates.any()) if known is None else known
