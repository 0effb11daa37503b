"""The convergence study: every numerical device of the clearance-fit cell moved toward its
physical or exact limit, on drawn Table 5 repeats (`benchmarks/convergence.py`,
docs/robustness.md).

The control period is not among them: it is the robot controller's (the paper gives none; an
unknown of `studies.unknowns`, swept 4-24 ms by the sensitivity study), and below the sensor's
4 ms latency and 250 Hz sampling it changes the loop's delay, not its resolution.

A device is converged at its default when moving it to its most refined setting moves R'_Fz at
r/h 1 and 2 by at most `LIMITS["ratio_pp"]`, the linear F_z by at most `LIMITS["fz_pct"]` and
the chamfer-crossing peak |F| by at most `LIMITS["peak_pct"]`. Per setting every case runs on
the same seeds (each draws the fixture error and the sensor), R'_Fz is the ratio of the F_z
means over the seeds (Table 5's procedure).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypedDict

import numpy as np

from screwbench.experiments.base import insertion_summary
from screwbench.jobs import Job
from screwbench.jobs.store import Row, row_number, row_text
from screwbench.sim.summary import RunSummary
from screwbench.studies.sensitivity import CASES, ratio_of_means_pct

LIMITS = {"ratio_pp": 0.3, "fz_pct": 2.0, "peak_pct": 15.0}
DEFAULT = "default"
REFERENCE_STEP_MS = 0.125  # the benchmarks' fine reference (docs/robustness.md)


def uniform_step(timestep_ms: float = REFERENCE_STEP_MS) -> list[str]:
    """The overrides of a run at one MuJoCo step throughout: no error control, no finer step in
    the mouth (the benchmarks' fine reference at `REFERENCE_STEP_MS`)."""
    return [
        "run.error_control=false",
        "run.mouth_timestep_ms=null",
        f"run.timestep_ms={timestep_ms:g}",
    ]


# the mass scaling of the earlier versions (every tool mode 20 Hz, arm modes at most 25 Hz)
MASS_SCALED = [
    "cell.quasi_static.tool_hz=20",
    "cell.quasi_static.tool_torsion_hz=20",
    "cell.quasi_static.arm_hz=25",
    "cell.quasi_static.axis6_hz=25",
]


@dataclass(frozen=True)
class Device:
    """A numerical device: its settings (name -> overrides; `DEFAULT` is the shipped one)
    and the most refined of them."""

    settings: dict[str, list[str]]
    refined: str


DEVICES: dict[str, Device] = {
    "timestep (0.5 ms; physical inertia, no mass scaling)": Device(
        {"dt 0.25 ms": ["run.timestep_ms=0.25"]}, "dt 0.25 ms"
    ),
    # A finer step in the mouth (`run.mouth_timestep_ms`; none by default since issue 36: the
    # step's error control refines where a contact needs it).
    "mouth timestep (none: the error control refines)": Device(
        {
            "mouth dt 0.125 ms": ["run.mouth_timestep_ms=0.125"],
            "mouth dt 0.0625 ms": ["run.mouth_timestep_ms=0.0625"],
        },
        "mouth dt 0.0625 ms",
    ),
    # A friction reference faster than a few timesteps is not resolved (at dt 0.5 ms, 1.25 ms
    # lets a sliding contact jump 40 um): the refined setting refines the timestep with it.
    "friction regularisation: reference time constant (5 ms)": Device(
        {
            "tau_f 2.5 ms": ["cell.contact.friction_timeconst_ms=2.5"],
            "tau_f 1.25 ms, dt 0.25 ms": [
                "cell.contact.friction_timeconst_ms=1.25",
                "run.timestep_ms=0.25",
            ],
        },
        "tau_f 1.25 ms, dt 0.25 ms",
    ),
    "friction regularisation: impratio (10)": Device(
        {"impratio 100": ["cell.contact.impratio=100"]}, "impratio 100"
    ),
    # friction that sticks where it holds a load (`cell.contact.noslip_*`: one primal pass);
    # more passes, or MuJoCo's dual pass, are the refined limits
    "noslip (1 primal pass)": Device(
        {
            "noslip 3 primal passes": ["cell.contact.noslip_iterations=3"],
            "noslip dual, 10 sweeps": [
                "cell.contact.noslip_mode=dual",
                "cell.contact.noslip_iterations=10",
            ],
        },
        "noslip 3 primal passes",
    ),
    # the step's error control (`cell.error_control`): a trip at half the depth, and the rule
    # before issue 36's fifth session (a settled contact trips too; a stall at 62.5 us), which
    # refines more periods than the default does
    "error control (2 um trip on unsettled contacts, no stall hold)": Device(
        {
            "trip 1 um": ["run.error_trip_um=1"],
            "trip on settled contacts, stalls at 62.5 us": [
                "run.error_trip_settled=true",
                "run.error_stall_halvings=3",
            ],
        },
        "trip on settled contacts, stalls at 62.5 us",
    ),
    "contact time constant (2 timesteps, 1 ms)": Device(
        {"tau 0.5 ms": ["cell.contact.timeconst_ms=0.5"]}, "tau 0.5 ms"
    ),
    "hole facets (32)": Device(
        {"64 facets": ["cell.hole_facets=64"], "128 facets": ["cell.hole_facets=128"]},
        "128 facets",
    ),
    # the mouth's narrow phase is the tip mesh against the chamfer: its cost grows with the
    # facets (a mouth crossing steps x1.5 faster at 256 than at 512, measured)
    "tip mesh facets (256)": Device(
        {
            "512 tip facets": ["cell.peg_tip_facets=512"],
            "1024 tip facets": ["cell.peg_tip_facets=1024"],
        },
        "1024 tip facets",
    ),
    "mass scaling (off; on: the old 20 / 25 Hz)": Device(
        {"mass scaling 20 / 25 Hz": MASS_SCALED}, DEFAULT
    ),
}


def settings(devices: list[str] | None = None) -> dict[str, list[str]]:
    """Every setting of every device (or of `devices`, by name), the default once."""
    out: dict[str, list[str]] = {DEFAULT: []}
    for name in devices or DEVICES:
        out.update(DEVICES[name].settings)
    return out


# Where users are, beside Table 5's draws (issue 36): a tight fit (10 um radial, mu 0.25, 1.5
# mm/s) and an ISO 286 H7/g6 fit on 30 mm (3.5-20.5 um radial, drawn per seed) at mu 0.25.
DRAWS: dict[str, list[str]] = {
    "table5": [],
    "tight": [
        "cell.peg_diameter_mm=29.98",
        "cell.friction=0.25",
        "controller.insertion_speed_mm_s=1.5",
    ],
    "H7/g6": ["cell.fit=H7/g6", "cell.friction=0.25", "controller.insertion_speed_mm_s=1.5"],
}


def convergence_jobs(
    seeds: int, devices: list[str] | None = None, draws: str = "table5"
) -> list[Job]:
    """One job per setting (of every device, or of `devices`), case and seed, on the cell of
    `draws` (a key of `DRAWS`)."""
    base = DRAWS[draws]
    return [
        Job(
            f"s{i:02d}_c{j}_rep{seed}",
            (*base, *ov, *case, f"run.seed={seed}"),
            {"setting": name, "case": cname, "seed": seed},
        )  # fmt: skip
        for i, (name, ov) in enumerate(settings(devices).items())
        for j, (cname, case) in enumerate(CASES.items())
        for seed in range(seeds)
    ]


# One setting's measurement (`measure`).
SettingMeasure = TypedDict(
    "SettingMeasure",
    {
        "linear_fz_n": float | None,
        "r/h 1": float | None,
        "r/h 2": float | None,
        "chamfer_peak_n": float | None,
        "max_penetration_um": float,
        "not_valid": int,
        "failed": int,
        "wall_s_per_run": float,
    },
)


def measure(rows: Sequence[Row]) -> dict[str, SettingMeasure]:
    """Per setting: R'_Fz at r/h 1 and 2 (%), the linear F_z (N), the mean chamfer-crossing
    peak |F| (N), the deepest penetration (um), how many runs were not valid, wall s per run."""
    by: dict[str, list[Row]] = {}
    for r in rows:
        by.setdefault(row_text(r, "setting"), []).append(r)
    out = {}
    for name, group in by.items():
        s = {
            (row_text(r, "case"), r["seed"]): insertion_summary(
                RunSummary.from_json_dict(json.loads(row_text(r, "summary")))
            )
            for r in group
            if "summary" in r
        }
        fz = {
            case: [f for (c, _), v in s.items() if c == case
                   and (f := v.mean_fz_window_n) is not None]
            for case in CASES
        }  # fmt: skip
        peaks = [p for v in s.values() if (p := v.max_force_chamfer_n)]
        out[name] = SettingMeasure(
            {
                "linear_fz_n": float(np.mean(fz["linear"])) if fz["linear"] else None,
                "r/h 1": ratio_of_means_pct(fz["r/h 1"], fz["linear"]),
                "r/h 2": ratio_of_means_pct(fz["r/h 2"], fz["linear"]),
                "chamfer_peak_n": float(np.mean(peaks)) if peaks else None,
                "max_penetration_um": 1e3 * max(v.max_penetration_mm for v in s.values()),
                "not_valid": sum(not v.is_valid for v in s.values()),
                "failed": sum(r.get("status") == "failed" for r in group),
                "wall_s_per_run": float(
                    np.mean([row_number(r, "wall_time_s") or 0.0 for r in group])
                ),
            }
        )
    return out


def verdicts(measured: dict[str, SettingMeasure]) -> dict[str, dict[str, str | float | bool]]:
    """Per device measured: the default against its most refined setting, and whether it is
    within `LIMITS`."""
    base = measured[DEFAULT]
    out: dict[str, dict[str, str | float | bool]] = {}
    for name, device in DEVICES.items():
        if not set(device.settings) <= set(measured):
            continue  # not in this study (`convergence_jobs(..., devices)`)
        if device.refined == DEFAULT:  # the default is the limit: what switching it on moves
            other = measured[next(iter(device.settings))]
            out[name] = {"refined": DEFAULT, **_moves(other, base), "converged": True}
            continue
        moves = _moves(base, measured[device.refined])
        out[name] = {
            "refined": device.refined,
            **moves,
            "converged": moves["ratio_pp"] <= LIMITS["ratio_pp"]
            and moves["fz_pct"] <= LIMITS["fz_pct"]
            and moves["peak_pct"] <= LIMITS["peak_pct"],
        }
    return out


def _moves(a: SettingMeasure, b: SettingMeasure) -> dict[str, float]:
    """How far setting `a` is from `b`: R'_Fz (largest of r/h 1, 2; pp), F_z and peak (%)."""
    return {
        "ratio_pp": max(
            abs(_measured(a["r/h 1"]) - _measured(b["r/h 1"])),
            abs(_measured(a["r/h 2"]) - _measured(b["r/h 2"])),
        ),
        "fz_pct": 100 * abs(_measured(a["linear_fz_n"]) / _measured(b["linear_fz_n"]) - 1),
        "peak_pct": 100 * abs(_measured(a["chamfer_peak_n"]) / _measured(b["chamfer_peak_n"]) - 1),
    }


def _measured(value: float | None) -> float:
    if value is None:
        raise ValueError("a setting without the number (no usable run)")
    return value
