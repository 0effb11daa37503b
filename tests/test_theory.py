"""The closed forms of screwbench.theory against hand-worked values and independent checks."""

import math

import numpy as np
import pytest

from screwbench import theory


def test_eq9_eq10_hand_values():
    # mu = 0.15, r/h = 1: mu_a = mu_t = 0.15 / sqrt(2)
    assert theory.mu_axial(0.15, 1.0) == pytest.approx(0.1060660, rel=1e-6)
    assert theory.mu_tangential(0.15, 1.0) == pytest.approx(0.1060660, rel=1e-6)
    # r/h = 0.75 is a 3-4-5 triangle: mu_a = 0.8 mu, mu_t = 0.6 mu
    assert theory.mu_axial(0.2, 0.75) == pytest.approx(0.16)
    assert theory.mu_tangential(0.2, 0.75) == pytest.approx(0.12)
    assert theory.axial_force_ratio(2.0) == pytest.approx(1 / math.sqrt(5))


def test_eq12_edge_contact_replaces_h_by_h_cos_alpha():
    # alpha = 60 deg, r/h = 1: h cos(alpha) = h / 2 -> mu_a = mu * 0.5 / sqrt(1.25)
    assert theory.mu_axial(0.2, 1.0, math.radians(60)) == pytest.approx(0.0894427, rel=1e-6)
    # and the resultant is still mu (Coulomb): mu_a^2 + mu_t^2 = mu^2
    a, t = theory.mu_axial(0.2, 1.3, 0.4), theory.mu_tangential(0.2, 1.3, 0.4)
    assert math.hypot(a, t) == pytest.approx(0.2)


def test_eq19_wrench_pitch():
    assert theory.wrench_pitch(0.015, 1.0) == pytest.approx(0.015)  # h = r -> h_W = r
    assert theory.wrench_pitch(0.015, 2.0) == pytest.approx(0.03)  # r^2 / (r / 2)


def test_eq24_area_equals_the_shoelace_area_of_the_vertices():
    for mu in (0.05, 0.15, 0.4):
        for depth in (0.002, 0.01, 0.028):
            q = theory.JammingQuadrangle(mu, depth, 0.015)
            assert theory.polygon_area(q.vertices) == pytest.approx(q.area, rel=1e-12)
    # hand value: mu 0.15, l 10 mm, r 15 mm -> lambda = 10 / 4.5, S = 4 lambda / mu
    q = theory.JammingQuadrangle(0.15, 0.010, 0.015)
    assert q.lam == pytest.approx(2.2222222)
    assert q.area == pytest.approx(59.259259, rel=1e-6)


def test_vertices_lie_on_the_two_point_contact_lines_of_eq21():
    q = theory.JammingQuadrangle(0.2, 0.012, 0.015)
    offsets = q.vertices[:, 1] - q.slope * q.vertices[:, 0]
    assert offsets[:2] == pytest.approx([q.lam, q.lam])  # top edge: y = m x + lambda
    assert offsets[2:] == pytest.approx([-q.lam, -q.lam])  # bottom edge: y = m x - lambda
    # Eq. 22 and Eq. 23 are two of the vertices
    assert q.vertices[0] == pytest.approx([1 / 0.2, -1.0])
    assert q.vertices[1] == pytest.approx([-1 / 0.2, (0.2 * 0.015 + 0.012) / (0.2 * 0.015)])


def test_contains():
    q = theory.JammingQuadrangle(0.15, 0.01, 0.015)
    assert q.contains(0.0, 0.0)
    assert q.contains(0.0, 0.99 * q.lam)
    assert not q.contains(0.0, 1.01 * q.lam)
    assert not q.contains(1.01 / 0.15, q.slope * 1.01 / 0.15)


@pytest.mark.parametrize("mu", [0.1, 0.15, 0.3])
def test_screw_quadrangle_is_larger_for_every_mu_a_below_mu(mu):
    for k in (0.1, 0.6, 1.0, 2.0, 4.0):
        linear, screw = theory.jamming_quadrangles(mu, 0.01, 0.015, k)
        assert screw.area > linear.area
        # S ~ l / (mu^2 r): the ratio is (mu / mu_a)^2 = 1 + (r/h)^2
        assert screw.area / linear.area == pytest.approx(1 + k * k)
        # Eq. 25
        assert 1 / screw.mu > 1 / linear.mu and screw.lam > linear.lam


def test_eq26_maximum_over_direction_is_eq27():
    r, d = 0.015, 1e-5
    phis = np.linspace(-math.pi, math.pi, 20001)
    for theta in (0.05, 0.4, 1.0, math.pi):
        worst = max(theory.radial_variation(r, d, theta, p) for p in phis)
        assert worst == pytest.approx(theory.max_radial_variation(d, theta), abs=d * d / r)
    # beyond pi a continuous screw has swept the full 2 d
    assert theory.max_radial_variation(d, 4.0) == pytest.approx(2 * d)
    assert theory.radial_variation(r, d, 0.0, 0.3) == 0.0


def test_eq28_bound_is_tight_and_eq29_is_its_small_angle_form():
    delta, d, k_m = 0.04e-3, 0.01e-3, 0.3
    theta = theory.theta_screw_max(delta, d, k_m)
    assert math.degrees(theta) == pytest.approx(73.7398, rel=1e-5)  # 2 asin(0.6)
    assert 2 * d * math.sin(theta / 2) == pytest.approx(k_m * delta)
    assert theory.theta_screw_max_small_angle(delta, d, k_m) == pytest.approx(1.2)
    small = theory.theta_screw_max(delta, 1e-3, k_m)
    assert small == pytest.approx(theory.theta_screw_max_small_angle(delta, 1e-3, k_m), rel=1e-4)
    assert theory.theta_screw_max(delta, 0.0, k_m) == math.pi


def test_eq30_eq32_hand_values():
    assert theory.f_screw_max(20.0, 0.3) == pytest.approx(6.0)
    assert theory.r_over_h_min(0.7) == pytest.approx(1.0202041)
    assert theory.mu_axial(1.0, theory.r_over_h_min(0.7)) == pytest.approx(0.7)  # Eq. 31 tight


@pytest.mark.parametrize(
    ("w_deg_s", "theta_deg"),
    [(2.55, 0.573), (5.1, 1.146), (8.49, 1.91), (16.98, 3.82), (33.96, 7.64)],
)
def test_table3_rows_are_one_frequency(w_deg_s, theta_deg):
    # Table 3: every row reciprocates at the 1.11 Hz the paper states.
    f = theory.screw_frequency(math.radians(w_deg_s), math.radians(theta_deg))
    assert f == pytest.approx(1.11, rel=0.005)


def test_lame_effective_modulus():
    # equal steels, solid shaft in an infinite hub: E_e = 2 / ((1 + nu) / E + (1 - nu) / E) = E
    assert theory.effective_modulus(200e9, 0.3, 200e9, 0.3) == pytest.approx(200e9)
    # rigid hole: Eq. 34 gives 2 E_p / (1 - nu_p), twice Eq. 38
    e34 = theory.effective_modulus(5e6, 0.49)
    assert e34 == pytest.approx(2 * theory.effective_modulus_elastic_peg(5e6, 0.49))
    # a finite hub is more compliant than an infinite one
    assert theory.effective_modulus(70e9, 0.33, 70e9, 0.33, 0.015, 0.03) < theory.effective_modulus(
        70e9, 0.33, 70e9, 0.33, 0.015
    )


def test_eq35_eq37_match_integrating_the_pressure():
    mu, k, depth, delta0, radius = 0.8, 1.0, 0.02, 0.2e-3, 0.015
    e38 = theory.effective_modulus_elastic_peg(4.4e6, 0.49)
    fa, mt = theory.interference_friction(mu, k, depth, delta0, radius, e38)
    p = theory.contact_pressure(delta0, radius, e38)
    n_theta, n_z = 360, 50  # midpoint rule over the contact surface (Eq. 16-17)
    dA = (2 * math.pi * radius / n_theta) * (depth / n_z)
    normal = p * dA * n_theta * n_z
    assert fa == pytest.approx(theory.mu_axial(mu, k) * normal)
    assert mt == pytest.approx(theory.mu_tangential(mu, k) * normal * radius)
    assert mt / fa == pytest.approx(theory.wrench_pitch(radius, k))  # Eq. 39


def test_nose_lead_in_matches_numerical_integration():
    r_p, r_h = 15.15e-3, 15e-3
    s = np.linspace(0.0, math.sqrt(r_p**2 - r_h**2), 200001)
    numeric = np.trapezoid(np.sqrt(r_p**2 - s**2) - r_h, s)
    assert theory.nose_interference_area(r_p, r_h) == pytest.approx(numeric, rel=1e-6)
    assert theory.nose_interference_area(r_h, r_h) == 0.0  # no interference, no lead-in


def test_straight_interference_area_is_delta0_l_plus_the_nose():
    r_p, r_h, depth = 15.15e-3, 15e-3, 0.012
    nose = theory.nose_interference_area(r_p, r_h)
    assert theory.interference_area(r_p, r_h, depth) == pytest.approx(0.15e-3 * depth + nose)
    assert theory.interference_area(r_p, r_h, -1.0) == pytest.approx(nose)  # above the bore


@pytest.mark.parametrize("depth", [0.004, 0.016, 0.05])
def test_taper_interference_area_matches_numerical_integration(depth):
    r_tip, r_top, length, r_h = 14.5e-3, 17e-3, 0.040, 15e-3
    slope = (r_top - r_tip) / length
    u = np.linspace(0.0, min(depth, length), 400001)
    numeric = np.trapezoid(np.clip(r_tip + slope * u - r_h, 0.0, None), u)
    area = theory.interference_area(r_tip, r_h, depth, slope, length)
    assert area == pytest.approx(numeric, rel=1e-6)


def test_winkler_wrench_of_a_straight_peg_is_eq35_eq37_and_a_taper_adds_its_wedge():
    mu, k, depth, delta0, r_h = 0.5, 2.0, 0.016, 0.15e-3, 15e-3
    e38 = theory.effective_modulus_elastic_peg(4.43e6, 0.49)
    fa, mt = theory.winkler_wrench(mu, k, e38, delta0 * depth, r_h)
    assert (fa, mt) == pytest.approx(theory.interference_friction(mu, k, depth, delta0, r_h, e38))
    wedge_fa, wedge_mt = theory.winkler_wrench(mu, k, e38, delta0 * depth, r_h, taper_slope=0.03)
    radial = 2 * math.pi * e38 * delta0 * depth
    assert wedge_fa - fa == pytest.approx(0.03 * radial) and wedge_mt == pytest.approx(mt)


def test_shore_a_conversion():
    # Gent (1958) at 65 Shore A, worked by hand: 0.0981 * 551.52 / (0.137505 * 88.9) MPa
    assert theory.shore_a_to_youngs_modulus(65) == pytest.approx(4.426e6, rel=1e-3)
    with pytest.raises(ValueError):
        theory.shore_a_to_youngs_modulus(120)
