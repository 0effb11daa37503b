"""The reciprocation planner: stroke parameters that satisfy Eq. 28-32 for a given cell.

Inputs are the clearance delta (hole minus peg diameter, as the paper uses it), the offset d
between the peg axis and the axis the arm turns it about, the cell's resonance f_r and the
paper's factors k_m (mating), k_i (inertia matching), k_f (friction reduction). The constraints:

    2 d |sin(theta_screw / 2)| <= k_m delta                                  (Eq. 28)
    f_screw = w / (4 theta_screw) <= k_i f_r                                 (Eq. 30)
    r / h >= sqrt((1 - k_f^2) / k_f^2)                                       (Eq. 32)

with w = v_a / h = v_a (r/h) / r the rotation rate and theta_screw the stroke amplitude (Eq. 30 is
used in the form that reproduces the paper's Table 3, see `theory.screw_frequency`). For a given
r/h the rate w is fixed, so Eq. 30 sets a lower bound on theta_screw and Eq. 28 an upper one: the
set is empty when w / (4 k_i f_r) > theta_max, i.e. when r/h > r_over_h_max =
4 k_i f_r theta_max r / v_a. In screwbench a stroke (motion step) of length s realises
theta_screw = s / (2 h) and f_screw = v_a / (2 s).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from screwbench import theory
from screwbench.errors import ConfigError
from screwbench.json_types import JsonLikeObject


@dataclass(frozen=True)
class PlanInputs:
    """What the planner needs (SI)."""

    clearance_m: float
    axis_offset_m: float
    resonance_hz: float
    radius_m: float = 0.015
    speed_m_s: float = 1e-3
    k_m: float = 0.3
    k_i: float = 0.3
    k_f: float = 0.7
    r_over_h: float | None = None  # None: the smallest the friction requirement allows
    preferred_motion_step_m: float = 1e-3

    def validate(self) -> None:
        """Raise `ConfigError` for inputs the constraints are not defined for."""
        for name in ("clearance_m", "resonance_hz", "radius_m", "speed_m_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(name, f"must be > 0, got {getattr(self, name)}")
        if self.axis_offset_m < 0:
            raise ConfigError("axis_offset_m", f"must be >= 0, got {self.axis_offset_m}")
        for name in ("k_m", "k_i", "k_f"):
            if not 0 < getattr(self, name) < 1:
                raise ConfigError(name, f"must lie in (0, 1), got {getattr(self, name)}")
        if self.r_over_h is not None and not self.r_over_h > 0:
            raise ConfigError("r_over_h", "must be > 0")


@dataclass(frozen=True)
class Plan:
    """The feasible set's bounds and, when it is not empty, one choice inside it."""

    theta_screw_deg_max: float  # Eq. 28
    f_screw_hz_max: float  # Eq. 30
    r_over_h_min: float  # Eq. 32
    r_over_h_max: float  # Eq. 28 + 30 at this speed and radius
    feasible: bool
    violated: list[str] = field(default_factory=list)
    r_over_h: float | None = None
    theta_screw_deg: float | None = None
    f_screw_hz: float | None = None
    rate_deg_s: float | None = None
    motion_step_mm: float | None = None

    def to_dict(self) -> JsonLikeObject:
        return asdict(self)


def plan(p: PlanInputs) -> Plan:
    """Choose r/h, theta_screw, f_screw and the motion step, or say which constraint fails.

    The choice: r/h as given (default: Eq. 32's minimum, the least rotation that gives the
    friction reduction asked for), then the frequency closest to the preferred motion step's
    v_a / (2 s) inside [w / (4 theta_max), k_i f_r].
    """
    p.validate()
    theta_max = theory.theta_screw_max(p.clearance_m, p.axis_offset_m, p.k_m)
    f_max = theory.f_screw_max(p.resonance_hz, p.k_i)
    k_min = theory.r_over_h_min(p.k_f)
    k_max = 4.0 * f_max * theta_max * p.radius_m / p.speed_m_s
    k = k_min if p.r_over_h is None else p.r_over_h
    violated = []
    if k < k_min * (1 - 1e-12):
        violated.append(
            f"Eq. 32: r/h = {k:g} < sqrt((1 - k_f^2) / k_f^2) = {k_min:.4g} (k_f = {p.k_f:g})"
        )
    if k > k_max:
        w_deg = math.degrees(k * p.speed_m_s / p.radius_m)
        violated.append(
            f"Eq. 28 + Eq. 30: at r/h = {k:.4g} the rate w = {w_deg:.4g}"
            f" deg/s needs theta_screw >= w / (4 k_i f_r) = "
            f"{w_deg / (4 * f_max):.4g} deg, above Eq. 28's "
            f"{math.degrees(theta_max):.4g} deg (2 d = {2e3 * p.axis_offset_m:g} mm against "
            f"k_m delta = {1e3 * p.k_m * p.clearance_m:g} mm); r/h must be <= {k_max:.4g}"
        )
    bounds: dict[str, Any] = dict(
        theta_screw_deg_max=math.degrees(theta_max),
        f_screw_hz_max=f_max,
        r_over_h_min=k_min,
        r_over_h_max=k_max,
    )
    if violated:
        return Plan(**bounds, feasible=False, violated=violated)
    w = k * p.speed_m_s / p.radius_m
    f_min = theory.screw_frequency(w, theta_max)
    f = min(max(p.speed_m_s / (2.0 * p.preferred_motion_step_m), f_min), f_max)
    theta = w / (4.0 * f)
    return Plan(
        **bounds,
        feasible=True,
        r_over_h=k,
        theta_screw_deg=math.degrees(theta),
        f_screw_hz=f,
        rate_deg_s=math.degrees(w),
        motion_step_mm=1e3 * p.speed_m_s / (2.0 * f),
    )


def check(p: PlanInputs, r_over_h: float, motion_step_m: float) -> list[str]:
    """The Eq. 28-32 inequalities that explicit screw parameters violate (empty: none)."""
    p.validate()
    h = p.radius_m / r_over_h
    theta = motion_step_m / (2.0 * h)
    f = p.speed_m_s / (2.0 * motion_step_m)
    out = []
    swing_m = theory.max_radial_variation(p.axis_offset_m, theta)
    if swing_m > p.k_m * p.clearance_m * (1 + 1e-9):
        out.append(
            f"Eq. 28: 2 d |sin(theta_screw / 2)| = {1e3 * swing_m:.4g} mm > k_m delta = "
            f"{1e3 * p.k_m * p.clearance_m:.4g} mm (theta_screw = {math.degrees(theta):.3g} deg)"
        )
    if f > theory.f_screw_max(p.resonance_hz, p.k_i) * (1 + 1e-9):
        out.append(f"Eq. 30: f_screw = {f:.3g} Hz > k_i f_r = {p.k_i * p.resonance_hz:.3g} Hz")
    k_min = theory.r_over_h_min(p.k_f)
    if r_over_h < k_min * (1 - 1e-12):
        out.append(f"Eq. 32: r/h = {r_over_h:g} < {k_min:.4g} (k_f = {p.k_f:g})")
    return out
