"""Tests of the jerk-limited `scurve` profile: its regimes, its shape, and ruckig's durations."""

import math

import hypothesis
from hypothesis import example
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
import ruckig

from cx4_suite import trajectory

# Any RuntimeWarning (0/0, inf * 0, overflow) inside the module is a bug.
pytestmark = pytest.mark.filterwarnings('error')

# Derandomised: the same draws on every run, so CI sees what was seen here.
PROPERTY_SETTINGS = settings(max_examples=150, deadline=None, derandomize=True)
RUCKIG_SETTINGS = settings(max_examples=1000, deadline=None, derandomize=True)
DURATION_TOLERANCE = 1e-6  # relative, against ruckig
PEAK_TOLERANCE = 1e-9  # relative

# (distance m, v_max m/s, a_max m/s^2, j_max m/s^3, a_max reached, v_max reached).
REGIMES = [
    pytest.param(0.30, 0.18, 0.9, 10.0, True, True, id='both-limits-reached'),
    pytest.param(0.30, 0.18, 0.9, 2.0, False, True, id='a_max-out-of-reach-below-v_max'),
    pytest.param(0.03, 0.18, 0.9, 100.0, True, False, id='v_max-out-of-reach'),
    pytest.param(1e-4, 0.18, 0.9, 10.0, False, False, id='short-distance'),
    pytest.param(0.01, 0.18, 0.9, 2.0, False, False, id='short-distance-below-v_max'),
]


def _log_uniform(low, high):
  """A strategy of floats spread evenly in log scale over [low, high]."""
  return st.floats(math.log10(low), math.log10(high)).map(lambda exponent: 10.0**exponent)


def _ramp(v_max, a_max, j_max):
  """Time, s, from rest to v_max."""
  if v_max * j_max >= a_max * a_max:
    return v_max / a_max + a_max / j_max
  return 2.0 * math.sqrt(v_max / j_max)


@st.composite
def segments(draw):
  """Draws (distance, v_max, a_max, j_max) spanning every regime.

  The distance is a multiple, from 1e-3 to 30, of the one covered speeding up
  to v_max and back, so v_max is reached about half the time; a_max is out of
  reach for `v_max * j_max < a_max^2` or short distances.
  """
  v_max = draw(_log_uniform(0.01, 3.0))
  a_max = draw(_log_uniform(0.05, 30.0))
  j_max = draw(_log_uniform(0.1, 1000.0))
  distance = v_max * _ramp(v_max, a_max, j_max) * draw(_log_uniform(1e-3, 30.0))
  return distance, v_max, a_max, j_max


def _closed_form_duration(distance, v_max, a_max, j_max):
  """The time-optimal rest-to-rest duration, s, in each regime's closed form."""
  ramp = _ramp(v_max, a_max, j_max)
  if distance >= v_max * ramp:
    return distance / v_max + ramp
  if distance >= 2.0 * a_max**3 / j_max**2:
    return a_max / j_max + math.sqrt((a_max / j_max)**2 + 4.0 * distance / a_max)
  return 4.0 * (distance / (2.0 * j_max))**(1.0 / 3.0)


def _ruckig_duration(distance, v_max, a_max, j_max):
  """Duration, s, of ruckig's time-optimal 1-DoF trajectory from rest to rest over `distance`."""
  otg = ruckig.Ruckig(1)
  parameters = ruckig.InputParameter(1)
  parameters.current_position = [0.0]
  parameters.current_velocity = [0.0]
  parameters.current_acceleration = [0.0]
  parameters.target_position = [distance]
  parameters.target_velocity = [0.0]
  parameters.target_acceleration = [0.0]
  parameters.max_velocity = [v_max]
  parameters.max_acceleration = [a_max]
  parameters.max_jerk = [j_max]
  result_trajectory = ruckig.Trajectory(1)
  assert otg.calculate(parameters, result_trajectory) == ruckig.Result.Working
  return result_trajectory.duration


def _phases(profile):
  """(length s, jerk m/s^3) of the seven phases, in order."""
  jerk = profile.peak_jerk
  return [(profile.t_jerk, jerk), (profile.t_accel, 0.0), (profile.t_jerk, -jerk),
          (profile.t_cruise, 0.0), (profile.t_jerk, -jerk), (profile.t_accel, 0.0),
          (profile.t_jerk, jerk)]


def _integrated_states(profile, times):
  """Position, velocity and acceleration at sorted `times` in the span, integrated phase by phase.

  Returns them as three arrays, with the position at the end.
  """
  states = []
  position = velocity = acceleration = start = 0.0
  remaining = list(times)
  for length, jerk in _phases(profile):
    while remaining and remaining[0] < start + length:
      s = remaining.pop(0) - start
      states.append((position + velocity * s + acceleration * s**2 / 2 + jerk * s**3 / 6,
                     velocity + acceleration * s + jerk * s**2 / 2,
                     acceleration + jerk * s))
    position += velocity * length + acceleration * length**2 / 2 + jerk * length**3 / 6
    velocity += acceleration * length + jerk * length**2 / 2
    acceleration += jerk * length
    start += length
  assert not remaining
  return np.array(states).T, position


@pytest.mark.parametrize('distance, v_max, a_max, j_max, a_reached, v_reached', REGIMES)
def test_each_regime_reaches_the_limits_it_can(distance, v_max, a_max, j_max, a_reached,
                                               v_reached):
  profile = trajectory.make_profile('scurve', distance, v_max, a_max, j_max)
  assert profile.duration == pytest.approx(
      _closed_form_duration(distance, v_max, a_max, j_max), rel=1e-12)
  assert profile.peak_jerk == pytest.approx(j_max, rel=1e-12)
  # Each limit reached has its phase (constant acceleration, cruise); one not reached has none.
  for reached, phase, peak, limit in (
      (a_reached, profile.t_accel, profile.peak_acceleration, a_max),
      (v_reached, profile.t_cruise, profile.peak_velocity, v_max)):
    if reached:
      assert phase > 0.0 and peak == pytest.approx(limit, rel=1e-12)
    else:
      assert phase == 0.0 and peak < 0.99 * limit
  times = np.linspace(0.0, profile.duration, 20001)
  _, velocity, acceleration = profile.sample(times)
  assert np.max(velocity) == pytest.approx(profile.peak_velocity, rel=1e-6)
  assert np.max(np.abs(acceleration)) == pytest.approx(profile.peak_acceleration, rel=1e-3)


@pytest.mark.parametrize('distance, v_max, a_max, j_max, a_reached, v_reached', REGIMES)
def test_each_regime_matches_ruckig(distance, v_max, a_max, j_max, a_reached, v_reached):
  del a_reached, v_reached  # The regime is only the case's name here.
  assert trajectory.make_profile('scurve', distance, v_max, a_max, j_max).duration == (
      pytest.approx(_ruckig_duration(distance, v_max, a_max, j_max), rel=DURATION_TOLERANCE))


@pytest.mark.slow
@RUCKIG_SETTINGS
@given(segments())
@example((0.30, 0.18, 0.9, 10.0))
@example((1e-6, 0.18, 0.9, 10.0))
@example((2.0, 0.01, 30.0, 0.1))
def test_duration_matches_ruckig(segment):
  ours = trajectory.make_profile('scurve', *segment).duration
  try:
    theirs = _ruckig_duration(*segment)
  except ruckig.RuckigError:
    # ruckig fails on some draws exactly on a regime's boundary, such as (2, 1, 1, 1):
    # there is nothing to compare with.
    hypothesis.reject()
  assert ours == pytest.approx(theirs, rel=DURATION_TOLERANCE)


@PROPERTY_SETTINGS
@given(segments())
def test_duration_matches_closed_form_and_limits_hold(segment):
  distance, v_max, a_max, j_max = segment
  profile = trajectory.make_profile('scurve', *segment)
  assert profile.duration == pytest.approx(_closed_form_duration(*segment), rel=1e-12)
  assert profile.peak_jerk == pytest.approx(j_max, rel=1e-12)
  assert profile.peak_acceleration <= a_max * (1.0 + PEAK_TOLERANCE)
  assert profile.peak_velocity <= v_max * (1.0 + PEAK_TOLERANCE)
  # A limit the profile does not reach leaves its phase out.
  if profile.t_accel > 0.0:
    assert profile.peak_acceleration == pytest.approx(a_max, rel=1e-12)
  if profile.t_cruise > 0.0:
    assert profile.peak_velocity == pytest.approx(v_max, rel=1e-12)


@pytest.mark.slow
@PROPERTY_SETTINGS
@given(segments(), st.floats(1.0, 10.0))
def test_samples_are_the_integrated_jerk_phases(segment, stretch):
  shortest = trajectory.make_profile('scurve', *segment)
  profile = trajectory.make_profile('scurve', *segment, duration=shortest.duration * stretch)
  times = np.linspace(0.0, profile.duration, 1001)[:-1]
  (position, velocity, acceleration), end = _integrated_states(profile, times)
  distance = profile.distance
  assert end == pytest.approx(distance, rel=1e-9)
  fraction, sampled_velocity, sampled_acceleration = profile.sample(times)
  np.testing.assert_allclose(fraction, position / distance, rtol=0.0, atol=1e-9)
  np.testing.assert_allclose(sampled_velocity, velocity, rtol=0.0,
                             atol=1e-9 * profile.peak_velocity)
  np.testing.assert_allclose(sampled_acceleration, acceleration, rtol=0.0,
                             atol=1e-9 * profile.peak_acceleration)


@pytest.mark.slow
@PROPERTY_SETTINGS
@given(segments(), st.floats(1.0, 10.0))
def test_acceleration_is_continuous_with_jerk_within_the_limit(segment, stretch):
  _, _, _, j_max = segment
  shortest = trajectory.make_profile('scurve', *segment)
  profile = trajectory.make_profile('scurve', *segment, duration=shortest.duration * stretch)
  boundaries = np.cumsum([length for length, _ in _phases(profile)])
  times = np.sort(np.concatenate([np.linspace(-0.01, 1.01, 20001) * profile.duration,
                                  boundaries, np.nextafter(boundaries, 0.0)]))
  _, _, acceleration = profile.sample(times)
  # Times are rounded to an ulp or so of the duration, which the jerk turns into this.
  tiny = 1e-15 * j_max * profile.duration
  assert np.all(np.abs(np.diff(acceleration)) <= j_max * np.diff(times) * (1.0 + PEAK_TOLERANCE)
                + tiny)
  eps = profile.duration * 1e-9
  _, _, shifted = profile.sample(times + eps)
  assert np.all(np.abs(shifted - acceleration) <= j_max * eps * (1.0 + PEAK_TOLERANCE) + tiny)


@PROPERTY_SETTINGS
@given(segments())
def test_phases_have_the_jerk_signs_of_an_s_curve(segment):
  profile = trajectory.make_profile('scurve', *segment)
  start = 0.0
  for length, jerk in _phases(profile):
    if length > 0.0:
      middle = start + length / 2
      _, _, (before, after) = profile.sample(np.array([middle - length / 4, middle + length / 4]))
      assert after - before == pytest.approx(jerk * length / 2, rel=1e-6,
                                             abs=1e-9 * profile.peak_acceleration)
    start += length
  assert start == pytest.approx(profile.duration, rel=1e-12)


@PROPERTY_SETTINGS
@given(segments(), st.lists(st.floats(0.0, 1.0), min_size=1, max_size=50))
def test_profile_is_point_symmetric(segment, normalised):
  profile = trajectory.make_profile('scurve', *segment)
  times = np.multiply(normalised, profile.duration)
  fraction, velocity, acceleration = profile.sample(times)
  mirrored_fraction, mirrored_velocity, mirrored_acceleration = profile.sample(
      profile.duration - times)
  inside = (times > 0.0) & (times < profile.duration)
  np.testing.assert_allclose(mirrored_fraction, 1.0 - fraction, rtol=0.0, atol=1e-12)
  np.testing.assert_allclose(mirrored_velocity[inside], velocity[inside], rtol=0.0,
                             atol=1e-9 * profile.peak_velocity)
  np.testing.assert_allclose(mirrored_acceleration[inside], -acceleration[inside], rtol=0.0,
                             atol=1e-9 * profile.peak_acceleration)


@PROPERTY_SETTINGS
@given(segments(), st.floats(1.0, 20.0))
def test_stretching_scales_the_phases_and_the_peaks(segment, stretch):
  shortest = trajectory.make_profile('scurve', *segment)
  duration = shortest.duration * stretch
  profile = trajectory.make_profile('scurve', *segment, duration=duration)
  assert profile.duration == duration
  for attribute in ('t_jerk', 't_accel', 't_cruise'):
    assert getattr(profile, attribute) == pytest.approx(
        getattr(shortest, attribute) * stretch, rel=1e-12, abs=0.0)
  assert profile.peak_velocity == pytest.approx(shortest.peak_velocity / stretch, rel=1e-9)
  assert profile.peak_acceleration == pytest.approx(
      shortest.peak_acceleration / stretch**2, rel=1e-9)
  assert profile.peak_jerk == pytest.approx(shortest.peak_jerk / stretch**3, rel=1e-9)


def _assert_close_profiles(below, above):
  assert below.duration == pytest.approx(above.duration, rel=1e-6)
  assert below.peak_velocity == pytest.approx(above.peak_velocity, rel=1e-6)
  assert below.peak_acceleration == pytest.approx(above.peak_acceleration, rel=1e-6)


@pytest.mark.parametrize('v_max, a_max, j_max', [(0.18, 0.9, 10.0), (0.18, 0.9, 2.0),
                                                 (1.0, 0.5, 100.0)])
def test_profile_is_continuous_across_regime_boundaries(v_max, a_max, j_max):
  # The distances where v_max, and (if v_max * j_max >= a_max^2) a_max, start being reached.
  boundaries = [v_max * _ramp(v_max, a_max, j_max)]
  if v_max * j_max >= a_max * a_max:
    boundaries.append(2.0 * a_max**3 / j_max**2)
  for boundary in boundaries:
    _assert_close_profiles(
        trajectory.make_profile('scurve', boundary * (1.0 - 1e-9), v_max, a_max, j_max),
        trajectory.make_profile('scurve', boundary * (1.0 + 1e-9), v_max, a_max, j_max))
  critical_jerk = a_max * a_max / v_max  # a_max is just reached on the way to v_max
  _assert_close_profiles(
      trajectory.make_profile('scurve', 1.0, v_max, a_max, critical_jerk * (1.0 - 1e-9)),
      trajectory.make_profile('scurve', 1.0, v_max, a_max, critical_jerk * (1.0 + 1e-9)))


def test_reference_profile():
  profile = trajectory.make_profile('scurve', 0.30, 0.18, 0.9, 10.0)
  assert profile.t_jerk == pytest.approx(0.09)
  assert profile.t_accel == pytest.approx(0.2 - 0.09)
  assert profile.t_cruise == pytest.approx(0.30 / 0.18 - 0.29)
  assert profile.duration == pytest.approx(0.30 / 0.18 + 0.2 + 0.09)
  assert profile.sample(profile.duration / 2) == (
      pytest.approx(0.5, abs=1e-15), pytest.approx(0.18), 0.0)
  assert profile.sample(profile.t_jerk + profile.t_accel / 2)[2] == pytest.approx(0.9)
  assert profile.sample(0.0) == (0.0, 0.0, 0.0)
  assert profile.sample(profile.duration) == (1.0, 0.0, 0.0)
