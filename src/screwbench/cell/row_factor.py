"""The factor by which MuJoCo's `discrete` integrator scales a constraint row's regulariser
(`row_factor`), and its value for the peg's contacts at a step (`peg_contact_row_factor`).

MuJoCo computes a row's regulariser from the impedance d and an approximate diagonal of the
constraint-space inertia, R = (1 - d) / d A_hat (MuJoCo's "Computation" chapter, the impedance;
A_hat from `body_invweight0`, the model's reference pose). Under `discrete` the realised
acceleration comes from the effective metric M + h D + h^2 K (the step h times the damping and
its square times the stiffness of the compliance chain and the servos), so MuJoCo 4 corrects
A_hat per row by the ratio of effective to bare inverse inertias over the row's DOFs
(`mj_regularizeConstraint`, engine_core_constraint.c):

    rho = sum_c J_c^2 / (M_cc + s_c)  /  sum_c J_c^2 / M_cc

with s = `mjData.efm_sdiag` (the metric's diagonal additions) and M_cc the diagonal of the mass
matrix. At rest R f = a_ref = -k r, so a contact's static stiffness is the one its impedance
was solved for (`ContactConfig.physical_impedance`, for the constraint mass m) divided by rho.
Solving it for m / rho instead gives the physical stiffness at every step.

rho depends on the row through J: on the peg it is dominated by the compliance chain's DOFs
(`cell.mount`), whose hinges and slides have M / (M + s) of 0.21 and 0.18 at 0.5 ms. The peg's
contacts take the value of a lateral row at the peg's tip in the home pose (the mean of the
peg frame's x and y, 0.212 at 0.5 ms): on the loaded contact rows of a tight-fit run the rows'
own 1 / rho at 0.5 ms are 4.60-4.70 against the 4.71 solved for, so they carry 0.98-1.00 k_n.
An axial row (the floor) has rho 0.386 at 0.5 ms, 0.899 at 0.125 ms, and carries 0.55 and 0.88
k_n (docs/contact_model.md).
"""

from __future__ import annotations

import mujoco
import numpy as np

PEG_BODY, PEG_TIP_SITE, HOME_KEY = "peg", "peg_tip", "home"


def row_factor(model: mujoco.MjModel, data: mujoco.MjData, jac_rows: np.ndarray) -> np.ndarray:
    """rho of constraint rows (module docstring).

    Args:
        model: the model, whose integrator decides (any but `discrete`: 1 for every row).
        data: its state, forward dynamics computed at the step the factor is for
            (`efm_sdiag` scales with it).
        jac_rows: the rows' Jacobians (rows x nv, or one row of nv).

    Returns:
        rho of each row, in (0, 1].
    """
    rows = np.atleast_2d(jac_rows)
    if model.opt.integrator != mujoco.mjtIntegrator.mjINT_DISCRETE:
        return np.ones(len(rows))
    mass_diag = data.M[model.M_rowadr + model.M_rownnz - 1]  # each CSR row ends on its diagonal
    squared = rows**2
    rho: np.ndarray = (squared @ (1.0 / (mass_diag + data.efm_sdiag))) / (
        squared @ (1.0 / mass_diag)
    )
    return rho


def peg_contact_row_factor(model: mujoco.MjModel, timestep_s: float) -> float:
    """rho of the peg's contacts at a step (module docstring).

    Args:
        model: a cell's model (its `peg` body, `peg_tip` site and `home` key); left as it was.
        timestep_s: the MuJoCo step the factor is for.

    Returns:
        The mean rho of the two lateral rows (the peg frame's x and y) at the peg's tip, in the
        home pose, forward dynamics computed at `timestep_s`.
    """
    data = mujoco.MjData(model)
    saved = model.opt.timestep
    model.opt.timestep = timestep_s
    try:
        mujoco.mj_resetDataKeyframe(model, data, model.key(HOME_KEY).id)
        mujoco.mj_forward(model, data)
    finally:
        model.opt.timestep = saved
    jac_world = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac_world, None, model.site(PEG_TIP_SITE).id)
    R_world_peg = data.xmat[model.body(PEG_BODY).id].reshape(3, 3)
    jac_peg = R_world_peg.T @ jac_world  # rows along the peg frame's axes
    return float(np.mean(row_factor(model, data, jac_peg[:2])))
