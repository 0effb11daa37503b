"""Calibrating a scenario to a real cell's measured F/T logs: the log format and its reader
(`logs`; its header in `log_header`, its value and unit checks in `log_checks`, the columns,
table and error they share in `log_table`; a calibration's logs checked together in
`log_set`), the fitted keys (`keys`), the comparison and the intervals (`residual`), the fit
(`fit`: its runs in `evaluator`, its start in `start`, its weighted residuals in `problem`, its
least squares in `solve`), what it writes (`outputs`) and logs synthesised from hidden
parameters (`synthetic`). docs/calibration.md is the user's guide."""

from screwbench.calibration.fit import Calibration, calibrate
from screwbench.calibration.logs import MeasuredLog, MeasuredLogError, read_log
from screwbench.calibration.outputs import write_calibration
from screwbench.calibration.synthetic import synthesize_log

__all__ = [
    "Calibration",
    "MeasuredLog",
    "MeasuredLogError",
    "calibrate",
    "read_log",
    "synthesize_log",
    "write_calibration",
]
