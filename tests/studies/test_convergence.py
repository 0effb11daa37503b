"""The convergence study (`studies.convergence`, slow; docs/robustness.md): at the defaults
every numerical device is within its limits of its most refined setting."""

import pytest

from conftest import SCENARIOS
from screwbench.jobs import run_jobs
from screwbench.studies.convergence import convergence_jobs, measure, verdicts

pytestmark = pytest.mark.slow


def test_every_numerical_device_is_converged_at_the_defaults(tmp_path):
    rows = run_jobs(SCENARIOS / "table5.yaml", convergence_jobs(5), tmp_path, writers=None)
    measured = measure(rows)
    assert all(m["failed"] == 0 and m["not_valid"] == 0 for m in measured.values()), measured
    not_converged = {n: v for n, v in verdicts(measured).items() if not v["converged"]}
    assert not not_converged, not_converged
