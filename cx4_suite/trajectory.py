"""Motion profiles for a straight Cartesian segment and for joint-space interpolation.

Pure, vectorised maths: no simulation. Every `*_sample` function returns
`(fraction, velocity, acceleration)` at time `t`, where `fraction` in [0, 1] is
the dimensionless progress along the segment, and `velocity` and
`acceleration` are of the distance travelled (`distance * d(fraction)/dt` and
`distance * d^2(fraction)/dt^2`, m/s and m/s^2 when the distance is in m).

Time conventions shared by every profile except `step_sample`:
  * `t < 0`: not started, `(0, 0, 0)`.
  * `t >= duration`: finished, `(1, 0, 0)`.
  * Each phase is the half-open interval `[start, end)`, so at a phase boundary
    the sample belongs to the phase that begins there (values are
    right-continuous). For instance the trapezoid reports `+a_max` at `t = 0`
    and the finished state at `t = duration`.

`t` may be a Python or NumPy real scalar, in which case three Python floats are
returned, or an array-like of any shape, in which case three float64 arrays of
that shape are returned. Both paths evaluate the same formulas in the same
order, so they agree exactly.
"""

import math
import numbers
import typing

import numpy as np

from cx4_suite import errors

# Normalised time (dimensionless, in [0, 1]) about which the quintic and
# smoothstep blends are point-symmetric; past it they are evaluated from the end.
_BLEND_MIDPOINT = 0.5

# (fraction, velocity, acceleration) outside a segment's time span.
_NOT_STARTED = (0.0, 0.0, 0.0)
_FINISHED = (1.0, 0.0, 0.0)

# NumPy dtype kinds accepted as real numbers: signed, unsigned, floating.
_REAL_DTYPE_KINDS = 'iuf'


class TrapezoidProfile(typing.NamedTuple):
  """Timing of a trapezoidal (or degenerate triangular) velocity profile over one segment."""

  distance: float  # m, >= 0
  v_max: float  # m/s, the cruise-speed limit asked for
  a_max: float  # m/s^2
  t_acc: float  # s, length of the acceleration phase (= deceleration phase)
  t_cruise: float  # s, 0.0 for a triangle
  v_peak: float  # m/s, reached: v_max (trapezoid) or sqrt(distance * a_max) (triangle)
  duration: float  # s, 2 * t_acc + t_cruise

  @property
  def is_triangle(self) -> bool:
    """Whether the profile has no cruise phase (the peak speed lasts an instant)."""
    return self.t_cruise == 0.0


def trapezoid_profile(distance, v_max, a_max) -> TrapezoidProfile:
  """Returns the shortest profile covering `distance` within the speed and acceleration limits.

  The profile accelerates at `a_max`, cruises at `v_max`, then decelerates at
  `a_max` to rest. When `distance` is too short to reach `v_max`
  (`distance < v_max**2 / a_max`) it is a triangle that peaks at
  `sqrt(distance * a_max)`. A zero distance gives a profile of duration 0.

  Args:
    distance: Length of the segment, m, finite and >= 0.
    v_max: Cruise-speed limit, m/s, finite and > 0.
    a_max: Acceleration (and deceleration) limit, m/s^2, finite and > 0.

  Returns:
    The profile's timing.

  Raises:
    InvalidParameterError (a ValueError): if an argument is not a finite number in its allowed range.
  """
  distance = _non_negative_number('distance', distance)
  v_max = _positive_number('v_max', v_max)
  a_max = _positive_number('a_max', a_max)
  t_acc = v_max / a_max
  d_acc = 0.5 * a_max * t_acc * t_acc
  if 2.0 * d_acc <= distance:
    t_cruise = (distance - 2.0 * d_acc) / v_max
    return TrapezoidProfile(distance, v_max, a_max, t_acc, t_cruise, v_max,
                            2.0 * t_acc + t_cruise)
  t_acc = math.sqrt(distance / a_max)
  return TrapezoidProfile(distance, v_max, a_max, t_acc, 0.0, a_max * t_acc,
                          2.0 * t_acc)


def trapezoid_sample(profile: TrapezoidProfile, t):
  """Returns the state along a trapezoidal profile at time `t`.

  Phases are `[0, t_acc)` accelerating at `+a_max`, `[t_acc, t_acc + t_cruise)`
  cruising at `v_peak`, `[t_acc + t_cruise, duration)` decelerating at
  `-a_max`; see the module docstring for times outside `[0, duration)`.

  Args:
    profile: A profile made by `trapezoid_profile`.
    t: Time since the start of the segment, s: a real scalar or an array.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `t` is not real or contains NaN.
  """
  phase_ends = (profile.t_acc, profile.t_acc + profile.t_cruise, profile.duration)
  return _piecewise(t, phase_ends, _TRAPEZOID_PHASES, profile)


def linear_sample(t, duration, distance=1.0):
  """Returns the state along a constant-speed segment at time `t`.

  Inside `[0, duration)` the velocity is `distance / duration` and the
  acceleration 0. The velocity jumps at both ends; the accelerations there are
  impulses, which are not represented.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  segment = _timed_segment(duration, distance)
  return _piecewise(t, (segment[0],), (_moving_linearly,), segment)


def step_sample(t, distance=1.0):
  """Returns the state of an instantaneous jump at `t = 0`.

  The fraction is 0 for `t <= 0` and 1 for `t > 0`; this is the one profile
  whose boundary sample belongs to the earlier side. Velocity and acceleration
  are 0 everywhere: the jump is an impulse, which is not represented.

  Args:
    t: Time since the jump, s: a real scalar or an array.
    distance: Length of the jump, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `distance` is out of range, or `t` is not real or contains NaN.
  """
  _non_negative_number('distance', distance)
  # Plain-float path for the per-step scalar call, as in `_piecewise`.
  if _is_real_scalar(t):
    return (1.0 if _scalar_real('t', t) > 0.0 else 0.0), 0.0, 0.0
  times = _array_real('t', t)
  return np.where(times > 0.0, 1.0, 0.0), np.zeros(times.shape), np.zeros(times.shape)


def quintic_sample(t, duration, distance=1.0):
  """Returns the state along a quintic (minimum-jerk) segment at time `t`.

  The fraction is `10 u^3 - 15 u^4 + 6 u^5` with `u = t / duration`, so
  velocity and acceleration are zero at both ends.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  segment = _timed_segment(duration, distance)
  return _piecewise(t, _half_ends(segment[0]), _BLEND_PHASES, (_quintic,) + segment)


def quintic_interpolation(q0, qf, n_points) -> np.ndarray:
  """Returns `n_points` joint configurations from `q0` to `qf` along a quintic blend.

  Row `i` is `q0 + (qf - q0) * (10 s^3 - 15 s^4 + 6 s^5)` with
  `s = linspace(0, 1, n_points)[i]`; the first row equals `q0` and the last
  equals `qf` exactly.

  Args:
    q0: Start configuration, a 1-D sequence of finite numbers.
    qf: End configuration, finite, of the same shape as `q0`.
    n_points: Number of rows, an integer >= 2.

  Returns:
    A float64 array of shape `(n_points, len(q0))`.

  Raises:
    InvalidParameterError (a ValueError): if `q0` or `qf` is not a finite 1-D vector, their shapes
      differ, or `n_points` is not an integer >= 2.
  """
  start = _joint_vector('q0', q0)
  end = _joint_vector('qf', qf)
  if start.shape != end.shape:
    raise errors.InvalidParameterError(
        f'q0 and qf must have the same shape, got {start.shape} and {end.shape}')
  if isinstance(n_points, bool) or not isinstance(n_points, numbers.Integral) or n_points < 2:
    raise errors.InvalidParameterError(f'n_points must be an integer >= 2, got {n_points!r}')
  s = np.linspace(0.0, 1.0, int(n_points))[:, np.newaxis]
  change = end - start
  # Rows past the midpoint are measured back from `qf`, so both ends are exact.
  return np.where(s < _BLEND_MIDPOINT,
                  start + change * _quintic_shape(s),
                  end - change * _quintic_shape(1.0 - s))


def smoothstep(x):
  """Returns `x^2 (3 - 2x)` with `x` clipped to [0, 1].

  Above one half it is evaluated as `1 - smoothstep(1 - x)` (the same
  polynomial), which keeps the result within [0, 1] and point-symmetric.

  Args:
    x: A real scalar or an array.

  Returns:
    A Python float for a scalar `x`, else a float64 array shaped like `x`.

  Raises:
    InvalidParameterError (a ValueError): if `x` is not real or contains NaN.
  """
  # Plain-float path for scalars, as in `_piecewise`; both paths use the same formula.
  if _is_real_scalar(x):
    value = min(max(_scalar_real('x', x), 0.0), 1.0)
    if value < _BLEND_MIDPOINT:
      return _smoothstep_shape(value)
    return 1.0 - _smoothstep_shape(1.0 - value)
  values = np.clip(_array_real('x', x), 0.0, 1.0)
  return np.where(values < _BLEND_MIDPOINT,
                  _smoothstep_shape(values),
                  1.0 - _smoothstep_shape(1.0 - values))


def smoothstep_sample(t, duration, distance=1.0):
  """Returns the state along a smoothstep segment at time `t`.

  The fraction is `smoothstep(t / duration)`, so the velocity is zero at both
  ends; the acceleration is `6 distance / duration^2` at the start and jumps
  to 0 at the end.

  Args:
    t: Time since the start of the segment, s: a real scalar or an array.
    duration: Length of the segment in time, s, finite and > 0.
    distance: Length of the segment, m, finite and >= 0.

  Returns:
    `(fraction, velocity, acceleration)`, in 1, m/s and m/s^2, each shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `duration` or `distance` is out of range, or `t` is not
      real or contains NaN.
  """
  segment = _timed_segment(duration, distance)
  return _piecewise(t, _half_ends(segment[0]), _BLEND_PHASES, (_smoothstep,) + segment)


def _piecewise(t, phase_ends, phases, parameters):
  """Returns `(fraction, velocity, acceleration)` of a segment made of consecutive phases.

  Args:
    t: Time, s: a real scalar or an array.
    phase_ends: Increasing end time of each phase, s; the last is the duration.
      Phase `i` covers `[phase_ends[i-1], phase_ends[i])`, the first from 0.
    phases: One function per phase, `phase(parameters, t)`, returning that
      phase's `(fraction, velocity, acceleration)`.
    parameters: Passed to every phase function.

  Returns:
    Three Python floats for a scalar `t`, else three float64 arrays shaped like `t`.

  Raises:
    InvalidParameterError (a ValueError): if `t` is not real or contains NaN.
  """
  # Two paths: the scalar one runs once per control step, so it uses plain
  # floats and branches; the array one evaluates every phase and selects.
  # Both call the same phase functions on the same values, so they agree.
  if _is_real_scalar(t):
    time = _scalar_real('t', t)
    if time < 0.0:
      return _NOT_STARTED
    for end, phase in zip(phase_ends, phases):
      if time < end:
        return phase(parameters, time)
    return _FINISHED
  times = _array_real('t', t)
  duration = phase_ends[-1]
  before = times < 0.0
  if not np.any(~before & (times < duration)):
    return _outside_only(before)
  # Clipping keeps infinities out of the phase formulas; in-span times are unchanged.
  inside = np.clip(times, 0.0, duration)
  conditions = [before] + [times < end for end in phase_ends]
  values = [phase(parameters, inside) for phase in phases]
  return tuple(
      np.select(conditions, [not_started] + [value[i] for value in values], finished)
      for i, (not_started, finished) in enumerate(zip(_NOT_STARTED, _FINISHED)))


def _outside_only(before):
  """Returns the state arrays when no time lies inside the segment's span."""
  fraction = np.where(before, _NOT_STARTED[0], _FINISHED[0])
  return fraction, np.zeros(before.shape), np.zeros(before.shape)


def _accelerating(profile, t):
  """State in the trapezoid's acceleration phase."""
  return 0.5 * profile.a_max * t * t / profile.distance, profile.a_max * t, profile.a_max


def _cruising(profile, t):
  """State in the trapezoid's cruise phase."""
  return profile.v_peak * (t - 0.5 * profile.t_acc) / profile.distance, profile.v_peak, 0.0


def _decelerating(profile, t):
  """State in the trapezoid's deceleration phase, measured back from the end."""
  remaining = profile.duration - t
  return (1.0 - 0.5 * profile.a_max * remaining * remaining / profile.distance,
          profile.a_max * remaining, -profile.a_max)


_TRAPEZOID_PHASES = (_accelerating, _cruising, _decelerating)


def _moving_linearly(segment, t):
  """State inside a constant-speed segment given as `(duration, distance)`."""
  duration, distance = segment
  return t / duration, distance / duration, 0.0


def _quintic_shape(u):
  """The quintic blend `10 u^3 - 15 u^4 + 6 u^5`."""
  return u * u * u * (10.0 + u * (6.0 * u - 15.0))


def _quintic(u):
  """The quintic blend of `u` and its first and second derivatives with respect to `u`."""
  return (_quintic_shape(u),
          30.0 * u * u * (1.0 - u) * (1.0 - u),
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u))


def _smoothstep_shape(u):
  """The smoothstep blend `u^2 (3 - 2u)`."""
  return u * u * (3.0 - 2.0 * u)


def _smoothstep(u):
  """The smoothstep blend of `u` and its first and second derivatives with respect to `u`."""
  return _smoothstep_shape(u), 6.0 * u * (1.0 - u), 6.0 - 12.0 * u


def _rising(blended_segment, t):
  """State in the first half of a blended segment `(blend, duration, distance)`."""
  blend, duration, distance = blended_segment
  shape, slope, curvature = blend(t / duration)
  return shape, distance / duration * slope, distance / duration / duration * curvature


def _settling(blended_segment, t):
  """State in the second half of a blended segment, using the blend's point symmetry.

  Measuring from the far end keeps the fraction within [0, 1] where the
  polynomial evaluated directly would round to just above 1.
  """
  blend, duration, distance = blended_segment
  shape, slope, curvature = blend(1.0 - t / duration)
  return 1.0 - shape, distance / duration * slope, -(distance / duration / duration * curvature)


_BLEND_PHASES = (_rising, _settling)


def _half_ends(duration):
  """Phase ends of a blended segment: its midpoint and its end, s."""
  return _BLEND_MIDPOINT * duration, duration


def _timed_segment(duration, distance):
  """Returns `(duration, distance)` as floats after checking their ranges."""
  return _positive_number('duration', duration), _non_negative_number('distance', distance)


def _is_real_scalar(value) -> bool:
  """Whether `value` is a real scalar (a bool is not)."""
  return type(value) is float or (
      isinstance(value, numbers.Real) and not isinstance(value, bool))


def _finite_float(value):
  """Returns `value` as a finite float, or None if it is not a finite real number."""
  if not _is_real_scalar(value):
    return None
  try:
    number = float(value)
  except OverflowError:
    return None
  return number if math.isfinite(number) else None


def _positive_number(name, value) -> float:
  """Returns `value` as a float if it is a finite number > 0."""
  number = _finite_float(value)
  if number is None or number <= 0.0:
    raise errors.InvalidParameterError(f'{name} must be a finite number > 0, got {value!r}')
  return number


def _non_negative_number(name, value) -> float:
  """Returns `value` as a float if it is a finite number >= 0."""
  number = _finite_float(value)
  if number is None or number < 0.0:
    raise errors.InvalidParameterError(f'{name} must be a finite number >= 0, got {value!r}')
  return number


def _scalar_real(name, value) -> float:
  """Returns a real scalar as a float if it is not NaN."""
  number = float(value)
  if math.isnan(number):
    raise errors.InvalidParameterError(
        f'{name} must be a real number or an array of real numbers without NaN, got {value!r}')
  return number


def _array_real(name, value) -> np.ndarray:
  """Returns an array-like of real numbers as a float64 array if it has no NaN."""
  allowed = f'{name} must be a real number or an array of real numbers without NaN'
  try:
    array = np.asarray(value)
  except ValueError:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}') from None
  if array.dtype.kind not in _REAL_DTYPE_KINDS:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r} (dtype {array.dtype})')
  array = array.astype(np.float64, copy=False)
  nan_count = int(np.count_nonzero(np.isnan(array)))
  if nan_count:
    raise errors.InvalidParameterError(f'{allowed}, got {nan_count} NaN value(s) in an array of shape {array.shape}')
  return array


def _joint_vector(name, value) -> np.ndarray:
  """Returns a 1-D sequence of finite real numbers as a float64 array."""
  allowed = f'{name} must be a 1-D sequence of finite real numbers'
  try:
    array = np.asarray(value)
  except ValueError:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}') from None
  if array.dtype.kind not in _REAL_DTYPE_KINDS or array.ndim != 1:
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}')
  array = array.astype(np.float64)
  if not np.all(np.isfinite(array)):
    raise errors.InvalidParameterError(f'{allowed}, got {value!r}')
  return array
