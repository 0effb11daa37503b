"""Stepping a cell (`cell.stepping`): MuJoCo's own warnings stay out of the user's folder and
stdout, and reach the summary."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from conftest import SCENARIOS
from screwbench import load_scenario, run_scenario
from screwbench.cell import build_cell
from screwbench.cell.probe import place_tool
from screwbench.cell.run_state import RunState
from screwbench.cell.stepping import Stepper, health_check, mujoco_warnings_kept
from screwbench.experiments.clearance import Clearance

BALL = "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"


def _diverge() -> mujoco.MjData:
    """One step of a ball thrown at infinite speed: MuJoCo's 'simulation is unstable' warning."""
    model = mujoco.MjModel.from_xml_string(BALL)
    data = mujoco.MjData(model)
    data.qvel[0] = np.inf
    mujoco.mj_step(model, data)
    return data


def test_mujoco_warnings_are_kept_not_printed_nor_logged_in_the_current_folder(
    tmp_path, monkeypatch, capfd
):
    monkeypatch.chdir(tmp_path)
    before = mujoco.get_mju_user_warning()
    with mujoco_warnings_kept() as kept:
        data = _diverge()
    assert len(kept) == 1 and "unstable" in kept[0] and "QVEL" in kept[0]
    assert "BADQVEL" in health_check(data)  # the run itself still ends "aborted"
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT
    assert "unstable" not in capfd.readouterr().out
    assert mujoco.get_mju_user_warning() is before  # the previous handler is back


def test_a_run_s_mujoco_warnings_go_to_its_summary(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    original = Clearance.run

    def run_with_a_warning(self, scenario, progress=None):
        _diverge()
        return original(self, scenario, progress)

    monkeypatch.setattr(Clearance, "run", run_with_a_warning)
    overrides = ["run.depth_mm=1", "run.window_mm=[0,1]"]
    result = run_scenario(load_scenario(SCENARIOS / "table5.yaml", overrides))
    assert any("unstable" in m for m in result.summary.checks.mujoco_warnings)
    assert list(tmp_path.iterdir()) == [] and "unstable" not in capfd.readouterr().out


def test_the_step_is_finer_while_the_tip_crosses_the_mouth_and_a_period_keeps_its_length():
    scenario = load_scenario(SCENARIOS / "table5.yaml", ["run.mouth_timestep_ms=0.125"])
    base, fine = scenario.run.timestep_s, scenario.run.mouth_timestep_s
    assert fine < base
    cell = build_cell(scenario.cell_config())
    run = RunState(cell)
    data = run.data
    period = scenario.controller.control_period_s
    stepper = Stepper(run, period)
    # tip 0.3 mm above the chamfer's foot (in the mouth), 5 mm down the bore, back in the mouth
    for depth_m, step in [(-0.3e-3, fine), (5e-3, base), (-0.3e-3, fine)]:
        place_tool(run, cell.T_world_tool_at_depth(depth_m))
        t0 = data.time
        assert not stepper.advance()
        assert run.model.opt.timestep == step and cell.model.opt.timestep == base
        assert stepper.substeps * step == pytest.approx(period, rel=1e-12)
        assert data.time - t0 == pytest.approx(period, rel=1e-9)
