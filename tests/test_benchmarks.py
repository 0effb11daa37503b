"""Every benchmark in benchmarks/ and the worked example in examples/ run end to end in their
`--smoke` mode (short runs, every loop once), and the probes of tools/ on a 1 mm run: exit 0,
the lines each one reports printed, nothing written outside a temporary folder. A script that
calls a renamed function or patches an internal that moved (benchmarks/workload.py,
benchmarks/run.py, tools/profile_run.py, tools/probe_contact_dropout.py) fails here.

One interpreter runs the smokes one after another, each as `python SCRIPT --smoke` would
(runpy, as __main__; their process pools fork from it; the probes last, as they patch for
the rest of the process what they time or watch): the simulation stack is imported once,
not once a script (1.5-2 s each on 2 cores). The calibration benchmark's smoke (two fits of
some 80 runs, 25-30 s of CPU) is `slow`; the worked example runs the same fit on one log."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.xdist_group("benchmarks")  # one worker: the smokes run once

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted(p.stem for p in (ROOT / "benchmarks").glob("*.py"))
SLOW = {"calibrate"}
# the Dask cluster and mujoco.batch's threads last: the pools of the others fork from this
# interpreter, better before any of them started threads
LAST = ("floor", "sweep")

# name: (the lines its smoke prints, as regular expressions, one match each)
REPORTS: dict[str, list[str]] = {
    "calibrate": [
        r"^set 0: hidden \(0\.18, 0\.3, 40\.0, 0\.5\); \d+ runs, \d+ iterations",
        r"^  sensor\.bias_n\[2\] +0\.5 +[0-9.]+ \[[0-9.]+, [0-9.]+\] (covers|MISSES)",
        r"^  held out r/h 2: mean F_z over \(-4\.0, 2\.0\) mm measured -?[0-9.]+ N, predicted",
        r"^goal: 1 keys from 4 logs: \d+ s, \d+ runs",
    ],
    "cell": [
        r"^cell irb1200_5_09: timestep 0\.5 ms, 32 wall facets",
        r"^  free space   : +[0-9.]+ us/step",
        r"^  wall contact : +[0-9.]+ us/step .*every side pair evaluated",
        r"^  wall contact, reachable pairs only: +[0-9.]+ us/step",
        r"^  wall contact, stepped as a run steps: +[0-9.]+ us/step",
        r"^  contact / free step cost ratio: [0-9.]+ every pair, [0-9.]+ reachable pairs only",
    ],
    "convergence": [
        r"^table5, 1 drawn repeats; R'_Fz",
        r"^  default +",
        r"^  impratio 100 +",
        r"^  friction regularisation: impratio \(10\) +vs impratio 100 +R' +[0-9.]+ pp",
    ],
    "domain": [
        r"^== H7/g6 on 30 mm$",
        r"^  defaults: \d of 2 valid, \d passed through a wall, \d refused",
        r"^  cost on the reference's draws, default: [0-9.]+ s, [0-9.]+ M steps",
        r"^  cost on the reference's draws, reference: [0-9.]+ s, [0-9.]+ M steps",
    ],
    "error_control": [
        r"^== tight$",
        r"^  before \(0\.5 ms, 0\.125 in the mouth, no control, no noslip\): wall",
        r"^  default \(error control, 0\.5 ms\): wall",
        r"^  reference 0\.125 ms: wall [0-9.]+ s, [0-9.]+ M MuJoCo steps",
        r"^    r/h 1: \d/1 valid, statuses differing from the reference",
    ],
    "floor": [
        r"^free space \(\d+ contacts\): loop [0-9.]+ us/step; mujoco\.batch of 8: 1 thread",
        r"^pressed on the wall \(\d+ contacts\): loop [0-9.]+ us/step",
        r"^two 1 mm Table 5 runs: one after the other [0-9.]+ s; two threads of one process",
        r"^free-space step at 0\.5 ms: [0-9.]+ us: one core at most x\d+ realtime",
        # the sweep folder the test writes (`_sweep_folder`): 2 runs, 30 s simulated, 3 s
        r"^\S+sweep: 2 runs, 30 s simulated, 3 s of run wall time \(10\.0x realtime\); with no "
        r"Python, on 2 cores: \d+ s with the physics as it is",
        r"^jam study, first 1 draws \(3 runs, \{.*\}\) in one process: [0-9.]+ s simulated",
    ],
    "robustness": [
        r"^robustness: 1 draws, 3 runs$",
        r"^  linear +1 [a-z]+$",
        r"^  max penetration: [0-9.]+ um in the window",
        r"^  screw_1: no usable draw$",
        r"^  no contact in the window: linear \d+ %, screw_1 \d+ %, screw_2 \d+ %$",
        r"^  against a uniform 0\.125 ms reference, 3 runs on 1 draws: \d default runs invalid",
    ],
    "run": [
        r"^Table 5 linear, reachable pairs: [0-9.]+ s simulated in [0-9.]+ s",
        r"^Table 5 screw r/h 2, every staged pair: ",
        r"^  pruning speed-up \(screw r/h 2\): end to end x[0-9.]+, raw stepping x[0-9.]+",
        r"^2-run sweep \(depth 1 mm\): 1 worker [0-9.]+ s .* speed-up x[0-9.]+",
        r"^jam study \(scenarios/jam_rate\.yaml, 1 draws, 3 runs\) on 2 workers: ",
    ],
    "sweep": [
        r"^2 runs \(Table 5 at 1 mm\):$",
        r"^  process pool, 1 worker : +[0-9.]+ runs/min",
        r"^  process pool, 2 workers: +[0-9.]+ runs/min +\(x[0-9.]+\)",
        r"^  Dask LocalCluster, 2   : +[0-9.]+ runs/min",
    ],
    "table4_sensitivity": [
        r"^ +R_h % at r/h 1$",
        r"^paper +90\.0$",
        r"^baseline +\| peaks +[0-9.]+ \(RMS +[0-9.]+ pp, (rising|not rising)\) \| steady ",
    ],
    "workload": [
        r"^best of 1 interleaved rounds, 1 mm deep, realtime factors:$",
        *(
            rf"^  {re.escape(variant)} +end to end x +[0-9.]+ \(x[0-9.]+ of none left out\)"
            for variant in (
                "all left out",
                "static bodies stepped",
                "unmatched bits kept",
                "arm/table every step",
                "sensors every step",
                "parked pairs' peg side",
                "none left out",
            )
        ),
    ],
}
ONE_MM = ["run.depth_mm=1", "run.window_mm=[0,1]"]
# tool: (its arguments, the lines it prints)
TOOLS: dict[str, tuple[list[str], list[str]]] = {
    "profile_run": (
        ONE_MM,
        [
            r"^table5\.yaml run\.depth_mm=1 run\.window_mm=\[0,1\]: \w+, [0-9.]+ s simulated",
            r"^  mouth +\d+ steps +[0-9.]+ us/step  narrow phase +[0-9.]+ us/step",
            *(
                rf"^  {re.escape(part)} +[0-9.]+ s +[0-9.]+ us/call +[0-9.]+ us/period$"
                for part in (
                    "an error-controlled period (steps, checks)",
                    "stage update and pair selection",
                    "Eq. 41/42 and the Jacobian solve",
                    "the sensor model",
                    "the whole loop",
                )
            ),
        ],
    ),
    "probe_contact_dropout": (
        ONE_MM,
        [r"^linear_00010: \w+, deepest [0-9.]+ um at [0-9.]+ mm$"],
    ),
}
EXAMPLE_REPORT = [
    r"^1 log, 1 key: at most \d+ runs",
    r"^sensor\.bias_n\[2\] +0\.5 +[0-9.]+ [0-9.]+-[0-9.]+$",
    r"^\d+ runs, \d+ iterations \(\d+ differenced\), \d+ s; residual RMS",
]


# Runs each [script, *args] as `python SCRIPT ARGS` would, one after another; writes
# {script: [exit code, stdout, stderr, seconds]} to the file named by its first argument.
CHILD = """
import contextlib, io, json, runpy, sys, time, traceback
answers, into, commands = {}, sys.argv[1], json.loads(sys.argv[2])
for script, *args in commands:
    sys.argv = [script, *args]
    out, err, code, start = io.StringIO(), io.StringIO(), None, time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            runpy.run_path(script, run_name="__main__")
        except SystemExit as exc:
            code = exc.code
        except BaseException:
            code = traceback.format_exc()
    answers[script] = [code, out.getvalue(), err.getvalue(), time.perf_counter() - start]
with open(into, "w") as f:
    json.dump(answers, f)
"""


def _sweep_folder(folder: Path) -> Path:
    """A sweep folder of two runs (results.csv and each run's summary.json): 12 + 18 s
    simulated in 1 + 2 s of run wall time, 0.5 + 1.5 s inside mj_step."""
    folder.mkdir(parents=True)
    (folder / "results.csv").write_text("name,sim_time_s,wall_time_s\na,12,1\nb,18,2\n")
    for name, step_s in (("a", 0.5), ("b", 1.5)):
        (folder / name).mkdir()
        (folder / name / "summary.json").write_text(json.dumps({"mj_step_time_s": step_s}))
    return folder


def _smokes(commands: list[list[str]], tmp: Path) -> dict[str, list[Any]]:
    """Each command ([script, *args]) in one child interpreter with this tree's
    screwbench, its working directory `tmp`/cwd (left empty: asserted); the answers by script."""
    cwd, answers = tmp / "cwd", tmp / "answers.json"
    cwd.mkdir()
    path = os.pathsep.join(p for p in (str(ROOT / "src"), os.environ.get("PYTHONPATH")) if p)
    child = subprocess.run(
        [sys.executable, "-c", CHILD, str(answers), json.dumps(commands)],
        cwd=cwd,
        env=dict(os.environ, PYTHONPATH=path),
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert child.returncode == 0, child.stderr
    assert list(cwd.iterdir()) == []  # (every output in a temporary folder)
    return json.loads(answers.read_text())


def _check(answer: list[Any], patterns: list[str], name: str) -> None:
    """Exit 0 (or no exit) and one line matching each of `patterns`."""
    code, out, err, _ = answer
    assert code in (0, None), f"{name}: exit {code}\n{err}"
    for pattern in patterns:
        assert re.search(pattern, out, re.MULTILINE), f"{name}: no line {pattern!r} in\n{out}"


@pytest.fixture(scope="module")
def smokes(tmp_path_factory) -> dict[str, list[Any]]:
    """The smokes of every benchmark but the `SLOW` ones, the worked example's, the tools'."""
    tmp = tmp_path_factory.mktemp("smokes")
    names = [n for n in BENCHMARKS if n not in SLOW and n not in LAST]
    names += [n for n in LAST if n in BENCHMARKS]
    sweep = str(_sweep_folder(tmp / "sweep"))
    commands = [
        [str(ROOT / "examples" / "calibrate_example.py"), "--smoke"],
        *(
            [str(ROOT / "benchmarks" / f"{n}.py"), "--smoke"]
            + (["--results", sweep] if n == "floor" else [])
            for n in names
        ),
        *([str(ROOT / "tools" / f"{n}.py"), *args] for n, (args, _) in TOOLS.items()),
    ]
    answers = _smokes(commands, tmp)
    return {Path(script).stem: answer for script, answer in answers.items()}


def test_every_benchmark_has_its_smoke_checked():
    assert set(REPORTS) == set(BENCHMARKS)
    assert SLOW.issubset(BENCHMARKS) and set(LAST).issubset(BENCHMARKS)


@pytest.mark.parametrize("name", sorted(set(BENCHMARKS) - SLOW))
def test_benchmark_smoke(name, smokes):
    _check(smokes[name], REPORTS[name], name)


def test_worked_example_smoke(smokes):
    _check(smokes["calibrate_example"], EXAMPLE_REPORT, "calibrate_example")


@pytest.mark.parametrize("name", sorted(TOOLS))
def test_tool_on_a_short_run(name, smokes):
    _check(smokes[name], TOOLS[name][1], name)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW))
def test_slow_benchmark_smoke(name, tmp_path):
    answers = _smokes([[str(ROOT / "benchmarks" / f"{name}.py"), "--smoke"]], tmp_path)
    _check(answers[str(ROOT / "benchmarks" / f"{name}.py")], REPORTS[name], name)
