"""The insertion controller's Eq. 41: wrench error -> tool-frame increment, and its loop gain.

Per admittance step T_s (applied in fractions T / T_s every control period T):

    Delta P = K_e (F - F_ref) + B_e (dF/dt - dF_ref/dt)                     (Eq. 41)

in the tool frame, F being the environment's wrench on the peg at the tool point (F_z < 0 is
friction against insertion, so k_z (F_z + 50) > 0 while the push is below 50 N). Axially the
insertion speed is imposed: Delta z = v_a T + min(0, k_z (F_z - F_ref,z) T / T_s), so v_a is the
speed in free motion and in contact up to the bound, and F_ref = -50 N bounds the push (beyond
it the admittance pulls back). This is Eq. 41 with its axial increment capped at v_a T, without
tying the speed v_a to the admittance step.

A control strategy may replace Delta theta_z by its own rotation about the peg axis (a
`MotionTerm`: the screw strategy's Eq. 42, `screwbench.control.screw`); without one,
Delta theta_z comes from M_z through k_thz like every other axis (linear insertion).

Units of K_e: the paper's numbers in mm/N and deg/(N m) per admittance step T_s, applied as
K_e (F - F_ref) T / T_s every control period T. Stability: in contact the wall pins the tool,
so a set-point change moves the measured wrench at once through the arm's Cartesian stiffness
K_tcp, and the error obeys e_{k+1} = (I - K_e (T / T_s) K_tcp) e_k. The loop is stable iff the
eigenvalues of K_e (T / T_s) K_tcp lie in (0, 2), free of oscillation below 1 (`loop_gain`;
the derivation and the choice of T_s are in docs/controller.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from screwbench.control.motion_term import MotionTerm


@dataclass(frozen=True, kw_only=True)
class AdmittanceGains:
    """Eq. 41 in SI, per admittance step T_s (see `per_period` for one control period).

    Attributes:
        stiffness: K_e diagonal (m/N x3, rad/(N m) x3).
        damping: B_e diagonal (K_e units times s).
        reference_wrench: F_ref (N x3, N m x3), tool frame.
        period_s: control period T.
        insertion_speed_m_s: v_a, the cap on |Delta z| / T.
        step_s: the admittance step T_s that K_e refers to: each control period applies
            K_e (F - F_ref) T / T_s, i.e. K_e / T_s is a velocity admittance.
    """

    stiffness: np.ndarray
    damping: np.ndarray
    reference_wrench: np.ndarray
    period_s: float
    insertion_speed_m_s: float
    step_s: float

    @property
    def per_period(self) -> np.ndarray:
        """K_e T / T_s: the compliance applied each control period (m/N, rad/(N m))."""
        return self.stiffness * (self.period_s / self.step_s)

    @property
    def position_controlled(self) -> bool:
        """K_e = 0: the tool follows the programmed trajectory (the interference fit's control)."""
        return not np.any(self.stiffness)


class InsertionController:
    """Eq. 41 as a per-period increment of the tool pose; `rotation` (a strategy's term, e.g.
    Eq. 42) replaces Delta theta_z when given."""

    def __init__(self, gains: AdmittanceGains, rotation: MotionTerm | None = None) -> None:
        self.gains = gains
        self.rotation = rotation
        self.previous_error: list[float] | None = None
        self.per_period = gains.per_period
        self.has_damping = bool(np.any(gains.damping))
        # Plain floats of the gains for `step_floats`.
        self._per_period = self.per_period.tolist()
        self._reference = gains.reference_wrench.tolist()
        self._damping = gains.damping.tolist()
        self._axial_m = gains.insertion_speed_m_s * gains.period_s  # v_a T

    def step(self, wrench_tool: np.ndarray, dz_m: float) -> np.ndarray:
        """Delta P (dx, dy, dz in m; dthx, dthy, dthz in rad), tool frame.

        Args:
            wrench_tool: environment's wrench on the peg at the tool point (N, N m).
            dz_m: the axial increment the rotation term turns by (Eq. 42's dz_i).
        """
        return np.array(self.step_floats(np.asarray(wrench_tool, dtype=float).tolist(), dz_m))

    def step_floats(self, wrench_tool: list[float], dz_m: float) -> list[float]:
        """`step` on plain floats (a list of 6 in, a list of 6 out): the controller's one
        implementation of Eq. 41 (`step` wraps it for arrays). It runs every control period,
        where a numpy call on a 6-vector costs more than its arithmetic;
        tests/test_float_paths.py checks it against numpy."""
        ref, k = self._reference, self._per_period
        error = [wrench_tool[i] - ref[i] for i in range(6)]
        delta = [k[i] * error[i] for i in range(6)]  # K_e (F - F_ref) T / T_s
        if self.has_damping:  # + B_e (dF/dt) T / T_s, dF/dt from the last two periods
            if (previous := self.previous_error) is not None:
                b, step_s = self._damping, self.gains.step_s
                delta = [delta[i] + b[i] * (error[i] - previous[i]) / step_s for i in range(6)]
            self.previous_error = error
        # Axial: v_a is imposed, Eq. 41 only bounds the push (F_z below F_ref pulls back).
        delta[2] = self._axial_m + min(delta[2], 0.0)
        if self.rotation is not None:
            delta[5] = self.rotation.rotation(dz_m)
        return delta


def loop_gain(gains: AdmittanceGains, stiffness_tool: np.ndarray) -> np.ndarray:
    """Eigenvalues of (K_e T / T_s) K_tcp (real, >= 0): stable iff all < 2, monotone if < 1."""
    root = np.sqrt(gains.per_period)
    return np.sort(np.linalg.eigvalsh(root[:, None] * stiffness_tool * root[None, :]))
