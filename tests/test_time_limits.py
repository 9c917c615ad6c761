"""The pick-and-place tasks' time limits: the defaults the README states, and a given limit
checked, not clipped."""

import pytest

from cx4_suite import errors
from cx4_suite.tasks import time_limits


@pytest.mark.parametrize('controller, placements, seconds', [
    ('scripted', 1, 30.0), ('scripted', 2, 80.0), ('scripted', 3, 120.0),
    ('agent', 1, 12.0), ('agent', 2, 24.0), ('agent', 3, 36.0)])
def test_the_default_is_the_controllers_for_each_placement(controller, placements, seconds):
  assert time_limits.episode_time_limit(None, controller, placements) == seconds


@pytest.mark.parametrize('seconds', [0.02, 12.34, 600.0])
def test_a_given_limit_of_whole_control_steps_is_kept(seconds):
  assert time_limits.episode_time_limit(seconds, 'agent', 3) == seconds


@pytest.mark.parametrize('seconds', [0.0, 0.03, 600.02, -1.0])
def test_a_limit_off_the_control_step_or_out_of_range_is_refused_by_name(seconds):
  with pytest.raises(errors.InvalidParameterError, match='time_limit'):
    time_limits.episode_time_limit(seconds, 'scripted')


@pytest.mark.parametrize('seconds', [0.0, 0.02, 60.0])
def test_a_settle_time_from_none_to_a_minute_is_kept(seconds):
  assert time_limits.settle_time(seconds) == seconds


@pytest.mark.parametrize('seconds', [60.02, 0.01, -0.02])
def test_a_settle_time_past_a_minute_or_off_the_step_is_refused(seconds):
  with pytest.raises(errors.InvalidParameterError, match='settle_time'):
    time_limits.settle_time(seconds)
