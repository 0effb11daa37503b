"""When a run is outside the model's validity: the checks, their thresholds and their words.

- Loop gain (docs/controller.md): the pinned-tool error obeys e_{k+1} = (I - K_e T/T_s K_tcp) e_k,
  monotone for eigenvalues below 1, oscillating from 1, unstable from 2. At >= 1 the run is
  valid with a warning; at >= 2 it is refused before anything is simulated (`check_loop_gain`).
- Penetration: the contact model is built for micrometre penetration (docs/contact_model.md):
  the Hertz contact of the peg on a wall settles at 0.6-1.0 um under a sliding run's loads, at
  2 um under the 110 N a wedge's point carries (F / k_n at 58 N/um). The limit derives from that
  converged contact, not from the clearance: `PENETRATION_LIMIT_M` (3.5 um), its equilibrium
  under 200 N on one point (`cell.error_control.LIMIT_M`; the step's error control refines
  from 2 um). A contact deeper than that at rest under its load (a wedge's, which can exceed
  the push many times over) is the converged contact at that load; the error control tells
  one from a contact the step did not resolve (`cell.error_control`, "settled"), and the run
  says so in a warning. A run whose error control could not bring a period within the limit
  at its finest step, or without error control whose contact went deeper anywhere, or whose
  contact in the summary window did, did not resolve its contact (or left the load range the
  window's ratios are scored in): the run is invalid and its outcome (jammed, inserted,
  stopped) is not a result, in the window or not (measured at a
  uniform 0.5 ms step: 20-676 um in 44 of the jam study's 450 runs, a sliding contact lifting
  for a step and the pressed peg landing deep; at a tight fit, a stall at 7.6 um that a finer
  step inserts, issue 36).
- Contact in the summary window: a ratio of window means is physics only if there was contact.
  With Gaussian sensor noise of sigma per force axis and no contact, |F| of a sample follows a
  chi distribution with 3 degrees of freedom: mean 1.596 sigma, standard deviation 0.673 sigma.
  The window shows contact when its mean |F| exceeds that mean by 5 standard errors
  (0.673 sigma / sqrt(n) each), plus what the sensor's per-run bias and drift can show on
  their own (a vector of per-axis sd s = sqrt(bias_sd^2 + (drift_sd t)^2) at the window's end:
  |b| stays below 4.0 s, the chi-3 99.9 % point), and at least `CONTACT_FLOOR_N` (the
  noise-free case: the tare residual of a free peg is below 0.02 N, docs/controller.md).
  Below, the run is invalid for ratios.
- Axial force in the window: a ratio of F_z means needs an F_z the sensor resolves. A window
  whose |mean F_z| is within what the bias and drift (4.03 s, as above) plus the noise's
  standard error (5 sigma / sqrt(n)) show alone is invalid for ratios, even with lateral
  contact (measured in the robustness benchmark: draws with 0.01-0.1 N of linear F_z gave
  R'_Fz of -120 to +200 %).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from screwbench.cell.error_control import LIMIT_M
from screwbench.errors import ConfigError
from screwbench.sim.summary import InsertionSummary

LOOP_GAIN_WARN = 1.0
LOOP_GAIN_REFUSE = 2.0
PENETRATION_LIMIT_M = LIMIT_M  # 3.5 um: what the step's error control cannot resolve
CONTACT_FLOOR_N = 0.05
_CHI3_MEAN, _CHI3_SD = 2.0 * math.sqrt(2.0 / math.pi), math.sqrt(3.0 - 8.0 / math.pi)
_CHI3_999 = 4.0331  # 99.9 % point of the chi distribution with 3 degrees of freedom


class UnstableLoopError(ConfigError):
    """The admittance loop gain is >= 2: the run would be unstable (nothing was simulated)."""


def check_loop_gain(gain_max: float, speed_mm_s: float, step: str) -> None:
    """Raise `UnstableLoopError` at a loop gain >= 2 (refuse to run).

    Args:
        gain_max: the largest eigenvalue of K_e T / T_s K_tcp (`control.loop_gain`).
        speed_mm_s: the insertion speed v_a, which the gain grows with.
        step: the admittance step as the scenario sets it (e.g. "admittance_step_mm = 0.5").
    """
    if gain_max >= LOOP_GAIN_REFUSE:
        raise UnstableLoopError(
            "controller.insertion_speed_mm_s",
            f"the admittance loop gain would be {gain_max:.3g} (>= {LOOP_GAIN_REFUSE:g}: "
            f"unstable, docs/controller.md) at {speed_mm_s:g} mm/s with controller.{step}; "
            "lower the insertion speed or raise the admittance step",
        )


def penetration_limit_m() -> float:
    """The deepest penetration a valid run may have anywhere: 3.5 um, from the converged contact
    (module docstring); the clearance does not set it."""
    return PENETRATION_LIMIT_M


def contact_threshold_n(
    force_noise_std_n: float, samples: int, systematic_sd_n: float = 0.0
) -> float:
    """The window mean |F| above which the window shows contact (module docstring).

    Args:
        force_noise_std_n: white noise sigma per force axis.
        samples: samples in the window.
        systematic_sd_n: sd per axis of what does not average out (bias, drift).
    """
    if samples <= 0:
        return math.inf
    sigma = force_noise_std_n
    noise = sigma * (_CHI3_MEAN + 5.0 * _CHI3_SD / math.sqrt(samples))
    return max(noise + _CHI3_999 * systematic_sd_n, CONTACT_FLOOR_N)


PASS_THROUGH = "contact passed through"  # the start of the reason (`passed_through`)


NO_CONTACT = "no contact in the summary window"  # the start of that reason


def outside_the_model(invalid_reasons: Sequence[str]) -> list[str]:
    """The reasons of a run's (`RunSummary.invalid_reasons`) that put its physics outside the
    model's validity (a penetration past its limit, a contact passed through), apart from those
    that only refuse it a ratio (no contact in the window, an axial force the sensor can not
    resolve)."""
    return [
        r for r in invalid_reasons if r.startswith("penetration ") or r.startswith(PASS_THROUGH)
    ]


def passed_through(invalid_reasons: Sequence[str]) -> bool:
    """Whether a run's invalid reasons say the contact passed through
    (`penetration_limit_m`)."""
    return any(r.startswith(PASS_THROUGH) for r in invalid_reasons)


def insertion_validity(
    summary: InsertionSummary,
    *,
    radial_clearance_m: float | None,
    force_noise_std_n: float,
    systematic_sd_n: float = 0.0,
) -> tuple[list[str], list[str]]:
    """(warnings, invalid reasons) of an insertion's summary.

    Args:
        summary: the run's summary (`sim.summary.summarize_insertion`, with its refinement).
        radial_clearance_m: the clearance the penetration is measured against (None: the fit
            has none, e.g. an interference fit).
        force_noise_std_n: the sensor's force noise sigma per axis.
        systematic_sd_n: sd per force axis of the sensor's bias and drift at the window's end.
    """
    warnings: list[str] = []
    invalid: list[str] = []
    gain = summary.loop_gain_max or 0.0
    if gain >= LOOP_GAIN_WARN:
        warnings.append(
            f"admittance loop gain {gain:.3g} >= {LOOP_GAIN_WARN:g}: the loop overshoots "
            "(docs/controller.md)"
        )
    limit_um = 1e6 * penetration_limit_m()
    pen_um = 1e3 * summary.max_penetration_mm
    refinement = summary.refinement
    unresolved = 0 if refinement is None else refinement.unresolved_periods
    loaded = 0 if refinement is None else refinement.loaded_periods
    # Under error control a contact deeper than the limit is the control's to judge: at rest
    # under its load it is converged (`loaded_periods`), else it is unresolved. A depth it did
    # not judge (no error control, or neither count) is not a result.
    unjudged = pen_um > limit_um and not (unresolved or loaded)
    where = summary.max_penetration_depth_mm
    at = f" at depth {where:.2f} mm" if where is not None else ""
    rigid = radial_clearance_m is not None and radial_clearance_m > 0  # (not a rubber's patches)
    window_um = 1e3 * (summary.max_penetration_window_mm or 0.0)
    if rigid and window_um > limit_um:
        invalid.append(
            f"penetration {window_um:.3g} um in the window > {limit_um:.3g} um (the converged "
            "contact's limit, docs/contact_model.md)"
        )
    elif unresolved or (rigid and unjudged):
        why = (
            f"the step's error control left {unresolved} control periods deeper than "
            f"{limit_um:.3g} um at its finest step"
            if unresolved
            else f"more than the converged contact's {limit_um:.3g} um"
        )
        invalid.append(
            f"{PASS_THROUGH}: the peg went {pen_um:.3g} um into a wall{at}, {why} (the step "
            "did not resolve the contact: keep run.error_control on, or refine "
            "run.timestep_ms, docs/robustness.md); its outcome is not a result"
        )
    elif rigid and loaded:
        warnings.append(
            f"a wedge's load: the peg's contacts sat up to {pen_um:.3g} um deep{at}, at rest "
            f"under their load in {loaded} control periods (beyond the "
            f"{limit_um:.3g} um of 200 N on one point; their depth is F_n / k_n, which the "
            "Hertz stiffness linearised at 30 N overstates there, docs/contact_model.md)"
        )
    force = summary.mean_abs_force_window_n
    if force is not None:  # (a run that never reached the window has no window means at all)
        threshold = contact_threshold_n(force_noise_std_n, summary.window_samples, systematic_sd_n)
        if force < threshold:
            invalid.append(
                f"{NO_CONTACT}: mean |F| {force:.3g} N is below "
                f"{threshold:.3g} N, what the sensor's noise, bias and drift show alone"
            )
    fz = summary.mean_fz_window_n
    samples = summary.window_samples
    if fz is not None and samples > 0 and not invalid:
        resolved = _CHI3_999 * systematic_sd_n + 5.0 * force_noise_std_n / math.sqrt(samples)
        if abs(fz) < resolved:
            invalid.append(
                f"axial force in the summary window {fz:.3g} N is within what the sensor's "
                f"bias, drift and noise show alone ({resolved:.3g} N): no ratio of F_z"
            )
    return warnings, invalid
