"""Motion segments and their limits: the ranges a task's speed, acceleration and jerk may
take, the profile's name, and a segment's steps and knots at its edges."""

import math

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import motion

DT = 0.02  # s, the control step

# The ranges pick_place's docstring states for the motion limits: v_max 0.01-2 m/s, a_max 0.05-50 m/s^2, j_max
# 0.5-5000 m/s^3, each bound allowed.
ORDER = ('v_max', 'a_max', 'j_max')
LIMITS = {'v_max': (0.01, 2.0), 'a_max': (0.05, 50.0), 'j_max': (0.5, 5000.0)}
INSIDE = {'v_max': 0.1, 'a_max': 1.0, 'j_max': 5.0}


@pytest.mark.parametrize('name', sorted(LIMITS))
def test_each_limit_takes_both_ends_of_its_range_and_nothing_beyond(name):
  low, high = LIMITS[name]
  for value in (low, high):
    limits = motion.check_limits(**{**INSIDE, name: value})
    assert limits == tuple(value if other == name else INSIDE[other] for other in ORDER)
  for value in (low * (1 - 1e-9), high * (1 + 1e-9), math.nan):
    with pytest.raises(errors.InvalidParameterError, match=f'^{name} must be a finite number'):
      motion.check_limits(**{**INSIDE, name: value})


def test_an_unknown_profile_is_named_with_those_there_are():
  assert motion.check_profile('scurve') == 'scurve'
  with pytest.raises(ValueError, match="^profile must be one of 'step', 'linear'"):
    motion.check_profile('cubic')


def test_a_step_takes_one_control_step():
  segment = motion.Segment([0.1, 0.0, 0.2], [0.05, 0.0, 0.0], 'step', (0.1, 1.0, 5.0), DT)
  assert segment.n_steps == 1
  assert segment.fractions() == [0.0, 1.0]


def test_a_segment_of_no_length_has_its_one_knot_at_its_end():
  segment = motion.Segment([0.1, 0.0, 0.2], [0.0, 0.0, 0.0], 'trapezoid', (0.1, 1.0, 5.0), DT,
                           duration=0.5)
  assert segment.n_steps == 25
  assert segment.knot_after(1, 0.0, 0.01) == (25, segment.fraction(25))


def test_past_its_end_a_segments_knot_is_the_step_itself_at_the_end():
  segment = motion.Segment([0.1, 0.0, 0.2], [0.05, 0.0, 0.0], 'trapezoid', (0.1, 1.0, 5.0), DT)
  past = segment.n_steps + 3
  assert segment.knot_after(past, 1.0, 0.01) == (past, 1.0)
  np.testing.assert_array_equal(segment.position(past), segment.position(segment.n_steps))
