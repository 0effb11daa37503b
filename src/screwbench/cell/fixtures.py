"""What the peg meets: a rigid bore, an elastic (interference-fit) bore, or a tilted plane.

A fixture is an entry of `FIXTURES` (the contract is `Fixture`): it checks what it needs of the
cell (`validate`), fills the fixture body (the hole frame: origin on the axis at depth 0, z
pointing along the insertion) and returns the names of the geoms the peg contacts through
explicit pairs (`build_cell` adds the pairs with the contact model's parameters and the
fixture's `pair_solimp`). A fixture's own parameters are its `section` (a `FixtureSection`
beside the class, which the experiment that uses the fixture puts in `CellConfig.fixture_section`);
what differs between fixtures is a method of theirs (`radius_along_m`, `clearance_fit`,
`pair_solimp`), never a branch on a fixture's name elsewhere. To add a fixture: a class here (its
`name`, its section) and one registry line.

Rigid bore (clearance fit, Table 5): `hole_facets` boxes whose inner faces are tangent to the
bore circle (cell module docstring for the clearance this leaves); the bore's edge broken by a
round of `hole_edge_radius_m` (one capsule per facet, tangent to the wall and to the chamfer);
the hole chamfer as one tilted box per facet, aligned with the walls (a polygonal chamfer's
corners must meet the bore's, or a flat-tipped peg lands on the corner's step: measured jams
at 0.7-1.5 mm of offset with 8 or 16 chamfer boxes); a top plate of as many facets and a
floor. The walls are the side's partners, the edge round and the chamfer the tip's.

Elastic bore (interference fit, Eq. 33-39, Tables 3-4): a rubber peg of radius r_p > r_h in a
rigid hole of radius r_h. Lame's solution for a solid elastic cylinder squeezed by a rigid
bore (Eq. 33 with Eq. 38's E_e = E_p / (1 - nu_p)) gives the contact pressure p = E_e delta / r_h
for a radial interference delta = r_p - r_h. That pressure is local in delta (a Winkler
foundation: no shear coupling between neighbouring sections), so it can be lumped into
`patches_per_ring` x (bore length / `ring_pitch_m`) compliant contact patches, each of area
A = 2 pi r_h pitch / n and radial stiffness

    K = p A / delta = 2 pi E_e pitch / n                                    (Eq. 33, 38)

Where the springs sit does not change a Winkler layer's forces; they sit on the bore, so that
each spring sees the peg's smooth surface (a capsule, or a fine-faceted cone for a taper) and
exactly one contact: a small sphere on a radial slide joint of stiffness K, resting with its
inner surface on the bore circle. A peg of local radius r(z) pushes it out by r(z) - r_h, so
the patch presses with N = K (r(z) - r_h): p = E_e delta / r_h summed over the bore. The
peg/patch contact itself is a stiff numerical contact (`ElasticBore.contact_stiffness_n_m`,
~110 K, `cell.elastic.patch_impedance`, solved for the bare constraint mass: the discrete
integrator's row factor, `cell.row_factor`, stiffens it at coarse steps, not corrected; it is a
numerical contact), so the friction cone, not
the spring, decides the split of sliding friction (Eq. 9-10). The patch mass
is numerical (`ElasticBore.patch_mass_kg`: a spring-mass resonance far above the 1.11 Hz
reciprocation, and light: MuJoCo's soft cone pushes a sliding contact apart by a shift that
grows with the constraint's mass and the slip speed, and ~1 N patches of 0.3 kg chattered off
a peg sliding at 8 mm/s); a damping ratio `damping_ratio` of the spring stands for the
rubber's loss.

Tilted plane (point contact, Fig. 3b and 12, Tables 1-2): one large box whose face makes the
angle beta0 with the peg axis, on the tool's -x side, nearest the peg at its tip end: the peg
touches it with the edge of its end (Eq. 12 with alpha = beta0).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar, TypeVar

import mujoco
import numpy as np

from screwbench.cell.config import CellConfig, FixtureSection
from screwbench.cell.elastic import PATCH_SOLIMP, ElasticBore, set_patch_impedance
from screwbench.cell.hertz import conformal_radius_m
from screwbench.errors import ConfigError
from screwbench.registry import Registry
from screwbench.robots.arm_builder import mat_to_quat

# Per geom: the normal the peg meets it with and its machining lay there (hole frame).
Lay = dict[str, tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class FixtureGeoms:
    """What a fixture built for the peg to meet, by the part of the peg that meets it.

    Attributes:
        walls: geoms the peg's side meets (bore walls, elastic patches, the plane).
        mouth: geoms only the peg's tip meets at the mouth (hole chamfer, the bore's rounded
            edge); with a round-nosed peg the side meets them too.
        top: the top plate around the mouth, met head-on by the tip.
        floor: the bore's floor.
        rim: the part of `mouth` that the peg's side can meet at the mouth (the bore's rounded
            edge, not the chamfer).
        bore_top_m: where the walls start (hole frame z; None: not a bore).
        lay: per geom, the normal the peg meets it with and the direction of its machining
            lay there, both in the hole frame (`ContactConfig.pair_friction`); a geom not
            listed is isotropic.
    """

    walls: list[str]
    mouth: list[str] = field(default_factory=list)
    top: list[str] = field(default_factory=list)
    floor: list[str] = field(default_factory=list)
    rim: list[str] = field(default_factory=list)
    bore_top_m: float | None = None
    lay: Lay = field(default_factory=dict)


def add_rigid_bore(
    body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault, plate: mujoco.MjsDefault
) -> FixtureGeoms:
    """Wall boxes, the bore's rounded edge, chamfer boxes, top plate and floor (module
    docstring); returns the peg's pair partners."""
    R, n = 0.5 * cfg.hole_diameter_m, cfg.hole_facets
    edge = _bore_edge(cfg)
    lay: Lay = {}
    walls = _add_walls(body, cfg, part, edge.wall_top_m, lay)
    rim = _add_edge_blend(body, cfg, part, edge, lay)
    mouth = rim + _add_chamfer(body, cfg, part, edge, lay)
    top, floor = _add_plate_and_floor(body, cfg, plate, R + _LEDGE_M + cfg.hole_chamfer_m, n, lay)
    return FixtureGeoms(
        walls=walls,
        mouth=mouth,
        top=top,
        floor=floor,
        rim=rim,
        bore_top_m=edge.wall_top_m,
        lay=lay,
    )


_WALL_T = 0.008  # radial thickness of the wall, chamfer and plate boxes
_OVERLAP = 1e-5  # neighbouring facets overlap so that no seam opens
# The chamfer face starts this far outside the bore: a box corner at the bore edge would reach
# into a peg that presses the wall (its 45 deg face then pushes the peg up).
_LEDGE_M = 50e-6


@dataclass(frozen=True)
class _Edge:
    """The bore's edge in the hole's (radial, z) profile: a round of radius `radius_m` tangent
    to the bore at z = `wall_top_m` and to the chamfer plane at (`chamfer_r_m`, `chamfer_z_m`);
    with radius 0 a sharp edge at the chamfer's foot."""

    radius_m: float
    wall_top_m: float
    chamfer_r_m: float
    chamfer_z_m: float


def _bore_edge(cfg: CellConfig) -> _Edge:
    """The tangent points of the edge round (closed form, module docstring of `_Edge`).

    The chamfer plane (radial rho, depth z, angle a from the axis) is rho cos a + z sin a =
    (R + ledge) cos a. A circle of radius b centred at (R + b, z_c) touches the bore line rho = R
    and, on the material side, the chamfer plane when z_c = ((R + ledge - R - b) cos a + b) /
    sin a; its tangent point on the chamfer is the centre minus b (cos a, sin a).
    """
    R, a, b = 0.5 * cfg.hole_diameter_m, cfg.hole_chamfer_angle_rad, cfg.hole_edge_radius_m
    if b == 0:
        return _Edge(0.0, 0.0, R + _LEDGE_M, 0.0)
    z_c = ((_LEDGE_M - b) * math.cos(a) + b) / math.sin(a)
    return _Edge(b, z_c, R + b - b * math.cos(a), z_c - b * math.sin(a))


def _facet_frame(i: int, n: int) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """(radial, tangent, quat about z) of facet i of n."""
    th = 2 * math.pi * i / n
    quat = [math.cos(th / 2), 0, 0, math.sin(th / 2)]
    return (
        np.array([math.cos(th), math.sin(th), 0.0]),
        np.array([-math.sin(th), math.cos(th), 0.0]),
        quat,
    )


def _add_walls(
    body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault, top_m: float, lay: Lay
) -> list[str]:
    """`hole_facets` boxes whose inner faces are tangent to the bore, from `top_m` down."""
    R, n, depth = 0.5 * cfg.hole_diameter_m, cfg.hole_facets, cfg.hole_depth_m
    names = []
    for i in range(n):
        radial, tangent, quat = _facet_frame(i, n)
        names.append(f"wall_{i}")
        lay[names[-1]] = (radial, tangent)
        body.add_geom(
            name=names[-1],
            default=part,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[_WALL_T / 2, R * math.tan(math.pi / n) + _OVERLAP, (depth - top_m) / 2],
            pos=(R + _WALL_T / 2) * radial + [0, 0, (depth + top_m) / 2],
            quat=quat,
        )
    return names


def _add_edge_blend(
    body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault, edge: _Edge, lay: Lay
) -> list[str]:
    """One capsule per wall facet along its top edge: the bore's rounded edge."""
    if edge.radius_m == 0:
        return []
    R, n, b = 0.5 * cfg.hole_diameter_m, cfg.hole_facets, edge.radius_m
    half = R * math.tan(math.pi / n) + _OVERLAP
    names = []
    for i in range(n):
        radial, tangent, _ = _facet_frame(i, n)
        centre = (R + b) * radial + [0, 0, edge.wall_top_m]
        names.append(f"edge_{i}")
        lay[names[-1]] = (radial, tangent)  # the peg's side meets it radially
        body.add_geom(
            name=names[-1],
            default=part,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            size=[b, 0, 0],
            fromto=[*(centre - half * tangent), *(centre + half * tangent)],
        )
    return names


def _add_chamfer(
    body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault, edge: _Edge, lay: Lay
) -> list[str]:
    """One tilted box per wall facet (aligned with the walls, so that the chamfer polygon's
    corners meet the bore's), from the edge round up to the mouth."""
    n, c, a, c_depth = (
        cfg.hole_facets,
        cfg.hole_chamfer_m,
        cfg.hole_chamfer_angle_rad,
        cfg.chamfer_depth_m,
    )
    R = 0.5 * cfg.hole_diameter_m
    top = np.array([R + _LEDGE_M + c, -c_depth])
    bottom = np.array([edge.chamfer_r_m, edge.chamfer_z_m])
    slope, mid = float(np.linalg.norm(top - bottom)), 0.5 * (top + bottom)
    names = []
    for i in range(n):
        radial, tangent, _ = _facet_frame(i, n)
        normal = math.cos(a) * radial + math.sin(a) * np.array([0, 0, 1.0])  # into material
        along = math.sin(a) * radial - math.cos(a) * np.array([0, 0, 1.0])  # up the chamfer
        R_box = np.column_stack([normal, tangent, -along])  # right-handed: x cross y = z
        names.append(f"chamfer_{i}")
        lay[names[-1]] = (normal, tangent)
        body.add_geom(
            name=names[-1],
            default=part,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[_WALL_T / 2, top[0] * math.tan(math.pi / n) + _OVERLAP, slope / 2],
            pos=mid[0] * radial + [0, 0, mid[1]] + (_WALL_T / 2) * normal,
            quat=mat_to_quat(R_box),
        )
    return names


def _add_plate_and_floor(
    body: mujoco.MjsBody,
    cfg: CellConfig,
    plate: mujoco.MjsDefault,
    inner_radius_m: float,
    n: int = 8,
    lay: Lay | None = None,
) -> tuple[list[str], list[str]]:
    """An n-gon top plate around the mouth (inner faces at `inner_radius_m`) and the floor;
    returns their names. The plate's faced top has its lay circumferential; the floor none."""
    R, c_depth = 0.5 * cfg.hole_diameter_m, cfg.chamfer_depth_m
    top_r, top_w, top_t = inner_radius_m, 0.03, 0.01
    for i in range(n):
        radial, tangent, quat = _facet_frame(i, n)
        if lay is not None:
            lay[f"top_{i}"] = (np.array([0.0, 0.0, 1.0]), tangent)
        body.add_geom(
            name=f"top_{i}",
            default=plate,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[top_w / 2, (top_r + top_w) * math.tan(math.pi / n) + _OVERLAP, top_t / 2],
            pos=(top_r + top_w / 2) * radial + [0, 0, -c_depth + top_t / 2],
            quat=quat,
        )
    body.add_geom(
        name="floor",
        default=plate,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[R + _WALL_T, R + _WALL_T, 0.005],
        pos=[0, 0, cfg.hole_depth_m + 0.005],
    )
    return [f"top_{i}" for i in range(n)], ["floor"]


def add_elastic_bore(
    body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault, plate: mujoco.MjsDefault
) -> FixtureGeoms:
    """Rings of spring-backed contact patches on the bore circle (module docstring), the top
    plate and the floor. Returns the patch geoms' names."""
    elastic = section_of(cfg, ElasticBore)
    R, rho, n = 0.5 * cfg.hole_diameter_m, elastic.patch_radius_m, elastic.patches_per_ring
    stiffness = elastic.patch_stiffness_n_m
    damping = 2.0 * elastic.damping_ratio * math.sqrt(stiffness * elastic.patch_mass_kg)
    rings = int(math.floor(cfg.hole_depth_m / elastic.ring_pitch_m))
    names, lay = [], {}
    for k in range(rings):
        z = (k + 0.5) * elastic.ring_pitch_m
        for i in range(n):
            th = 2.0 * math.pi * (i + 0.5 * (k % 2)) / n  # staggered rings
            radial = np.array([math.cos(th), math.sin(th), 0.0])
            patch = body.add_body(name=f"patch_{k}_{i}", pos=(R + rho) * radial + [0, 0, z])
            patch.add_joint(
                name=f"patch_{k}_{i}",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=radial,
                stiffness=stiffness,
                damping=damping,
            )
            names.append(f"patch_{k}_{i}")
            lay[names[-1]] = (radial, np.array([-math.sin(th), math.cos(th), 0.0]))
            patch.add_geom(
                name=names[-1],
                default=part,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[rho, 0, 0],
                mass=elastic.patch_mass_kg,
                rgba=[0.25, 0.25, 0.25, 1],
            )
    _add_plate_and_floor(body, cfg, plate, R + cfg.hole_chamfer_m)
    return FixtureGeoms(walls=names, lay=lay)


def add_plane(body: mujoco.MjsBody, cfg: CellConfig, part: mujoco.MjsDefault) -> FixtureGeoms:
    """The point-contact plane (module docstring): its face passes through the peg's edge
    (x = -r) at depth `PlaneSection.contact_depth_m` and makes beta0 = `PlaneSection.tilt_rad`
    with the axis, approaching it along +z. Returns the plane geom's name."""
    plane = section_of(cfg, PlaneSection)
    beta, r = plane.tilt_rad, 0.5 * cfg.peg_diameter_m
    normal = np.array([math.cos(beta), 0.0, -math.sin(beta)])  # face normal, towards the peg
    along = np.array([math.sin(beta), 0.0, math.cos(beta)])  # in the face, along the slide
    thickness, half = 0.01, 0.05
    face_point = np.array([-r, 0.0, plane.contact_depth_m])
    body.add_geom(
        name="plane",
        default=part,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[thickness / 2, half, half],
        pos=face_point - 0.5 * thickness * normal,
        quat=mat_to_quat(np.column_stack([normal, [0.0, 1.0, 0.0], along])),
    )
    # The peg slides along `along` and turns across it: the lay runs across the slide.
    return FixtureGeoms(walls=["plane"], lay={"plane": (normal, np.array([0.0, 1.0, 0.0]))})


F = TypeVar("F", bound=FixtureSection)


def section_of(cfg: CellConfig, cls: type[F]) -> F:
    """The cell's fixture section, which must be a `cls`.

    Raises:
        ConfigError: the cell has none of that class.
    """
    section = cfg.fixture_section
    if not isinstance(section, cls):
        raise ConfigError(
            "cell.fixture_section",
            f"the {cfg.fixture} fixture needs its {cls.__name__}, got {section!r}",
        )
    return section


@dataclass(frozen=True, kw_only=True)
class PlaneSection(FixtureSection):
    """The tilted plane's parameters (SI; set by the point-contact bench's section).

    Attributes:
        tilt_rad: beta0, the angle between the plane and the peg axis.
        contact_depth_m: where along the nominal axis the plane meets the peg's edge.
    """

    tilt_rad: float = math.radians(0.5)
    contact_depth_m: float = 0.005

    def validate(self, prefix: str) -> None:
        if not 0 <= self.tilt_rad < math.radians(10):
            raise ConfigError(f"{prefix}.tilt_rad", "must lie in [0, 10) deg")


class Fixture(ABC):
    """What the peg meets (module docstring). A fixture does not know the peg's shape.

    Attributes:
        name: its registry name (`cell.fixture`).
        section: the class of its own parameters (`CellConfig.fixture_section`; None: it has
            none beyond the cell's keys).
        clearance_fit: whether the peg goes into it with clearance (a rigid bore: what the
            reciprocation planner, Eq. 28-32, plans for).
    """

    name: ClassVar[str]
    clearance_fit: ClassVar[bool] = False
    section: ClassVar[type[FixtureSection] | None] = None

    def validate(self, cfg: CellConfig, prefix: str) -> None:
        """Raise `ConfigError` if the cell does not suit this fixture: its section is the
        fixture's own (and valid), then `validate_cell`."""
        given = cfg.fixture_section
        if self.section is None and given is not None:
            raise ConfigError(
                f"{prefix}.fixture_section", f"the {self.name} fixture takes none, got {given!r}"
            )
        if self.section is not None:
            section_of(cfg, self.section).validate(f"{prefix}.fixture_section")
        self.validate_cell(cfg, prefix)

    @abstractmethod
    def validate_cell(self, cfg: CellConfig, prefix: str) -> None:
        """Raise `ConfigError` if the cell's keys do not suit this fixture."""

    @abstractmethod
    def build(
        self,
        body: mujoco.MjsBody,
        cfg: CellConfig,
        part: mujoco.MjsDefault,
        plate: mujoco.MjsDefault,
    ) -> FixtureGeoms:
        """Add the fixture's geoms to `body` (hole frame); return what the peg meets."""

    def pair_solimp(self, cfg: CellConfig) -> tuple[float, ...] | None:
        """The impedance of the peg's pairs with this fixture; None: the contact model's
        physical one (`cell.pairs.set_contact_impedance`), or its explicit `solimp`."""
        return cfg.contact.solimp

    def set_impedance(self, model: mujoco.MjModel, cfg: CellConfig) -> None:
        """Set, on the compiled model, the impedance of the pairs this fixture compiled with a
        marker of its own in `pair_solimp` (after `cell.pairs.set_contact_impedance`)."""

    def radius_along_m(self, cfg: CellConfig) -> float:
        """The relative radius of the peg's contact with this fixture along the peg's
        circumference (Hertz's R'' or R'): on a plane or on patches, the peg's own radius."""
        return 0.5 * cfg.peg_diameter_m


def mouth_tilt_limit_rad(cfg: CellConfig) -> float:
    """The largest tilt between peg and hole axes at which the peg's tip still enters the
    mouth: the tip (radius r_p less the peg's chamfer; a point for a round nose) cut by the
    mouth's plane is an ellipse of semi-major axis r_tip / cos(tilt), which must stay inside the
    chamfer's outer radius r_h + c_h. Beyond it the tip lands on the top face whatever the
    offsets; below it, whether the peg enters, jams or misses is the simulation's result."""
    tip_m = 0.0 if cfg.peg_chamfer_m is None else 0.5 * cfg.peg_diameter_m - cfg.peg_chamfer_m
    return math.acos(min(1.0, tip_m / (0.5 * cfg.hole_diameter_m + cfg.hole_chamfer_m)))


class RigidBore(Fixture):
    """A clearance-fit hole: wall and chamfer boxes, top plate and floor (Table 5)."""

    name = "rigid_bore"
    clearance_fit = True

    def radius_along_m(self, cfg: CellConfig) -> float:
        """The conformal radius of the peg in the bore (`cell.hertz.conformal_radius_m`)."""
        return conformal_radius_m(0.5 * cfg.peg_diameter_m, 0.5 * cfg.hole_diameter_m)

    def validate_cell(self, cfg: CellConfig, prefix: str) -> None:
        if not cfg.hole_diameter_m > cfg.peg_diameter_m:
            raise ConfigError(
                f"{prefix}.hole_diameter_mm",
                f"{cfg.hole_diameter_m * 1e3:.3f} mm is not larger than the peg "
                f"({cfg.peg_diameter_m * 1e3:.3f} mm): a clearance fit needs hole > peg",
            )
        tilt_rad = abs(cfg.hole_tilt_rad) + abs(cfg.peg_tilt_rad)  # between the axes, at most
        if tilt_rad > mouth_tilt_limit_rad(cfg):
            raise ConfigError(
                "misalignment.hole_tilt_deg",
                f"{math.degrees(tilt_rad):.3g} deg between peg and hole puts the peg's tip "
                "outside the hole's mouth (chamfer included): it cannot enter; this cell admits "
                f"at most {math.degrees(mouth_tilt_limit_rad(cfg)):.3g} deg",
            )

    def build(
        self,
        body: mujoco.MjsBody,
        cfg: CellConfig,
        part: mujoco.MjsDefault,
        plate: mujoco.MjsDefault,
    ) -> FixtureGeoms:
        return add_rigid_bore(body, cfg, part, plate)


class ElasticBoreFixture(Fixture):
    """An interference fit: rings of spring-backed patches on the bore (Tables 3-4)."""

    name = "elastic_bore"
    section = ElasticBore

    def validate_cell(self, cfg: CellConfig, prefix: str) -> None:
        if cfg.peg_chamfer_m is not None and cfg.peg_taper is None:
            raise ConfigError(
                f"{prefix}.peg_chamfer_mm",
                "the elastic bore takes a round-nosed or tapered peg (Eq. 35-37's lead-in)",
            )

    def build(
        self,
        body: mujoco.MjsBody,
        cfg: CellConfig,
        part: mujoco.MjsDefault,
        plate: mujoco.MjsDefault,
    ) -> FixtureGeoms:
        return add_elastic_bore(body, cfg, part, plate)

    def pair_solimp(self, cfg: CellConfig) -> tuple[float, ...]:
        return section_of(cfg, ElasticBore).solimp or PATCH_SOLIMP

    def set_impedance(self, model: mujoco.MjModel, cfg: CellConfig) -> None:
        set_patch_impedance(model, section_of(cfg, ElasticBore), cfg.contact)


class TiltedPlane(Fixture):
    """The point-contact bench's plane at beta0 to the peg axis (Tables 1-2)."""

    name = "plane"
    section = PlaneSection

    def validate_cell(self, cfg: CellConfig, prefix: str) -> None:
        """(The plane's own checks: `PlaneSection.validate`.)"""

    def build(
        self,
        body: mujoco.MjsBody,
        cfg: CellConfig,
        part: mujoco.MjsDefault,
        plate: mujoco.MjsDefault,
    ) -> FixtureGeoms:
        return add_plane(body, cfg, part)


FIXTURES: Registry[Fixture] = Registry("fixture", "cell.fixture")
FIXTURES.add(RigidBore())
FIXTURES.add(ElasticBoreFixture())
FIXTURES.add(TiltedPlane())
