"""The controller's section (`control.config`): Eq. 41's keys and each strategy's own section,
read flat from `controller:`."""

from __future__ import annotations

import pickle

import pytest

from screwbench.control import ControllerConfig, ScrewSection, SpinSection
from screwbench.scenario import scenario_from_dict


def _controller(**keys: object) -> ControllerConfig:
    return scenario_from_dict({"controller": {"strategy": "screw", **keys}}).controller


def test_a_key_two_strategies_declare_is_given_to_both_and_read_as_one():
    c = _controller(r_over_h=2.5, motion_step_mm=0.9)
    assert c.section(ScrewSection).r_over_h == c.section(SpinSection).r_over_h == 2.5
    assert c.r_over_h == 2.5 and c.motion_step_m == pytest.approx(0.9e-3)


def test_replace_changes_every_section_that_has_the_field_and_refuses_an_unknown_one():
    c = _controller(r_over_h=1.0).replace(r_over_h=3.0, insertion_speed_m_s=2e-3)
    assert c.section(ScrewSection).r_over_h == c.section(SpinSection).r_over_h == 3.0
    assert c.insertion_speed_m_s == 2e-3
    with pytest.raises(TypeError, match="unknown controller fields"):
        c.replace(r_over_hh=1.0)


def test_a_controller_pickles_as_it_is_and_has_no_attribute_it_does_not_declare():
    c = _controller(r_over_h=1.5, screw_increment="actual")
    assert pickle.loads(pickle.dumps(c)) == c  # (runs go to worker processes)
    with pytest.raises(AttributeError):
        _ = c.not_a_key
