"""Contact mechanics (`cell.hertz`) against closed forms and finite differences, and the
contact model's static stiffness in MuJoCo against it (`cell.contact`)."""

from __future__ import annotations

import math

import pytest

from screwbench.cell.hertz import conformal_radius_m, contact_modulus, hertz_contact

E_AL, NU_AL = 68.9e9, 0.33


def test_a_nearly_circular_contact_is_hertz_s_circle():
    """R' -> R'': the ellipse's solution tends to a = (3 F R / 4 E*)^(1/3), delta = a^2 / R."""
    R, F = 0.01, 10.0
    e_star = contact_modulus(E_AL, NU_AL)
    a = (3 * F * R / (4 * e_star)) ** (1 / 3)
    near = hertz_contact(F, R, R * 1.001, E_AL, NU_AL)
    assert near.a == pytest.approx(a, rel=2e-3) and near.b == pytest.approx(a, rel=2e-3)
    assert near.delta == pytest.approx(a * a / R, rel=2e-3)
    exact = hertz_contact(F, R, R, E_AL, NU_AL)
    assert exact.delta == pytest.approx(a * a / R, rel=1e-12)


def test_the_approach_grows_as_f_to_two_thirds_and_the_stiffness_is_its_derivative():
    r2 = conformal_radius_m(14.98e-3, 15.0e-3)
    c = hertz_contact(30.0, 0.1e-3, r2, E_AL, NU_AL)
    up = hertz_contact(30.0 * 1.001, 0.1e-3, r2, E_AL, NU_AL)
    down = hertz_contact(30.0 / 1.001, 0.1e-3, r2, E_AL, NU_AL)
    assert up.delta / c.delta == pytest.approx(1.001 ** (2 / 3), rel=1e-9)
    fd = (up.force - down.force) / (up.delta - down.delta)
    assert c.k_normal == pytest.approx(fd, rel=1e-5)
    # p0 = 3 F / (2 pi a b): the load is the integral of the ellipsoidal pressure
    assert c.p0 * 2 * math.pi * c.a * c.b / 3 == pytest.approx(30.0, rel=1e-12)


def test_table5_s_edge_on_the_bore_is_a_long_thin_ellipse():
    """The 0.1 mm edge round of a 29.96 mm peg in a 30 mm bore (R'' = 11.2 m): Johnson's
    ratio a/b grows as (R''/R')^(2/3) for elongated contacts; 0.78 um at 30 N."""
    r2 = conformal_radius_m(14.98e-3, 15.0e-3)
    assert r2 == pytest.approx(11.235, rel=1e-3)
    c = hertz_contact(30.0, 0.1e-3, r2, E_AL, NU_AL)
    assert c.a / c.b > 0.3 * (r2 / 0.1e-3) ** (2 / 3)
    assert 0.5e-6 < c.delta < 1.2e-6 and 4e7 < c.k_normal < 8e7


def test_the_compiled_contact_has_the_hertz_stiffness_at_any_inertia(irb_cell):
    """MuJoCo's static stiffness of a contact point, F / r = m d^2 K / (1 - d) (the impedance
    at the reference approach, K = k / dmax^2 of the direct-form solref), is the Hertz value
    whatever the peg's constraint mass (physical here; 100x heavier with mass scaling). The
    compiled pairs are solved for the mass the discrete integrator's regulariser sees, 1 /
    (`body_invweight0` rho) (`cell.row_factor`; the static stiffness this gives at rest:
    tests/cell/test_error_control.py)."""
    from screwbench.cell.pairs import contact_radii_m
    from screwbench.cell.row_factor import peg_contact_row_factor

    cfg = irb_cell.config
    k_hertz = cfg.contact.normal_stiffness_n_m(*contact_radii_m(cfg))
    for mass in (0.15, 15.0):
        solimp, solref = cfg.contact.physical_impedance(contact_radii_m(cfg), mass, 5e-4)
        d, K = solimp[1], -solref[0] / solimp[1] ** 2
        assert mass * d * d * K / (1 - d) == pytest.approx(k_hertz, rel=1e-9)
    m = irb_cell.model
    peg = m.body("peg").id
    d = m.pair_solimp[0, 1]
    K = -m.pair_solref[0, 0] / d**2
    rho = peg_contact_row_factor(m, m.opt.timestep)
    assert 0.2 < rho < 0.25  # (0.5 ms: the compliance chain's h^2 K is ~4 times its mass)
    seen_mass = 1.0 / (m.body_invweight0[peg, 0] * rho)
    assert d * d * K / (1 - d) * seen_mass == pytest.approx(k_hertz, rel=1e-9)
