"""Whether this tree's runs are bit-identical to a reference tree's: the full result table
(`np.array_equal`) and every number of the summary but the timings and the code fingerprint.

The cases: Table 5 linear and screw r/h 1 and 2 (full depth and 12 mm deep), every staged
pair (`run.prune_pairs=false`), the jam_linear scenario, a screw run with a low-pass filter,
Eq. 41's damping and the measured increment, a sensor without noise, zero or drift (Table 5
draws all three by default), the taper in the elastic bore, the point-contact bench and the
UR5 cell. Each tree runs in a subprocess of its own (PYTHONPATH = its
`src`); the reference's results are cached by its commit in the temporary directory.

Run: python tools/check_identical.py --ref /path/to/reference/worktree [--only NAME ...]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHORT = ["run.depth_mm=12", "run.window_mm=[4,10]"]
SCREW = ["controller.strategy=screw"]
CASES: dict[str, tuple[str, list[str]]] = {
    "table5 linear": ("table5.yaml", []),
    "table5 screw r/h 1": ("table5.yaml", [*SCREW, "controller.r_over_h=1"]),
    "table5 screw r/h 2": ("table5.yaml", [*SCREW, "controller.r_over_h=2"]),
    "table5 linear 12 mm seed 3": ("table5.yaml", [*SHORT, "run.seed=3"]),
    "table5 screw r/h 2 12 mm seed 1": (
        "table5.yaml",
        [*SCREW, "controller.r_over_h=2", *SHORT, "run.seed=1"],
    ),
    "table5 linear, every staged pair": ("table5.yaml", ["run.prune_pairs=false"]),
    "table5 screw r/h 2, every staged pair, 12 mm": (
        "table5.yaml",
        [*SCREW, "controller.r_over_h=2", "run.prune_pairs=false", *SHORT],
    ),
    "jam_linear": ("jam_linear.yaml", []),
    "screw r/h 1, filter, damping, measured increment": (
        "table5.yaml",
        [
            *SCREW,
            "controller.r_over_h=1",
            "controller.screw_increment=actual",
            "controller.damping=[0.0005,0.0005,0.0005,0.0002,0.0002,0.0002]",
            "sensor.cutoff_hz=60",
            "sensor.bias_n=[0.1,-0.2,0.3]",
            *SHORT,
            "run.seed=7",
        ],
    ),
    "linear, sensor without noise, zero or drift": (
        "table5.yaml",
        [
            "sensor.force_noise_n=0",
            "sensor.torque_noise_nm=0",
            "sensor.bias_sd_n=0",
            "sensor.bias_sd_nm=0",
            "sensor.drift_sd_n_s=0",
            "sensor.drift_sd_nm_s=0",
            "sensor.force_lsb_n=0",
            "sensor.torque_lsb_nm=0",
            *SHORT,
        ],
    ),
    "interference taper r/h 1, 6 mm": (
        "interference_taper.yaml",
        ["run.depth_mm=6", "run.window_mm=[3,6]"],
    ),
    "point contact, short stages": ("point_contact.yaml", ["point_contact.stage_mm=0.12"]),
    "ur5 clearance, 12 mm": ("ur5_clearance.yaml", SHORT),
}
TIMINGS = {"wall_time_s", "realtime_factor", "mj_step_time_s", "fingerprint"}


def _numbers(value: Any, prefix: str = "") -> dict[str, Any]:
    """The summary flattened to key paths, timings and the fingerprint left out."""
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            if k not in TIMINGS:
                out |= _numbers(v, f"{prefix}{k}.")
        return out
    return {prefix.rstrip("."): value}


def dump(out: Path, only: list[str]) -> None:
    """Run the cases with the screwbench on the path; tables to out.npz, summaries to out.json."""
    from screwbench import run_scenario
    from screwbench.scenario import load_scenario

    tables, summaries = {}, {}
    for name in only:
        scenario, overrides = CASES[name]
        result = run_scenario(load_scenario(ROOT / "scenarios" / scenario, overrides))
        tables[name] = result.table
        summary = result.summary
        tree = summary.to_json_dict() if hasattr(summary, "to_json_dict") else summary
        summaries[name] = _numbers(tree)
    # (numpy's stub types savez's keywords as its `allow_pickle` flag's bool)
    np.savez(out.with_suffix(".npz"), **tables)  # type: ignore[arg-type]
    out.with_suffix(".json").write_text(json.dumps(summaries, default=repr))


def _run_tree(src: Path, out: Path, only: list[str]) -> None:
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, __file__, "--dump", str(out), "--only", *only]
    subprocess.run(cmd, env=env, check=True, cwd=ROOT)


def _stem(name: str) -> str:
    return hashlib.sha1(name.encode()).hexdigest()[:12]


def _commit(tree: Path) -> str:
    return subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ref", type=Path, help="the reference worktree")
    parser.add_argument("--only", nargs="+", choices=list(CASES), default=list(CASES))
    parser.add_argument("--dump", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.dump:
        dump(args.dump, args.only)
        return
    if args.ref is None:
        parser.error("--ref is required")
    cache = Path(tempfile.gettempdir()) / f"check_identical_{_commit(args.ref)}"
    missing = [n for n in args.only if not (cache / f"{_stem(n)}.npz").exists()]
    cache.mkdir(exist_ok=True)
    for name in missing:
        _run_tree(args.ref / "src", cache / _stem(name), [name])
    with tempfile.TemporaryDirectory() as tmp:
        _run_tree(ROOT / "src", Path(tmp) / "mine", args.only)
        mine_tables = np.load(Path(tmp) / "mine.npz")
        mine_summaries = json.loads((Path(tmp) / "mine.json").read_text())
        failed = 0
        for name in args.only:
            stem = cache / _stem(name)
            ref_table = np.load(stem.with_suffix(".npz"))[name]
            ref_summary = json.loads(stem.with_suffix(".json").read_text())[name]
            table = mine_tables[name]
            same_table = table.shape == ref_table.shape and np.array_equal(table, ref_table)
            differ = sorted(
                k
                for k in ref_summary.keys() | mine_summaries[name].keys()
                if ref_summary.get(k, "<missing>") != mine_summaries[name].get(k, "<missing>")
            )
            ok = same_table and not differ
            failed += not ok
            print(
                f"{'identical' if ok else 'DIFFERENT'}: {name}: table {table.shape} "
                f"{'equal' if same_table else 'differs'}, {len(ref_summary)} summary numbers"
                + (f", differ: {differ}" if differ else "")
                + f" ({mine_summaries[name].get('status')})"
            )
    print(f"{len(args.only) - failed} of {len(args.only)} cases identical to {_commit(args.ref)}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
