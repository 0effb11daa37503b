"""Raw speed of the cell: microseconds per mj_step in free space and in wall contact.

Prints, from one run on this machine: us per step for the arm holding still above the hole
(switched as a run has it there: no staged pair acts, the arm's table test is off) and for the
peg pressed against the bore wall (20 N), with every side pair evaluated and with only those
the peg can reach within a control period (`cell.reach`, and the arm's table test off while no
link can reach the table: `cell.workload`), then the same pressed peg stepped by control
periods through the `Stepper` as a run steps it (the sensors computed in each period's last
step only; the time inside mj_step), and the realtime factor (timestep / step time) of each.
With `--against REV` it measures the cell of that git revision too, in the same run (a
temporary worktree; three interleaved rounds each, best of each), and prints each line's cost
in both trees and their ratio.

Run: python benchmarks/cell.py [--robot irb1200_5_09] [--steps 5000] [--against 30f68b6]
     python benchmarks/cell.py --smoke   (200 steps a timing: seconds)
"""

from __future__ import annotations

import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco

from screwbench import CellConfig, build_cell
from screwbench.cell.motion import press_against_wall
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper

LINES = (
    "free space",
    "wall contact",
    "wall contact, reachable pairs only",
    "wall contact, stepped as a run steps",
)


def _time_steps(model: mujoco.MjModel, data: mujoco.MjData, steps: int) -> float:
    """Seconds per mj_step, best of three batches."""
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        best = min(best, (time.perf_counter() - start) / steps)
    return best


def _this_script(tree: Path) -> Path:
    """This benchmark in the worktree `tree` (scripts/bench_cell.py before it moved here)."""
    moved = tree / "benchmarks" / "cell.py"
    return moved if moved.exists() else tree / "scripts" / "bench_cell.py"


def _against(rev: str, steps: int, robot: str) -> None:
    """This script here and at `rev`, interleaved in subprocesses: in-contact us/step of both."""
    root = Path(__file__).resolve().parents[1]
    patterns = {
        label: re.compile(rf"{re.escape(label)}\s*:\s+([0-9.]+) us/step") for label in LINES
    }
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "rev"
        subprocess.run(
            ["git", "-C", str(root), "worktree", "add", "--detach", str(tree), rev],
            check=True,
            capture_output=True,
        )
        try:
            best = {name: dict.fromkeys(LINES, float("inf")) for name in ("this", rev)}
            for _ in range(3):
                for name, src in (("this", root), (rev, tree)):
                    env = {**os.environ, "PYTHONPATH": str(src / "src")}
                    out = subprocess.run(
                        [
                            sys.executable,
                            str(_this_script(src)),
                            "--steps",
                            str(steps),
                            "--robot",
                            robot,
                        ],
                        env=env,
                        capture_output=True,
                        text=True,
                        check=True,
                    ).stdout
                    for label, pattern in patterns.items():
                        if found := pattern.search(out):
                            best[name][label] = min(best[name][label], float(found.group(1)))
        finally:
            subprocess.run(
                ["git", "-C", str(root), "worktree", "remove", "--force", str(tree)],
                check=False,
                capture_output=True,
            )
    print(f"best of 3 interleaved rounds, us per step (this tree / {rev}):")
    for label in LINES:
        mine, theirs = best["this"][label], best[rev][label]
        if math.isfinite(theirs):
            print(f"  {label:36s} {mine:6.1f} / {theirs:6.1f}: ratio {mine / theirs:.2f}")
        else:
            print(f"  {label:36s} {mine:6.1f} / (not measured there)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="irb1200_5_09")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--against", metavar="REV", help="also measure the cell of this revision")
    parser.add_argument("--smoke", action="store_true", help="200 steps a timing (seconds)")
    args = parser.parse_args()
    if args.smoke:
        args.steps = 200
    if args.against:
        _against(args.against, args.steps, args.robot)
        return
    cell = build_cell(CellConfig(robot=args.robot))
    m = cell.model
    dt = m.opt.timestep

    free_run = RunState(cell)
    free = free_run.data
    # as a run has it above the hole: every staged pair and the arm's table test off (no link
    # can reach the table within a period), the same switching the pressed lines get below
    free_run.stage_contacts(0.012)
    t_free = _time_steps(free_run.model, free, args.steps)

    run = RunState(cell)
    pressed = run.data
    press_against_wall(run, 20.0, 0.01)
    for _ in range(300):
        mujoco.mj_step(run.model, pressed)
    ncon = pressed.ncon
    t_contact = _time_steps(run.model, pressed, args.steps)
    # The pairs a resting peg can reach within a 12 ms control period (`cell.reach`); the
    # state is re-pressed from the same start so that both measure the same contact.
    run.stage_contacts(0.012)
    assert run.stages is not None
    acting, pruned = int(run.stages.acting.sum()), run.stages.pruned
    t_pruned = _time_steps(run.model, pressed, args.steps)
    # As a run steps: control periods through the Stepper (from the same pressed state)
    stepper = Stepper(run, 0.012)
    periods = max(1, args.steps // stepper.substeps)
    t_run = float("inf")
    for _ in range(3):
        stepper.step_time_s, before = 0.0, pressed.time
        for _ in range(periods):
            stepper.advance()
        t_run = min(t_run, stepper.step_time_s / round((pressed.time - before) / dt))

    print(
        f"cell {cell.profile.name}: timestep {dt * 1e3:g} ms, {cell.config.hole_facets} "
        f"wall facets, {m.npair} peg/hole pairs, nv = {m.nv}"
    )
    print(f"  free space   : {t_free * 1e6:7.1f} us/step  realtime x{dt / t_free:6.1f}")
    print(
        f"  wall contact : {t_contact * 1e6:7.1f} us/step  realtime x{dt / t_contact:6.1f}"
        f"  ({ncon} contacts, peg pressed at 20 N, every side pair evaluated)"
    )
    print(
        f"  wall contact, reachable pairs only: {t_pruned * 1e6:7.1f} us/step  realtime "
        f"x{dt / t_pruned:6.1f}  ({acting} of the stage's pairs act"
        f"{'' if pruned else ', none pruned'})"
    )
    print(
        f"  wall contact, stepped as a run steps: {t_run * 1e6:7.1f} us/step  realtime "
        f"x{dt / t_run:6.1f}  (control periods of 12 ms, the sensors in each one's last step)"
    )
    print(
        f"  contact / free step cost ratio: {t_contact / t_free:.2f} every pair, "
        f"{t_pruned / t_free:.2f} reachable pairs only"
    )


if __name__ == "__main__":
    main()
