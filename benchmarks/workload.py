"""What each of MuJoCo's left-out computations (`cell.workload`, the Stepper's sensors) buys a run,
in one process: Table 5 runs end to end with all of them, with each one put back, and with none.

Prints, for a Table 5 linear run and a screw run at r/h 2 (`--depth-mm` deep, default 12): the
realtime factor end to end and inside mj_step of each variant, best of `--rounds` interleaved
rounds (these machines are noisy: the variants alternate within each round), and each one's
ratio to the variant with every computation left out. The variants put back, one at a time:
the static bodies' kinematics (MuJoCo's sleep filter off), the collision bits that match
nothing, the arm's table test every step, the sensors in every step, the switched-off pairs'
tests on their peg side (`cell.stages`: only the fixture side parked). The results are the same
in all of them (tools/check_identical.py); only the time moves.

Run: python benchmarks/workload.py [--rounds 5] [--depth-mm 12]
     python benchmarks/workload.py --smoke   (one round 1 mm deep: seconds)

The variants put the computations back by patching the cell's internals (`mock.patch`): no
scenario key switches them (`run.prune_pairs` is the one switch a run has, measured by
benchmarks/run.py), since each is bit-identical and only slower; a renamed internal fails
this benchmark's smoke test (tests/test_benchmarks.py).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from unittest import mock

import screwbench.cell.build as build
import screwbench.cell.run_state as run_state
import screwbench.cell.stages as stages
import screwbench.cell.stepping as stepping
from screwbench import load_scenario, run_scenario
from screwbench.experiments.base import insertion_summary

ROOT = Path(__file__).resolve().parents[1]
RUNS = {
    "Table 5 linear": [],
    "Table 5 screw r/h 2": ["controller.strategy=screw", "controller.r_over_h=2"],
}


def _no_table_reach(model, arm_contype):
    return None


def _peg_side_unparked() -> mock._patch:
    """Switched-off pairs keep their peg geom (only the fixture side parked, as before)."""
    init = stages.PairSwitch.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.peg_parking = self.pegs

    return mock.patch.object(stages.PairSwitch, "__init__", patched)


PUT_BACK: dict[str, Callable[[], mock._patch]] = {
    "static bodies stepped": lambda: mock.patch.object(
        build, "skip_static_bodies", lambda spec: None
    ),
    "unmatched bits kept": lambda: mock.patch.object(build, "clear_unmatched_bits", lambda m: None),
    "arm/table every step": lambda: mock.patch.object(run_state.TableReach, "of", _no_table_reach),
    "sensors every step": lambda: mock.patch.object(stepping, "_SENSOR", 0),
    "parked pairs' peg side": _peg_side_unparked,
}
VARIANTS = {"all left out": [], **{k: [k] for k in PUT_BACK}, "none left out": list(PUT_BACK)}


@contextmanager
def _variant(names: list[str]) -> Iterator[None]:
    with ExitStack() as stack:
        for name in names:
            stack.enter_context(PUT_BACK[name]())
        yield


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--depth-mm", type=float, default=12.0)
    parser.add_argument("--smoke", action="store_true", help="one round 1 mm deep")
    args = parser.parse_args()
    if args.smoke:
        args.rounds, args.depth_mm = 1, 1.0
    depth = [f"run.depth_mm={args.depth_mm:g}", f"run.window_mm=[0,{args.depth_mm:g}]"]
    best = {(run, v): (0.0, 0.0) for run in RUNS for v in VARIANTS}
    for _ in range(args.rounds):
        for run, overrides in RUNS.items():
            scenario = load_scenario(ROOT / "scenarios" / "table5.yaml", [*overrides, *depth])
            for variant, names in VARIANTS.items():
                with _variant(names):
                    s = insertion_summary(run_scenario(scenario).summary)
                end_to_end = s.sim_time_s / s.wall_time_s
                raw = s.sim_time_s / (s.mj_step_time_s or float("nan"))
                e, r = best[run, variant]
                best[run, variant] = (max(e, end_to_end), max(r, raw))
    print(f"best of {args.rounds} interleaved rounds, {args.depth_mm:g} mm deep, realtime factors:")
    for run in RUNS:
        e0, r0 = best[run, "none left out"]
        print(f"{run}:")
        for variant in VARIANTS:
            e, r = best[run, variant]
            print(
                f"  {variant:22s} end to end x{e:5.1f} (x{e / e0:.2f} of none left out), "
                f"inside mj_step x{r:5.1f} (x{r / r0:.2f})"
            )


if __name__ == "__main__":
    main()
