"""The columns of a run's time-series table, one row per control period: `COLUMNS`, and the
named columns and slices every reader uses instead of column numbers (`sim.result` re-exports
them beside `RunResult`)."""

from __future__ import annotations

COLUMNS = (
    ["time_s", "depth_mm"]
    + [f"q{i}_rad" for i in range(1, 7)]
    + ["fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"]
    + ["dx_mm", "dy_mm", "dz_mm", "dthx_deg", "dthy_deg", "dthz_deg"]
    + ["penetration_mm", "contact_normal_n", "grip_slip_deg"]
)
COLUMN = {name: i for i, name in enumerate(COLUMNS)}

# Named columns and slices of the table (one row per control period).
TIME = COLUMN["time_s"]
DEPTH = COLUMN["depth_mm"]  # tip depth below the chamfer bottom (point contact: the slide)
Q = slice(COLUMN["q1_rad"], COLUMN["q6_rad"] + 1)  # measured joint positions
WRENCH = slice(COLUMN["fx_n"], COLUMN["mz_nm"] + 1)  # environment on peg, tool frame, at tip
FORCE = slice(COLUMN["fx_n"], COLUMN["fz_n"] + 1)
MOMENT = slice(COLUMN["mx_nm"], COLUMN["mz_nm"] + 1)
FX, FY, FZ = COLUMN["fx_n"], COLUMN["fy_n"], COLUMN["fz_n"]
MX, MY, MZ = COLUMN["mx_nm"], COLUMN["my_nm"], COLUMN["mz_nm"]
DELTA_P = slice(COLUMN["dx_mm"], COLUMN["dthz_deg"] + 1)  # commanded Delta P, mm and deg
DZ = COLUMN["dz_mm"]
DTHZ = COLUMN["dthz_deg"]
PENETRATION = COLUMN["penetration_mm"]  # deepest contact penetration of the period
# Sum of the contacts' normal forces (MuJoCo's, not the sensor's): what the friction acts on.
CONTACT_NORMAL = COLUMN["contact_normal_n"]
GRIP_SLIP = COLUMN["grip_slip_deg"]  # how far the peg has turned in the fingers
