"""`screwbench baseline` (`regression.baseline`): what a baseline records, which files it writes
and refuses, and the baselines no check could pass."""

from __future__ import annotations

import json

import pytest

import screwbench as sb
from conftest import SCENARIOS, SHORT_TABLE5_GRID, one_line_error, run_cli

pytestmark = pytest.mark.xdist_group("baseline")  # one worker: the baseline is recorded once

TABLE5 = str(SCENARIOS / "table5.yaml")


def test_a_baseline_records_each_point_with_its_runs(baseline):
    content = json.loads(baseline.read_text())
    (point,) = content["points"]
    assert point["point"] == "screw r/h 1" and point["r_over_h"] == 1.0
    assert 60 < point["mean_pct"] < 80 and point["linear_fz_n"] < 0
    lo, hi = point["ci95_pct"]
    assert lo < point["mean_pct"] < hi
    assert (content["tolerance_pct"], content["tolerance_pp"]) == (1.0, 0.5)  # the defaults
    assert len(content["runs"]) == 4 and content["screwbench_version"] == sb.__version__
    for run in content["runs"].values():
        assert set(run["fingerprint"]) == {"scenario", "model", "code", "version", "engine"}
    # each seed's own F_z, which a check compares that seed with: the point's means are theirs
    runs = content["runs"]
    for which in ("linear", "screw"):
        seeds = [runs[n]["fz_window_n"] for n in point[f"{which}_runs"]]
        assert all(f < 0 for f in seeds) and len(set(seeds)) == 2  # two draws, two forces
        assert point[f"{which}_fz_n"] == pytest.approx(sum(seeds) / 2)
    assert [runs[n]["scenario"]["run"]["seed"] for n in point["screw_runs"]] == [0, 1]


def test_a_tampered_truncated_or_foreign_baseline_is_bad_input(baseline, tmp_path):
    content = json.loads(baseline.read_text())
    content["points"][0]["mean_pct"] += 5  # a hand-edited number
    (tmp_path / "edited.json").write_text(json.dumps(content))
    (tmp_path / "cut.json").write_text(baseline.read_text()[:500])
    content = json.loads(baseline.read_text())
    content["screwbench_version"] = "9.0.0"
    from screwbench.regression.baseline import _checksum

    content["checksum"] = _checksum({k: v for k, v in content.items() if k != "checksum"})
    (tmp_path / "future.json").write_text(json.dumps(content))
    for name, needle in [
        ("edited.json", "checksum mismatch"),
        ("cut.json", "not a baseline file"),
        ("future.json", "recorded by screwbench 9.0.0"),
        ("missing.json", "not found"),
    ]:
        err = one_line_error(run_cli("check", name, cwd=tmp_path))
        assert needle in err and name in err
    err = one_line_error(run_cli("check", str(baseline), "--set", "cell.cnoe=x", cwd=tmp_path))
    assert "--set" in err and "cell.cnoe" in err


def test_a_baseline_of_another_experiment_is_refused(tmp_path):
    err = one_line_error(
        run_cli("baseline", str(SCENARIOS / "point_contact.yaml"), "--out", "b.json", cwd=tmp_path)
    )
    assert "clearance fit" in err and not (tmp_path / "b.json").exists()


@pytest.mark.parametrize(
    "text",
    [
        '{"mine": 1}\n',
        # a note that names what screwbench writes is still the user's
        'Run `screwbench check` on it; "screwbench_version" <mujoco model="screwbench_x">\n',
    ],
    ids=["json", "mentions-screwbench"],
)
def test_a_file_the_user_has_is_never_overwritten(baseline, tmp_path, text):
    mine = tmp_path / "mine.json"
    mine.write_text(text)
    for args in (
        ("baseline", TABLE5, "--param", "controller.r_over_h=0,1", "--out", str(mine)),
        ("check", str(baseline), "--junit-xml", str(mine)),
        ("cell", "--check", "--export-xml", str(mine)),
    ):
        err = one_line_error(run_cli(*args, cwd=tmp_path))
        assert str(mine) in err and "not written by screwbench" in err, err
    assert mine.read_text() == text


def test_a_file_screwbench_wrote_is_replaced(tmp_path):
    # (a check's JUnit report, written twice: test_check.py's unchanged check)
    mjcf = tmp_path / "cell.xml"
    for _ in range(2):
        result = run_cli("cell", "--check", "--export-xml", str(mjcf), cwd=tmp_path)
        assert result.returncode == 0, result.stderr
    assert mjcf.read_text().startswith('<mujoco model="screwbench_')


def test_a_baseline_no_check_could_pass_is_not_recorded(tmp_path):
    # 3 mm from the chamfer the peg has not touched the bore: no contact in the window, every
    # run invalid, so R'_Fz has nothing to be formed from.
    result = run_cli(
        "baseline",
        TABLE5,
        *SHORT_TABLE5_GRID,
        "--repeats",
        "2",
        "--out",
        "bl.json",
        cwd=tmp_path,
    )
    assert result.returncode == 1, result.stderr
    last = result.stderr.strip().splitlines()[-1]
    assert (
        last.startswith("screwbench: baseline not recorded: screw r/h 1, ") and "not valid" in last
    )
    assert "Traceback" not in result.stderr and not (tmp_path / "bl.json").exists()
