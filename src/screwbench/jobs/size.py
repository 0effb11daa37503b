"""How big a study is before it starts: the number of runs, checked against a cap
(`check_size`: above `MAX_RUNS` a study is refused unless the user says `--yes`), and an
estimate of its time (`estimate_s`) that the sweep says on stderr before it runs.

The estimate: a run simulates its approach, the chamfer and its depth at v_a, at
`REALTIME_FACTOR` times real time per worker at MuJoCo's step of `REFERENCE_TIMESTEP_S` (the
cost is per step: half the step, half the factor; the mouth's finer step likewise over the
chamfer crossing), after building its cell (`BUILD_S`):
measured by `benchmarks/convergence.py` on a 2-core machine with 2 workers (3.75 s per
Table 5 run of 32 s at a uniform 0.5 ms, 7.0-7.5 s at 0.25 ms; docs/robustness.md; the mouth's
0.125 ms adds about 16 %). A study whose runs jam in the mouth takes longer (the jam study:
19 min measured, a few minutes over the estimate); a loaded machine is slower.
"""

from __future__ import annotations

from screwbench.cell.stages import APPROACH_M
from screwbench.errors import ConfigError
from screwbench.scenario.model import Scenario

MAX_RUNS = 20_000  # above this a study needs --yes (10 000 runs take about 5 h on 2 cores)
REALTIME_FACTOR = 8.5  # simulated seconds per wall-clock second, per worker, at the reference
REFERENCE_TIMESTEP_S = 0.5e-3
BUILD_S = 0.3  # building a run's cell and writing its outputs, per run


def check_size(runs: int, yes: bool, flag: str = "--repeats") -> None:
    """Refuse a study of more than `MAX_RUNS` runs unless `yes`.

    Raises:
        ConfigError: naming `flag` and the count, and how to go ahead.
    """
    if runs > MAX_RUNS and not yes:
        raise ConfigError(
            flag,
            f"{runs} runs is above the {MAX_RUNS} a study runs without asking; give --yes to "
            "run them (or fewer values or repeats)",
        )


def run_seconds(scenario: Scenario) -> float:
    """The wall-clock seconds one run of `scenario` takes on one worker (module docstring)."""
    c, cell = scenario.controller, scenario.cell_config()
    travel = scenario.run.depth_m + cell.chamfer_depth_m + scenario.run.approach_m
    factor = REALTIME_FACTOR * scenario.run.timestep_s / REFERENCE_TIMESTEP_S
    # The mouth (`stages.APPROACH_M` above the top face down to the rim inside the bore) at
    # the mouth's finer step, if any: its steps cost as many more as they are finer.
    mouth = min(travel, cell.chamfer_depth_m + APPROACH_M + cell.peg_rim_height_m)
    finer = scenario.run.timestep_s / (cell.mouth_timestep_s or scenario.run.timestep_s)
    return BUILD_S + (travel + (finer - 1.0) * mouth) / c.insertion_speed_m_s / factor


def describe_time(seconds: float) -> str:
    """ "under 1 s", "about 40 s", "about 12 min", "about 3.5 h"."""
    if seconds < 1:
        return "under 1 s"
    if seconds < 90:
        return f"about {seconds:.0f} s"
    if seconds < 5400:
        return f"about {seconds / 60:.0f} min"
    return f"about {seconds / 3600:.1f} h"
