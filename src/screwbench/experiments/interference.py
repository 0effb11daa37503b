"""Interference-fit results (Eq. 33-39, Tables 3-4): f_a, M_t and h'_W of a run, and theory.

The run itself is the insertion loop (`screwbench.sim.insertion`) under position control
(K_e = 0: the tool follows v_a, Eq. 42 turns it) into the elastic bore of
`screwbench.cell.fixtures`; the screw's pitch refers to the bore's radius (Eq. 39:
h_W = r_h^2 / h). What this module adds:

- `summarize`: f_a = -F_z and M_t = |M_z| at the end of the stroke: a straight line through
  the samples of the last reciprocation cycle (two motion steps; the same depth span for a
  linear run), evaluated one motion step before the target depth, the samples taken from the
  steady end of each complete stroke (`_stroke_ends`: a stroke cut by the cycle's start or by
  the run's end is left out; the cycle holds one or two). At each Eq. 42 reversal the spin
  stops, the whole friction turns axial for ~50 ms (the peak is reported as `fa_peak_n`), the
  position servo lags axially and catches up over ~0.2 s with a twist flatter than r/h; the
  paper's Table 4 takes the peaks of F_z and M_z, to stand clear of the fluctuation: that
  reading is `fa_peak_n`, `mt_peak_nm` and `h_w_peaks_mm` over the same cycle (a maximum of
  the reversal's spike, it moves with the time step; the steady one does not, and is the one
  the scorecard scores). `windup_deg` is
  the twist 2 M_t / k_t that each reversal undoes in the springs (sensor, grasp, and the rubber
  body with `rubber_free_length_mm`) before the interface turns back, beside the tool's
  `stroke_deg`. `normal_scatter` is the peg's normal load about its trend in depth over the
  same cycle: the bore's patches chattering off the peg (MuJoCo's soft cone lifting sliding
  contacts) make a run invalid (`Interference.validity`).
- `theory`: the Winkler form of Eq. 35-37 for any peg profile, f_a = 2 pi mu_a E_e I and
  M_t = 2 pi mu_t E_e I r_h with I = integral of the interference delta(z) over the engaged
  length. A straight peg of interference delta0 engaged over l gives I = delta0 l: Eq. 35-36
  exactly. The capsule's rounded nose adds a closed-form lead-in, the taper a triangle and a
  wedge term: the closed forms are `screwbench.theory` (`interference_area`,
  `winkler_wrench`); `theory_wrench` applies them to a scenario.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from screwbench import theory
from screwbench.cell import CellConfig, ElasticBore
from screwbench.cell.fixtures import ElasticBoreFixture
from screwbench.cell.tool import tool_spring
from screwbench.errors import ConfigError
from screwbench.experiments import insertion_setup
from screwbench.experiments.base import Experiment, Progress, summary_number
from screwbench.experiments.clearance import Clearance
from screwbench.experiments.insertion_setup import run_insertion_scenario
from screwbench.json_types import JsonValue, as_optional_float
from screwbench.scenario.model import ExperimentSection, Scenario
from screwbench.sim.result import CONTACT_NORMAL, DEPTH, DTHZ, FZ, MZ, RunResult
from screwbench.sim.summary import RunSummary
from screwbench.units import check_bounds, param


@dataclass(frozen=True, kw_only=True)
class InterferenceSection(ExperimentSection):
    """The elastic peg of an interference fit (Eq. 33-39, Tables 3-4), the scenario section
    `interference`: the elastic bore (`cell.ElasticBore`, its keys at this level: the rubber's
    modulus from `youngs_modulus_mpa` or `shore_a` by Gent, its Poisson ratio, the patch rings)
    and the peg's taper and density. `taper_top_diameter_mm` makes the peg a cone from
    `cell.peg_diameter_mm` at the tip to that diameter over `taper_length_mm` (the paper's
    29-34 mm peg); null: a straight peg.

    `rubber_free_length_mm` makes the rubber between its holder and the bore an elastic body in
    tension and in torsion (`rubber_body_compliance`: E A and G J of the free length above the
    mouth and of the engaged length, loaded as the friction loads them), in series with the
    grasp; null: the peg's body is rigid (a rubber skin on a rigid core). The paper does not say
    how its peg was built or held (docs/experiments.md, section 2: what each choice gives).

    `friction_speed_exponent` n makes the rubber's friction rate dependent,
    mu = cell.friction (v / `friction_reference_speed_mm_s`)^n at the run's nominal sliding
    speed v = v_a sqrt(1 + k^2) (`sliding_friction`; constant through a run, not followed
    through the reversals); 0: Coulomb's.
    """

    bore: ElasticBore = param(factory=ElasticBore, flat=True)
    # Bounds (file units): elastomers weigh 0.85-2.2 t/m^3 (filled ones the most); a peg of at
    # most 0.5 m across and 1 m long (the arm reaches 0.9 m; `validate` then checks the taper
    # against this peg); rubber friction master curves span 1e-6-1 m/s of sliding speed, and a
    # friction that grew faster than the speed (n > 1) would be no friction law.
    density_kg_m3: float = param(1150.0, "kg/m^3", ge=500, le=3000)
    taper_top_diameter_m: float | None = param(None, "mm", gt=0, le=500)
    taper_length_m: float = param(40.0, "mm", gt=0, le=1000)
    rubber_free_length_m: float | None = param(None, "mm", ge=0, le=1000)
    friction_speed_exponent: float = param(0.0, ge=0, le=1)
    friction_reference_speed_m_s: float = param(2.0, "mm/s", ge=1e-3, le=1000)

    def validate(self, scenario: Scenario, prefix: str) -> None:
        self.bore.validate(prefix)
        check_bounds(self, prefix)
        cell = scenario.cell
        if self.taper_top_diameter_m is not None and not (
            self.taper_top_diameter_m > cell.peg_diameter_m
            and self.taper_length_m < cell.peg_length_m
        ):
            raise ConfigError(
                f"{prefix}.taper_top_diameter_mm",
                "must exceed cell.peg_diameter_mm (the tip), over a taper_length_mm inside the peg",
            )

    def cell_presets(self) -> dict[str, JsonValue]:
        """The rubber peg: round-nosed (Eq. 35-37's lead-in is the round nose's; a taper, with
        `taper_top_diameter_mm`), isotropic (a moulded peg has no turning lay), of the
        section's density."""
        return {
            "peg_chamfer_mm": None,
            "friction_anisotropy": 1.0,
            "peg_density_kg_m3": self.density_kg_m3,
        }

    def apply_to_cell(self, cell: CellConfig, scenario: Scenario) -> CellConfig:
        """The interference fit's cell: the elastic bore, the rubber peg (`cell_presets`; its
        taper), its body's axial and torsional compliance in series with the grasp's
        (`rubber_body_compliance`), and the rubber's friction at the run's sliding speed
        (`sliding_friction`: `cell.friction` itself with the default Coulomb law)."""
        taper = None
        if self.taper_top_diameter_m is not None:
            taper = (self.taper_top_diameter_m, self.taper_length_m)
        axial_m_n, torsion_rad_nm = rubber_body_compliance(scenario)
        kx, ky, kz, krx, kry, krz = cell.tool.grip_stiffness
        grip = (kx, ky, 1.0 / (1.0 / kz + axial_m_n), krx, kry, 1.0 / (1.0 / krz + torsion_rad_nm))
        return dataclasses.replace(
            cell,
            tool=dataclasses.replace(cell.tool, grip_stiffness=grip),
            fixture=ElasticBoreFixture.name,
            fixture_section=self.bore,
            peg_taper=taper,
            friction=sliding_friction(scenario),
            # the step's error control trips at the rigid bore's converged Hertz contact (2 um);
            # the rubber's patches sink by design (their own contact, `cell.elastic`)
            error_control=None,
        )


def sliding_friction(scenario: Scenario, r_over_h: float | None = None) -> float:
    """The rubber's friction at the nominal sliding speed v = v_a sqrt(1 + k^2) (the helix of
    Eq. 42 at the bore) of the run, or of its cell at r/h `r_over_h`: cell.friction
    (v / v_ref)^n (`InterferenceSection`)."""
    fit = section_of(scenario)
    k = scenario.effective_r_over_h if r_over_h is None else r_over_h
    speed = scenario.controller.insertion_speed_m_s * math.hypot(1.0, k)
    ratio = speed / fit.friction_reference_speed_m_s
    return scenario.cell.friction * float(ratio**fit.friction_speed_exponent)


def taper_slope(scenario: Scenario) -> float:
    """dr/du of the peg's taper, its radius' rise per height (tan alpha; 0 for a straight peg)."""
    fit = section_of(scenario)
    if fit.taper_top_diameter_m is None:
        return 0.0
    return 0.5 * (fit.taper_top_diameter_m - scenario.cell.peg_diameter_m) / fit.taper_length_m


def _peg_radius(scenario: Scenario, height_m: np.ndarray) -> np.ndarray:
    """The rubber peg's free radius at `height_m` above its tool point (the taper's tip)."""
    fit = section_of(scenario)
    height = np.minimum(height_m, fit.taper_length_m)
    radius: np.ndarray = 0.5 * scenario.cell.peg_diameter_m + taper_slope(scenario) * height
    return radius


def rubber_body_compliance(scenario: Scenario, samples: int = 4001) -> tuple[float, float]:
    """(axial m/N, torsion rad/(N m)): the rubber between its holder and the bore, loaded by the
    friction at the run's depth (0, 0 without `rubber_free_length_mm`).

    The bore loads the engaged length u in [0, D] (D the run's depth, u the height above the
    tool point) in proportion to the interference delta(u) (the Winkler pressure of Eq. 33);
    the section at u carries the share W(u) = int_0^u delta / int_0^D delta of the resultant,
    all of it over the free length up to the holder at D + L_free. The work-conjugate
    compliance of a bar so loaded is

        C_t = int W(u)^2 / (G J(u)) du,   C_a = int W(u)^2 / (E A(u)) du,

    G = E / (2 (1 + nu)), J = pi r^4 / 2 and A = pi r^2 of the section's radius (the bore's
    inside it, the free radius above). A straight peg: C_t = (D / 3 + L_free) / (G J) with the
    engaged and the free J (uniform load: int_0^D (u / D)^2 du = D / 3).
    """
    fit = section_of(scenario)
    if fit.rubber_free_length_m is None:
        return 0.0, 0.0
    E, nu = fit.bore.modulus_pa, fit.bore.poisson_ratio
    G = E / (2.0 * (1.0 + nu))
    r_h, depth = 0.5 * scenario.cell.hole_diameter_m, scenario.run.depth_m
    u = np.linspace(0.0, depth + fit.rubber_free_length_m, samples)
    free = _peg_radius(scenario, u)
    inside = u <= depth
    delta = np.where(inside, np.clip(free - r_h, 0.0, None), 0.0)
    share = np.r_[0.0, np.cumsum(0.5 * (delta[1:] + delta[:-1]) * np.diff(u))]
    if share[-1] <= 0:
        return 0.0, 0.0  # not engaged at the run's depth: nothing loads the body
    W = share / share[-1]
    radius = np.where(inside, np.minimum(free, r_h), free)
    torsion = np.trapezoid(W**2 / (G * 0.5 * math.pi * radius**4), u)
    axial = np.trapezoid(W**2 / (E * math.pi * radius**2), u)
    return float(axial), float(torsion)


def interference_area(scenario: Scenario, depth_m: float) -> float:
    """Integral of delta(z) over the bore for the peg's tool point at `depth_m` (m^2):
    `theory.interference_area` of this scenario's peg (a capsule, or the section's taper)."""
    cell, fit = scenario.cell, section_of(scenario)
    r_h, r_tip = 0.5 * cell.hole_diameter_m, 0.5 * cell.peg_diameter_m
    if fit.taper_top_diameter_m is None:
        return theory.interference_area(r_tip, r_h, depth_m)
    return theory.interference_area(r_tip, r_h, depth_m, taper_slope(scenario), fit.taper_length_m)


def theory_wrench(scenario: Scenario, depth_m: float) -> tuple[float, float]:
    """(f_a, M_t) of the Winkler form of Eq. 35-37 at `depth_m` (N, N m):
    `theory.winkler_wrench` with this scenario's rubber, friction and taper."""
    fit = section_of(scenario)
    E_e = theory.effective_modulus_elastic_peg(fit.bore.modulus_pa, fit.bore.poisson_ratio)
    return theory.winkler_wrench(
        sliding_friction(scenario),
        scenario.effective_r_over_h,
        E_e,
        interference_area(scenario, depth_m),
        0.5 * scenario.cell.hole_diameter_m,
        taper_slope(scenario),
    )


def screw_radius_m(scenario: Scenario) -> float:
    """The r of the twist's pitch: the bore's radius (Eq. 39: h_W = r_h^2 / h)."""
    return 0.5 * scenario.cell.hole_diameter_m


def section_of(scenario: Scenario) -> InterferenceSection:
    """The scenario's interference section (it runs this experiment)."""
    if not isinstance(scenario.section, InterferenceSection):
        raise TypeError(f"{scenario.name} does not run the interference fit")  # a bug
    return scenario.section


def _stroke_ends(dtheta: np.ndarray, keep: float = 0.4) -> np.ndarray:
    """Mask of the last `keep` of every complete stroke (a run of constant sign of the Eq. 42
    term `dtheta`) in the series: the first and the last runs are cut by the series' ends (a
    stroke begun before it, or stopped by its end) and are left out, as are runs of zero."""
    sign = np.sign(dtheta)
    mask = np.zeros(len(sign), dtype=bool)
    edges = np.flatnonzero(np.diff(sign) != 0) + 1
    bounds = np.r_[0, edges, len(sign)]
    for a, b in zip(bounds[1:-2], bounds[2:-1], strict=True):
        if sign[a] != 0:
            mask[b - max(1, int(round(keep * (b - a)))) : b] = True
    return mask


def _window_stroke_ends(dtheta: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """`_stroke_ends` of the strokes wholly inside the window `rows` (indices into `dtheta`,
    the whole run's): the series is read one sample beyond the window on each side, so that a
    stroke that starts or ends exactly at the window's edge counts as complete and one that
    runs past it does not."""
    lo, hi = max(int(rows[0]) - 1, 0), min(int(rows[-1]) + 2, len(dtheta))
    mask: np.ndarray = _stroke_ends(dtheta[lo:hi])[rows - lo]
    return mask


def _line_at(x: np.ndarray, y: np.ndarray, at: float) -> float:
    """The least-squares line through (x, y) evaluated at `at` (the mean if x is constant)."""
    if np.ptp(x) < 1e-9:
        return float(np.mean(y))
    slope, intercept = np.polyfit(x, y, 1)
    return float(slope * at + intercept)


def measured_at(scenario: Scenario, table: np.ndarray, depth_m: float) -> tuple[float, float]:
    """(f_a, M_t) of a run at `depth_m`: a line through the steady samples of the reciprocation
    cycle (two motion steps) centred there, from its complete strokes only.

    Raises:
        ValueError: the run never reached the cycle, or the cycle holds no complete stroke.
    """
    span = 2.0 * scenario.controller.motion_step_m
    depth = table[:, DEPTH] * 1e-3
    rows = np.flatnonzero(np.abs(depth - depth_m) <= 0.5 * span)
    if len(rows) == 0:
        raise ValueError(f"the run never reached {depth_m * 1e3:g} mm")
    if scenario.effective_r_over_h > 0:  # a reciprocating stroke: its complete strokes' ends
        steady = _window_stroke_ends(table[:, DTHZ], rows)
        if not steady.any():
            raise ValueError(
                f"no complete stroke around {depth_m * 1e3:g} mm (the window holds "
                f"{span * 1e3:g} mm, two motion steps)"
            )
        rows = rows[steady]
    fa = _line_at(depth[rows], -table[rows, FZ], depth_m)
    mt = _line_at(depth[rows], np.abs(table[rows, MZ]), depth_m)
    return fa, mt


# Of the mean: healthy runs scatter 0.1-0.3 % (10 g patches: 0.7-1.1 %); at 1.4-1.5 % chattering
# patches had moved M_t by 2-6 %, at 4-6 % f_a by up to 27 % (docs/experiments.md, section 2).
NORMAL_SCATTER_LIMIT = 0.01


def normal_scatter(depth_m: np.ndarray, normal_n: np.ndarray) -> float:
    """The RMS of the peg's summed contact normal force about its trend in depth (a parabola:
    a taper's load grows as the square of its engaged interference), over its mean: the
    interference's load is quasi-static, so what scatters about the trend is the patches
    bouncing off the peg."""
    if len(normal_n) < 4 or np.mean(normal_n) <= 0:
        return 0.0
    residual = normal_n - np.polyval(np.polyfit(depth_m, normal_n, 2), depth_m)
    return float(np.sqrt(np.mean(residual**2)) / np.mean(normal_n))


def summarize(scenario: Scenario, table: np.ndarray) -> dict[str, Any]:
    """The interference fields of summary.json (module docstring), from a run's table."""
    depth = table[:, DEPTH] * 1e-3
    if len(depth) == 0 or depth.max() < scenario.run.depth_m:
        return {"fa_n": None, "mt_nm": None, "h_w_mm": None, "h_w_peaks_mm": None}
    # One depth for every strategy (f_a of a taper grows ~25 %/mm): the last full cycle's.
    span = 2.0 * scenario.controller.motion_step_m
    at = scenario.run.depth_m - 0.5 * span
    try:
        fa, mt = measured_at(scenario, table, at)
    except ValueError as error:  # no complete stroke in the last cycle: no steady reading
        return {"fa_n": None, "mt_nm": None, "h_w_mm": None, "h_w_peaks_mm": None,
                "reading_error": str(error)}  # fmt: skip
    fa_th, mt_th = theory_wrench(scenario, at)
    k = scenario.effective_r_over_h
    r_h = 0.5 * scenario.cell.hole_diameter_m
    last = depth >= at - 0.5 * span
    fa_peak, mt_peak = float(np.max(-table[last, FZ])), float(np.max(np.abs(table[last, MZ])))
    k_twist = tool_spring(scenario.cell_config())[0][5]  # sensor, grasp and rubber in series
    return {
        "normal_scatter": normal_scatter(depth[last], table[last, CONTACT_NORMAL]),
        "fa_n": fa,
        "mt_nm": mt,
        "h_w_mm": 1e3 * mt / fa if fa > 0 else None,
        "h_w_theory_mm": 1e3 * theory.wrench_pitch(r_h, k) if k > 0 else 0.0,
        "fa_theory_n": fa_th,
        "mt_theory_nm": mt_th,
        "fa_peak_n": fa_peak,
        "mt_peak_nm": mt_peak,
        "h_w_peaks_mm": 1e3 * mt_peak / fa_peak if fa_peak > 0 else None,
        # The twist a reversal undoes elastically before the interface turns back (2 M_t / k),
        # beside the tool's stroke (motion step / h) it takes out of.
        "windup_deg": math.degrees(2.0 * mt_peak / k_twist),
        "stroke_deg": math.degrees(scenario.controller.motion_step_m * k / r_h),
        "interference_depth_mm": 1e3 * at,
    }


class Interference(Experiment):
    """Section V.B: an elastic peg pushed into a rigid hole under position control."""

    name = "interference"
    section = InterferenceSection
    comparison_keys = (
        "fa_n",
        "fa_theory_n",
        "mt_nm",
        "mt_theory_nm",
        "h_w_mm",
        "h_w_theory_mm",
        "fa_peak_n",
        "mt_peak_nm",
        "h_w_peaks_mm",
    )

    def run(self, scenario: Scenario, progress: Progress | None = None) -> RunResult:
        result = run_insertion_scenario(scenario, progress, screw_radius_m=screw_radius_m(scenario))
        result.summary = result.summary.with_extra(summarize(scenario, result.table))
        return result

    def preflight(self, scenario: Scenario) -> None:
        insertion_setup.preflight(scenario, screw_radius_m(scenario))

    def validity(self, result: RunResult) -> tuple[list[str], list[str]]:
        warnings, invalid = insertion_setup.validity(result, radial_clearance_m=None)
        extra = result.summary.extra
        if extra.get("reading_error"):
            invalid.append(f"f_a and M_t not read: {extra['reading_error']}")
        scatter = as_optional_float(extra.get("normal_scatter"), "normal_scatter") or 0.0
        if scatter > NORMAL_SCATTER_LIMIT:
            invalid.append(
                f"the bore's patches chattered off the peg: its normal load scattered "
                f"{100 * scatter:.1f} % about its trend over the last cycle (limit "
                f"{100 * NORMAL_SCATTER_LIMIT:.1f} %); MuJoCo's soft cone pushes sliding "
                "contacts apart (docs/contact_model.md): lower interference.patch_mass_kg or, "
                "with the rubber body, run.timestep_ms"
            )
        return warnings, invalid

    def figures(self, result: RunResult, folder: Path) -> list[str]:
        return _clearance().figures(result, folder)  # F_z against depth, as for a clearance fit

    def result_line(self, scenario: Scenario, summary: RunSummary) -> str:
        def num(key: str, fmt: str) -> str:
            return summary_number(summary, key, fmt)

        return (
            f"depth {num('depth_reached_mm', '.2f')} mm, f_a = {num('fa_n', '.2f')} N "
            f"(Eq. 35: {num('fa_theory_n', '.2f')}), M_t = {num('mt_nm', '.3f')} N m "
            f"(Eq. 36: {num('mt_theory_nm', '.3f')}), h'_W = {num('h_w_mm', '.2f')} mm "
            f"(h_W = {num('h_w_theory_mm', '.2f')}), {num('realtime_factor', '.1f')}x realtime"
        )

    def derived_columns(self, r_over_h: float, row: dict[str, Any]) -> dict[str, Any]:
        """R_h = h'_W / h_W in % (Table 4's matching rate)."""
        theory_mm, peaks_mm = row["h_w_theory_mm"], row.get("h_w_peaks_mm")
        return {
            "rh_pct": 100 * row["h_w_mm"] / theory_mm if theory_mm else None,
            # Table 4's own reading: f_a and M_t at the peaks of F_z and M_z
            "rh_peaks_pct": 100 * peaks_mm / theory_mm if theory_mm and peaks_mm else None,
        }

    def comparison_figures(self, runs: list[tuple[Path, RunSummary]], folder: Path) -> list[str]:
        return _clearance().comparison_figures(runs, folder)


def _clearance() -> Experiment:
    """The registered clearance experiment, whose figures an interference run shares (the same
    insertion loop): looked up, not built (the registry imports this module, hence here)."""
    from screwbench.experiments import EXPERIMENTS

    return EXPERIMENTS.get(Clearance.name)
