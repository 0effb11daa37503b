"""The fixture in the cell and the peg's explicit contact pairs: the hole body (nominally at the
work point, axis down, with its drawn pose error), the fixture's geoms (`cell.fixtures`), the
pairs by peg part with the contact model's parameters, their staging groups (`cell.stages`),
and the table."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig
from screwbench.cell.contact import pair_friction
from screwbench.cell.fixtures import FIXTURES
from screwbench.cell.frames import error_transform, pose
from screwbench.cell.peg import PegGeoms
from screwbench.cell.row_factor import peg_contact_row_factor
from screwbench.cell.stages import (
    PARKING_GEOM,
    PARKING_POS_M,
    PEG_PARKING_GEOM,
    PEG_PARKING_POS_M,
)
from screwbench.robots import RobotProfile, arm_builder


def add_fixture(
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
    T_world_hole_nominal = pose(np.diag([1.0, -1.0, -1.0]), np.array(profile.work_point_m))
    T_world_hole = T_world_hole_nominal @ error_transform(
        cfg.hole_offset_m, cfg.hole_tilt_rad, cfg.hole_tilt_azimuth_rad
    )
    hole = spec.worldbody.add_body(
        name="hole", pos=T_world_hole[:3, 3], quat=arm_builder.mat_to_quat(T_world_hole[:3, :3])
    )
    fixture = FIXTURES.get(cfg.fixture)
    found = fixture.build(hole, cfg, part, plate)
    own = fixture.pair_solimp(cfg)
    solimp = list(PHYSICAL_SOLIMP if own is None else own)
    tip = peg.tip or peg.side  # a round-nosed peg meets the mouth with its side
    # The tip meets the top plate and the floor through pairs (the broad phase would hand its
    # mesh to the convex narrow phase against every plate facet: 50 us a step); a round-nosed
    # peg meets them in the broad phase, as the plate class says.
    plates = found.top if peg.tip is not None else []
    R_world_hole = T_world_hole[:3, :3]
    lay = {g: (R_world_hole @ n, R_world_hole @ d) for g, (n, d) in found.lay.items()}

    def pairs(peg_geom: str | None, partners: list[str]) -> list[str]:
        return add_pairs(spec, cfg, solimp, peg_geom, partners, lay)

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
        for name, pos in ((PARKING_GEOM, PARKING_POS_M), (PEG_PARKING_GEOM, PEG_PARKING_POS_M)):
            spec.worldbody.add_geom(  # where the stages point the pairs they switch off
                name=name,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[1e-3] * 3,
                pos=pos,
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


# The impedance the physical pairs are compiled with; `set_contact_impedance` replaces it.
PHYSICAL_SOLIMP = (0.9, 0.9, 1e-3, 0.5, 2.0)


def contact_radii_m(cfg: CellConfig) -> tuple[float, float]:
    """The relative principal radii (R', R'') of the peg's contact with its fixture: across
    it the peg's edge round (a round nose: its radius), along it the conformal radius of the
    peg in the bore (on a plane: the peg's radius)."""
    r_peg = 0.5 * cfg.peg_diameter_m
    across = cfg.peg_edge_round_m if cfg.peg_chamfer_m is not None else r_peg
    along = FIXTURES.get(cfg.fixture).radius_along_m(cfg)
    across = across if across > 0 else 1e-5  # a sharp edge: a 10 um round of wear
    return min(across, along), max(across, along)


def _physical_impedance(
    model: mujoco.MjModel, cfg: CellConfig, timestep_s: float
) -> tuple[tuple[float, ...], tuple[float, float]]:
    """(solimp, solref) of the contact model at `timestep_s`, for the peg's constraint mass as
    the integrator's regulariser sees it: the bare mass (`body_invweight0`) over the discrete
    integrator's row factor at that step (`cell.row_factor`), so that the static stiffness is
    the physical one at every step."""
    peg = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "peg")
    mass = 1.0 / float(model.body_invweight0[peg, 0])
    rho = peg_contact_row_factor(model, timestep_s)
    return cfg.contact.physical_impedance(contact_radii_m(cfg), mass / rho, timestep_s)


def _rows_of(model: mujoco.MjModel, solimp: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """The pairs and the geoms whose impedance is `solimp`."""
    marker = np.array(solimp)
    return (
        np.all(np.isclose(model.pair_solimp, marker), axis=1),
        np.all(np.isclose(model.geom_solimp, marker), axis=1),
    )


def set_contact_impedance(model: mujoco.MjModel, cfg: CellConfig) -> tuple[float, float]:
    """Give every pair and plate geom compiled with `PHYSICAL_SOLIMP` the contact model's
    physical impedance for the peg's constraint mass (`ContactConfig.physical_solref`), and
    the fixture its own (`Fixture.set_impedance`); returns (the solref stiffness, the ramp's
    width) of the physical one."""
    solimp, solref = _physical_impedance(model, cfg, model.opt.timestep)
    pairs, geoms = _rows_of(model, PHYSICAL_SOLIMP)
    model.pair_solimp[pairs], model.pair_solref[pairs] = solimp, solref
    model.geom_solimp[geoms], model.geom_solref[geoms] = solimp, solref
    FIXTURES.get(cfg.fixture).set_impedance(model, cfg)
    return -solref[0], solimp[2]


class ContactAtStep:
    """The physical contact's impedance at each MuJoCo step a run takes (its base step, the
    mouth's, the error control's halvings: `cell.run_state`, `cell.error_control`), as a run
    at that step uniformly would have it: the time constant 2 of its steps
    (`ContactConfig.timeconst_s` None; a set one is the same at every step) and the mass
    over the discrete integrator's row factor at that step (`cell.row_factor`), so that the
    static stiffness is the same at every step (`ContactConfig.physical_impedance`).
    `apply(timestep_s)` writes it into the run's model (the run's own copy:
    `cell.run_state`); each step's impedance is computed once.

    Args:
        model: the run's model, at the step it was compiled with (its physical pairs carry
            that step's impedance: `set_contact_impedance`).
        cfg: the cell's configuration.
    """

    def __init__(self, model: mujoco.MjModel, cfg: CellConfig) -> None:
        dt = model.opt.timestep
        compiled = _physical_impedance(model, cfg, dt)
        self._pairs, self._geoms = _rows_of(model, compiled[0])
        self._at: dict[float, tuple[tuple[float, ...], tuple[float, float]]] = {dt: compiled}
        self._model, self._cfg = model, cfg

    def apply(self, timestep_s: float) -> None:
        """Give the physical pairs and geoms the impedance at the step `timestep_s`."""
        impedance = self._at.get(timestep_s)
        if impedance is None:
            impedance = _physical_impedance(self._model, self._cfg, timestep_s)
            self._at[timestep_s] = impedance
        solimp, solref = impedance
        m, pairs, geoms = self._model, self._pairs, self._geoms
        m.pair_solimp[pairs], m.pair_solref[pairs] = solimp, solref
        m.geom_solimp[geoms], m.geom_solref[geoms] = solimp, solref


def add_pairs(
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
            friction=pair_friction(
                cfg.friction, cfg.friction_anisotropy, *lay.get(name, (None, None))
            ),
            solref=[contact.timeconst_s or 2 * cfg.timestep_s, contact.dampratio],
            # direct form: MuJoCo clamps a time constant to 2 timesteps, the limit study
            # goes below (B = 2 / (dmax tau_f), as MuJoCo forms it from a time constant)
            solreffriction=[-1.0, -2.0 / contact.friction_timeconst_s],
            solimp=solimp,
            margin=contact.margin_m,
        )
    return names
