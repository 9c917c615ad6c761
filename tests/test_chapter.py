"""Tests of cx4_suite.chapter: the profiles sampled as functions of time."""

import math
import re

from hypothesis import given
import numpy as np
import pytest

from cx4_suite import chapter
from cx4_suite import profiles
from cx4_suite import trajectory

from profile_cases import acceleration_limits
from profile_cases import distances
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

BLEND_SAMPLES = [
    pytest.param(chapter.quintic_sample, id='quintic'),
    pytest.param(chapter.smoothstep_sample, id='smoothstep'),
]


# Linear and step.


@PROPERTY_SETTINGS
@given(durations, distances, normalised_times)
def test_linear_moves_at_constant_speed(duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, velocity, acceleration = chapter.linear_sample(times, duration, distance)
  inside = (times >= 0.0) & (times < duration)
  np.testing.assert_array_equal(fraction[inside], times[inside] / duration)
  np.testing.assert_array_equal(velocity[inside], distance / duration)
  np.testing.assert_array_equal(fraction[times < 0.0], 0.0)
  np.testing.assert_array_equal(fraction[times >= duration], 1.0)
  np.testing.assert_array_equal(velocity[~inside], 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)


def test_linear_boundaries():
  assert chapter.linear_sample(0.0, 2.0, 0.5) == (0.0, 0.25, 0.0)
  assert chapter.linear_sample(1.0, 2.0, 0.5) == (0.5, 0.25, 0.0)
  assert chapter.linear_sample(2.0, 2.0, 0.5) == (1.0, 0.0, 0.0)
  assert chapter.linear_sample(-1e-12, 2.0, 0.5) == (0.0, 0.0, 0.0)


def test_step_jumps_just_after_zero():
  times = [-np.inf, -1.0, -0.0, 0.0, 5e-324, 1.0, np.inf]
  fraction, velocity, acceleration = chapter.step_sample(times, 0.3)
  np.testing.assert_array_equal(fraction, [0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
  np.testing.assert_array_equal(velocity, 0.0)
  np.testing.assert_array_equal(acceleration, 0.0)
  assert chapter.step_sample(0.0) == (0.0, 0.0, 0.0)
  assert chapter.step_sample(1e-9) == (1.0, 0.0, 0.0)


# Quintic and smoothstep.


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_starts_and_ends_at_rest(sample, duration, distance):
  assert sample(0.0, duration, distance)[:2] == (0.0, 0.0)
  assert sample(duration, duration, distance) == (1.0, 0.0, 0.0)
  _, velocity, _ = sample(duration * (1.0 - 1e-9), duration, distance)
  assert 0.0 <= velocity <= 1e-8 * distance / duration


@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_quintic_acceleration_is_zero_at_both_ends(duration, distance):
  assert chapter.quintic_sample(0.0, duration, distance)[2] == 0.0
  _, _, acceleration = chapter.quintic_sample(duration * (1.0 - 1e-9), duration, distance)
  assert abs(acceleration) <= 1e-7 * distance / duration**2


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_fraction_is_monotone_and_bounded(sample, duration, distance):
  fraction, velocity, _ = sample(grid(duration), duration, distance)
  assert np.all(np.diff(fraction) >= 0.0)
  assert np.all((fraction >= 0.0) & (fraction <= 1.0))
  assert np.all(velocity >= 0.0)


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances, normalised=normalised_times)
def test_blend_is_point_symmetric(sample, duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, velocity, acceleration = sample(times, duration, distance)
  mirrored_times = duration - times
  mirrored_fraction, mirrored_velocity, mirrored_acceleration = sample(
      mirrored_times, duration, distance)
  inside = ((times > 0.0) & (times < duration)
            & (mirrored_times > 0.0) & (mirrored_times < duration))
  np.testing.assert_allclose(mirrored_fraction, 1.0 - fraction, rtol=0.0, atol=1e-12)
  np.testing.assert_allclose(mirrored_velocity[inside], velocity[inside],
                             rtol=0.0, atol=1e-9 * distance / duration)
  np.testing.assert_allclose(mirrored_acceleration[inside], -acceleration[inside],
                             rtol=0.0, atol=1e-9 * distance / duration**2)


@pytest.mark.parametrize('sample', BLEND_SAMPLES)
@PROPERTY_SETTINGS
@given(duration=durations, distance=positive_distances)
def test_blend_velocity_and_acceleration_are_derivatives(sample, duration, distance):
  h = duration * 1e-6
  times = np.linspace(2 * h, duration - 2 * h, 501)
  fraction_after, velocity_after, _ = sample(times + h, duration, distance)
  fraction_before, velocity_before, _ = sample(times - h, duration, distance)
  _, velocity, acceleration = sample(times, duration, distance)
  np.testing.assert_allclose(distance * (fraction_after - fraction_before) / (2 * h), velocity,
                             rtol=0.0, atol=1e-6 * distance / duration)
  np.testing.assert_allclose((velocity_after - velocity_before) / (2 * h), acceleration,
                             rtol=0.0, atol=1e-6 * distance / duration**2)


def test_quintic_reference_values():
  fraction, velocity, acceleration = chapter.quintic_sample(1.0, 2.0, 0.3)
  assert fraction == 0.5
  assert velocity == pytest.approx(1.875 * 0.3 / 2.0)
  assert acceleration == pytest.approx(0.0, abs=1e-15)
  fraction, velocity, acceleration = chapter.quintic_sample(0.5, 2.0, 0.3)
  assert fraction == pytest.approx(10 * 0.25**3 - 15 * 0.25**4 + 6 * 0.25**5)
  assert velocity == pytest.approx(0.3 / 2.0 * 30 * 0.25**2 * 0.75**2)
  assert acceleration == pytest.approx(0.3 / 4.0 * 60 * 0.25 * 0.75 * 0.5)


def test_smoothstep_sample_reference_values():
  assert chapter.smoothstep_sample(0.0, 2.0, 0.3) == (0.0, 0.0, pytest.approx(6 * 0.3 / 4.0))
  fraction, velocity, acceleration = chapter.smoothstep_sample(1.0, 2.0, 0.3)
  assert fraction == 0.5
  assert velocity == pytest.approx(1.5 * 0.3 / 2.0)
  assert acceleration == pytest.approx(0.0, abs=1e-15)


@PROPERTY_SETTINGS
@given(duration=durations, distance=distances, normalised=normalised_times)
def test_smoothstep_sample_fraction_is_smoothstep_of_normalised_time(
    duration, distance, normalised):
  times = np.multiply(normalised, duration)
  fraction, _, _ = chapter.smoothstep_sample(times, duration, distance)
  np.testing.assert_array_equal(fraction, profiles.smoothstep(times / duration))


@pytest.mark.parametrize('name, sample', [('linear', chapter.linear_sample),
                                          ('quintic', chapter.quintic_sample),
                                          ('smoothstep', chapter.smoothstep_sample)])
@PROPERTY_SETTINGS
@given(duration=durations, distance=distances, normalised=normalised_times)
def test_each_timed_function_samples_the_registrys_profile_of_that_duration(
    name, sample, duration, distance, normalised):
  times = np.multiply(normalised, duration)
  # Limits so high that every duration drawn is at least the shortest.
  profile = trajectory.make_profile(name, distance, 1e12, 1e12, 1e12, duration=duration)
  for sampled, expected in zip(sample(times, duration, distance), profile.sample(times)):
    np.testing.assert_array_equal(sampled, expected)


# Scalar and array paths.


def _sampler_cases(distance, v_max, a_max, duration):
  """(name, sample function of t, boundary times) for every `*_sample` function."""
  profile = profiles.trapezoid_profile(distance, v_max, a_max)
  return [
      ('trapezoid', lambda t: chapter.trapezoid_sample(profile, t),
       [profile.t_acc, profile.t_acc + profile.t_cruise, profile.duration]),
      ('linear', lambda t: chapter.linear_sample(t, duration, distance), [duration]),
      ('step', lambda t: chapter.step_sample(t, distance), []),
      ('quintic', lambda t: chapter.quintic_sample(t, duration, distance),
       [duration / 2, duration]),
      ('smoothstep', lambda t: chapter.smoothstep_sample(t, duration, distance),
       [duration / 2, duration]),
  ]


@PROPERTY_SETTINGS
@given(distances, speed_limits, acceleration_limits, durations, normalised_times)
def test_scalar_and_array_paths_agree_exactly(distance, v_max, a_max, duration, normalised):
  for name, sample, boundaries in _sampler_cases(distance, v_max, a_max, duration):
    times = np.concatenate([np.multiply(normalised, duration), boundaries,
                            [0.0, -0.0, -np.inf, np.inf]])
    array_values = sample(times)
    for i, t in enumerate(times):
      scalar_values = sample(float(t))
      assert all(type(value) is float for value in scalar_values), name
      assert scalar_values == tuple(values[i] for values in array_values), (name, t)


@pytest.mark.parametrize('shape', [(), (0,), (3,), (2, 3)])
def test_outputs_have_the_shape_of_t(shape):
  times = np.full(shape, 0.4)
  profile = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)
  for values in (chapter.trapezoid_sample(profile, times),
                 chapter.linear_sample(times, 1.0),
                 chapter.step_sample(times),
                 chapter.quintic_sample(times, 1.0),
                 chapter.smoothstep_sample(times, 1.0)):
    assert [np.shape(value) for value in values] == [shape] * 3


# Argument checks.

_PROFILE = profiles.trapezoid_profile(0.30, REFERENCE_V_MAX, REFERENCE_A_MAX)


@pytest.mark.parametrize('call, message', [
    (lambda: chapter.linear_sample(0.1, 0.0), 'duration must be'),
    (lambda: chapter.linear_sample(0.1, -1.0), 'duration must be'),
    (lambda: chapter.linear_sample(0.1, math.inf), 'duration must be'),
    (lambda: chapter.linear_sample(0.1, math.nan), 'duration must be'),
    (lambda: chapter.linear_sample(0.1, True), 'duration must be'),
    (lambda: chapter.quintic_sample(0.1, 0.0), 'duration must be'),
    (lambda: chapter.quintic_sample(0.1, math.inf), 'duration must be'),
    (lambda: chapter.smoothstep_sample(0.1, 0.0), 'duration must be'),
    (lambda: chapter.smoothstep_sample(0.1, -2.0), 'duration must be'),
    (lambda: chapter.linear_sample(0.1, 1.0, -0.3), 'distance must be'),
    (lambda: chapter.quintic_sample(0.1, 1.0, math.nan), 'distance must be'),
    (lambda: chapter.smoothstep_sample(0.1, 1.0, math.inf), 'distance must be'),
    (lambda: chapter.step_sample(0.1, -0.3), 'distance must be'),
    (lambda: chapter.trapezoid_sample(_PROFILE, math.nan), 't must be'),
    (lambda: chapter.linear_sample(np.float32('nan'), 1.0), 't must be'),
    (lambda: chapter.step_sample(math.nan), 't must be'),
    (lambda: chapter.step_sample(np.array([[0.0], [math.nan]])), 't must be'),
    (lambda: chapter.quintic_sample([math.nan], 1.0), 't must be'),
    (lambda: chapter.smoothstep_sample(math.nan, 1.0), 't must be'),
])
def test_bad_arguments_raise_value_error_naming_them(call, message):
  with pytest.raises(ValueError, match=re.escape(message)):
    call()


def test_error_messages_give_value_and_allowed_range():
  with pytest.raises(ValueError, match='^duration must be a finite number > 0, got 0.0$'):
    chapter.quintic_sample(0.1, 0.0)
