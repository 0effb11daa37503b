"""The discrete integrator's row factor (`cell.row_factor`) against its closed form on a slide
joint, and the stiffness it corrects: a block on a sprung slide, pressed on a wall, rests at the
depth its contact's impedance was solved for only when the factor is taken into account."""

import mujoco
import numpy as np
import pytest

from screwbench.cell.row_factor import peg_contact_row_factor, row_factor

MASS_KG, SPRING_N_M, DAMPING_N_S_M = 0.5, 2.0e4, 10.0


def _block(integrator: str, timestep_s: float, solref: str = "0.002 1") -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(f"""
    <mujoco>
      <option timestep="{timestep_s}" integrator="{integrator}" gravity="0 0 0"/>
      <worldbody>
        <geom name="wall" type="box" size="0.01 0.1 0.1" pos="0.02 0 0" condim="1"
              solimp="0.95 0.95 1e-9 0.5 2"/>
        <body name="block">
          <joint name="x" type="slide" axis="1 0 0" stiffness="{SPRING_N_M}"
                 damping="{DAMPING_N_S_M}" springref="0.02"/>
          <geom type="sphere" size="0.005" mass="{MASS_KG}" solref="{solref}"
                condim="1" solimp="0.95 0.95 1e-9 0.5 2"/>
        </body>
      </worldbody>
    </mujoco>""")


@pytest.mark.parametrize("timestep_s", [5e-4, 1e-4])
def test_the_factor_of_a_slide_is_its_mass_over_the_effective_metric(timestep_s):
    # Closed form: one DOF, J = 1, so rho = m / (m + h b + h^2 k).
    model = _block("discrete", timestep_s)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rho = row_factor(model, data, np.ones((1, 1)))
    h = timestep_s
    expected = MASS_KG / (MASS_KG + h * DAMPING_N_S_M + h**2 * SPRING_N_M)
    np.testing.assert_allclose(rho, expected, rtol=1e-9)


def test_the_factor_of_a_row_over_two_dofs_weighs_each_by_its_jacobian():
    # Two slides in series (a carriage along x, a slider on it at 45 deg): a row along x at the
    # slider has J = [1, 1 / sqrt 2] and the mass matrix [[m1 + m2, m2 / sqrt 2], [m2 / sqrt 2,
    # m2]] (its off-diagonal unlike its diagonal, so a wrong index into MuJoCo's sparse M
    # shows); closed form with the diagonal from mj_fullM and each DOF's damping and spring:
    # sum J^2 / (M_cc + h b_c + h^2 k_c) over sum J^2 / M_cc.
    h, (m1, m2), (b1, b2), (k1, k2) = 5e-4, (2.0, 0.5), (30.0, 10.0), (1e5, 2e4)
    model = mujoco.MjModel.from_xml_string(f"""
    <mujoco>
      <option timestep="{h}" integrator="discrete" gravity="0 0 0"/>
      <worldbody>
        <body name="carriage">
          <joint type="slide" axis="1 0 0" stiffness="{k1}" damping="{b1}"/>
          <geom type="box" size="0.01 0.01 0.01" mass="{m1}"/>
          <body name="slider">
            <joint type="slide" axis="1 1 0" stiffness="{k2}" damping="{b2}"/>
            <geom type="sphere" size="0.005" mass="{m2}"/>
          </body>
        </body>
      </worldbody>
    </mujoco>""")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((2, 2))
    mujoco.mj_fullM(model, data, full)
    np.testing.assert_allclose(full, [[m1 + m2, m2 / 2**0.5], [m2 / 2**0.5, m2]], rtol=1e-12)
    jac = np.array([1.0, 2**-0.5])
    s = np.array([h * b1 + h**2 * k1, h * b2 + h**2 * k2])
    expected = np.sum(jac**2 / (np.diag(full) + s)) / np.sum(jac**2 / np.diag(full))
    np.testing.assert_allclose(row_factor(model, data, jac), expected, rtol=1e-9)


def test_the_peg_contacts_factor_rises_to_one_as_the_step_shrinks(irb_cell):
    # h D + h^2 K vanishes against M as h -> 0; the model's own step is left as it was.
    model = irb_cell.model
    compiled = model.opt.timestep
    rho = [peg_contact_row_factor(model, 5e-4 / 2**k) for k in range(6)]
    assert model.opt.timestep == compiled
    assert all(0 < a < b < 1 for a, b in zip(rho, rho[1:], strict=False))
    assert rho[-1] > 0.99  # 15.6 us


def test_the_factor_is_one_under_another_integrator():
    model = _block("implicitfast", 5e-4)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert row_factor(model, data, np.ones((1, 1)))[0] == 1.0


@pytest.mark.parametrize("integrator", ["discrete", "implicitfast"])
def test_a_pressed_block_rests_at_the_stiffness_of_its_impedance_over_the_factor(integrator):
    # The slide's spring pulls the block's sphere 10 mm past the wall's face; the contact in
    # direct form (solref -k -b: MuJoCo's spring is k / d^2 times the impedance d). At rest
    # R f = k r / d with R = (1 - d) / d A_hat rho, so F / r = k / ((1 - d) A_hat rho), with
    # A_hat = 1 / m. Independent of the factor's code: the force and depth MuJoCo reached,
    # against the closed form with rho from the slide's mass, damping and spring.
    h, d, k = 5e-4, 0.95, 4.0e6
    model = _block(integrator, h, solref=f"{-k} -2000")
    data = mujoco.MjData(model)
    for _ in range(4000):
        mujoco.mj_step(model, data)
    assert data.ncon == 1 and abs(data.qvel[0]) < 1e-9
    depth = data.contact[0].includemargin - data.contact[0].dist
    force = data.efc_force[data.contact[0].efc_address]
    a_hat = float(model.body_invweight0[model.body("block").id, 0])
    rho = MASS_KG / (MASS_KG + h * DAMPING_N_S_M + h**2 * SPRING_N_M)
    rho = rho if integrator == "discrete" else 1.0
    np.testing.assert_allclose(force / depth, k / ((1 - d) * a_hat * rho), rtol=1e-6)
