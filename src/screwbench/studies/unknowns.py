"""What the paper does not give (`UNKNOWNS`): every quantity of the Table 5 cell the paper leaves
open, its value or range, where that comes from, and what kind of number it is; and the range
over which the sensitivity study moves it (`Unknown.low`, `Unknown.high`: scenario overrides,
one unknown at a time, on the shared draws of `studies.sensitivity`).

Kinds:
- "set": taken from a source (cited).
- "drawn": drawn per repeat from the stated range (the repeats' spread is the band).
- "assumed": no source found; a stated range around the value used.
- "chosen": picked by how runs came out, with the reason (not physics; its range is swept).
- "calibrated": one scalar fitted to one named measurement (at most two, `CALIBRATED`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Kind = Literal["set", "drawn", "assumed", "chosen", "calibrated"]


@dataclass(frozen=True, kw_only=True)
class Unknown:
    """One quantity the paper does not give (module docstring).

    Attributes:
        quantity: what it is.
        value: the value or range the scenarios use.
        source: where it comes from, or why it is what it is.
        kind: how it is set (module docstring).
        low, high: the scenario overrides at the two ends of its range for the sensitivity
            study (empty: it does not act in Table 5's cell).
    """

    quantity: str
    value: str
    source: str
    kind: Kind
    low: tuple[str, ...] = ()
    high: tuple[str, ...] = ()

    @property
    def swept(self) -> bool:
        return bool(self.low and self.high)

    def row(self) -> list[str]:
        return [self.quantity, self.value, self.source, self.kind]


def _scaled(key: str, values: tuple[float, ...], factor: float) -> str:
    return f"{key}=[{','.join(f'{v * factor:g}' for v in values)}]"


_SENSOR_K = (1e7, 1e7, 2e7, 1e4, 1e4, 1.5e4)  # cell.tool.sensor_stiffness (ToolCompliance)
_GRIP_K = (5e6, 5e6, 1e6, 6e3, 6e3, 3e3)  # cell.tool.grip_stiffness

UNKNOWNS: list[Unknown] = [
    Unknown(
        quantity="hole tilt (Table 5)",
        value="U(0.1, 0.3) deg, azimuth U(0, 360)",
        source="chosen: below 0.1 deg the peg meets no wall before the 22-28 mm window, above "
        "0.3 deg the entry wedge jams the linear insertion; an untaught hole is 0.1-0.5 deg "
        "(docs/cell_parameters.md)",
        kind="chosen",
        low=("misalignment.draw_tilt_deg=[0.1,0.1]",),
        high=("misalignment.draw_tilt_deg=[0.3,0.3]",),
    ),
    Unknown(
        quantity="hole offset (Table 5)",
        value="|.| U(0, 0.05) mm",
        source="taught hole: IRB 1200 repeatability +-0.025 mm plus the fixture",
        kind="drawn",
        low=("misalignment.draw_offset_mm=null",),
        high=("misalignment.draw_offset_mm=[0.05,0.05]",),
    ),
    Unknown(
        quantity="peg offset in the gripper, d of Eq. 26 (Table 5)",
        value="|.| U(0, 0.03) mm",
        source="assumption: a parallel gripper's centring",
        kind="drawn",
        low=("misalignment.draw_peg_offset_mm=null",),
        high=("misalignment.draw_peg_offset_mm=[0.03,0.03]",),
    ),
    Unknown(
        quantity="sensor bias, drift, noise",
        value="sd 0.03 N, 0.002 N/s, 0.05 N",
        source="resolution FS / 5200 of ATI Gamma-class sensors (docs/cell_parameters.md); "
        "swept 0-2x",
        kind="drawn",
        low=("sensor.bias_sd_n=0", "sensor.drift_sd_n_s=0", "sensor.force_noise_n=0"),
        high=("sensor.bias_sd_n=0.06", "sensor.drift_sd_n_s=0.004", "sensor.force_noise_n=0.1"),
    ),
    Unknown(
        quantity="admittance step T_s (the unit of Eq. 41's K_e)",
        value="0.52 mm of insertion",
        source="Table 5's linear F_z = -11.12 N (100 repeats each: 0.5 mm gave -10.62 N, "
        "0.535 mm -11.47 N; interpolated); swept over that bracket",
        kind="calibrated",
        low=("controller.admittance_step_mm=0.5",),
        high=("controller.admittance_step_mm=0.54",),
    ),
    Unknown(
        quantity="friction anisotropy mu_lay / mu_across",
        value="0.96",
        source="Table 1's median k'/k = 0.934 (simulated at 1.0: 1.018); across/along 1.00-1.10 "
        "(docs/cell_parameters.md); swept 0.92-1.0",
        kind="calibrated",
        low=("cell.friction_anisotropy=0.92",),
        high=("cell.friction_anisotropy=1.0",),
    ),
    Unknown(
        quantity="friction mu, aluminium on aluminium (Table 5)",
        value="0.15, range 0.13-0.17",
        source="assumed: the paper's own point-contact rows give sqrt(mu_a^2 + mu_t^2) = "
        "0.13-0.135 for Al/Al (Tables 1, 2), and a turned bore after a turned peg is not the "
        "flat of the bench; mu trades one for one with the calibrated admittance step through "
        "F_z = mu N",
        kind="assumed",
        low=("cell.friction=0.13",),
        high=("cell.friction=0.17",),
    ),
    Unknown(
        quantity="control period, set-point ramp",
        value="12 ms",
        source="EGM cycle 4 ms, path corrections every 24-48 ms (ABB 3HAC073318-001); swept "
        "4-24 ms",
        kind="set",
        low=("controller.control_period_ms=4",),
        high=("controller.control_period_ms=24",),
    ),
    Unknown(
        quantity="motion step of Eq. 42 (depth per half cycle)",
        value="1 mm",
        source="chosen: where the contact model kept Eq. 9 on reciprocating strokes (0.2 mm "
        "strokes were 5-7 % off, docs/contact_model.md); the paper gives no value; swept "
        "0.5-2 mm",
        kind="chosen",
        low=("controller.motion_step_mm=0.5",),
        high=("controller.motion_step_mm=2",),
    ),
    Unknown(
        quantity="sensor stiffness",
        value="1e7 / 2e7 N/m, 1e4 / 1.5e4 N m/rad",
        source="ATI Gamma-class figures (docs/cell_parameters.md); swept x0.5-2",
        kind="assumed",
        low=(_scaled("cell.tool.sensor_stiffness", _SENSOR_K, 0.5),),
        high=(_scaled("cell.tool.sensor_stiffness", _SENSOR_K, 2.0),),
    ),
    Unknown(
        quantity="grasp stiffness",
        value="5e6 / 1e6 N/m, 6e3 / 3e3 N m/rad",
        source="finger beams 3 E I / L^3, contacts' shear (docs/cell_parameters.md); swept x0.5-2",
        kind="assumed",
        low=(_scaled("cell.tool.grip_stiffness", _GRIP_K, 0.5),),
        high=(_scaled("cell.tool.grip_stiffness", _GRIP_K, 2.0),),
    ),
    Unknown(
        quantity="edge rounds: peg tip, hole mouth",
        value="0.1 mm, 0.2 mm",
        source="assumption: a machined edge is broken, never sharp; swept 0.05-0.2 / 0.1-0.3 mm",
        kind="assumed",
        low=("cell.peg_edge_round_mm=0.05", "cell.hole_edge_radius_mm=0.1"),
        high=("cell.peg_edge_round_mm=0.2", "cell.hole_edge_radius_mm=0.3"),
    ),
    Unknown(
        quantity="peg length below the sensor",
        value="80 mm",
        source="assumption (docs/cell_parameters.md); swept 70-100 mm",
        kind="assumed",
        low=("cell.peg_length_mm=70",),
        high=("cell.peg_length_mm=100",),
    ),
    Unknown(
        quantity="grasp friction torque about the peg axis",
        value="0.9 N m, range 0.45-1.8",
        source="assumed: T = 2 mu_g N_jaw r for metal jaws (mu_g 0.15-0.3 on aluminium, "
        "100-200 N per jaw, r 15 mm); beyond it the peg turns in the fingers",
        kind="assumed",
        low=("cell.tool.grip_torque_nm=0.45",),
        high=("cell.tool.grip_torque_nm=1.8",),
    ),
    Unknown(
        quantity="contact stiffness: the load at which Hertz's is taken",
        value="30 N per contact (Hertz: 58 N/um; E 68.9 GPa, nu 0.33, 6061-T6)",
        source="chosen: about |F_z| / (2 mu) of Table 5's two-point contact; Hertz's elliptic "
        "contact of the 0.1 mm edge on the bore (Johnson 1985); swept 15-60 N (46-73 N/um)",
        kind="chosen",
        low=("cell.contact.reference_load_n=15",),
        high=("cell.contact.reference_load_n=60",),
    ),
    Unknown(
        quantity="rubber modulus (Table 4)",
        value="E_p 4.43 MPa, nu 0.49",
        source="65 Shore A, Gent's relation",
        kind="set",
    ),
    Unknown(
        quantity="rubber peg's body: the rubber that twists and stretches (Table 4)",
        value="none: a rigid body (interference.rubber_free_length_mm null)",
        source="chosen: the paper does not say how its peg was built or held; a solid 65 Shore A "
        "body (G J / L: 7-74 N m/rad for 20-0 mm free) winds up 2 M_t / k_t per reversal, more "
        "than the stroke at r/h 0.3 from 5 mm free (R_h 17-59 % against the paper's 82 %, with "
        "the earlier 0.3 kg patches); "
        "swept by benchmarks/table4_sensitivity.py (docs/experiments.md)",
        kind="chosen",
    ),
    Unknown(
        quantity="taper length of the 29 -> 34 mm peg (Table 4)",
        value="40 mm (tan alpha 0.0625), range 30-50 mm",
        source="assumption: not in the paper; 30-50 mm engages the 29 mm tip in the 30 mm bore "
        "at 16 mm with the paper's f_a order; swept by benchmarks/table4_sensitivity.py",
        kind="assumed",
    ),
    Unknown(
        quantity="rubber's friction on the aluminium bore (Table 4)",
        value="0.5, range 0.5-1.0",
        source="assumption: rubber has no single friction coefficient (it depends on hardness, "
        "finish and speed); handbook tables give ~0.8 static, 0.76 sliding for dry rubber on "
        "dry steel (after Bowden and Tabor); swept by benchmarks/table4_sensitivity.py",
        kind="assumed",
    ),
    Unknown(
        quantity="rate dependence of the rubber's friction (Table 4)",
        value="none (n = 0), range n 0-0.2 in mu ~ v^n",
        source="assumption: rubber's friction on a smooth hard surface rises with the sliding "
        "speed below a maximum at higher speeds (Grosch 1963; Schallamach's bond model); the "
        "exponent at the 2-8 mm/s of Table 4 is not known for this peg; swept by "
        "benchmarks/table4_sensitivity.py",
        kind="assumed",
    ),
]

CALIBRATED = {
    ("table5", "linear F_z"): "admittance step T_s = 0.52 mm of insertion",
    ("table1", "median k'/k"): "friction anisotropy 0.96",
}
UNKNOWNS_HEADER = ["quantity", "value or range", "source", "kind"]
