"""The lumped elastic interface of an interference fit (`ElasticBore`, Eq. 33-39): the rubber
peg's modulus and the rings of spring-backed contact patches that carry its pressure
(`screwbench.cell.fixtures` builds them; the derivation is in its module docstring)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from screwbench import theory
from screwbench.cell.config import FixtureSection
from screwbench.cell.contact import SOLIMP_MAX, ContactConfig, Solimp, validate_solimp
from screwbench.errors import ConfigError
from screwbench.units import check_bounds, param


@dataclass(frozen=True, kw_only=True)
class ElasticBore(FixtureSection):
    """The lumped elastic interface of an interference fit.

    Attributes:
        shore_a: the rubber's hardness; its modulus is Gent's conversion of it unless
            `youngs_modulus_pa` is given (the conversion holds for 20-80).
        youngs_modulus_pa: E_p of the peg material (None: from `shore_a`; 65 Shore A gives
            4.43 MPa).
        poisson_ratio: nu_p (rubber: 0.49).
        ring_pitch_m: axial spacing of the patch rings.
        patches_per_ring: patches around the bore.
        patch_radius_m: radius of the patch spheres.
        patch_mass_kg: numerical mass of one patch (the rubber's own under a patch is ~30 mg).
            MuJoCo's elliptic soft cone pushes a sliding contact apart by a shift that grows
            with the constraint's mass times the slip speed over its load (docs/contact_model.md,
            findings 1-2): with 0.3 kg the ~1 N patches of a straight peg sliding at 8.2 mm/s
            (r/h 4 at 2 mm/s) chattered off it (normal load 4-231 N, f_a 19 % of Eq. 35); with
            0.01 kg the peg's normal load still scattered 0.7-1.1 % about its trend, with
            0.003 kg 0.1-0.3 %. Refined toward the rubber's mass in
            `benchmarks/table4_sensitivity.py` (case `patch_1g`).
        damping_ratio: damping of each patch's spring-mass.
        contact_stiffness_n_m: static normal stiffness of a peg/patch contact (numerical: the
            patch spring is the rubber). Chosen 5e5 N/m, 110 times the patch spring (~1.6 um
            under a patch's ~0.7 N): 2.5e5 moves R_h by at most 0.3 pp; from 2e6 the patches chatter
            (a stiffer contact has less penetration to absorb the soft cone's lift), so rigid is
            not a limit MuJoCo reaches. The contact keeps it as the time step and the masses
            change (`patch_impedance`; measured 4.1 / 4.6e5 N/m at 0.5 / 0.125 ms: the
            ~0.7 N patches sit on the touch ramp, and MuJoCo's diagonal approximation of these
            contacts is ~2x the bodies' `body_invweight0` sum, so the nominal value is met to
            ~20 %, not exactly): a MuJoCo impedance fixed in metres (the earlier
            `solimp` ramp over 10 um) put the patches' equilibrium penetration, which scales
            as dt^2, on a different part of the ramp at each step, and below 0.25 ms the
            friction no longer saturated (the taper's linear f_a / N 0.558 at 0.5 and 0.25 ms,
            0.518 at 0.125, 0.415 at 0.0625).
        solimp: an explicit MuJoCo impedance for those contacts instead (None: the stiffness).
    """

    shore_a: float = param(65.0, ge=0, le=100)  # (the Shore A scale)
    youngs_modulus_pa: float | None = param(None, "MPa", gt=0, le=1e4)
    poisson_ratio: float = param(0.49, ge=0, lt=0.5)
    ring_pitch_m: float = param(1.0, "mm", gt=0, le=100)
    patches_per_ring: int = param(12, ge=6, le=256)
    patch_radius_m: float = param(2.0, "mm", gt=0, le=100)
    patch_mass_kg: float = param(0.003, gt=0, le=10)
    damping_ratio: float = param(1.0, ge=0, le=100)
    contact_stiffness_n_m: float = param(5e5, "N/m", gt=0, le=1e12)
    solimp: Solimp | None = param(None, gt=0, le=SOLIMP_MAX)

    def validate(self, prefix: str = "cell.elastic") -> None:
        """Raise `ConfigError` naming the first invalid field."""
        if self.youngs_modulus_pa is None and not 20 <= self.shore_a <= 80:
            raise ConfigError(
                f"{prefix}.shore_a",
                f"the Shore A -> E conversion holds for 20-80, got {self.shore_a}",
            )
        check_bounds(self, prefix)
        if self.solimp is not None:
            validate_solimp(self.solimp, f"{prefix}.solimp")

    @property
    def modulus_pa(self) -> float:
        """E_p: `youngs_modulus_pa`, or Gent's conversion of `shore_a`."""
        if self.youngs_modulus_pa is not None:
            return self.youngs_modulus_pa
        return theory.shore_a_to_youngs_modulus(self.shore_a)

    @property
    def effective_modulus_pa(self) -> float:
        """E_e = E_p / (1 - nu_p) (Eq. 38)."""
        return self.modulus_pa / (1.0 - self.poisson_ratio)

    @property
    def patch_stiffness_n_m(self) -> float:
        """Radial stiffness of one patch, K = 2 pi E_e pitch / n (Eq. 33, 38)."""
        return 2.0 * math.pi * self.effective_modulus_pa * self.ring_pitch_m / self.patches_per_ring


# The impedance the peg/patch pairs are compiled with; `set_patch_impedance` replaces it.
PATCH_SOLIMP = (0.9, 0.9, 2e-3, 0.5, 2.0)
PATCH_LOAD_N = 1.0  # a patch's load, about: the touch ramp ends at its penetration


def patch_impedance(
    bore: ElasticBore, contact: ContactConfig, mass_kg: float, timestep_s: float
) -> tuple[tuple[float, ...], tuple[float, float]]:
    """(solimp, solref) of a peg/patch contact of constraint mass `mass_kg`: the contact
    model's constant-impedance form (`ContactConfig.physical_impedance`) with the bore's
    `contact_stiffness_n_m`, ramping in from d = 0.5 at touch over the penetration of
    `PATCH_LOAD_N` (for the bare mass: the discrete integrator's row factor, which the peg's
    pairs are solved for, `cell.row_factor`, is not applied here)."""
    stiff = dataclasses.replace(
        contact, stiffness_n_m=bore.contact_stiffness_n_m, reference_load_n=PATCH_LOAD_N
    )
    return stiff.physical_impedance((1.0, 1.0), mass_kg, timestep_s)


def set_patch_impedance(model: mujoco.MjModel, bore: ElasticBore, contact: ContactConfig) -> None:
    """Give every pair compiled with `PATCH_SOLIMP` its `patch_impedance`, for the constraint
    mass of its two bodies taken as 1 / the sum of their translational `body_invweight0`
    (MuJoCo's own diagonal for these contacts is ~2x smaller: `ElasticBore`'s
    `contact_stiffness_n_m` says what that does)."""
    rows = np.flatnonzero(np.all(np.isclose(model.pair_solimp, PATCH_SOLIMP), axis=1))
    for row in rows:
        bodies = model.geom_bodyid[[model.pair_geom1[row], model.pair_geom2[row]]]
        mass = 1.0 / float(np.sum(model.body_invweight0[bodies, 0]))
        solimp, solref = patch_impedance(bore, contact, mass, model.opt.timestep)
        model.pair_solimp[row] = solimp
        model.pair_solref[row] = solref
