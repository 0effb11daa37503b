"""The contact model of the peg's pairs (`ContactConfig`): the normal stiffness from contact
mechanics (`cell.hertz`: Hertz's elliptical contact of the peg's edge on the bore, aluminium
6061-T6), MuJoCo's solver numbers (numerical devices, each a scenario key under `cell.contact`),
and the per-pair friction that puts a turned surface's anisotropy along its lay
(`pair_friction`).

How a stiffness in N/m becomes MuJoCo's soft contact (MuJoCo's engine_core_constraint.c,
`mj_makeImpedance`, measured in MuJoCo 4.1): with solref (tau, zeta) and a constant impedance d
(solimp d0 = dmax = d), a contact point's static stiffness is F / r = m / ((1 - d) tau^2 zeta^2),
m being the peg's mass as the constraint's regulariser sees it: 1 / `body_invweight0` (with
mass scaling the armature counts) over the discrete integrator's row factor at the step
(`cell.row_factor`: MuJoCo scales the regulariser by it, and the contact would otherwise carry
4.6 times Hertz's stiffness at 0.5 ms, 1.27 times at 0.125 ms). `physical_impedance` solves
that for d, so that the static stiffness is the physical one whatever the inertia, the step and
the time constant (the numerical device: how fast the contact responds, at least 2 timesteps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from screwbench.units import check_bounds, param

Solimp = tuple[float, float, float, float, float]
NoslipMode = Literal["primal", "dual"]
# Every component of an impedance within (0, 100] (`validate_solimp` checks each one's own
# range: d0, dwidth and mid in (0, 1), width > 0, power >= 1).
SOLIMP_MAX = 100.0


@dataclass(frozen=True, kw_only=True)
class ContactConfig:
    """Contact model of the peg/hole pairs (explicit MuJoCo pairs; docs/contact_model.md).

    Physical (the normal stiffness, `normal_stiffness_n_m`):
        youngs_modulus_pa, poisson_ratio: of peg and hole (aluminium 6061-T6: 68.9 GPa, 0.33,
            the Aluminum Association's data sheet values).
        reference_load_n: the load per contact at which Hertz's stiffness (which grows as
            F^(1/3)) is taken: chosen, the two-point contact of Table 5's window carries about
            |F_z| / (2 mu) = 37 N each; over 15-60 N the stiffness is within -21/+26 %.
        stiffness_n_m: a contact point's normal stiffness; None: Hertz's at the reference
            load (`hertz.hertz_contact`).

    Numerical devices:
        timeconst_s: normal solref time constant; None means 2 timesteps, the fastest MuJoCo
            accepts.
        dampratio: normal solref damping ratio.
        solimp: None: a constant impedance d from the stiffness (module docstring); a
            MuJoCo impedance (d0, dwidth, width, midpoint, power) instead: the contact of the
            earlier versions, (0.5, 0.999, 1 um, 0.5, 2), whose stiffness depends on the mass.
        friction_timeconst_s: solref time constant of the friction rows (MuJoCo's friction
            decelerates a slip at the reference rate 2 / tau_f).
        impratio: friction-to-normal impedance ratio.
        noslip_iterations: MuJoCo's noslip: the friction rows solved without regularisation,
            so that a friction that holds a load sticks instead of creeping (0: off). In the
            primal mode the passes of the main solver (1 by default), in the dual mode the PGS
            sweeps after it. Without it the regularised friction is a damper below
            saturation: a held peg creeps at a speed that grows as the contact's time constant
            shrinks (tests/cell/test_friction_probe.py), and a peg wedged under the 100 N push
            creeps through a jam at a fine step (docs/robustness.md): a jam would be a
            property of the step, not of the friction.
        noslip_mode: "primal" (MuJoCo's `mjENBL_PRIMALNOSLIP`, 4.2: inside the Newton solver,
            the normal forces solved together with the friction; 1.13x the cost of a run
            without noslip on Table 5's seed 11) or "dual" (the PGS pass after the main solver,
            1.20x).
        margin_m: contact margin (0: contacts act on touch).
        native_ccd: MuJoCo's native convex collision (GJK/EPA) for the mesh and cylinder pairs;
            False: libccd's MPR (its contacts differ a little; on 13 of 20 jam-study draws
            whose chamfer crossing passes through at a uniform 0.5 ms step it does not:
            docs/jamming.md).
    """

    youngs_modulus_pa: float = param(68.9, "GPa", gt=0, le=1200)
    poisson_ratio: float = param(0.33, gt=0, lt=0.5)
    reference_load_n: float = param(30.0, "N", gt=0, le=1e4)
    stiffness_n_m: float | None = param(None, "N/m", gt=0, le=1e12)
    timeconst_s: float | None = param(None, "ms", gt=0, le=1000)
    dampratio: float = param(1.0, gt=0, le=100)
    solimp: Solimp | None = param(None, gt=0, le=SOLIMP_MAX)
    friction_timeconst_s: float = param(5.0, "ms", gt=0, le=1000)
    impratio: float = param(10.0, gt=0, le=1e4)
    noslip_iterations: int = param(1, ge=0, le=1000)
    noslip_mode: NoslipMode = param("primal")
    margin_m: float = param(0.0, "mm", ge=0, le=10)
    native_ccd: bool = param(True)

    def validate(self, prefix: str = "cell.contact") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        check_bounds(self, prefix)
        if self.solimp is not None:
            validate_solimp(self.solimp, f"{prefix}.solimp")

    def normal_stiffness_n_m(self, r_small_m: float, r_large_m: float) -> float:
        """A contact point's normal stiffness: `stiffness_n_m`, or Hertz's at the reference
        load for relative principal radii `r_small_m`, `r_large_m` (`hertz.hertz_contact`)."""
        if self.stiffness_n_m is not None:
            return self.stiffness_n_m
        from screwbench.cell.hertz import hertz_contact

        return hertz_contact(
            self.reference_load_n,
            r_small_m,
            r_large_m,
            self.youngs_modulus_pa,
            self.poisson_ratio,
        ).k_normal

    def physical_impedance(
        self, radii_m: tuple[float, float], mass_kg: float, timestep_s: float
    ) -> tuple[tuple[float, ...], tuple[float, float]]:
        """(solimp, solref) of a contact point of the constraint mass `mass_kg` (module
        docstring): the contact responds with the time constant tau (`timeconst_s`, default 2
        timesteps: a numerical device), K = 1 / tau^2; the impedance ramps from
        `TOUCH_IMPEDANCE` at touch to d_ref at Hertz's approach under the reference load and
        stays there, d_ref solving (1 - d) / d^2 = m K / k_n so that the static stiffness
        F / r = m d^2 K / (1 - d) is the physical k_n (`normal_stiffness_n_m`)."""
        from screwbench.cell.hertz import hertz_contact

        k_n = self.normal_stiffness_n_m(*radii_m)
        if self.stiffness_n_m is None:
            c = hertz_contact(self.reference_load_n, *radii_m, self.youngs_modulus_pa,
                              self.poisson_ratio)  # fmt: skip
            width = c.delta
        else:
            width = self.reference_load_n / k_n
        tau = self.timeconst_s or 2.0 * timestep_s
        K = 1.0 / tau**2
        q = mass_kg * K / k_n  # (1 - d) / d^2 = q
        d_ref = (math.sqrt(1.0 + 4.0 * q) - 1.0) / (2.0 * q)
        d0 = min(TOUCH_IMPEDANCE, d_ref)
        # direct form: K = k / dmax^2, B = b / dmax (MuJoCo's mj_makeImpedance)
        k, b = K * d_ref**2, 2.0 * self.dampratio / tau * d_ref
        return (d0, d_ref, width, 0.5, 2.0), (-k, -b)


TOUCH_IMPEDANCE = 0.5  # d at touch: a soft start absorbs the lift of sliding contacts


def validate_solimp(solimp: Solimp, key: str) -> None:
    """Raise `ConfigError` unless `solimp` is a MuJoCo impedance (d0, dwidth, width, mid, power)."""
    from screwbench.errors import ConfigError

    d0, dw, width, mid, power = solimp
    if not (0 < d0 < 1 and 0 < dw < 1 and width > 0 and 0 < mid < 1 and power >= 1):
        raise ConfigError(key, f"invalid impedance {list(solimp)}")


def pair_friction(
    mu: float,
    anisotropy: float,
    normal_world: np.ndarray | None,
    lay_world: np.ndarray | None,
) -> list[float]:
    """A pair's friction (MuJoCo's five coefficients) with mu * anisotropy along the lay.

    MuJoCo builds the frame of a contact from its normal n alone (`mju_makeFrame`,
    engine_util_spatial.c): the first tangent is world y made orthogonal to n when
    |n_y| < 0.5, otherwise world z made orthogonal to n. On a vertical bore that is the
    circumferential direction on some facets and the axial one on others, so the order of
    the two coefficients is chosen per pair from the normal its contacts will have. Under
    sliding the friction then follows the orthotropic law f_t / f_a = anisotropy^2 v_t / v_a.

    Args:
        mu: the friction coefficient across the lay.
        anisotropy: mu along the lay over mu across it (1: isotropic).
        normal_world: the contact normal the pair's geoms meet with (either sign), or None
            for a surface without a lay (isotropic).
        lay_world: the direction of the lay at that contact.
    """
    a = anisotropy
    if a == 1.0 or normal_world is None or lay_world is None:
        return [mu, mu, 0.0, 0.0, 0.0]
    n = normal_world / np.linalg.norm(normal_world)
    t1 = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.5 else np.array([0.0, 0.0, 1.0])
    t1 = t1 - (t1 @ n) * n
    along_lay = abs(t1 @ lay_world) / (np.linalg.norm(t1) * np.linalg.norm(lay_world))
    first, second = (mu * a, mu) if along_lay >= math.sqrt(0.5) else (mu, mu * a)
    return [first, second, 0.0, 0.0, 0.0]
