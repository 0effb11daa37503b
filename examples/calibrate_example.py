"""The worked example of docs/calibration.md: two logs synthesised from hidden parameters (Table
5's cell, 20 mm deep, 0.25 ms steps; linear and screw r/h 1), then a fit of friction, tilt,
azimuth and the z force bias, printing each key's hidden value, fit and interval, the run count
and wall time.

    python examples/calibrate_example.py [OUT_DIR]     (default runs/calibrate_example)
    python examples/calibrate_example.py --smoke [OUT_DIR]   (seconds: the linear log alone,
        2 mm deep at 0.5 ms, which ends before contact: the z force bias alone fitted, at most
        one evaluation a stage; into a temporary folder unless OUT_DIR)
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from screwbench.calibration import calibrate, synthesize_log
from screwbench.calibration.outputs import write_calibration

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
# Every run at 0.25 ms: at the scenario's 0.5 ms screw runs of this cell can leave the model's
# validity (benchmarks/calibrate.py: STEP_MS).
STEP = ["run.timestep_ms=0.25"]
HIDDEN = {
    "cell.friction": 0.18,
    "misalignment.hole_tilt_deg": 0.3,
    "misalignment.hole_tilt_azimuth_deg": 40.0,
    "sensor.bias_n[2]": 0.0,
}
CELL = [
    "cell.friction=0.18",
    "misalignment.hole_tilt_deg=0.3",
    "misalignment.hole_tilt_azimuth_deg=40",
    "misalignment.draw_tilt_deg=null",
    "misalignment.draw_offset_mm=null",
    "misalignment.draw_peg_offset_mm=null",
    "run.depth_mm=20",
    "run.window_mm=[1, 20]",
    *STEP,
]
STRATEGIES = (
    ["controller.strategy=linear"],
    ["controller.strategy=screw", "controller.r_over_h=1"],
)
# --smoke: a log that ends before contact fits only sensor keys (`calibrate`'s contact check);
# its z force bias is what it reads in the window (a valid run's window has a force to read)
SMOKE_STEP = ["run.timestep_ms=0.5"]
SMOKE_HIDDEN = {"sensor.bias_n[2]": 0.5}
SMOKE_CELL = [
    *CELL[:-3],
    "sensor.bias_n=[0, 0, 0.5]",
    "run.depth_mm=2",
    "run.window_mm=[1, 2]",
    *SMOKE_STEP,
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "out",
        nargs="?",
        type=Path,
        help="output folder: logs/ (kept and reused) and fit/ (default runs/calibrate_example)",
    )
    parser.add_argument("--smoke", action="store_true", help="a seconds-long fit (see above)")
    args = parser.parse_args()
    if not args.smoke:
        example(args.out or Path("runs/calibrate_example"), CELL, STRATEGIES, HIDDEN, STEP)
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp)
        example(out, SMOKE_CELL, STRATEGIES[:1], SMOKE_HIDDEN, SMOKE_STEP, max_evaluations=1)


def example(
    out: Path,
    cell: list[str],
    strategies: Sequence[list[str]],
    hidden: dict[str, float],
    step: list[str],
    max_evaluations: int = 25,
) -> None:
    """Logs of `cell` for each of `strategies` into `out`/logs (kept and reused), the fit of
    the keys of `hidden` into `out`/fit, and its table against their `hidden` values."""
    logs = []
    for i, strategy in enumerate(strategies):
        path = out / "logs" / f"log{i}.csv"
        if not path.exists():
            synthesize_log(SCENARIO, path, cell + strategy, seed=i + 1)
        logs.append(path)
    started = time.perf_counter()
    cal = calibrate(
        SCENARIO,
        logs,
        fit=list(hidden),
        fixed=step,
        out=out / "fit",
        max_evaluations=max_evaluations,
        progress=print,
    )
    write_calibration(cal, out / "fit")
    print(f"{'key':<38} {'hidden':>8} {'fitted':>10} 95 % interval")
    for i, key in enumerate(cal.keys):
        lo, hi = cal.interval(i)
        print(f"{key.name:<38} {hidden[key.name]:>8.4g} {cal.values[i]:>10.5g} {lo:.5g}-{hi:.5g}")
    print(
        f"{cal.evaluations} runs, {cal.iterations} iterations ({cal.refreshes} differenced), "
        f"{time.perf_counter() - started:.0f} s; residual RMS {cal.residual_rms}"
    )


if __name__ == "__main__":
    main()
