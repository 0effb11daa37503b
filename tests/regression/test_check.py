"""`screwbench check` (`regression.check`): an unchanged check passes, also with the physics
disturbed far beyond float rounding; a changed physics fails naming the point (a 10 % friction
change among them), each seed against itself; the tolerances used are printed; JUnit XML."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

import screwbench as sb
from conftest import SCENARIOS, run_cli
from screwbench.control import ScrewTerm

pytestmark = pytest.mark.xdist_group("baseline")  # one worker: the baseline is recorded once

TABLE5 = str(SCENARIOS / "table5.yaml")


def test_an_unchanged_check_passes_and_writes_junit(baseline, tmp_path):
    """A check of the unchanged physics passes and writes its JUnit report over one it wrote
    before (a file screwbench wrote is replaced, one it did not write is refused:
    test_baseline.py)."""
    # an earlier check's report (7 points, 3 failed), as a check writes its first lines
    (tmp_path / "check.xml").write_text(
        '<?xml version="1.0" encoding="utf-8"?>\n<testsuites><testsuite name="screwbench check"'
        ' tests="7" failures="3"></testsuite></testsuites>\n'
    )
    result = run_cli(
        "check", str(baseline), "--junit-xml", "check.xml", "--workers", "2", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert "+0.00" in result.stdout and "check passed" in result.stdout
    suite = ET.parse(tmp_path / "check.xml").getroot().find("testsuite")
    assert suite.get("tests") == "1" and suite.get("failures") == "0"
    assert [c.get("name") for c in suite.iter("testcase")] == ["screw r/h 1"]


# Slow: its runs take twice an elliptic cone's. A changed physics failing the check by its point
# stays in the default run: the broken alternation's R'_Fz and the friction's F_z (CLI, JUnit).
@pytest.mark.slow
def test_a_pyramidal_cone_fails_the_check_naming_the_point(baseline, tmp_path):
    result = run_cli(
        "check",
        str(baseline),
        "--set",
        "cell.cone=pyramidal",
        "--junit-xml",
        "check.xml",
        cwd=tmp_path,
    )
    assert result.returncode == 1, result.stderr
    failed = [line for line in result.stderr.splitlines() if "check failed" in line]
    assert len(failed) == 1 and "screw r/h 1: " in failed[0]
    assert "R'_Fz moved" in failed[0] or "not valid now" in failed[0]
    suite = ET.parse(tmp_path / "check.xml").getroot().find("testsuite")
    assert suite.get("tests") == "1" and suite.get("failures") == "1"
    message = next(suite.iter("failure")).get("message")
    assert "moved" in message or "not valid" in message


def test_a_broken_eq42_alternation_fails_the_check(baseline, monkeypatch):
    # A reciprocation that flips every control period instead of every motion step.
    original = ScrewTerm.rotation

    def flip_every_call(self, dz_m):
        self.step_index += 1
        return original(self, dz_m)

    monkeypatch.setattr(ScrewTerm, "rotation", flip_every_call)  # the pool's forks see it
    result = sb.check(baseline, workers=2)
    assert result.exit_code == 1 and not result.passed
    (point,) = result.points
    assert point.r_over_h == 1.0 and point.ratio_move_pp is not None
    assert abs(point.ratio_move_pp.value) > point.tolerance_pp


def test_a_ten_percent_friction_change_fails_on_the_forces_though_the_ratio_holds(
    baseline, tmp_path
):
    """Friction 0.15 -> 0.165 (+10 %): every F_z grows about 10 % (F_z ~ mu N at the same
    lateral force) while Eq. 9's ratio hardly moves: the check names the linear and the screw
    F_z; the JUnit text carries numbers, never None. (The old 3-standard-error tolerance, 34 %
    of the force at 3 repeats, passed even +20 %.)"""
    result = run_cli(
        "check", str(baseline), "--set", "cell.friction=0.165", "--junit-xml", "check.xml",
        cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 1, result.stderr
    (failed,) = [line for line in result.stderr.splitlines() if "check failed" in line]
    assert "screw r/h 1: " in failed  # the point
    assert "linear F_z moved +" in failed and "screw F_z moved +" in failed
    assert "R'_Fz moved" not in failed  # the ratio stays within 0.5 pp of each seed's
    moved = float(failed.split("linear F_z moved +")[1].split(" %")[0])
    assert 7 < moved < 13
    assert "each seed's F_z within 1 % of its baseline value" in result.stdout
    text = (tmp_path / "check.xml").read_text()
    assert "None" not in text and "nan" not in text.lower()
    suite = ET.parse(tmp_path / "check.xml").getroot().find("testsuite")
    assert suite.get("tests") == "1" and suite.get("failures") == "1"
    failure = next(suite.iter("failure"))
    assert "linear F_z" in failure.get("message") and " -> " in failure.text


def test_a_disturbance_far_beyond_rounding_passes_at_the_default_tolerance(baseline, tmp_path):
    """Another machine with the same versions differs by float rounding (~1e-16 relative per
    operation). A 7e-7 relative change of the friction disturbs every step far more (enough to
    flip a few of the sensor's 0.032 N steps), and every seed still reproduces to a small
    fraction of the 1 % tolerance: the default passes an unchanged physics elsewhere.
    `--tolerance-pp` replaces the baseline's, and says so."""
    result = run_cli(
        "check", str(baseline), "--set", "cell.friction=0.1500001", "--tolerance-pp", "0.4",
        cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "tolerance (--tolerance-pp, the other the baseline's)" in result.stdout
    assert "within 1 % of its baseline value, its paired R'_Fz within 0.4 pp" in result.stdout
    (row,) = [line for line in result.stdout.splitlines() if line.startswith("screw r/h 1 ")]
    cells = row.split()  # "screw r/h 1", baseline, now, Eq. 9, seed pp, F_z, seed %, F_z, seed %
    seed_moves = [float(cells[i]) for i in (6, 8, 10)]
    assert all(abs(v) < 0.05 for v in seed_moves), row


def _point_with_moves(linear_pct: list[float], screw_pct: list[float]):
    """`_compare_point` on a hand-made point of two seeds whose F_z move by these %."""
    from screwbench.regression.check import _compare_point

    was = {"L0": -10.0, "L1": -8.0, "S0": -7.0, "S1": -6.0}
    moves = dict(zip(["L0", "L1", "S0", "S1"], [*linear_pct, *screw_pct], strict=True))
    runs = {
        n: {"scenario": {"run": {"seed": int(n[1])}}, "fz_window_n": fz} for n, fz in was.items()
    }
    rows = {
        n: {"name": n, "status": "ok", "valid": True, "mean_fz_window_n": fz * (1 + m / 100)}
        for (n, fz), m in zip(was.items(), moves.values(), strict=True)
    }
    point = {
        "point": "screw r/h 1", "r_over_h": 1.0, "mean_pct": 72.0, "theory_pct": 70.7,
        "linear_fz_n": -9.0, "screw_fz_n": -6.5, "linear_runs": ["L0", "L1"],
        "screw_runs": ["S0", "S1"],
    }  # fmt: skip
    return _compare_point(point, {"runs": runs}, rows, 1.0, 0.5)


def test_each_seed_is_held_to_the_tolerance_not_their_mean():
    # Seed 0's forces +3 %, seed 1's -3 % (its force is smaller): the mean linear F_z moves
    # +0.5 % and the mean screw F_z +0.2 %, both inside 1 %, yet two seeds moved 3 %.
    result = _point_with_moves([+3.0, -3.0], [+3.0, -3.0])
    assert not result.passed
    assert "linear F_z moved +3.00 % at seed 0" in result.reason  # the first of equal moves
    assert "screw F_z moved +3.00 % at seed 0" in result.reason
    assert abs(result.linear_fz_n[1] / -9.0 - 1) < 0.01  # the mean held
    # Seed 1's forces move 0.6 % each, in opposite directions: within 1 %, but its paired
    # R'_Fz moves 75.00 -> 75.91 %, beyond 0.5 pp.
    ratio_only = _point_with_moves([0.0, -0.6], [0.0, +0.6])
    assert not ratio_only.passed and "F_z moved" not in ratio_only.reason
    assert "R'_Fz moved +0.91 pp at seed 1 (75.00 -> 75.91 %)" in ratio_only.reason
    assert _point_with_moves([0.3, -0.3], [0.2, -0.1]).passed  # within both
