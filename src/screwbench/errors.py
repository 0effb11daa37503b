"""Typed exceptions of screwbench.

Every error that a user can cause (a bad parameter, a missing file) is a `ScrewbenchError`
whose message is one line naming the parameter and the problem; the CLI prints it and exits 2.
"""

from __future__ import annotations


class ScrewbenchError(Exception):
    """Base class of all screwbench errors."""


class ConfigError(ScrewbenchError, ValueError):
    """A parameter is out of range or inconsistent.

    Args:
        param: dotted name of the parameter, as the user wrote it (e.g. ``cell.hole_diameter_m``).
        problem: what is wrong with it, in a few words.
    """

    def __init__(self, param: str, problem: str) -> None:
        self.param = param
        self.problem = problem
        super().__init__(f"{param}: {problem}")


class RobotModelError(ScrewbenchError):
    """A robot description cannot be used (file not found, not a 6-DOF serial chain)."""
