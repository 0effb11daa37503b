"""What a run draws from its seed: the hole's pose error and the peg's offset in the gripper
(`misalignment.draw_*` ranges and `random_*` scatter), each from a generator stream of its own.

A range is drawn as the file writes it (numpy's uniform over the numbers of the file, then to
SI): the same distribution as drawing in SI, and the same numbers whatever the unit.
"""

from __future__ import annotations

import math

import numpy as np

from screwbench.cell import CellConfig
from screwbench.errors import ConfigError
from screwbench.iso286 import draw_diameters, fit_limits, has_no_clearance
from screwbench.json_types import JsonObject
from screwbench.scenario.sections import Misalignment
from screwbench.units import to_file, to_si

Offset = tuple[float, float]


def _uniform(rng: np.random.Generator, span: tuple[float, float] | None, unit: str) -> float:
    lo, hi = to_file(span, unit) if span is not None else (0.0, 0.0)
    return to_si(rng.uniform(lo, hi), unit)


def hole_pose_error(m: Misalignment, seed: int) -> tuple[Offset, float, float]:
    """Hole offset (m), tilt and tilt azimuth (rad) of a run: the set values or the drawn ones
    (`draw_tilt_deg`, `draw_offset_mm`), plus the seeded scatter (a tilt vector is that plus a
    random one of std `random_tilt_deg`)."""
    offset = np.array(m.hole_offset_m)
    azimuth, tilt = m.hole_tilt_azimuth_rad, m.hole_tilt_rad
    if m.draw_tilt_rad is not None or m.draw_offset_m is not None:
        draw = np.random.default_rng([seed, 0xD2A3])  # its own stream
        tilt_draw = _uniform(draw, m.draw_tilt_rad, "deg")
        azimuth_draw = draw.uniform(0.0, 2 * math.pi)
        if m.drawn("draw_tilt_rad"):
            tilt, azimuth = tilt_draw, azimuth_draw
        if m.drawn("draw_offset_m"):
            size, direction = _uniform(draw, m.draw_offset_m, "mm"), draw.uniform(0, 2 * math.pi)
            offset = size * np.array([math.cos(direction), math.sin(direction)])
    tilt_vec = tilt * np.array([math.cos(azimuth), math.sin(azimuth)])
    if m.random_tilt_rad > 0 or m.random_offset_m > 0:
        rng = np.random.default_rng([seed, 0x5C3E])  # apart from the sensor's
        offset = offset + rng.normal(0.0, m.random_offset_m, 2)
        tilt_vec = tilt_vec + rng.normal(0.0, m.random_tilt_rad, 2)
    tilt = float(np.hypot(*tilt_vec))
    azimuth = float(math.atan2(tilt_vec[1], tilt_vec[0])) % (2 * math.pi) if tilt > 0 else azimuth
    return (float(offset[0]), float(offset[1])), tilt, azimuth


def peg_offset_m(m: Misalignment, seed: int) -> Offset:
    """The peg's offset in the gripper (m): set, or drawn per seed (`draw_peg_offset_mm`)."""
    if not m.drawn("draw_peg_offset_m"):
        return m.peg_offset_m
    draw = np.random.default_rng([seed, 0xA0F5])  # its own stream
    size, direction = _uniform(draw, m.draw_peg_offset_m, "mm"), draw.uniform(0, 2 * math.pi)
    return (size * math.cos(direction), size * math.sin(direction))


def fit_diameters_m(cell: CellConfig, seed: int) -> tuple[float, float]:
    """(hole, peg) diameters (m) of a run: the cell's, or with `cell.fit` drawn per seed inside
    the fit's zones about the nominal `hole_diameter_m` (`iso286.draw_diameters`). A draw
    without clearance raises `ConfigError`: a transition fit is not a clearance fit."""
    if cell.fit is None:
        return cell.hole_diameter_m, cell.peg_diameter_m
    fit = fit_limits(cell.fit, 1e3 * cell.hole_diameter_m)
    hole_mm, peg_mm = draw_diameters(fit, np.random.default_rng([seed, 0x150F]))  # its own
    if has_no_clearance(hole_mm, peg_mm):
        raise ConfigError(
            "cell.fit",
            f"{fit.designation} on {fit.nominal_diameter_mm:g} mm is a {fit.kind} fit: run.seed "
            f"{seed} draws a peg of {peg_mm:.4f} mm in a hole of {hole_mm:.4f} mm (no "
            "clearance); it is not simulated as a clearance fit (another seed, or a clearance "
            "fit such as H7/g6)",
        )
    return 1e-3 * hole_mm, 1e-3 * peg_mm


def pose_error_record(m: Misalignment, seed: int) -> JsonObject:
    """`hole_pose_error` of summary.json in the scenario's units (what this run drew)."""
    (x, y), tilt, azimuth = hole_pose_error(m, seed)
    return {
        "hole_offset_mm": [round(x * 1e3, 6), round(y * 1e3, 6)],
        "hole_offset_norm_mm": round(math.hypot(x, y) * 1e3, 6),
        "hole_tilt_deg": round(math.degrees(tilt), 6),
        "hole_tilt_azimuth_deg": round(math.degrees(azimuth), 4),
        "peg_offset_mm": [round(v * 1e3, 6) for v in peg_offset_m(m, seed)],
    }
