"""The floor under issue 21's speed goals on this machine: what two cores give, what one step
costs at the physics defaults, and the least time each study could take.

Prints, measured in this one run:
- how the cell's physics scales on this machine: the same steps in one loop, in a
  `mujoco.batch.Batch` of 8 simulations on 1 and 2 threads, and in 1 and 2 processes (the
  sweep pool's way), for the arm in free space and for the peg pressed on the bore wall at
  20 N with the pairs it can reach: us per simulated step and each speed-up;
- two Table 5 runs (12 mm) one after the other, at once in two threads of one process (the
  physics in parallel, the Python of both under one interpreter: a batch without a vectorised
  controller) and at once in two processes (the sweep pool), and the speed-ups;
- the cheapest step the model has (the arm in free space, every staged pair switched off) at
  the run's step and at the mouth's, and the realtime factor it caps one core at;
- with `--results DIR ...` (a sweep's or a report's output folder), per sweep folder under it
  (each `results.csv`) and in all: runs, simulated seconds, the runs' wall time, and two
  floors with Python taken off entirely, on 2 cores (the measured 2-process speed-up): the
  physics as it is (the runs' time inside mj_step, from their `summary.json`, where every run
  wrote one) and every step at the free-space cost (simulated time / Table 5's 0.5 ms step x
  the free step: a lower bound, the mouth's finer step, every contact and any finer step of
  another experiment left out);
- with `--jam N`: the jam study's first N draws x 3 strategies run one after another in this
  process: the share of mj_step in their time and the same two floors in runs per minute.

Run: python benchmarks/floor.py [--steps 3000] [--results runs/report_quick ...] [--jam 20]
     python benchmarks/floor.py --smoke   (100 steps a timing, 1 mm runs, the jam study's
         first draw 1 mm deep: seconds)
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import functools
import json
import math
import multiprocessing as mp
import time
import warnings
from collections.abc import Callable
from multiprocessing.queues import Queue
from multiprocessing.synchronize import Barrier
from pathlib import Path

import mujoco
import mujoco.batch
import numpy as np

from screwbench import build_cell, run_scenario
from screwbench.cell.motion import press_against_wall
from screwbench.cell.run_state import RunState
from screwbench.errors import ScrewConstraintWarning
from screwbench.experiments.base import insertion_summary
from screwbench.scenario import load_scenario
from screwbench.studies.random_sweep import load_sweep_file, random_jobs

ROOT = Path(__file__).resolve().parents[1]
TABLE5, JAM = ROOT / "scenarios" / "table5.yaml", ROOT / "scenarios" / "jam_rate.yaml"
NSIM = 8  # simulations in the batch
TWELVE_MM = ("run.depth_mm=12", "run.window_mm=[4,10]")
SMOKE = ("run.depth_mm=1", "run.window_mm=[0,1]")  # the runs of --smoke
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
DT_S = load_scenario(TABLE5).cell_config().timestep_s  # the run's step at the defaults


def _cell_state(pressed: bool, mouth: bool = False) -> tuple[RunState, mujoco.MjData]:
    """A run of the cell (its `model`) and its MjData: the arm at home, or the peg pressed on
    the wall (20 N, 10 mm deep) with the pairs it can reach in a 12 ms period acting, stepped
    300 steps to rest."""
    cell = build_cell(load_scenario(TABLE5).cell_config())  # as a Table 5 run builds it
    run = RunState(cell)
    data = run.data
    if pressed:
        press_against_wall(run, 20.0, 0.01)
    run.stage_contacts(0.012)  # the reachable pairs, or none in free space
    mujoco.mj_step(run.model, data, 300)
    if pressed:
        run.stage_contacts(0.012)
    if mouth:  # (after the staging, which sets the run's step while no mouth pair acts)
        run.model.opt.timestep = cell.config.mouth_timestep_s or cell.config.timestep_s
    return run, data


def _loop_us(model: mujoco.MjModel, data: mujoco.MjData, steps: int) -> float:
    """us per mj_step of one simulation in a loop, best of 3."""
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        mujoco.mj_step(model, data, steps)
        best = min(best, (time.perf_counter() - t0) / steps)
    return 1e6 * best


def _batch_us(model: mujoco.MjModel, data: mujoco.MjData, steps: int, nthread: int) -> float:
    """us per simulated step of `NSIM` copies of `data` in a persistent batch, best of 3."""
    state = np.empty(mujoco.mj_stateSize(model, _STATE))
    mujoco.mj_getState(model, data, state, _STATE)
    batch = mujoco.batch.Batch(model, NSIM, nthread=nthread, persistent=True)
    batch.state[:] = state
    per_sim = max(1, steps // NSIM)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        batch.step(nstep=per_sim)
        best = min(best, (time.perf_counter() - t0) / (NSIM * per_sim))
    return 1e6 * best


def _process(queue: Queue, pressed: bool, steps: int, start: Barrier) -> None:
    cell, data = _cell_state(pressed)
    start.wait()
    queue.put(_loop_us(cell.model, data, steps))


def _processes_us(pressed: bool, steps: int, n: int) -> float:
    """us per simulated step of `n` processes stepping a cell each at once (the pool's way)."""
    queue: Queue[float] = mp.Queue()
    start = mp.Barrier(n)
    procs = [mp.Process(target=_process, args=(queue, pressed, steps, start)) for _ in range(n)]
    for p in procs:
        p.start()
    times = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    return float(np.mean(times)) / n


def scaling(steps: int) -> dict[str, float]:
    """The loop, the batch on 1 and 2 threads, 1 and 2 processes; returns the 2-process
    speed-up of each state."""
    speedup = {}
    for pressed in (False, True):
        cell, data = _cell_state(pressed)
        m, label = cell.model, "pressed on the wall" if pressed else "free space"
        loop = _loop_us(m, data, steps)
        b1, b2 = (_batch_us(m, data, steps, n) for n in (1, 2))
        p1, p2 = (_processes_us(pressed, steps, n) for n in (1, 2))
        speedup[label] = p1 / p2
        print(
            f"{label} ({data.ncon} contacts): loop {loop:.2f} us/step; mujoco.batch of {NSIM}: "
            f"1 thread {b1:.2f}, 2 threads {b2:.2f} (x{b1 / b2:.2f}); processes: 1 {p1:.2f}, "
            f"2 {p2:.2f} (x{p1 / p2:.2f})"
        )
    return speedup


def _run(seed: int, depth: tuple[str, ...] = TWELVE_MM) -> float:
    """A Table 5 linear run (12 mm deep, or `depth`'s overrides); its seconds end to end."""
    overrides = [*depth, f"run.seed={seed}"]
    t0 = time.perf_counter()
    run_scenario(load_scenario(TABLE5, overrides))
    return time.perf_counter() - t0


def runs_at_once(depth: tuple[str, ...] = TWELVE_MM) -> None:
    """Two runs one after the other, at once in two threads of one process, at once in two
    processes. MuJoCo lets go of the interpreter inside mj_step (its steps run in parallel in
    threads, as a batch's would) while the Python of the two runs takes turns: what batching
    runs without a controller vectorised over them would get."""
    run = functools.partial(_run, depth=depth)
    run(0)  # imports and caches warm
    t0 = time.perf_counter()
    run(0), run(1)
    one = time.perf_counter() - t0
    walls = {}
    executors: dict[str, Callable[..., concurrent.futures.Executor]] = {
        "two threads of one process": concurrent.futures.ThreadPoolExecutor,
        "two processes": concurrent.futures.ProcessPoolExecutor,
    }
    for label, executor in executors.items():
        with executor(max_workers=2) as pool:
            list(pool.map(run, [0, 0]))  # start-up and caches warm
            t0 = time.perf_counter()
            list(pool.map(run, [0, 1]))
            walls[label] = time.perf_counter() - t0
    deep = next(o for o in depth if o.startswith("run.depth_mm=")).split("=")[1]
    print(
        f"two {deep} mm Table 5 runs: one after the other {one:.2f} s; "
        + "; ".join(f"{k} {v:.2f} s (x{one / v:.2f})" for k, v in walls.items())
    )


def ceiling(steps: int) -> float:
    """The free-space step at the run's and the mouth's timestep; returns the first (s)."""
    out = 0.0
    for mouth in (False, True):
        cell, data = _cell_state(False, mouth)
        dt, us = cell.model.opt.timestep, _loop_us(cell.model, data, steps)
        out = out or 1e-6 * us
        print(
            f"free-space step at {dt * 1e3:g} ms: {us:.2f} us: one core at most "
            f"x{dt / (1e-6 * us):.0f} realtime, with no contact and no Python"
        )
    return out


def _family(folder: Path) -> dict[str, float]:
    """Runs, simulated and wall seconds of a sweep folder's `results.csv`, and the time inside
    mj_step summed over its runs' `summary.json` (nan unless every run wrote one)."""
    with (folder / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    steps = [json.loads(p.read_text()).get("mj_step_time_s") for p in folder.rglob("summary.json")]
    complete = len(steps) == len(rows) and None not in steps  # else not every run's is known
    return {
        "runs": len(rows),
        "sim": sum(float(r.get("sim_time_s") or 0.0) for r in rows),
        "wall": sum(float(r.get("wall_time_s") or 0.0) for r in rows),
        "step": sum(steps) if complete else math.nan,
    }


def _floor_line(label: str, t: dict[str, float], free_step_s: float, speedup: float) -> str:
    free = t["sim"] / DT_S * free_step_s / speedup
    physics = t["step"] / speedup
    as_is = "not recorded for every run" if math.isnan(physics) else f"{physics:.0f} s"
    realtime = t["sim"] / t["wall"] if t["wall"] > 0 else math.nan
    return (
        f"{label}: {t['runs']:.0f} runs, {t['sim']:.0f} s simulated, {t['wall']:.0f} s of run "
        f"wall time ({realtime:.1f}x realtime); with no Python, on 2 cores: "
        f"{as_is} with the physics as it is, {free:.0f} s with every step at the "
        "free-space cost"
    )


def floors(folders: list[Path], free_step_s: float, speedup: float) -> None:
    """The floors of every sweep folder (a `results.csv`) under each of `folders`."""
    for folder in folders:
        parts = {p.parent: _family(p.parent) for p in sorted(folder.rglob("results.csv"))}
        if not parts:
            print(f"{folder}: no results.csv under it")
            continue
        total = {k: sum(t[k] for t in parts.values()) for k in ("runs", "sim", "wall", "step")}
        print(_floor_line(str(folder), total, free_step_s, speedup))
        if len(parts) > 1:
            for path, t in parts.items():
                print("  " + _floor_line(str(path.relative_to(folder)), t, free_step_s, speedup))


def jam_floor(draws: int, free_step_s: float, speedup: float, extra: tuple[str, ...] = ()) -> None:
    """The jam study's first `draws` draws x its strategies (with the overrides `extra`), one
    after another in this process: where their time goes, and the runs per minute on 2 cores
    with no Python at all."""
    sweep = load_sweep_file(JAM)
    jobs = random_jobs(sweep)[: draws * len(sweep.strategies)]
    t = {"runs": len(jobs), "sim": 0.0, "wall": 0.0, "step": 0.0}
    statuses: dict[str, int] = {}
    for job in jobs:
        with warnings.catch_warnings():  # (the sweep's own validation shows them once)
            warnings.simplefilter("ignore", ScrewConstraintWarning)
            scenario = load_scenario(job.scenario or sweep.scenario, [*job.overrides, *extra])
        try:
            s = insertion_summary(run_scenario(scenario).summary)
        except Exception as exc:  # a failing run is counted, its time left out
            key = f"failed ({type(exc).__name__})"
            statuses[key] = statuses.get(key, 0) + 1
            continue
        t["sim"] += s.sim_time_s
        t["wall"] += s.wall_time_s
        t["step"] += s.mj_step_time_s or 0.0
        statuses[s.status] = statuses.get(s.status, 0) + 1
    if not t["step"]:
        print(f"jam study, first {draws} draws: no run finished ({statuses})")
        return
    per_run = 60.0 * t["runs"] / t["wall"]
    print(
        f"jam study, first {draws} draws ({t['runs']} runs, {statuses}) in one process: "
        f"{t['sim']:.0f} s simulated, {t['wall']:.0f} s end to end ({per_run:.0f} runs/min on one "
        f"core), {t['step']:.0f} s inside mj_step ({100 * t['step'] / t['wall']:.0f} %); on 2 "
        f"cores with no Python: {60 * t['runs'] * speedup / t['step']:.0f} runs/min with the "
        f"physics as it is, {60 * t['runs'] * speedup / (t['sim'] / DT_S * free_step_s):.0f} "
        "runs/min with every step at the free-space cost"
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=3000, help="steps per timing (default 3000)")
    parser.add_argument(
        "--results", type=Path, nargs="*", default=[], help="sweep or report output folders"
    )
    parser.add_argument("--jam", type=int, default=0, metavar="N", help="the jam study's N draws")
    parser.add_argument(
        "--speedup",
        type=float,
        metavar="X",
        help="take this 2-core speed-up instead of measuring it (skips the scaling and the two "
        "runs at once)",
    )
    parser.add_argument(
        "--smoke", action="store_true", help="100 steps a timing, 1 mm runs, --jam 1: seconds"
    )
    args = parser.parse_args()
    depth = SMOKE if args.smoke else TWELVE_MM
    steps, jam = (100, 1) if args.smoke else (args.steps, args.jam)
    if args.speedup is None:
        speedup = scaling(steps)["pressed on the wall"]
        runs_at_once(depth)
    else:
        speedup = args.speedup
    free_step_s = ceiling(steps)
    floors(args.results, free_step_s, speedup)
    if jam:
        jam_floor(jam, free_step_s, speedup, SMOKE if args.smoke else ())


if __name__ == "__main__":
    main()
