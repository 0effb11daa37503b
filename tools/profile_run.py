"""Where one run's time goes: per contact stage, MuJoCo's step and narrow phase (its timers);
per control period, the Python around the steps (the loop's parts, timed in place).

Prints, for one run of SCENARIO (default scenarios/table5.yaml) with KEY=VALUE overrides: for
each stage (approach, mouth, side) the MuJoCo steps, us per step and per narrow phase, and the
wall time; then the loop's parts in us per call and per control period.

Run: python tools/profile_run.py [SCENARIO] [KEY=VALUE ...]
e.g. python tools/profile_run.py scenarios/table5.yaml run.prune_pairs=false
"""

from __future__ import annotations

import argparse
import functools
import time
from collections import defaultdict
from pathlib import Path

import mujoco
import numpy as np

import screwbench.cell.run_state as run_state
import screwbench.cell.sensor as sensor
import screwbench.cell.stepping as stepping
import screwbench.sim.insertion as insertion
from screwbench import load_scenario, run_scenario

DEFAULT = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
STAGES = {
    (False, False, False): "approach",
    (True, False, False): "mouth",
    (False, True, False): "side (capsule)",
    (False, False, True): "side (cylinder)",
}
# (a part never called in a run is not printed: `_mj_step` and `_step_pruned` run without the
# error control, `run.error_control=false`; with it, `_step_controlled`)
PARTS = [
    (stepping.Stepper, "_mj_step", "MuJoCo steps"),
    (stepping.Stepper, "_step_pruned", "a pruned period (steps, checks, repeats)"),
    (stepping.Stepper, "_step_controlled", "an error-controlled period (steps, checks)"),
    (run_state.RunState, "stage_contacts", "stage update and pair selection"),
    (insertion._Loop, "_next_set_point", "Eq. 41/42 and the Jacobian solve"),
    (sensor.WrenchReader, "read_floats", "the sensor model"),
    (insertion._Loop, "run", "the whole loop"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "scenario",
        nargs="?",
        type=Path,
        default=DEFAULT,
        help="scenario YAML (default scenarios/table5.yaml)",
    )
    parser.add_argument("overrides", nargs="*", metavar="KEY=VALUE", help="scenario overrides")
    parsed = parser.parse_args()
    path, args = parsed.scenario, list(parsed.overrides)
    if "=" in str(path):  # overrides only: the default scenario
        path, args = DEFAULT, [str(path), *args]
    per_stage: dict[str, np.ndarray] = defaultdict(lambda: np.zeros(3))
    spent: dict[str, float] = defaultdict(float)
    calls: dict[str, int] = defaultdict(int)
    T = mujoco.mjtTimer
    advance = stepping.Stepper.advance

    def staged_advance(self):
        d, stages = self.data, self.run.stages
        name = STAGES.get(stages.active, "no stages") if stages else "no stages"
        before = (d.timer[T.mjTIMER_STEP].duration, d.timer[T.mjTIMER_COL_NARROW].duration)
        steps = d.timer[T.mjTIMER_STEP].number
        out = advance(self)
        per_stage[name] += [
            d.timer[T.mjTIMER_STEP].duration - before[0],
            d.timer[T.mjTIMER_COL_NARROW].duration - before[1],
            d.timer[T.mjTIMER_STEP].number - steps,
        ]
        return out

    stepping.Stepper.advance = staged_advance  # type: ignore[method-assign]  # (this process)
    for owner, name, label in PARTS:
        f = getattr(owner, name)

        @functools.wraps(f)
        def timed(*a, _f=f, _label=label, **k):
            t0 = time.perf_counter()
            try:
                return _f(*a, **k)
            finally:
                spent[_label] += time.perf_counter() - t0
                calls[_label] += 1

        setattr(owner, name, timed)
    result = run_scenario(load_scenario(path, args))
    s = result.summary
    print(
        f"{path.name} {' '.join(args)}: {s.status}, {s.sim_time_s:.1f} s simulated in "
        f"{s.wall_time_s:.2f} s (MuJoCo's timers on: slower than a plain run)"
    )
    for name, (step_s, narrow_s, n) in per_stage.items():
        if n:
            print(
                f"  {name:16s} {int(n):7d} steps  {1e6 * step_s / n:6.1f} us/step  narrow phase "
                f"{1e6 * narrow_s / n:6.1f} us/step  {step_s:.2f} s"
            )
    periods = calls["stage update and pair selection"] or 1
    for _, _, label in PARTS:
        if calls[label]:
            print(
                f"  {label:42s} {spent[label]:6.2f} s  {1e6 * spent[label] / calls[label]:8.1f} "
                f"us/call  {1e6 * spent[label] / periods:8.1f} us/period"
            )


if __name__ == "__main__":
    main()
