"""End-to-end speed of a Table 5 run against raw MuJoCo stepping, sweep scaling, jam-study
throughput.

Prints, measured in this one process run (these machines are noisy: the single runs are
interleaved, pruned and unpruned, best of `--rounds` each):
- the Table 5 run (scenarios/table5.yaml; linear and screw r/h 2) end to end on one core:
  realtime factor, the time inside mj_step (raw stepping) and the ratio end-to-end / raw, the
  Python cost per control period, with only the reachable pairs evaluated (`cell.reach`, the
  default) and with every staged pair (`run.prune_pairs=false`): the speed-up of the pruning;
- a 10-run sweep (6 mm deep) on 1 and on 2 worker processes, and the speed-up;
- with `--jam N`: the jam study (scenarios/jam_rate.yaml, its first N draws x 3 strategies) on
  2 workers, in runs per minute.

With `--against TREE` (another worktree of the project, e.g. the commit before a change) the
single runs are made in subprocesses, one per run, alternating this tree and TREE (PYTHONPATH =
each tree's `src`), best of `--rounds` each, and printed side by side; `--no-sweep` leaves out
the sweep.

Run: python benchmarks/run.py [--rounds 2] [--sweep-depth-mm 6] [--jam 40]
     python benchmarks/run.py --against ../wt21_ref --rounds 3 --no-sweep
     python benchmarks/run.py --smoke   (one round of 1 mm runs, a 2-run sweep, the jam
         study's first draw 1 mm deep: seconds)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any
from unittest import mock

import screwbench.sim.insertion as insertion
from screwbench import run_scenario
from screwbench.experiments.base import insertion_summary
from screwbench.scenario import load_scenario
from screwbench.studies.grid import run_grid
from screwbench.studies.random_sweep import run_sweep_file

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "table5.yaml"
JAM = ROOT / "scenarios" / "jam_rate.yaml"
CASES = {"linear": [], "screw r/h 2": ["controller.strategy=screw", "controller.r_over_h=2"]}
SWEEP_R_OVER_H = [0, 0.6, 1, 1.5, 2]
SMOKE = ["run.depth_mm=1", "run.window_mm=[0,1]"]  # the runs of --smoke


def _single(overrides: list[str]) -> dict[str, float]:
    """One run: end to end, inside mj_step, inside the loop, control periods."""
    loop: dict[str, float] = {}
    run = insertion._Loop.run

    def timed(self, progress):
        t0 = time.perf_counter()
        out = run(self, progress)
        loop["loop_s"] = time.perf_counter() - t0
        loop["periods"] = self.stepper.periods
        return out

    with mock.patch.object(insertion._Loop, "run", timed):
        s = insertion_summary(run_scenario(load_scenario(SCENARIO, overrides)).summary)
    step_s = s.mj_step_time_s or 0.0
    return {
        "wall_s": s.wall_time_s,
        "step_s": step_s,
        "sim_s": s.sim_time_s,
        "python_us": 1e6 * (loop["loop_s"] - step_s) / loop["periods"],
    }


def single_runs(rounds: int, extra: list[str]) -> None:
    """Each case with and without pruning, best of `rounds` (the overrides `extra` in each)."""
    for name, overrides in CASES.items():
        best: dict[bool, dict[str, float]] = {}
        for _ in range(rounds):
            for prune in (True, False):
                r = _single([*overrides, *extra, f"run.prune_pairs={str(prune).lower()}"])
                if prune not in best or r["wall_s"] < best[prune]["wall_s"]:
                    best[prune] = r
        for prune in (True, False):
            r = best[prune]
            print(
                f"Table 5 {name}, {'reachable pairs' if prune else 'every staged pair'}: "
                f"{r['sim_s']:.1f} s simulated in {r['wall_s']:.2f} s -> realtime "
                f"x{r['sim_s'] / r['wall_s']:.1f} end to end; inside mj_step {r['step_s']:.2f} s "
                f"(x{r['sim_s'] / r['step_s']:.1f}); end to end / raw stepping = "
                f"{r['wall_s'] / r['step_s']:.2f}; Python {r['python_us']:.0f} us per period"
            )
        e2e = best[False]["wall_s"] / best[True]["wall_s"]
        raw = best[False]["step_s"] / best[True]["step_s"]
        print(f"  pruning speed-up ({name}): end to end x{e2e:.2f}, raw stepping x{raw:.2f}")


def _single_in(tree: Path, overrides: list[str]) -> dict[str, float]:
    """`_single` in a subprocess that imports screwbench from `tree`'s src."""
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    out = subprocess.run(
        [sys.executable, __file__, "--single-json", json.dumps(overrides)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def _line(r: dict[str, float]) -> str:
    return (
        f"realtime x{r['sim_s'] / r['wall_s']:.1f} end to end, x{r['sim_s'] / r['step_s']:.1f} "
        f"raw; end to end / raw = {r['wall_s'] / r['step_s']:.3f}; "
        f"Python {r['python_us']:.0f} us per period"
    )


def against(other: Path, rounds: int, extra: list[str]) -> None:
    """The single runs of this tree and of `other`, alternating, best of `rounds` each (by
    the ratio end to end / raw: the machine's load scales both)."""
    trees = {"this tree": ROOT, str(other): other}
    for name, overrides in CASES.items():
        for prune in (True, False):
            case = [*overrides, *extra, f"run.prune_pairs={str(prune).lower()}"]
            best: dict[str, dict[str, float]] = {}
            for _ in range(rounds):
                for label, tree in trees.items():
                    r = _single_in(tree, case)
                    ratio = r["wall_s"] / r["step_s"]
                    if label not in best or ratio < best[label]["wall_s"] / best[label]["step_s"]:
                        best[label] = r
            print(f"Table 5 {name}, {'reachable pairs' if prune else 'every staged pair'}:")
            for label in trees:
                print(f"  {label:24s} {_line(best[label])}")


def sweep(depth: float, r_over_h: list[float], repeats: int = 2) -> None:
    """A sweep over `r_over_h`, `repeats` each, `depth` mm deep, on 1 and on 2 workers."""
    grid: dict[str, list[Any]] = {
        "controller.r_over_h": list(r_over_h),
        "run.depth_mm": [depth],
        "run.window_mm": [[0, depth]],
    }
    n = repeats * len(r_over_h)
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            start = time.perf_counter()
            run_grid(SCENARIO, grid, Path(tmp) / f"w{workers}", repeats=repeats, workers=workers)
            times[workers] = time.perf_counter() - start
    print(
        f"{n}-run sweep (depth {depth:g} mm): 1 worker {times[1]:.1f} s "
        f"({60 * n / times[1]:.1f} runs/min), 2 workers {times[2]:.1f} s "
        f"({60 * n / times[2]:.1f} runs/min): speed-up x{times[1] / times[2]:.2f}"
    )


def jam(samples: int, extra: list[str]) -> None:
    """The jam study's first `samples` draws (the overrides `extra` in each run) on 2 workers."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = run_sweep_file(
            JAM, Path(tmp) / "jam", workers=2, samples=samples, overrides=extra, yes=True
        )
        elapsed = time.perf_counter() - start
    n = len(result.rows)
    print(
        f"jam study (scenarios/jam_rate.yaml, {samples} draws, {n} runs) on 2 workers: "
        f"{elapsed:.0f} s, {60 * n / elapsed:.0f} runs/min "
        f"(a 10 000-run study: {10_000 / (60 * n / elapsed):.0f} min)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2, help="interleaved rounds per single run")
    parser.add_argument(
        "--sweep-depth-mm",
        type=float,
        default=6.0,
        help="insertion depth of the sweep runs (shorter = faster bench)",
    )
    parser.add_argument("--jam", type=int, metavar="N", help="also the jam study's first N draws")
    parser.add_argument(
        "--against", type=Path, metavar="TREE", help="single runs against another worktree"
    )
    parser.add_argument("--no-sweep", action="store_true", help="leave out the sweep")
    parser.add_argument("--smoke", action="store_true", help="seconds: 1 mm runs, --jam 1")
    parser.add_argument("--single-json", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.single_json is not None:
        print(json.dumps(_single(json.loads(args.single_json))))
        return
    extra = SMOKE if args.smoke else []
    rounds = 1 if args.smoke else args.rounds
    if args.against is not None:
        against(args.against.resolve(), rounds, extra)
    else:
        single_runs(rounds, extra)
    if not args.no_sweep:
        if args.smoke:
            sweep(1.0, SWEEP_R_OVER_H[:1], repeats=2)
        else:
            sweep(args.sweep_depth_mm, SWEEP_R_OVER_H)
    jam_draws = 1 if args.smoke else args.jam
    if jam_draws:
        jam(jam_draws, extra)


if __name__ == "__main__":
    main()
