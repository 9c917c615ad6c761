"""The profiles as functions of time, for code that samples them by these names.

New code makes a profile with `trajectory.make_profile` and calls its
`sample(t)`; each function here is that call on the profile it names, and
returns what it returns (see `trajectory`): `(fraction, velocity,
acceleration)` at `t`, in 1, m/s and m/s^2, three Python floats for a real
scalar `t` (s) or three float64 arrays shaped like an array `t`.

The arguments: `duration`, the segment's length in time, s, finite and > 0;
`distance`, its length, m, finite and >= 0 (1 by default, so that the velocity
and the acceleration are of the fraction). A value out of its range, or a `t`
that is not real or holds NaN, raises `InvalidParameterError` (a ValueError)
naming it.
"""

from cx4_suite import profiles
from cx4_suite import validation


def trapezoid_sample(profile, t):
  """Returns the state at `t` along `profile`, a `trajectory.trapezoid_profile`."""
  return profile.sample(t)


def linear_sample(t, duration, distance=1.0):
  """Returns the state at `t` along a constant-speed segment; see `profiles.LinearProfile`."""
  return profiles.LinearProfile(*_timed_segment(duration, distance)).sample(t)


def step_sample(t, distance=1.0):
  """Returns the state at `t` of a jump at `t = 0`; see `profiles.StepProfile`."""
  return profiles.StepProfile(validation.non_negative('distance', distance)).sample(t)


def quintic_sample(t, duration, distance=1.0):
  """Returns the state at `t` along a quintic (minimum-jerk) segment; see
  `profiles.QuinticProfile`."""
  return profiles.QuinticProfile(*_timed_segment(duration, distance)).sample(t)


def smoothstep_sample(t, duration, distance=1.0):
  """Returns the state at `t` along a smoothstep segment; see `profiles.SmoothstepProfile`."""
  return profiles.SmoothstepProfile(*_timed_segment(duration, distance)).sample(t)


def _timed_segment(duration, distance):
  """Returns `(distance, duration)` as floats, the arguments of a profile class, after
  checking their ranges (the duration first)."""
  duration = validation.positive('duration', duration)
  return validation.non_negative('distance', distance), duration
