"""Tests of cx4_suite.trajectory: the registry of profiles and what every profile it makes
does."""

import copy
import inspect
import math
import pickle
import re

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import trajectory
from cx4_suite import validation

from profile_cases import acceleration_limits
from profile_cases import durations
from profile_cases import grid
from profile_cases import normalised_times
from profile_cases import positive_distances
from profile_cases import PROPERTY_SETTINGS
from profile_cases import REFERENCE_A_MAX
from profile_cases import REFERENCE_V_MAX
from profile_cases import speed_limits

# Any RuntimeWarning (0/0, inf * 0, overflow) inside the module is a bug.
pytestmark = pytest.mark.filterwarnings('error')


# Profile objects and the registry.

PROFILE_NAMES = list(trajectory.PROFILES)
STRETCHABLE_NAMES = [name for name in PROFILE_NAMES if name != 'step']
# How many of (v_max, a_max, j_max), in that order, each shape keeps to.
RESPECTED_LIMIT_COUNT = {
    'step': 0, 'linear': 1, 'trapezoid': 2, 'smoothstep': 2, 'quintic': 3, 'scurve': 3,
}
PEAK_TOLERANCE = 1e-9  # relative
# A distance, m, and limits, m/s, m/s^2 and m/s^3, of a typical segment.
REFERENCE_SEGMENT = (0.30, REFERENCE_V_MAX, REFERENCE_A_MAX, 10.0)

jerk_limits = st.floats(0.1, 500.0)
stretches = st.floats(1.0, 20.0)
# Distances, m, of profile objects: none so small that their accelerations overflow.
profile_distances = st.one_of(st.just(0.0), st.floats(1e-12, 2.0))


@st.composite
def profile_cases(draw, name, distance=profile_distances):
  """Draws (profile, (v_max, a_max, j_max)): the shortest profile, or one stretched longer."""
  length = draw(distance)
  limits = (draw(speed_limits), draw(acceleration_limits), draw(jerk_limits))
  shortest = trajectory.make_profile(name, length, *limits)
  if name == 'step' or not draw(st.booleans()):
    return shortest, limits
  duration = draw(durations) if length == 0.0 else shortest.duration * draw(stretches)
  return trajectory.make_profile(name, length, *limits, duration=duration), limits


def _times_around(profile, n_points=2001):
  """Times covering the profile's span and a margin either side, and its phase boundaries, s."""
  if profile.duration == 0.0:
    return np.array([-1.0, -1e-9, 0.0, 1e-9, 1.0])
  return np.sort(np.concatenate([grid(profile.duration, n_points), [0.0, profile.duration],
                                 _phase_boundaries(profile)]))


def _phase_boundaries(profile):
  """The times, s, where the profile's phases meet."""
  if isinstance(profile, trajectory.TrapezoidProfile):
    return [profile.t_acc, profile.t_acc + profile.t_cruise]
  if isinstance(profile, trajectory.SCurveProfile):
    lengths = [profile.t_jerk, profile.t_accel, profile.t_jerk, profile.t_cruise,
               profile.t_jerk, profile.t_accel]
    return list(np.cumsum(lengths))
  return [profile.duration / 2]


def _peaks(profile):
  return profile.peak_velocity, profile.peak_acceleration, profile.peak_jerk


def test_registry_names_and_signature():
  assert PROFILE_NAMES == ['step', 'linear', 'trapezoid', 'quintic', 'smoothstep', 'scurve']
  for name, constructor in trajectory.PROFILES.items():
    parameters = inspect.signature(constructor).parameters
    assert list(parameters) == ['distance', 'v_max', 'a_max', 'j_max', 'duration'], name
    assert parameters['duration'].default is None
    profile = constructor(*REFERENCE_SEGMENT)
    assert profile.name == name
    assert profile == trajectory.make_profile(name, *REFERENCE_SEGMENT)
    assert profile.distance == REFERENCE_SEGMENT[0]


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_fraction_rises_from_zero_to_one(name, data):
  profile, _ = data.draw(profile_cases(name))
  fraction, velocity, _ = profile.sample(_times_around(profile))
  assert np.all(np.diff(fraction) >= 0.0)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert np.all(velocity >= 0.0)
  assert profile.sample(np.nextafter(0.0, -1.0)) == (0.0, 0.0, 0.0)
  assert profile.sample(profile.duration + 1.0) == (1.0, 0.0, 0.0)
  if name == 'step':
    assert profile.sample(0.0) == (0.0, 0.0, 0.0)
    assert profile.sample(np.nextafter(0.0, 1.0))[0] == 1.0
  elif profile.duration == 0.0:
    assert profile.sample(0.0) == (1.0, 0.0, 0.0)
  else:
    fraction, velocity, _ = profile.sample(0.0)
    assert fraction == 0.0
    assert velocity == (profile.distance / profile.duration if name == 'linear' else 0.0)
    assert profile.sample(profile.duration) == (1.0, 0.0, 0.0)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_peaks_stay_within_the_limits_its_shape_respects(name, data):
  profile, limits = data.draw(profile_cases(name))
  respected = RESPECTED_LIMIT_COUNT[name]
  peaks = _peaks(profile)
  for peak, limit in zip(peaks[:respected], limits):
    assert peak <= limit * (1.0 + PEAK_TOLERANCE)
  if profile.distance == 0.0:
    assert peaks == (0.0, 0.0, 0.0)
  else:
    assert all(peak == math.inf for peak in peaks[respected:])
  _, velocity, acceleration = profile.sample(_times_around(profile))
  for sampled, peak in ((velocity, peaks[0]), (np.abs(acceleration), peaks[1])):
    assert np.all(sampled <= peak * (1.0 + PEAK_TOLERANCE))
    if math.isfinite(peak):
      # The grid passes close to the peak, so the attribute is not an overestimate.
      assert np.max(sampled) >= 0.99 * peak


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_shortest_profile_reaches_one_of_its_limits(name, distance, v_max, a_max, j_max):
  limits = (v_max, a_max, j_max)
  profile = trajectory.make_profile(name, distance, *limits)
  respected = RESPECTED_LIMIT_COUNT[name]
  assert any(math.isclose(peak, limit, rel_tol=PEAK_TOLERANCE)
             for peak, limit in zip(_peaks(profile)[:respected], limits))


@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_blend_shortest_durations_match_closed_forms(distance, v_max, a_max, j_max):
  limits = (v_max, a_max, j_max)
  assert trajectory.make_profile('linear', distance, *limits).duration == distance / v_max
  assert trajectory.make_profile('smoothstep', distance, *limits).duration == pytest.approx(
      max(1.5 * distance / v_max, math.sqrt(6.0 * distance / a_max)), rel=1e-12)
  assert trajectory.make_profile('quintic', distance, *limits).duration == pytest.approx(
      max(1.875 * distance / v_max, math.sqrt(10.0 / math.sqrt(3.0) * distance / a_max),
          (60.0 * distance / j_max)**(1.0 / 3.0)), rel=1e-12)
  assert trajectory.make_profile('step', distance, *limits).duration == 0.0


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_velocity_and_acceleration_match_finite_differences(name, data):
  profile, _ = data.draw(profile_cases(name, distance=positive_distances))
  duration, distance = profile.duration, profile.distance
  h = duration * 1e-6
  times = np.linspace(2 * h, duration - 2 * h, 501)
  fraction_after, velocity_after, acceleration_after = profile.sample(times + h)
  fraction_before, velocity_before, acceleration_before = profile.sample(times - h)
  _, velocity, acceleration = profile.sample(times)
  largest_acceleration = np.max(np.abs([acceleration_after, acceleration_before, acceleration]))
  rounding = 1e-9 * distance / duration
  np.testing.assert_allclose(
      distance * (fraction_after - fraction_before) / (2 * h), velocity, rtol=0.0,
      atol=largest_acceleration * h + 1e-7 * np.max(velocity) + rounding)
  # Where the acceleration does not jump inside the stencil; the difference
  # quotient is its mean over the stencil, within its change across it.
  change = np.abs(acceleration_after - acceleration_before)
  continuous = change <= 1e-3 * largest_acceleration
  error = np.abs((velocity_after - velocity_before) / (2 * h) - acceleration)
  assert np.all(error[continuous] <= change[continuous] + 1e-7 * largest_acceleration
                + rounding / duration)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(distance=positive_distances, v_max=speed_limits, a_max=acceleration_limits,
       j_max=jerk_limits, stretch=stretches)
def test_given_duration_stretches_the_shortest_shape(name, distance, v_max, a_max, j_max,
                                                     stretch):
  limits = (v_max, a_max, j_max)
  shortest = trajectory.make_profile(name, distance, *limits)
  assert trajectory.make_profile(name, distance, *limits, duration=shortest.duration) == shortest
  duration = shortest.duration * stretch
  stretched = trajectory.make_profile(name, distance, *limits, duration=duration)
  assert stretched.duration == duration
  assert stretched.name == name
  for order, (peak, stretched_peak) in enumerate(zip(_peaks(shortest), _peaks(stretched)),
                                                 start=1):
    if math.isinf(peak):
      assert math.isinf(stretched_peak)
    else:
      assert stretched_peak == pytest.approx(peak / stretch**order, rel=1e-9)
  normalised = np.linspace(0.0, 1.0, 101)
  np.testing.assert_allclose(stretched.sample(normalised * duration)[0],
                             shortest.sample(normalised * shortest.duration)[0],
                             rtol=0.0, atol=1e-9)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@PROPERTY_SETTINGS
@given(positive_distances, speed_limits, acceleration_limits, jerk_limits)
def test_duration_shorter_than_the_shortest_is_refused(name, distance, v_max, a_max, j_max):
  shortest = trajectory.make_profile(name, distance, v_max, a_max, j_max).duration
  message = (f'duration must be None or a finite number >= {shortest!r}, the shortest within'
             f' the limits, got {shortest * (1.0 - 1e-6)!r}')
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, distance, v_max, a_max, j_max,
                            duration=shortest * (1.0 - 1e-6))


@pytest.mark.parametrize('duration', [0.5, 1e-9, -1.0, math.nan, True, '0'])
def test_step_takes_no_time(duration):
  assert trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=0.0).duration == 0.0
  assert trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=0).duration == 0.0
  message = f'duration must be None or 0 for a step, which takes no time, got {duration!r}'
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile('step', 0.3, 0.18, 0.9, 10.0, duration=duration)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data(), normalised=normalised_times)
def test_profile_scalar_and_array_paths_agree_exactly(name, data, normalised):
  profile, _ = data.draw(profile_cases(name))
  duration = profile.duration
  times = np.concatenate([
      np.multiply(normalised, duration), _phase_boundaries(profile),
      [0.0, -0.0, duration, np.nextafter(duration, 0.0), np.nextafter(duration / 2, 0.0),
       -np.inf, np.inf]])
  array_values = profile.sample(times)
  assert all(values.shape == times.shape for values in array_values)
  for i, t in enumerate(times):
    scalar_values = profile.sample(float(t))
    assert all(type(value) is float for value in scalar_values)
    assert scalar_values == tuple(values[i] for values in array_values), t
    assert profile.sample(np.float64(t)) == scalar_values


@pytest.mark.parametrize('name', PROFILE_NAMES)
@pytest.mark.parametrize('shape', [(), (0,), (3,), (2, 3)])
def test_profile_outputs_have_the_shape_of_t(name, shape):
  profile = trajectory.make_profile(name, *REFERENCE_SEGMENT)
  times = np.full(shape, 0.4)
  values = profile.sample(times)
  assert [np.shape(value) for value in values] == [shape] * 3
  if times.size:
    assert tuple(float(np.ravel(value)[0]) for value in values) == profile.sample(0.4)


@pytest.mark.slow
@pytest.mark.parametrize('name', PROFILE_NAMES)
@PROPERTY_SETTINGS
@given(data=st.data())
def test_profile_survives_pickle_and_deepcopy(name, data):
  profile, _ = data.draw(profile_cases(name))
  times = _times_around(profile, n_points=101)
  for copy_ in (pickle.loads(pickle.dumps(profile)), copy.deepcopy(profile)):
    assert copy_ == profile
    assert hash(copy_) == hash(profile)
    assert _peaks(copy_) == _peaks(profile)
    for copied, original in zip(copy_.sample(times), profile.sample(times)):
      np.testing.assert_array_equal(copied, original)


@pytest.mark.parametrize('name', PROFILE_NAMES)
def test_profile_is_immutable_and_compares_by_value(name):
  profile = trajectory.make_profile(name, *REFERENCE_SEGMENT)
  with pytest.raises(AttributeError):
    profile.distance = 1.0  # pytype: disable=not-writable
  assert profile == trajectory.make_profile(name, *REFERENCE_SEGMENT)
  assert profile != trajectory.make_profile(name, 0.31, *REFERENCE_SEGMENT[1:])
  others = [trajectory.make_profile(other, *REFERENCE_SEGMENT)
            for other in PROFILE_NAMES if other != name]
  assert all(profile != other for other in others)


def test_blends_of_equal_numbers_differ():
  assert trajectory.QuinticProfile(0.3, 2.0) != trajectory.SmoothstepProfile(0.3, 2.0)
  assert trajectory.QuinticProfile(0.3, 2.0) == trajectory.QuinticProfile(0.3, 2.0)


# A step takes no time, so it has no duration to stretch to.
@pytest.mark.parametrize('name, duration', [
    (name, duration) for name in PROFILE_NAMES for duration in (None, 0.0, 1.5)
    if name != 'step' or not duration])
def test_zero_distance_does_not_move(name, duration):
  profile = trajectory.make_profile(name, 0.0, *REFERENCE_SEGMENT[1:], duration=duration)
  assert profile.duration == (duration or 0.0)
  assert _peaks(profile) == (0.0, 0.0, 0.0)
  fraction, velocity, acceleration = profile.sample(_times_around(profile))
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert np.all(np.diff(fraction) >= 0.0)
  if duration:
    assert profile.sample(0.0)[0] == 0.0
    assert profile.sample(duration / 2)[0] == 0.5
    assert profile.sample(duration) == (1.0, 0.0, 0.0)


def test_registry_trapezoid_is_trapezoid_profile():
  profile = trajectory.make_profile('trapezoid', *REFERENCE_SEGMENT)
  assert type(profile) is trajectory.TrapezoidProfile
  assert profile == trajectory.trapezoid_profile(*REFERENCE_SEGMENT[:3])
  assert profile.peak_velocity == REFERENCE_V_MAX
  assert profile.peak_acceleration == REFERENCE_A_MAX
  assert profile.peak_jerk == math.inf


def test_stretched_trapezoid_is_the_shortest_for_lowered_limits():
  stretched = trajectory.make_profile('trapezoid', *REFERENCE_SEGMENT, duration=4.0)
  stretch = 4.0 / trajectory.trapezoid_profile(*REFERENCE_SEGMENT[:3]).duration
  lowered = trajectory.trapezoid_profile(0.30, REFERENCE_V_MAX / stretch,
                                         REFERENCE_A_MAX / stretch**2)
  assert stretched.duration == 4.0
  np.testing.assert_allclose(stretched, lowered, rtol=1e-12)


# The fraction of each shape in normalised time u, and its first and second derivatives in u.
SHAPE_CLOSED_FORMS = {
    'linear': lambda u: (u, np.ones_like(u), np.zeros_like(u)),
    'quintic': lambda u: (10 * u**3 - 15 * u**4 + 6 * u**5,
                          30 * u**2 - 60 * u**3 + 30 * u**4,
                          60 * u - 180 * u**2 + 120 * u**3),
    'smoothstep': lambda u: (3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, 6 - 12 * u),
}


@pytest.mark.parametrize('name', list(SHAPE_CLOSED_FORMS))
@PROPERTY_SETTINGS
@given(distance=profile_distances, duration=durations, normalised=normalised_times)
def test_shaped_profiles_follow_their_closed_forms(name, distance, duration, normalised):
  times = np.concatenate([np.multiply(normalised, duration),
                          [0.0, duration / 2, np.nextafter(duration, 0.0), duration]])
  inside = (times >= 0.0) & (times < duration)
  fraction, slope, curvature = SHAPE_CLOSED_FORMS[name](np.clip(times / duration, 0.0, 1.0))
  expected = (np.where(inside, fraction, np.where(times < 0.0, 0.0, 1.0)),
              np.where(inside, distance / duration * slope, 0.0),
              np.where(inside, distance / duration**2 * curvature, 0.0))
  # Limits so high that every duration drawn is at least the shortest.
  profile = trajectory.make_profile(name, distance, 1e12, 1e12, 1e12, duration=duration)
  scales = (1.0, distance / duration, distance / duration**2)
  for sampled, closed_form, scale in zip(profile.sample(times), expected, scales):
    np.testing.assert_allclose(sampled, closed_form, rtol=0.0, atol=1e-12 * scale)


@pytest.mark.parametrize('name', [
    'trapezoidal', 'S-curve', '', 'Linear', None, 3, ('scurve',),
])
def test_make_profile_refuses_unknown_names(name):
  message = (f'profile {name!r} does not exist; available: step, linear, trapezoid, quintic,'
             ' smoothstep, scurve')
  with pytest.raises(errors.UnknownNameError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, *REFERENCE_SEGMENT)


@pytest.mark.parametrize('name', PROFILE_NAMES)
@pytest.mark.parametrize('index, argument, value, allowed', [
    (0, 'distance', -0.1, '>= 0'),
    (0, 'distance', math.inf, '>= 0'),
    (0, 'distance', '0.3', '>= 0'),
    (1, 'v_max', 0.0, '> 0'),
    (1, 'v_max', math.nan, '> 0'),
    (2, 'a_max', -0.9, '> 0'),
    (2, 'a_max', True, '> 0'),
    (3, 'j_max', 0.0, '> 0'),
    (3, 'j_max', math.inf, '> 0'),
    (3, 'j_max', None, '> 0'),
])
def test_make_profile_refuses_bad_numbers_naming_them(name, index, argument, value, allowed):
  arguments = list(REFERENCE_SEGMENT)
  arguments[index] = value
  message = f'{argument} must be a finite number {allowed}, got {value!r}'
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    trajectory.make_profile(name, *arguments)


@pytest.mark.parametrize('index, argument', [(1, 'distance'), (2, 'v_max'), (5, 'duration')])
def test_a_refused_number_is_reported_under_the_name_the_caller_gave_it(index, argument):
  arguments = ['trapezoid', *REFERENCE_SEGMENT, None]
  arguments[index] = -1.0
  with pytest.raises(errors.InvalidParameterError, match='^speed must be ') as refused:
    with validation.renamed('speed'):
      trajectory.make_profile(*arguments)
  assert (refused.value.parameter, refused.value.value) == ('speed', -1.0)


@pytest.mark.parametrize('name', STRETCHABLE_NAMES)
@pytest.mark.parametrize('duration', [math.nan, math.inf, -1.0, '2.0', True])
def test_make_profile_refuses_bad_durations(name, duration):
  message = f'^duration must be None or a finite number >= .*, got {re.escape(repr(duration))}$'
  with pytest.raises(errors.InvalidParameterError, match=message):
    trajectory.make_profile(name, *REFERENCE_SEGMENT, duration=duration)



@pytest.mark.parametrize('name', ['trapezoid', 'scurve', 'quintic', 'linear'])
def test_an_array_of_any_shape_and_order_samples_as_its_entries_do(name):
  profile = trajectory.make_profile(name, 0.2, 0.07, 0.9, 5.0)
  times = np.array([[profile.duration, -1.0, 0.3], [0.0, profile.duration / 2, 1e9]])
  for values, entries in zip(profile.sample(times), zip(*map(profile.sample, times.ravel()))):
    assert values.shape == times.shape
    assert values.ravel().tolist() == list(entries)
