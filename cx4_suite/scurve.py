"""The jerk-limited `scurve` profile: seven phases of jerk +j, 0, -j, 0, -j, 0, +j, the
shortest rest-to-rest motion within a speed, an acceleration and a jerk limit.

Its shape in normalised time is made of cubic pieces; like the blends of
`profiles`, it is point-symmetric about its midpoint and sampled as they are.
"""

import bisect
import dataclasses
import math
import typing

import numpy as np

from cx4_suite import profiles

# Each of the S-curve's four jerk phases lasts this part of its duration when
# the distance vanishes, so that neither a_max nor v_max is reached.
_VANISHING_JERK_PART = 0.25


@dataclasses.dataclass(frozen=True)
class SCurveProfile(profiles.PiecewiseProfile):
  """A jerk-limited profile of seven phases, the profile named `scurve`; see `trajectory.Profile`.

  The phases have jerk `+j, 0, -j, 0, -j, 0, +j`: four jerk phases of
  `t_jerk`, two constant-acceleration phases of `t_accel` and a cruise of
  `t_cruise` between them. Like the blends, it is point-symmetric about its
  midpoint.
  """

  name: typing.ClassVar[str] = 'scurve'
  t_jerk: float  # s, length of each jerk phase, > 0 unless the duration is 0
  t_accel: float  # s, length of each constant-acceleration phase, 0 when a_max is not reached
  t_cruise: float  # s, length of the cruise, 0 when v_max is not reached

  def __post_init__(self):
    if self.duration > 0.0:
      blend = _blend(self.t_jerk / self.duration, self.t_accel / self.duration)
    else:
      blend = _blend(_VANISHING_JERK_PART, 0.0)
    self._set_phases(profiles.half_ends(self.duration), profiles.BLEND_PHASES,
                     (blend, self.duration, self.distance))

  @property
  def _shape_peaks(self) -> tuple:
    """The peaks of its blend, which its phase lengths set."""
    blend, _, _ = self._parameters
    return blend.peaks


def make_scurve(distance, v_max, a_max, j_max, duration=None) -> SCurveProfile:
  """Returns the S-curve over `distance`, m, time-optimal within all three limits."""
  distance, v_max, a_max, j_max = profiles.checked_limits(distance, v_max, a_max, j_max)
  t_jerk, t_accel, t_cruise = _phase_times(distance, v_max, a_max, j_max)
  shortest = 2.0 * (2.0 * t_jerk + t_accel) + t_cruise
  duration = profiles.checked_duration(duration, shortest)
  if shortest == 0.0:
    # A distance that vanishes (or rounds its duration to 0) has no stretch factor.
    return SCurveProfile(distance, duration, _VANISHING_JERK_PART * duration, 0.0, 0.0)
  stretch = duration / shortest
  return SCurveProfile(distance, duration, t_jerk * stretch, t_accel * stretch,
                       t_cruise * stretch)


@dataclasses.dataclass(frozen=True)
class _CubicBlend:
  """The first half of a point-symmetric blend made of cubic pieces in normalised time `u`.

  Called with `u` in [0, 1/2], a float or an array, it returns the blend and
  its first and second derivatives with respect to `u`, as the blends of
  `profiles` do. The blend is capped at one half, its value at the midpoint:
  rounding could otherwise overshoot it, and the fraction would dip where the
  halves meet.
  """

  starts: tuple  # where each piece after the first begins, non-decreasing, in (0, 1/2]
  pieces: tuple  # (start, blend, slope, curvature, third derivative) of each piece at its start
  peaks: tuple  # largest magnitudes of the slope, curvature and third derivative

  def __call__(self, u):
    """Returns the blend and its first and second derivatives with respect to `u` at `u`."""
    if isinstance(u, float):
      blend, slope, curvature = _cubic_piece(self.pieces[bisect.bisect_right(self.starts, u)], u)
      return min(blend, profiles.BLEND_MIDPOINT), slope, curvature
    table = np.asarray(self.pieces).T
    blend, slope, curvature = _cubic_piece(
        table[:, np.searchsorted(self.starts, u, side='right')], u)
    return np.minimum(blend, profiles.BLEND_MIDPOINT), slope, curvature


def _cubic_piece(piece, u):
  """Returns a cubic piece `(start, blend, slope, curvature, third)` and two derivatives at `u`."""
  start, blend, slope, curvature, third = piece
  w = u - start
  return (blend + w * (slope + w * (0.5 * curvature + w * (third / 6.0))),
          slope + w * (curvature + w * (0.5 * third)),
          curvature + w * third)


def _blend(jerk_part, accel_part) -> _CubicBlend:
  """Returns the S-curve's shape given its phase lengths as parts of the duration.

  Args:
    jerk_part: Length of each jerk phase over the duration, in (0, 1/4].
    accel_part: Length of each constant-acceleration phase over the duration,
      >= 0, with `4 jerk_part + 2 accel_part <= 1` (the rest is the cruise).

  Returns:
    The first half of the blend: rising jerk, constant acceleration, falling
    jerk, then half the cruise.
  """
  ramp = 2.0 * jerk_part + accel_part  # normalised end of the acceleration
  # Covering half the distance over half the duration fixes the cruise slope;
  # the slope is gained at a constant curvature over `jerk_part + accel_part`.
  slope = 1.0 / (1.0 - ramp)
  curvature = slope / (jerk_part + accel_part)
  third = curvature / jerk_part
  rising = (0.0, 0.0, 0.0, 0.0, third)
  steady = (jerk_part,) + _cubic_piece(rising, jerk_part)[:2] + (curvature, 0.0)
  easing_start = jerk_part + accel_part
  easing = (easing_start,) + _cubic_piece(steady, easing_start)[:2] + (curvature, -third)
  cruise = (ramp, _cubic_piece(easing, ramp)[0], slope, 0.0, 0.0)
  return _CubicBlend((jerk_part, easing_start, ramp), (rising, steady, easing, cruise),
                     (slope, curvature, third))


def _phase_times(distance, v_max, a_max, j_max):
  """Returns `(t_jerk, t_accel, t_cruise)`, s, of the time-optimal rest-to-rest S-curve.

  The peak acceleration is `a_max` unless `v_max * j_max < a_max^2` or the
  distance is under `2 a_max^3 / j_max^2`; the peak speed is `v_max` unless
  the distance is under the one covered speeding up to `v_max` and back.

  Args:
    distance: Length of the segment, m, >= 0.
    v_max: Speed limit, m/s, > 0.
    a_max: Acceleration limit, m/s^2, > 0.
    j_max: Jerk limit, m/s^3, > 0.
  """
  if distance == 0.0:
    return 0.0, 0.0, 0.0
  if v_max * j_max >= a_max * a_max:
    t_jerk = a_max / j_max
    t_accel = max(v_max / a_max - t_jerk, 0.0)
  else:
    t_jerk = math.sqrt(v_max / j_max)
    t_accel = 0.0
  ramp = 2.0 * t_jerk + t_accel  # s, from rest to v_max
  if distance >= v_max * ramp:
    return t_jerk, t_accel, max(distance / v_max - ramp, 0.0)
  if distance >= 2.0 * a_max * (a_max / j_max) ** 2:
    # v_peak^2 + (a_max^2 / j_max) v_peak = a_max distance, solved without cancellation.
    jerk_speed = a_max * a_max / j_max  # m/s, gained over the two jerk phases alone
    v_peak = 2.0 * a_max * distance / (
        jerk_speed + math.sqrt(jerk_speed * jerk_speed + 4.0 * a_max * distance))
    return a_max / j_max, max(v_peak / a_max - a_max / j_max, 0.0), 0.0
  return (0.5 * distance / j_max) ** (1.0 / 3.0), 0.0, 0.0


