"""How big a study is before it starts (`jobs.size`): the count and an estimate on stderr,
a cap above which it needs `--yes`, and nothing written or simulated when refused."""

from __future__ import annotations

import pytest

from conftest import SCENARIOS, one_line_error, run_cli
from screwbench.errors import ConfigError
from screwbench.jobs.size import MAX_RUNS, check_size, describe_time, run_seconds
from screwbench.scenario import load_scenario

TABLE5 = str(SCENARIOS / "table5.yaml")


@pytest.mark.parametrize(
    "args",
    [
        ["sweep", TABLE5, "--param", "controller.r_over_h=0,1", "--repeats", "100000000"],
        ["baseline", TABLE5, "--param", "controller.r_over_h=0,1", "--repeats", "100000000"],
        ["report", "--repeats", "100000000"],
    ],
    ids=["sweep", "baseline", "report"],
)
def test_a_study_above_the_cap_is_refused_before_anything_is_built(tmp_path, args):
    out = "bl.json" if args[0] == "baseline" else "out"
    err = one_line_error(run_cli(*args, "--out", out, cwd=tmp_path))
    assert "--repeats" in err and f"above the {MAX_RUNS}" in err and "--yes" in err
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_file_above_the_cap_names_its_samples(tmp_path):
    text = (SCENARIOS / "jam_rate.yaml").read_text()
    assert "samples: 150\n" in text and "scenario: table5.yaml\n" in text
    sweep_file = tmp_path / "big.yaml"
    sweep_file.write_text(
        text.replace("samples: 150\n", "samples: 100000000\n").replace(
            "scenario: table5.yaml\n", f"scenario: {SCENARIOS / 'table5.yaml'}\n"
        )
    )
    err = one_line_error(run_cli("sweep", str(sweep_file), "--out", "o", cwd=tmp_path))
    assert "samples" in err and "--yes" in err
    assert not (tmp_path / "o").exists()


def test_the_cap_is_a_bound_and_yes_lifts_it():
    check_size(MAX_RUNS, yes=False)
    check_size(MAX_RUNS + 1, yes=True)
    with pytest.raises(ConfigError, match="--yes"):
        check_size(MAX_RUNS + 1, yes=False)


def test_the_estimate_is_near_the_measured_cost_and_scales_with_the_step():
    """Table 5 at 0.5 ms with the mouth at 0.125 ms: one run measured 4.8 s (6.9x realtime over
    33 s simulated; 4.0 s at a uniform 0.5 ms, 8.2x; docs/jamming.md); the estimate is within
    25 % of that, the physics part doubles when the step halves, and the mouth's finer step
    costs its share."""
    scenario = load_scenario(TABLE5, overrides=["run.mouth_timestep_ms=0.125"])
    assert run_seconds(scenario) == pytest.approx(4.8, rel=0.25)
    uniform = load_scenario(TABLE5)  # the default: 0.5 ms throughout
    assert run_seconds(uniform) == pytest.approx(4.0, rel=0.25)
    assert run_seconds(uniform) < run_seconds(scenario)
    fine = load_scenario(TABLE5, overrides=["run.timestep_ms=0.25", "run.mouth_timestep_ms=0.0625"])
    assert run_seconds(fine) - 0.3 == pytest.approx(2 * (run_seconds(scenario) - 0.3))
    assert 7.0 * 0.75 < run_seconds(fine) < 7.5 * 1.25
    assert describe_time(40) == "about 40 s"
    assert describe_time(600) == "about 10 min"
    assert describe_time(3 * 3600) == "about 3.0 h"


def test_a_sweep_says_its_count_and_time_before_it_runs(tmp_path):
    result = run_cli(
        "sweep", TABLE5, "--param", "controller.r_over_h=0,1", "--param", "run.depth_mm=2",
        "--param", "run.window_mm=[0,2]", "--workers", "2", "--out", "sw", cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    first = result.stderr.splitlines()[0]
    assert first.startswith("sweep: 2 runs: 2 new; about ") and first.endswith(" on 2 workers")
