"""Which of the peg's staged pairs it can reach within the next control period: a lower bound
on each pair's distance, so that a contact step runs the narrow phase only on the facets beside
the peg.

A 30 mm peg in a 30.04 mm bore is within 20 um of all 32 wall facets at once, and every pair
passes MuJoCo's bounding-sphere filter (the walls are 60 mm long): the narrow phase ran on all of
them every step (60 % of a step; in the mouth, the tip mesh against 96 geoms: 100 us a step).
What separates them is the side the peg leans to.

The bound. Every partner geom of a facet (its wall box, edge-round capsule, chamfer box, top
plate) lies in a half-space {x : (x - o) . n >= h} of the hole frame (o the hole origin, n the
facet's radial direction, h the geom's support in -n, from its shape) and within an axial band
[z_lo, z_hi] along the hole axis (`PartnerBounds`). Every peg geom lies within discs of radius r
perpendicular to the peg's axis, centred on a segment of it, plus balls about a capsule's ends
(`PegCore`). A disc about the axis point P reaches the half-space only if (P - o) . n + r >= h,
and the band only if z(P) is within r sin(tilt) of it (tilt: the peg axis to the hole's). Over
the part of the segment inside the band (a linear function, largest at an end)

    across = h - max over the part's ends of (P - o) . n - r

is a lower bound on the pair's distance; a part outside the band is at least its axial
separation `along` away. tests/cell/test_reach.py compares the bound with `mj_geomDistance` at
random poses, in a square and a tilted bore, and finds it equal on the facet the peg faces.

The selection (`PairReach.select`, every `stages.RESELECT_PERIODS` periods or sooner): a pair
acts when its bound less its contact margin (MuJoCo makes contacts from the margin on) is below
tau, `TAU_FLOOR_M` plus `MOTION_SAFETY` times how far the core
would move within the period at its present velocity (across the bore, or along it for a part
outside its band). The smallest bounds left out are the budgets. The guard (`Stepper`): the
period is stepped in chunks of `stepping.REACH_CHECK_S`; after each, `closed_m` bounds how
much nearer the peg has come to any partner (its tip's displacement, its tilt times the core's
lever), and if that reaches a budget the period is stepped again from its start with every
staged pair on. A switched-off pair can only make a contact once the peg has come within it,
so a run is bit-identical to one with every staged pair evaluated (`run.prune_pairs=false`),
unless the peg goes there and back between two checks (1 ms): the tests run both and compare
the tables.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench.cell.frames import quat_matrix

TAU_FLOOR_M = 2e-6  # pairs nearer than this act whatever the peg's speed (penetrations are ~1 um)
MOTION_SAFETY = 2.0  # tau: this many times how far the present velocity moves the peg in a period
_BOX, _CAPSULE, _CYLINDER, _MESH, _SPHERE = (
    int(mujoco.mjtGeom.mjGEOM_BOX),
    int(mujoco.mjtGeom.mjGEOM_CAPSULE),
    int(mujoco.mjtGeom.mjGEOM_CYLINDER),
    int(mujoco.mjtGeom.mjGEOM_MESH),
    int(mujoco.mjtGeom.mjGEOM_SPHERE),
)
_ALWAYS = -np.inf  # the support of a partner the bound does not cover: the pair always acts


@dataclass(frozen=True)
class PegCore:
    """The peg's geoms as discs and balls about its axis: discs of radius `radius_m`
    perpendicular to the axis, centred on it from `lo_m` to `hi_m`, and balls (a capsule's
    hemispheres) of radius `ball_radius_m` centred on it at `ball_at_m` (axial coordinates from
    the tip site along its z axis, which points into the hole)."""

    radius_m: float
    lo_m: float
    hi_m: float
    ball_at_m: np.ndarray
    ball_radius_m: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel, geoms: Sequence[int], tip_site: int) -> PegCore:
        """The core of the peg geoms `geoms` (one body: capsules, cylinders, convex meshes),
        in the frame of `tip_site` on that body."""
        body = model.site_bodyid[tip_site]
        R_site = quat_matrix(model.site_quat[tip_site])
        p_site = model.site_pos[tip_site]
        lo, hi, radius = np.inf, -np.inf, 0.0
        ball_at: list[float] = []
        ball_radius: list[float] = []
        for g in geoms:
            if model.geom_bodyid[g] != body:
                raise ValueError(f"geom {g} is not on the tip site's body")
            R_g, p_g = quat_matrix(model.geom_quat[g]), model.geom_pos[g]
            kind = int(model.geom_type[g])
            if kind in (_CAPSULE, _CYLINDER):
                # A cylinder is the hull of its end discs (each spans r sin(angle to the axis)
                # along it); a capsule adds a ball about each end.
                half, r = model.geom_size[g, 1], model.geom_size[g, 0]
                ends = (p_g + np.outer([-half, half], R_g[:, 2]) - p_site) @ R_site
                off_axis = np.hypot(ends[:, 0], ends[:, 1])
                sin_angle = np.sqrt(max(0.0, 1.0 - float(R_site[:, 2] @ R_g[:, 2]) ** 2))
                lo = min(lo, ends[:, 2].min() - r * sin_angle)
                hi = max(hi, ends[:, 2].max() + r * sin_angle)
                radius = max(radius, float(off_axis.max()) + r)
                if kind == _CAPSULE:
                    ball_at += ends[:, 2].tolist()
                    ball_radius += (off_axis + r).tolist()
                continue
            if kind != _MESH:
                raise ValueError(f"geom {g}: a peg core takes capsules, cylinders and meshes")
            m = model.geom_dataid[g]
            start, count = model.mesh_vertadr[m], model.mesh_vertnum[m]
            points = p_g + model.mesh_vert[start : start + count] @ R_g.T
            local = (points - p_site) @ R_site  # site frame
            lo, hi = min(lo, local[:, 2].min()), max(hi, local[:, 2].max())
            radius = max(radius, float(np.hypot(local[:, 0], local[:, 1]).max()))
        return cls(
            radius_m=radius,
            lo_m=float(lo),
            hi_m=float(hi),
            ball_at_m=np.array(ball_at),
            ball_radius_m=np.array(ball_radius),
        )


@dataclass(frozen=True)
class PartnerBounds:
    """Per pair: the half-space and band its partner geom lies in (hole frame, module
    docstring). Rows of `normal` are unit radial directions; `support_m` is -inf and the band
    infinite where the bound does not apply (a geom on a moving body, or of a shape it does not
    bound: the pair always acts)."""

    normal: np.ndarray  # (P, 3), world frame
    support_m: np.ndarray  # (P,)
    band_lo_m: np.ndarray  # (P,)
    band_hi_m: np.ndarray  # (P,)

    @classmethod
    def of(
        cls, model: mujoco.MjModel, partners: np.ndarray, T_world_hole: np.ndarray
    ) -> PartnerBounds:
        """The bounds of the partner geoms `partners` from their poses at the model's
        defaults (static: on bodies welded to the world; any other always acts)."""
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        origin, axis = T_world_hole[:3, 3], T_world_hole[:3, 2]
        n = len(partners)
        normal, support = np.zeros((n, 3)), np.full(n, _ALWAYS)
        lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        for j, g in enumerate(partners):
            centre = data.geom_xpos[g] - origin
            lateral = centre - (centre @ axis) * axis
            if np.linalg.norm(lateral) < 1e-6:
                continue
            normal[j] = lateral / np.linalg.norm(lateral)
            half = _half_extent(model, g, data.geom_xmat[g])
            if half is None:
                continue
            if model.body_weldid[model.geom_bodyid[g]] != 0:
                continue  # it moves: the pair always acts
            support[j] = centre @ normal[j] - half(normal[j])
            lo[j] = centre @ axis - half(axis)
            hi[j] = centre @ axis + half(axis)
        return cls(normal=normal, support_m=support, band_lo_m=lo, band_hi_m=hi)


def geom_support_m(
    kind: int, size: Sequence[float], xmat: Sequence[float], d: Sequence[float]
) -> float | None:
    """How far a box, capsule, sphere or cylinder reaches from its centre along the unit
    direction `d` (world): `size` is MuJoCo's geom size, `xmat` its orientation (MuJoCo's
    row-major `geom_xmat`); None for another shape. Plain floats: `cell.workload` calls it in
    the loop."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = xmat
    d0, d1, d2 = d
    if kind == _BOX:
        return (
            abs(r00 * d0 + r10 * d1 + r20 * d2) * size[0]
            + abs(r01 * d0 + r11 * d1 + r21 * d2) * size[1]
            + abs(r02 * d0 + r12 * d1 + r22 * d2) * size[2]
        )
    along = r02 * d0 + r12 * d1 + r22 * d2  # the geom's axis (its z) along d
    if kind == _CAPSULE:
        return size[0] + size[1] * abs(along)
    if kind == _SPHERE:
        return size[0]
    if kind == _CYLINDER:
        return size[1] * abs(along) + size[0] * math.sqrt(max(0.0, 1.0 - along * along))
    return None


def _half_extent(
    model: mujoco.MjModel, g: int, xmat: np.ndarray
) -> Callable[[np.ndarray], float] | None:
    """The geom's support about its centre in a direction (a function of it), or None."""
    kind, size, R = int(model.geom_type[g]), model.geom_size[g].tolist(), xmat.tolist()
    if geom_support_m(kind, size, R, (1.0, 0.0, 0.0)) is None:
        return None

    def half(d: np.ndarray) -> float:
        support = geom_support_m(kind, size, R, d.tolist())
        assert support is not None  # (a shape it covers, checked above)
        return support

    return half


class ReachGeometry:
    """What the bound knows of the staged pairs, fixed when the cell is built and shared by
    all its runs (nothing here changes): per pair its peg geom's core (`PegCore`), its
    partner's half-space and band (`PartnerBounds`) and MuJoCo's contact margin; `gaps` and
    `bound` are functions of the peg's pose alone.

    Args:
        cores: per pair, its peg geom as a core.
        bounds: the partners' half-spaces, one row per pair.
        T_world_hole: the bore's frame.
        margin_m: per pair, MuJoCo's contact margin (a pair makes contacts from there on).
    """

    def __init__(
        self,
        cores: list[PegCore],
        bounds: PartnerBounds,
        T_world_hole: np.ndarray,
        margin_m: np.ndarray,
    ) -> None:
        self.bounds = bounds
        self.margin_m = np.asarray(margin_m, dtype=float)
        self.origin, self.axis = T_world_hole[:3, 3].copy(), T_world_hole[:3, 2].copy()
        self._radius = np.array([c.radius_m for c in cores])
        self._lo, self._hi = np.array([c.lo_m for c in cores]), np.array([c.hi_m for c in cores])
        balls = max((len(c.ball_at_m) for c in cores), default=0)
        self._ball_at, self._ball_r = np.zeros((balls, len(cores))), np.zeros((balls, len(cores)))
        self._has_ball = np.zeros((balls, len(cores)), dtype=bool)
        for j, c in enumerate(cores):
            k = len(c.ball_at_m)
            self._ball_at[:k, j], self._ball_r[:k, j], self._has_ball[:k, j] = (
                c.ball_at_m,
                c.ball_radius_m,
                True,
            )
        self.extent_m = float(np.max(np.abs(np.r_[self._lo, self._hi]), initial=0.0))
        self.radius_max_m = float(np.max(self._radius, initial=0.0))
        # how far the core's axial extent moves per radian of tilt (its ends and discs)
        self.axial_lever_m = self.extent_m + self.radius_max_m
        self.hole_axis = self.axis.tolist()

    def gaps(self, tip_m: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Per pair, lower bounds on its distance for the peg's tip at `tip_m` with its axis
        `axis` (world, into the hole; MuJoCo's margin not subtracted): over the peg's parts
        within the partner's band (across the bore; -inf for a pair the bound does not cover)
        and over those outside it (their axial separation), each inf where no part is; and the
        farthest axial distance from the tip of a core point within a band. The distance is at
        least the smaller of the two."""
        b, r = self.bounds, self._radius
        z0, dz = float((tip_m - self.origin) @ self.axis), float(axis @ self.axis)
        n = len(b.support_m)
        if dz < 0.5:  # the peg lies across the bore: no band argument
            return np.full(n, _ALWAYS), np.full(n, np.inf), self.extent_m
        # A disc of the core at axis parameter t spans z(t) +- r sin(tilt) along the hole axis
        # and reaches (P(t) - o) . n + r along a radial n: the core's part within each band.
        spread = r * math.sqrt(max(0.0, 1.0 - dz * dz))
        t_lo = np.maximum((b.band_lo_m - spread - z0) / dz, self._lo)
        t_hi = np.minimum((b.band_hi_m + spread - z0) / dz, self._hi)
        at_tip, along = b.normal @ (tip_m - self.origin), b.normal @ axis
        in_band = t_lo <= t_hi
        across = np.where(
            in_band, b.support_m - (at_tip + np.maximum(t_lo * along, t_hi * along) + r), np.inf
        )
        # Out of its band a part is at least its axial separation from the partner (the
        # projection on the hole axis shortens every distance).
        apart = np.maximum(
            b.band_lo_m - (z0 + self._hi * dz + spread), z0 + self._lo * dz - spread - b.band_hi_m
        )
        axial = np.where(in_band, np.inf, apart)
        span = (
            float(np.abs(np.concatenate((t_lo[in_band], t_hi[in_band]))).max())
            if in_band.any()
            else 0.0
        )
        if len(self._ball_at):  # a ball (a capsule's end) of radius rb: in band within rb
            z, rb = z0 + self._ball_at * dz, self._ball_r
            apart = np.maximum(b.band_lo_m - (z + rb), z - rb - b.band_hi_m)
            near = (apart <= 0.0) & self._has_ball
            ball = b.support_m - (at_tip + self._ball_at * along + rb)
            across = np.minimum(across, np.where(near, ball, np.inf).min(axis=0))
            axial = np.minimum(axial, np.where(~near & self._has_ball, apart, np.inf).min(axis=0))
            if near.any():
                span = max(span, float(np.abs(self._ball_at[near]).max()))
        return across, axial, span

    def bound(self, tip_m: np.ndarray, axis: np.ndarray) -> np.ndarray:
        """Per pair, a lower bound on its distance (`gaps`)."""
        across, axial, _ = self.gaps(tip_m, axis)
        nearest: np.ndarray = np.minimum(across, axial)
        return nearest


def closing_speeds_m_s(
    twist: Sequence[float], hole_axis: Sequence[float], peg_axis: Sequence[float]
) -> tuple[float, float, float]:
    """How fast the peg closes its gaps, from its tip's twist (w, v; world): (the speed
    across the hole axis, the signed speed along it, the rate of tilt: the angular velocity
    less its spin about the peg's own axis, which does not move the core). Plain floats, the
    operations of the 3-vector products they replace (tests/cell/test_reach.py checks them
    against numpy's): `PairReach.select` runs every few control periods."""
    w0, w1, w2, v0, v1, v2 = twist
    a0, a1, a2 = hole_axis
    u0, u1, u2 = peg_axis
    v_along = v0 * a0 + v1 * a1 + v2 * a2
    w_axial = w0 * u0 + w1 * u1 + w2 * u2
    e0, e1, e2 = w0 - w_axial * u0, w1 - w_axial * u1, w2 - w_axial * u2
    tilting = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    v_across = math.sqrt(max(0.0, (v0 * v0 + v1 * v1 + v2 * v2) - v_along * v_along))
    return v_across, v_along, tilting


class PairReach:
    """One run's selection of the staged pairs the peg can reach in the next control period
    (module docstring): the pose and budgets of its last `select`, read through persistent
    views into the run's MjData.

    Args:
        geometry: the cell's bounds of the pairs (`ReachGeometry`, shared).
        model: the run's model.
        data: the run's MjData.
        tip_site: the peg's tip site (its z axis points into the hole).
    """

    def __init__(
        self, geometry: ReachGeometry, model: mujoco.MjModel, data: mujoco.MjData, tip_site: int
    ) -> None:
        self.geometry, self.model, self.data, self.tip_site = geometry, model, data, tip_site
        self.budget_across_m = self.budget_along_m = math.inf
        self.lever_across_m, self.sin_tilt = 0.0, 0.0
        self.pose0: tuple[float, ...] = (0.0,) * 6  # tip position and axis at the last select
        self._velocity = np.zeros(6)
        self._pos = data.site_xpos[tip_site]  # views: MuJoCo never reallocates them
        self._z = data.site_xmat[tip_site][2::3]

    def select(self, horizon_s: float, candidates: np.ndarray) -> np.ndarray:
        """The `candidates` (a mask over the pairs) the peg can reach within `horizon_s`: a
        bound below tau, `TAU_FLOOR_M` plus `MOTION_SAFETY` times how far the core would move
        (across the bore, or along it for a part outside its band) in `horizon_s` at its
        present velocity. Keeps the pose and the budgets for `outran`: the smallest bounds of
        the candidates left out."""
        g, tip, axis = self.geometry, self._pos, self._z
        across, axial, span = g.gaps(tip, axis)
        # A pair makes contacts from its margin on: its distance to a contact is that much less.
        across, axial = across - g.margin_m, axial - g.margin_m
        self.pose0 = (*tip.tolist(), *axis.tolist())
        self.lever_across_m = span + g.radius_max_m
        self.sin_tilt = math.sqrt(max(0.0, 1.0 - float(axis @ g.axis) ** 2))
        mujoco.mj_objectVelocity(
            self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self.tip_site, self._velocity, 0
        )
        # Across the bore only motion across its axis closes a gap; out of band, motion along
        # the axis.
        v_across, v_along, tilting = closing_speeds_m_s(
            self._velocity.tolist(), g.hole_axis, axis.tolist()
        )
        scale = MOTION_SAFETY * horizon_s
        near: np.ndarray = candidates & (
            (across < TAU_FLOOR_M + scale * (v_across + span * tilting))
            | (axial < TAU_FLOOR_M + scale * (abs(v_along) + g.axial_lever_m * tilting))
        )
        left_out = candidates & ~near
        self.budget_across_m = float(across[left_out].min()) if left_out.any() else math.inf
        self.budget_along_m = float(axial[left_out].min()) if left_out.any() else math.inf
        return near

    def closed_m(self) -> tuple[float, float]:
        """Upper bounds on how much nearer the peg has come to a partner since the last
        `select`: across the bore (the tip's displacement across it, the tilt's over the
        core's part in reach and its discs' radius, the band's shift along a tilted axis) and
        along it (the tip's displacement along the axis and the tilt's over the whole core).
        Plain floats on the persistent views (tests/cell/test_reach.py checks them against
        numpy's): the stepper's guard runs it every millisecond of simulated time."""
        x, y, z = self._pos.tolist()
        u, v, w = self._z.tolist()
        x0, y0, z0, u0, v0, w0 = self.pose0
        ax, ay, az = self.geometry.hole_axis
        dx, dy, dz = x - x0, y - y0, z - z0
        along = abs(dx * ax + dy * ay + dz * az)
        tilt = math.sqrt((u - u0) ** 2 + (v - v0) ** 2 + (w - w0) ** 2)
        return (
            math.sqrt(max(0.0, dx * dx + dy * dy + dz * dz - along * along))
            + self.lever_across_m * tilt
            + along * self.sin_tilt,
            along + self.geometry.axial_lever_m * tilt,
        )

    def outran(self, fraction: float = 1.0) -> bool:
        """Whether the peg has moved `fraction` of a budget since the last `select` (at 1: it
        may have come within reach of a pair left out; the stepper checks after every chunk
        of a period, `stepping.REACH_CHECK_S`)."""
        across, along = self.closed_m()
        return across >= fraction * self.budget_across_m or along >= fraction * self.budget_along_m
