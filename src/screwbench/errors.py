"""Every error and warning type of screwbench, and the exit codes of the command line.

Every error that a user can cause (a bad parameter, a missing file, an unknown name) is a
`ScrewbenchError` whose message is one line naming the parameter and the problem, and where it
can, the fix; the CLI prints it and exits with the error's `exit_code`.
"""

from __future__ import annotations

import difflib
import signal
from collections.abc import Iterable
from pathlib import Path

EXIT_OK = 0
EXIT_FAILED = 1  # the simulation ran and failed (aborted run, failed sweep rows)
EXIT_USAGE = 2  # bad input: nothing was simulated, nothing was written
EXIT_ENGINE_CHANGED = 3  # `check`: the baseline came from another physics engine (versions named)
EXIT_INTERRUPTED = 130  # Ctrl-C / SIGTERM (128 + SIGINT)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)  # what stops a command: SIGTERM as Ctrl-C does


class ScrewbenchError(Exception):
    """Base class of all screwbench errors; `exit_code` is what the CLI returns for it."""

    exit_code = EXIT_USAGE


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


def did_you_mean(name: str, choices: Iterable[str], cutoff: float = 0.6) -> str | None:
    """The closest of `choices` to `name` (difflib's ratio; the first listed wins a tie), or
    None if none is as close as `cutoff`."""
    best, best_score = None, cutoff
    for choice in choices:
        score = difflib.SequenceMatcher(None, str(name), choice).ratio()
        if score > best_score or (best is None and score >= best_score):
            best, best_score = choice, score
    return best


class UnknownNameError(ConfigError):
    """A name that is not in its registry (robot, experiment, strategy, fixture, writer, key).

    The message lists the valid names and the closest one: "unknown robot 'irb120'; did you
    mean 'irb1200_5_09'? (must be one of irb1200_5_09, irb1200_7_07, ur5)".
    """

    def __init__(self, param: str, kind: str, name: object, choices: Iterable[str]) -> None:
        self.name = name
        self.choices = tuple(choices)
        guess = did_you_mean(str(name), self.choices)
        hint = f"; did you mean {guess!r}?" if guess else ""
        listed = ", ".join(self.choices)
        super().__init__(param, f"unknown {kind} {name!r}{hint} (must be one of {listed})")


class RobotModelError(ScrewbenchError):
    """A robot description cannot be used (file not found, not a 6-DOF serial chain)."""


class UnknownRobotError(UnknownNameError, RobotModelError):
    """A robot name that is not registered (`screwbench.robots.ROBOTS`)."""


class ScenarioFileError(ConfigError):
    """A `ConfigError` that also names the file."""

    def __init__(self, file: Path, error: ConfigError) -> None:
        self.file = file
        super().__init__(error.param, error.problem)
        self.args = (f"{file}: {error.param}: {error.problem}",)

    def __str__(self) -> str:
        return self.args[0]


class RunsFailedError(ScrewbenchError):
    """Simulations of a study failed (not bad input: the CLI exits 1 with this one line)."""

    exit_code = EXIT_FAILED


class OutsideValidityError(RunsFailedError):
    """A run that must be a result (a synthetic measurement) is outside the model's validity
    (`sim.validity`); the message gives the check, and the run's summary what to try."""


class ShadowedScenarioWarning(UserWarning):
    """A local scenario file of a shipped scenario's name is used instead of the shipped one."""


class ScrewConstraintWarning(UserWarning):
    """Explicit screw parameters violate one of Eq. 28-32 (the run still goes ahead)."""
