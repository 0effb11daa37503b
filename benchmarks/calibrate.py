"""Issue 23's validation and its goal, measured in one run (docs/calibration.md):

1. For each hidden set (friction, hole tilt and azimuth, a z force bias), two logs synthesised
   with the scenario's sensor (noise, a per-log zero and drift, quantisation): linear and screw
   r/h 1. Fit the four keys; print each key's hidden value, fit, 95 % interval, whether the
   interval covers it and the fit's error (relative; angles in deg).
2. The held-out prediction: a screw r/h 2 log of the same hidden cell against the calibrated
   scenario's r/h 2 runs (`--repeats` of them, each drawing the fitted keys): its mean F_z over
   the window inside the 95 % prediction interval of one new log from those runs
   (mean +- t(n - 1) sd sqrt(1 + 1 / n): the draws' mean and sd are estimates from n runs)?
3. With `--goal`: a four-key fit from four logs (linear, r/h 0.6, 1, 2) of the first set, timed.

    python benchmarks/calibrate.py [--sets 3] [--repeats 8] [--depth-mm 16] [--step-ms 0.25]
        [--goal] [--out DIR]
    python benchmarks/calibrate.py --smoke   (one set and the goal from 2 mm logs at 0.5 ms,
        which end before contact: the z force bias alone fitted, at most one evaluation a
        stage, 2 held-out draws, in a temporary folder; the numbers mean nothing, the path is
        the benchmark's; some 80 runs: 20 s on 2 quiet cores, 70 s on busy ones)
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any, cast

import numpy as np
from scipy import stats

from screwbench.calibration import Calibration, calibrate, read_log, synthesize_log
from screwbench.calibration.outputs import write_calibration
from screwbench.experiments import run_scenario
from screwbench.scenario import load_scenario
from screwbench.sim.result import DEPTH, FZ

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table5.yaml"
SETS = (  # friction, tilt deg, azimuth deg, z force bias N: inside Table 5's drawn ranges
    (0.18, 0.30, 40.0, 0.5),
    (0.12, 0.35, -100.0, -0.8),
    (0.22, 0.25, 160.0, 0.0),
)
KEYS = ("cell.friction", "misalignment.hole_tilt_deg", "misalignment.hole_tilt_azimuth_deg")
BIAS = "sensor.bias_n[2]"
LINEAR = ["controller.strategy=linear"]
SMOKE_DEPTH_MM = 2.0
# Every run of the validation (the logs, the fits, the predictions) steps at 0.25 ms: at the
# scenario's 0.5 ms the screw runs of these cells leave the model's validity (`sim.validity`,
# measured: the r/h 2 logs of sets 0 and 2 press 23 and 36 um into the 20 um clearance's wall,
# the goal's r/h 1 log 4.65 um against the 2 um limit of then, 3.5 um now); at 0.25 ms the
# r/h 2 logs of all three sets are valid. `--step-ms` sets it.
STEP_MS = 0.25


def screw(r_over_h: float) -> list[str]:
    return ["controller.strategy=screw", f"controller.r_over_h={r_over_h}"]


def hidden_cell(
    values: tuple[float, float, float, float], depth_mm: float, step_ms: float = STEP_MS
) -> list[str]:
    mu, tilt, azimuth, bias = values
    return [
        *numerics(step_ms),
        f"cell.friction={mu}",
        f"misalignment.hole_tilt_deg={tilt}",
        f"misalignment.hole_tilt_azimuth_deg={azimuth}",
        f"sensor.bias_n=[0, 0, {bias}]",
        "misalignment.draw_tilt_deg=null",
        "misalignment.draw_offset_mm=null",
        "misalignment.draw_peg_offset_mm=null",
        f"run.depth_mm={depth_mm}",
        f"run.window_mm=[1, {depth_mm}]",
    ]


def numerics(step_ms: float) -> list[str]:
    """The time step of every run (the mouth's finer step kept where it is finer)."""
    return [f"run.timestep_ms={step_ms}", f"run.mouth_timestep_ms={min(step_ms, 0.125)}"]


def fit(
    logs: list[Path],
    out: Path,
    step_ms: float = STEP_MS,
    *,
    keys: tuple[str, ...] = (*KEYS, BIAS),
    max_evaluations: int = 25,
) -> tuple[Calibration, float]:
    """Fit `keys` to `logs` into `out` (calibration.json, calibrated.yaml); the fit and its
    wall time (s)."""
    started = time.perf_counter()
    cal = calibrate(
        SCENARIO,
        logs,
        fit=list(keys),
        fixed=numerics(step_ms),
        out=out,
        max_evaluations=max_evaluations,
        progress=lambda line: None,
    )
    write_calibration(cal, out)
    return cal, time.perf_counter() - started


def mean_fz(table_fz: np.ndarray, depth: np.ndarray, window: tuple[float, float]) -> float:
    inside = (depth >= window[0]) & (depth <= window[1])
    return float(table_fz[inside].mean())


def validate(
    values: tuple[float, float, float, float],
    s: int,
    folder: Path,
    *,
    depth_mm: float,
    repeats: int,
    step_ms: float = STEP_MS,
    keys: tuple[str, ...] = (*KEYS, BIAS),
    max_evaluations: int = 25,
) -> dict[str, object]:
    """One hidden set: its logs, the fit of `keys`, the held-out prediction (module docstring,
    1-2)."""
    window = (depth_mm - 6.0, depth_mm)
    cell = hidden_cell(values, depth_mm, step_ms)
    logs = [
        synthesize_log(SCENARIO, folder / "linear.csv", cell + LINEAR, seed=10 * s + 1),
        synthesize_log(SCENARIO, folder / "screw1.csv", cell + screw(1), seed=10 * s + 2),
    ]
    held_out = synthesize_log(SCENARIO, folder / "screw2.csv", cell + screw(2), seed=10 * s + 3)
    cal, wall = fit(logs, folder / "fit", step_ms, keys=keys, max_evaluations=max_evaluations)
    log = read_log(held_out)
    measured = mean_fz(log.wrench[:, 2], log.depth_mm, window)
    predicted: list[float] = []
    invalid: list[str] = []
    for seed in range(repeats):
        run = load_scenario(
            folder / "fit" / "calibrated.yaml",
            [
                *screw(2),
                *numerics(step_ms),
                f"run.seed={seed}",
                f"run.depth_mm={depth_mm}",
                f"run.window_mm=[1, {depth_mm}]",
            ],
        )
        result = run_scenario(run)
        if not result.summary.is_valid:  # not a prediction (sim.validity)
            invalid.append(result.summary.invalid_reasons[0])
            continue
        predicted.append(mean_fz(result.table[:, FZ], result.table[:, DEPTH], window))
    mean, sd = float(np.mean(predicted)), float(np.std(predicted, ddof=1))
    n = len(predicted)
    band = float(stats.t.ppf(0.975, n - 1)) * sd * np.sqrt(1.0 + 1.0 / n)
    return {
        "keys": fitted_keys(cal, values),
        "runs": cal.evaluations,
        "iterations": cal.iterations,
        "refreshes": cal.refreshes,
        "wall_s": wall,
        "window": window,
        "held_out": (measured, mean, band, 2 * sd),
        "held_out_inside": abs(measured - mean) <= band,
        "invalid": invalid,
        "outside": list(cal.outside_validity),
        "draws": len(predicted),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=3, help="hidden sets validated (default 3)")
    parser.add_argument(
        "--repeats", type=int, default=8, help="calibrated runs per held-out prediction"
    )
    parser.add_argument("--depth-mm", type=float, default=16.0, help="insertion depth of the logs")
    parser.add_argument("--goal", action="store_true", help="also the timed four-log fit")
    parser.add_argument("--step-ms", type=float, default=STEP_MS, help="MuJoCo step, ms")
    parser.add_argument("--out", type=Path, help="output folder (default runs/bench_calibrate)")
    parser.add_argument("--smoke", action="store_true", help="every step, short (20-70 s)")
    args = parser.parse_args()
    if args.smoke:
        with tempfile.TemporaryDirectory() as tmp:
            smoke = dict(sets=1, repeats=2, depth_mm=SMOKE_DEPTH_MM, step_ms=0.5, goal=True)
            benchmark(argparse.Namespace(**{**vars(args), **smoke, "out": args.out or Path(tmp)}))
        return
    benchmark(args)


def benchmark(args: argparse.Namespace) -> None:
    """The validation of `args.sets` hidden sets, and the goal with `args.goal`; with
    `args.smoke`, the bias alone (its logs end before contact) at most one evaluation a stage."""
    out = args.out or Path("runs/bench_calibrate")
    keys, evaluations = ((BIAS,), 1) if args.smoke else ((*KEYS, BIAS), 25)
    for s, values in enumerate(SETS[: args.sets]):
        result = validate(
            values,
            s,
            out / f"set{s}",
            depth_mm=args.depth_mm,
            repeats=args.repeats,
            step_ms=args.step_ms,
            keys=keys,
            max_evaluations=evaluations,
        )
        print(
            f"set {s}: hidden {values}; {result['runs']} runs, {result['iterations']} "
            f"iterations ({result['refreshes']} differenced), {result['wall_s']:.0f} s"
        )
        print_keys(result["keys"])  # type: ignore[arg-type]
        measured, mean, band, two_sd = cast(tuple[float, ...], result["held_out"])
        inside = "inside" if result["held_out_inside"] else "OUTSIDE"
        print(
            f"  held out r/h 2: mean F_z over {result['window']} mm measured {measured:.2f} N, "
            f"predicted {mean:.2f} +- {band:.2f} N (95 % prediction interval of one log from "
            f"{result['draws']} valid draws; 2 sd: {two_sd:.2f}): "
            f"{inside}"
        )
        for reason in cast(list[str], result["outside"]):
            print(f"  a fitted value's run outside the model's validity: {reason}")
        for reason in cast(list[str], result["invalid"]):
            print(f"  a held-out draw outside the model's validity (left out): {reason}")
    if args.goal:
        cell = hidden_cell(SETS[0], args.depth_mm, args.step_ms)
        folder = out / "goal"
        logs = [
            synthesize_log(SCENARIO, folder / f"log{i}.csv", cell + strategy, seed=100 + i)
            for i, strategy in enumerate([LINEAR, screw(0.6), screw(1), screw(2)])
        ]
        cal, wall = fit(logs, folder / "fit", args.step_ms, keys=keys, max_evaluations=evaluations)
        print(
            f"goal: {len(cal.keys)} keys from {len(logs)} logs: {wall:.0f} s, "
            f"{cal.evaluations} runs, {cal.iterations} iterations ({cal.refreshes} "
            "differenced); the goal is 300 s"
        )
        print_keys(fitted_keys(cal, SETS[0]))


def fitted_keys(cal: Calibration, values: tuple[float, ...]) -> list[tuple[Any, ...]]:
    """(name, hidden, fitted, interval, determined) of the fitted keys the hidden set gives."""
    hidden = dict(zip((*KEYS, BIAS), values, strict=True))
    return [
        (key.name, hidden[key.name], float(cal.values[i]), cal.interval(i), cal.determined[i])
        for i, key in enumerate(cal.keys)
        if key.name in hidden
    ]


def print_keys(keys: list[tuple[Any, ...]]) -> None:
    """Each key's hidden value, fit, interval, whether it covers and the error."""
    for name, truth, fitted, (lo, hi), determined in keys:
        error = fitted - truth
        if name.endswith("_deg"):
            shown = f"{error:+.4f} deg"
        elif truth:
            shown = f"{error / truth:+.2%}"
        else:
            shown = f"{error:+.3f}"
        covered = "covers" if lo <= truth <= hi else "MISSES"
        flag = "" if determined else " (not determined)"
        print(
            f"  {name:<38} {truth:>8.4g} {fitted:>10.5g} "
            f"[{lo:.5g}, {hi:.5g}] {covered} ({shown}){flag}"
        )


if __name__ == "__main__":
    main()
