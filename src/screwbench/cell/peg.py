"""The peg's collision geoms (`add_peg_geoms`): a capsule for a round nose; for a chamfered peg
its side as a capsule and as a cylinder and its tip (chamfer, edge round) as a convex mesh
(`cell.stages` switches which act); a faceted cone for a taper; and the peg's inertia."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.robots import arm_builder

PEG_BIT = 4  # collision bit of the peg against the plate geoms (top plate, floor)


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
    points: np.ndarray = local @ T_err[:3, :3].T + T_err[:3, 3]
    return points


@dataclass(frozen=True)
class PegGeoms:
    """The peg's collision geoms: `side` (a capsule: the whole peg when round-nosed), and for a
    chamfered peg `side_exact` (the same side as a cylinder) and `tip` (a convex mesh)."""

    side: str
    side_exact: str | None = None
    tip: str | None = None


def add_peg_geoms(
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


def _tip_profile(cfg: CellConfig) -> list[tuple[float, float]]:
    """(height above the end face, radius) of the chamfered tip: end face, 45 deg chamfer, the
    broken edge as a round in 8 segments, then the side up to `TIP_SIDE_M`."""
    assert cfg.peg_chamfer_m is not None  # (a round-nosed peg has no tip mesh)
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
    n, L = cfg.peg_tip_facets, cfg.peg_length_m
    angles = math.pi / n + 2.0 * math.pi * np.arange(n) / n
    sec = 1.0 / math.cos(math.pi / n)
    rings = [
        np.column_stack([rr * sec * np.cos(angles), rr * sec * np.sin(angles), np.full(n, L - h)])
        for h, rr in _tip_profile(cfg)
    ]
    points: np.ndarray = np.vstack(rings) @ T_err[:3, :3].T + T_err[:3, 3]
    return points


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
