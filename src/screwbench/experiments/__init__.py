"""The paper's experiments (Section V) as a registry: `EXPERIMENTS` and `run_scenario`.

- `clearance`: Section V.C, the Eq. 41 loop into a rigid bore (Table 5, Fig. 19-20);
- `interference`: Section V.B, the same loop under position control into an elastic fit
  (Tables 3-4);
- `point_contact`: Section V.A, the peg's edge slid along a tilted plane (Tables 1-2, Eq. 40).

The contract of an experiment is `base.Experiment`. To add one: a module here (the experiment
and, if it has parameters of its own, its section class: the scenario file's section of the
same name), one registry line below, and a shipped scenario.
"""

from __future__ import annotations

from screwbench.cell.stepping import mujoco_warnings_kept
from screwbench.experiments.base import Experiment, Progress
from screwbench.experiments.clearance import Clearance
from screwbench.experiments.interference import Interference
from screwbench.experiments.point_contact import PointContact
from screwbench.provenance import fingerprint, versions
from screwbench.registry import Registry
from screwbench.scenario.model import Scenario
from screwbench.sim.result import RunResult
from screwbench.sim.summary import RunChecks

EXPERIMENTS: Registry[Experiment] = Registry("experiment", "experiment")
EXPERIMENTS.add(Clearance())
EXPERIMENTS.add(Interference())
EXPERIMENTS.add(PointContact())


def experiment_of(scenario: Scenario) -> Experiment:
    """The experiment a scenario runs."""
    return EXPERIMENTS.get(scenario.experiment)


def run_scenario(scenario: Scenario, progress: Progress | None = None) -> RunResult:
    """Simulate one scenario with its experiment.

    The summary says whether the run is inside the model's validity (`valid`, `warnings`,
    `invalid_reasons`: `screwbench.sim.validity`), carries the scenario's `notes`, the
    run's `fingerprint` and the `versions` of what computed it (`screwbench.provenance`),
    and MuJoCo's warning messages
    (`mujoco_warnings`, kept there instead of stdout and a MUJOCO_LOG.TXT in the current
    directory).

    Args:
        scenario: a validated scenario (`screwbench.load_scenario`).
        progress: called with the fraction done, now and then.

    Returns:
        The run's table, summary and cell.

    Raises:
        ConfigError: a scenario that must not run (an unstable loop), before it runs.
    """
    experiment = experiment_of(scenario)
    experiment.preflight(scenario)  # what must not run is refused before anything is simulated
    with mujoco_warnings_kept() as mujoco_warnings:
        result = experiment.run(scenario, progress)
    warnings, invalid = experiment.validity(result)
    checks = RunChecks(
        mujoco_warnings=tuple(mujoco_warnings),
        valid=not invalid,
        warnings=tuple(invalid + warnings),
        invalid_reasons=tuple(invalid),
        notes=tuple(scenario.notes),
        fingerprint=fingerprint(scenario),
        versions=versions(),
    )
    result.summary = result.summary.with_checks(checks)
    return result


def preflight(scenario: Scenario) -> None:
    """`Experiment.preflight` of the scenario's experiment: raise before anything runs."""
    experiment_of(scenario).preflight(scenario)


__all__ = ["EXPERIMENTS", "Experiment", "experiment_of", "preflight", "run_scenario"]
