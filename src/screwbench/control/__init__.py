"""The insertion controller: its parameters (`config`), Eq. 41 (`admittance`), the strategies
that add to it (`strategy` the contract, `strategies` the registry: linear, screw with Eq. 42 in
`screw`, spin in `spin`; each strategy's own keys, its section, beside it), and the Jacobian
map to joint increments (`jacobian`)."""

from __future__ import annotations

from screwbench.control.admittance import AdmittanceGains, InsertionController, loop_gain
from screwbench.control.config import ControllerConfig, StrategySection
from screwbench.control.jacobian import cartesian_stiffness, joint_increment
from screwbench.control.motion_term import MotionTerm
from screwbench.control.screw import Screw, ScrewSection, ScrewTerm
from screwbench.control.spin import Spin, SpinSection, SpinTerm
from screwbench.control.strategies import (
    STRATEGIES,
    effective_r_over_h,
    is_reference,
    key_label,
    strategy_for,
    strategy_key,
    validate_controller,
)
from screwbench.control.strategy import REFERENCE, Linear, Strategy

__all__ = [
    "REFERENCE",
    "STRATEGIES",
    "AdmittanceGains",
    "ControllerConfig",
    "InsertionController",
    "Linear",
    "MotionTerm",
    "Screw",
    "ScrewSection",
    "ScrewTerm",
    "Spin",
    "SpinSection",
    "SpinTerm",
    "Strategy",
    "StrategySection",
    "cartesian_stiffness",
    "effective_r_over_h",
    "is_reference",
    "joint_increment",
    "key_label",
    "loop_gain",
    "strategy_for",
    "strategy_key",
    "validate_controller",
]
