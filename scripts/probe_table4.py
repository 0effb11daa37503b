"""Table 4 under overrides: the taper's f_a, M_t and R_h from the steady reading and from the
peaks of F_z and M_z (the paper's), linear and r/h 0.3, 1, 4 on 2 processes (docs/experiments.md:
the rubber body).

Run: python scripts/probe_table4.py [--rows 0,0.3,1,4] [KEY=VALUE ...]
e.g. interference.rubber_free_length_mm=5, or run.timestep_ms=0.125 for its convergence.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from screwbench import paper, run_scenario
from screwbench.scenario import load_scenario

TAPER = Path(__file__).resolve().parents[1] / "scenarios" / "interference_taper.yaml"


def _row(args: tuple[float, list[str]]) -> tuple[float, dict]:
    k, overrides = args
    strategy = ["controller.strategy=linear"] if k == 0 else [f"controller.r_over_h={k:g}"]
    return k, run_scenario(load_scenario(TAPER, [*overrides, *strategy])).summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", default="0,0.3,1,4", help="r/h values, 0 for linear")
    parser.add_argument("overrides", nargs="*", help="KEY=VALUE scenario overrides")
    args = parser.parse_args()
    rows = [(float(k), args.overrides) for k in args.rows.split(",")]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(_row, rows))
    print("overrides:", " ".join(args.overrides) or "(none)")
    for k, s in results:
        hw = s.get("h_w_theory_mm") or 0.0
        rh = 100 * s["h_w_mm"] / hw if hw and s.get("h_w_mm") else 0.0
        rh_peaks = 100 * s["h_w_peaks_mm"] / hw if hw and s.get("h_w_peaks_mm") else 0.0
        mt_paper, fa_paper, _, _ = paper.TABLE4.get(k, (0.0, 0.0, 0.0, 0.0))
        print(
            f"r/h {k:4g}: f_a {s['fa_n']:6.2f} N, M_t {s['mt_nm']:6.3f} N m, R_h {rh:5.1f} % | "
            f"peaks {s['fa_peak_n']:6.2f} N, {s['mt_peak_nm']:6.3f} N m, R_h {rh_peaks:5.1f} % | "
            f"wind-up {s['windup_deg']:.2f} of {s['stroke_deg']:.2f} deg | paper {fa_paper} N, "
            f"{mt_paper} N m | {s['status']}{' (invalid)' if s.get('invalid_reasons') else ''}"
        )


if __name__ == "__main__":
    main()
