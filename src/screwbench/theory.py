"""The paper's closed-form results, as functions (SI units, angles in rad unless named _deg).

These are the formulas the simulation is checked against; nothing in the simulation calls them
to produce a force. Equation numbers are the paper's.

Two places where the paper's printed formulas disagree with each other, and what is used here:
- Eq. 33 writes the hub term of Lame's E_e with "- nu_h"; the Lame solution has "+ nu_h" (the
  sign only matters for an elastic hole; the paper's experiments use a rigid one). Here: "+".
- Eq. 34's E_e (E_h -> inf) is 2 E_p / (1 - nu_p), twice Eq. 38's E_p / (1 - nu_p); Eq. 35-37
  (f_a = 2 pi mu_a l E_e delta0) hold with Eq. 38's. Here the pressure is
  p = delta0 E_e34 / (2 R) = delta0 E_e38 / R, and Eq. 35-37 take E_e38.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# --- friction reallocation (Section II) -----------------------------------------------------


def mu_axial(mu: float, r_over_h: float, edge_angle_rad: float = 0.0) -> float:
    """Equivalent axial friction coefficient mu_a (Eq. 9; Eq. 12 with an edge angle alpha).

    Args:
        mu: Coulomb friction coefficient.
        r_over_h: screw parameter k = r / h (0 = linear insertion).
        edge_angle_rad: alpha, angle between the cylinder axis and the tangent plane at an edge
            contact (Eq. 11-12: h becomes h cos(alpha)); 0 for side-surface contact.
    """
    c = math.cos(edge_angle_rad)
    return mu * c / math.hypot(c, r_over_h)


def mu_tangential(mu: float, r_over_h: float, edge_angle_rad: float = 0.0) -> float:
    """Equivalent tangential friction coefficient mu_t (Eq. 10; Eq. 12's counterpart)."""
    c = math.cos(edge_angle_rad)
    return mu * r_over_h / math.hypot(c, r_over_h)


def axial_force_ratio(r_over_h: float) -> float:
    """R_Fz = f_a(screw) / f_a(linear) = mu_a / mu = 1 / sqrt(1 + (r/h)^2) (Eq. 7, 9)."""
    return 1.0 / math.hypot(1.0, r_over_h)


def wrench_pitch(radius_m: float, r_over_h: float) -> float:
    """Pitch of the face-contact friction wrench h_W = M_t / f_a = r^2 / h (Eq. 19, Eq. 39), m."""
    if r_over_h == 0:
        return 0.0
    return radius_m**2 / (radius_m / r_over_h)


# --- jamming (Section III.A-B) --------------------------------------------------------------


@dataclass(frozen=True)
class JammingQuadrangle:
    """The jamming diagram in (F_x / F_z, M_y / (r F_z)) for friction mu at depth l (Eq. 21-24).

    The vertices are the one-point contact equilibria of Eq. 22 and Eq. 23 and their mirror
    images through the origin; the top and bottom edges are the two-point contact lines of
    Eq. 21, y = m x +- lambda with m = -(l + 2 mu r) / (2 r) and lambda = l / (2 mu r). Inside,
    the peg slides in; outside, it jams. For screw insertion pass mu_a (Eq. 25).
    """

    mu: float
    depth_m: float
    radius_m: float

    @property
    def lam(self) -> float:
        """lambda = l / (2 mu r) (Eq. 21)."""
        return self.depth_m / (2.0 * self.mu * self.radius_m)

    @property
    def slope(self) -> float:
        """m = -(l + 2 mu r) / (2 r) (Eq. 21)."""
        return -(self.depth_m + 2.0 * self.mu * self.radius_m) / (2.0 * self.radius_m)

    @property
    def vertices(self) -> np.ndarray:
        """4x2 array, counter-clockwise: Eq. 22, Eq. 23 and their point reflections."""
        x = 1.0 / self.mu
        top_left = 1.0 + self.depth_m / (self.mu * self.radius_m)  # Eq. 23: (mu r + l) / (mu r)
        return np.array([[x, -1.0], [-x, top_left], [-x, 1.0], [x, -top_left]])

    @property
    def area(self) -> float:
        """S = 4 lambda / mu (Eq. 24)."""
        return 4.0 * self.lam / self.mu

    def contains(self, fx_over_fz: float, my_over_rfz: float, tol: float = 1e-12) -> bool:
        """Whether a wrench ratio lies in the quadrangle (the peg slides, does not jam)."""
        inside_x = abs(fx_over_fz) <= 1.0 / self.mu + tol
        offset = my_over_rfz - self.slope * fx_over_fz
        return bool(inside_x and abs(offset) <= self.lam + tol)


def polygon_area(vertices: np.ndarray) -> float:
    """Shoelace area of a simple polygon (independent check of Eq. 24)."""
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def jamming_quadrangles(
    mu: float, depth_m: float, radius_m: float, r_over_h: float
) -> tuple[JammingQuadrangle, JammingQuadrangle]:
    """(linear, screw) quadrangles: the screw one uses mu_a of Eq. 9 (Eq. 25)."""
    return (
        JammingQuadrangle(mu, depth_m, radius_m),
        JammingQuadrangle(mu_axial(mu, r_over_h), depth_m, radius_m),
    )


# --- axis offset (Section III.C) ------------------------------------------------------------


def radial_variation(radius_m: float, offset_m: float, theta_r: float, phi_r: float) -> float:
    """|BB'|: radial change of the peg surface seen along a ray from the rotation axis (Eq. 26).

    The peg (radius r) turns by theta_r about an axis A offset d from its own axis; phi_r is the
    angle between the ray from A and the direction from A back to the peg centre (Eq. 26's
    phi_r). Each distance is |AB| = d cos(phi) + sqrt(r^2 - d^2 + d^2 cos^2(phi)).
    """

    def reach(phi: float) -> float:
        c = math.cos(phi)
        return offset_m * c + math.sqrt(radius_m**2 - offset_m**2 + (offset_m * c) ** 2)

    return abs(reach(phi_r) - reach(phi_r + theta_r))


def max_radial_variation(offset_m: float, theta_r: float) -> float:
    """Delta = 2 d |sin(theta_r / 2)| (Eq. 27); 2 d once theta_r reaches pi (continuous screw)."""
    return 2.0 * offset_m * abs(math.sin(min(abs(theta_r), math.pi) / 2.0))


# --- reciprocation constraints (Eq. 28-32) --------------------------------------------------


def theta_screw_max(clearance_m: float, offset_m: float, k_m: float) -> float:
    """Largest stroke amplitude with 2 d |sin(theta/2)| <= k_m delta (Eq. 28), rad.

    delta is the diametral clearance (hole minus peg diameter), as the paper uses it. With no
    offset, or an offset the clearance covers at any angle, the bound is pi (no limit).
    """
    if offset_m <= 0.0 or k_m * clearance_m >= 2.0 * offset_m:
        return math.pi
    return 2.0 * math.asin(k_m * clearance_m / (2.0 * offset_m))


def theta_screw_max_small_angle(clearance_m: float, offset_m: float, k_m: float) -> float:
    """Eq. 29, the small-angle form of Eq. 28: theta_screw <= k_m delta / d."""
    return math.inf if offset_m <= 0 else k_m * clearance_m / offset_m


def f_screw_max(resonance_hz: float, k_i: float) -> float:
    """f_screw <= k_i f_r (Eq. 30), Hz."""
    return k_i * resonance_hz


def screw_frequency(rate_rad_s: float, theta_screw: float) -> float:
    """Reciprocation frequency of a triangular stroke of amplitude theta_screw at rate w, Hz.

    One cycle turns 4 theta_screw (0 -> +theta -> -theta -> 0), so f = w / (4 theta_screw). The
    paper writes Eq. 30 as f = w / theta_screw but its Table 3 follows w / (4 theta): every row
    has theta / w = 0.225 s and f = 1.11 Hz.
    """
    return rate_rad_s / (4.0 * theta_screw)


def r_over_h_min(k_f: float) -> float:
    """r/h >= sqrt((1 - k_f^2) / k_f^2) (Eq. 32), from mu_a <= k_f mu (Eq. 31)."""
    return math.sqrt((1.0 - k_f**2) / k_f**2)


# --- interference fit (Section IV) ----------------------------------------------------------


def effective_modulus(
    E_peg: float,
    nu_peg: float,
    E_hole: float = math.inf,
    nu_hole: float = 0.0,
    radius_m: float = 1.0,
    hole_outer_m: float = math.inf,
    peg_inner_m: float = 0.0,
) -> float:
    """Lame's E_e of Eq. 33 (hub term with +nu_h), so that p = delta0 E_e / (2 R).

    Solid peg in an infinite hole: Eq. 34, 2 / ((1 + nu_h) / E_h + (1 - nu_p) / E_p); a rigid hole
    gives 2 E_p / (1 - nu_p), twice Eq. 38's normalisation (module docstring).
    """
    R2 = radius_m**2
    peg = ((R2 + peg_inner_m**2) / (R2 - peg_inner_m**2) - nu_peg) / E_peg
    if math.isinf(E_hole):
        hole = 0.0
    else:
        ratio = 1.0 if math.isinf(hole_outer_m) else (hole_outer_m**2 + R2) / (hole_outer_m**2 - R2)
        hole = (ratio + nu_hole) / E_hole
    return 2.0 / (hole + peg)


def effective_modulus_elastic_peg(E_peg: float, nu_peg: float) -> float:
    """E_e = E_p / (1 - nu_p) (Eq. 38): elastic solid peg, rigid hole."""
    return E_peg / (1.0 - nu_peg)


def contact_pressure(interference_m: float, radius_m: float, E_e38: float) -> float:
    """Lame contact pressure p = delta0 E_e / R with Eq. 38's E_e (= Eq. 33 with Eq. 34's), Pa."""
    return interference_m * E_e38 / radius_m


def interference_friction(
    mu: float, r_over_h: float, depth_m: float, interference_m: float, radius_m: float, E_e38: float
) -> tuple[float, float]:
    """(f_a, M_t) of a straight interference fit at depth l (Eq. 35-37), N and N m.

    f_a = 2 pi mu_a l E_e delta0, M_t = 2 pi mu_t l E_e delta0 r_h, with Eq. 38's E_e and r_h the
    (rigid) hole radius.
    """
    base = 2.0 * math.pi * depth_m * E_e38 * interference_m
    return mu_axial(mu, r_over_h) * base, mu_tangential(mu, r_over_h) * base * radius_m


def nose_interference_area(peg_radius_m: float, hole_radius_m: float) -> float:
    """Integral of the interference over a hemispherical nose of radius r_p in a bore r_h (m^2).

    delta(s) = sqrt(r_p^2 - s^2) - r_h for 0 <= s <= s_max = sqrt(r_p^2 - r_h^2), s measured
    from the nose's equator towards its tip.
    """
    if peg_radius_m <= hole_radius_m:
        return 0.0
    s_max = math.sqrt(peg_radius_m**2 - hole_radius_m**2)
    return 0.5 * peg_radius_m**2 * math.asin(s_max / peg_radius_m) - 0.5 * hole_radius_m * s_max


def interference_area(
    tip_radius_m: float,
    hole_radius_m: float,
    depth_m: float,
    taper_slope: float | None = None,
    taper_length_m: float = 0.0,
) -> float:
    """Integral of the interference delta(z) over a bore that starts at depth 0, for a peg whose
    tool point is at `depth_m` (m^2): Eq. 35-37's delta0 l generalised to any profile.

    A straight peg (`taper_slope` None) is a capsule: a cylinder of the tip radius above the tool
    point and a hemispherical nose below (`nose_interference_area`). A taper runs from the tip
    radius at the tool point with dr/du = `taper_slope` over `taper_length_m` above it:
    delta(u) = r_tip + slope u - r_h, u the height above the tool point, up to the mouth.
    """
    r_tip, r_h = tip_radius_m, hole_radius_m
    if taper_slope is None:
        engaged = max(depth_m, 0.0)
        return max(r_tip - r_h, 0.0) * engaged + nose_interference_area(r_tip, r_h)
    u0 = max((r_h - r_tip) / taper_slope, 0.0)  # where the cone reaches the bore
    u1 = min(max(depth_m, 0.0), taper_length_m)
    if u1 <= u0:
        return 0.0
    return 0.5 * taper_slope * (u1 - u0) ** 2 + max(r_tip - r_h, 0.0) * (u1 - u0)


def winkler_wrench(
    mu: float,
    r_over_h: float,
    E_e38: float,
    area_m2: float,
    hole_radius_m: float,
    taper_slope: float = 0.0,
) -> tuple[float, float]:
    """(f_a, M_t) of the Winkler form of Eq. 35-37 (N, N m): the radial load 2 pi E_e I (I the
    interference integral, `interference_area`) with mu_a and mu_t of Eq. 9-10, M_t at the
    hole radius r_h. On a taper of slope tan(alpha) the pressure also pushes back along the
    axis: f_a gains tan(alpha) times the radial load, a wedge term no screw motion reduces. A
    straight peg engaged over l (I = delta0 l) is `interference_friction`.
    """
    radial = 2.0 * math.pi * E_e38 * area_m2  # sum of N
    return (
        (mu_axial(mu, r_over_h) + taper_slope) * radial,
        mu_tangential(mu, r_over_h) * radial * hole_radius_m,
    )


def shore_a_to_youngs_modulus(shore_a: float) -> float:
    """Young's modulus of a rubber from its Shore A hardness (Gent 1958), Pa.

    E = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S)) MPa, valid for 20 < S < 80
    (65 Shore A -> 4.43 MPa).
    """
    if not 0.0 < shore_a < 100.0:
        raise ValueError("Shore A hardness must lie in (0, 100)")
    return 1e6 * 0.0981 * (56.0 + 7.62336 * shore_a) / (0.137505 * (254.0 - 2.54 * shore_a))
