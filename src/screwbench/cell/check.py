"""The cell's own measurements, as `screwbench cell --check` prints them (`CellCheck`): the
bore's clearance by `mj_geomDistance`, the penetration under a side load, the tool's stiffness
at the tip (K_tcp) now and before the compliance chain, the chain's modes, Pinocchio against
MuJoCo, Eq. 9 of a screw slide along the wall through the F/T sensor, and the tare at rest.

The cell is the ideal one (isotropic friction, an ideal sensor): what is measured is the
contact model and the chain, not the turned surfaces' anisotropy or the sensor's errors.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from screwbench.cell import probe
from screwbench.cell.build import build_cell
from screwbench.cell.config import CellConfig
from screwbench.cell.friction_probe import ScrewSlideResult, screw_slide
from screwbench.cell.handle import Cell
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper

PROBE_OFFSET_M = 15e-6  # the clearance probe's peg sits this far off the axis
REST_S = 0.3  # the peg hangs this long before the tare is read


@dataclass(frozen=True, kw_only=True)
class CellCheck:
    """What `check_cell` measured (module docstring).

    Attributes:
        cell: the cell measured.
        clearances_m: radial clearance in 16 directions (8 on face normals, 8 on vertices).
        penetration_m: deepest penetration at a 10 N and a 100 N side load.
        tcp_stiffness: K_tcp now (joints, sensor and gripper in series), tool frame.
        tcp_stiffness_before: K_tcp of the cell before the compliance chain.
        modes_hz: the arm's and the tool's natural frequencies (mass scaling included).
        agreement: Pinocchio against MuJoCo over 100 configurations.
        slide: a screw slide at r/h `r_over_h` along the wall, through the sensor.
        r_over_h: its screw parameter.
        rest_wrench: the sensor's reading of a free peg at rest (tool load compensated).
    """

    cell: Cell
    clearances_m: list[float]
    penetration_m: tuple[float, float]
    tcp_stiffness: np.ndarray
    tcp_stiffness_before: np.ndarray
    modes_hz: np.ndarray
    agreement: probe.AgreementResult
    slide: ScrewSlideResult
    r_over_h: float
    rest_wrench: np.ndarray

    @property
    def config(self) -> CellConfig:
        return self.cell.config

    @property
    def eq9_ratio(self) -> float:
        """Eq. 9's mu_a / mu at `r_over_h`."""
        return 1.0 / math.sqrt(1.0 + self.r_over_h**2)


def ideal_config(robot: str) -> CellConfig:
    """The ideal cell of `robot`: isotropic friction, an ideal sensor (module docstring)."""
    return dataclasses.replace(CellConfig(robot=robot), friction_anisotropy=1.0)


def check_cell(robot: str = "irb1200_5_09", r_over_h: float = 1.0) -> CellCheck:
    """Build the ideal cell of `robot` and measure it (module docstring)."""
    cell = build_cell(ideal_config(robot))
    placed = RunState(cell)
    n = cell.config.hole_facets
    azimuths = [k * math.pi / 8 + (math.pi / n if k % 2 else 0.0) for k in range(16)]
    clearances = [
        probe.radial_clearance_m(placed, a, probe_offset_m=PROBE_OFFSET_M) for a in azimuths
    ]
    low, high = (probe.side_load_penetration(cell, f).max_penetration_m for f in (10.0, 100.0))
    dt = cell.model.opt.timestep
    stepper = Stepper(RunState(cell), dt, cell.wrench_reader())
    stepper.settle(REST_S)
    return CellCheck(
        cell=cell,
        clearances_m=clearances,
        penetration_m=(low, high),
        tcp_stiffness=cell.tcp_stiffness(),
        tcp_stiffness_before=probe.legacy_tcp_stiffness(cell),
        modes_hz=probe.chain_modes_hz(cell),
        agreement=probe.kinematic_agreement(cell, samples=100),
        slide=screw_slide(cell, r_over_h),
        r_over_h=r_over_h,
        rest_wrench=stepper.wrench(),
    )
