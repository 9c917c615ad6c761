"""Motion profiles for a straight Cartesian segment and for joint-space interpolation.

Pure, vectorised maths: no simulation. The `sample(t)` method of every profile
object returns `(fraction, velocity, acceleration)` at time `t` along a
segment of length `distance`, where
`fraction` in [0, 1] is the dimensionless progress along the segment, and
`velocity` and `acceleration` are of the distance travelled
(`distance * d(fraction)/dt` and `distance * d^2(fraction)/dt^2`, m/s and
m/s^2 when the distance is in m).

Profile objects. `make_profile(name, distance, v_max, a_max, j_max,
duration=None)`, or equally `PROFILES[name](distance, v_max, a_max, j_max,
duration=None)`, returns an immutable profile that is picklable and compares
by value. Each has the attributes of `Profile`: `name` (its key in
`PROFILES`), `distance` (m), `duration` (s), `peak_velocity`,
`peak_acceleration` and `peak_jerk` (of the distance, m/s, m/s^2 and m/s^3;
`math.inf` where the shape jumps in velocity or acceleration), and the method
`sample(t)`. The names are:
  * `step`: an instantaneous jump.
  * `linear`: constant speed; respects v_max.
  * `trapezoid`: accelerate at a_max, cruise at v_max, decelerate, or a
    triangle when the distance is too short to reach v_max; the shortest is
    the one `trapezoid_profile` gives.
  * `smoothstep`: the `smoothstep` blend; respects v_max and a_max.
  * `quintic`: the minimum-jerk blend; respects v_max, a_max and j_max.
  * `scurve`: jerk-limited, seven phases of jerk +j, 0, -j, 0, -j, 0, +j; the
    constant-acceleration phases vanish when a_max is out of reach, and the
    cruise when v_max is; respects v_max, a_max and j_max.
Without a duration a profile takes the shortest time within the limits its
shape respects (it ignores the others). Given a `duration`, it is the same
shape uniformly stretched in time to last exactly that long: with `k` the
ratio of the duration to the shortest, its velocities are divided by `k`, its
accelerations by `k^2` and its jerks by `k^3`, so a duration shorter than the
shortest is refused. A step takes no time, so its duration can only be 0.
A zero distance takes no time either; stretched to a duration, it keeps the
shape the profile tends to as the distance vanishes, at zero velocity.

Time conventions shared by every profile except the step:
  * `t < 0`: not started, `(0, 0, 0)`.
  * `t >= duration`: finished, `(1, 0, 0)`.
  * Each phase is the half-open interval `[start, end)`, so at a phase boundary
    the sample belongs to the phase that begins there (values are
    right-continuous). For instance the trapezoid reports `+a_max` at `t = 0`
    and the finished state at `t = duration`.
Profiles that are point-symmetric about their midpoint (all but the step and
linear) evaluate their second half measured back from the end, so the fraction
stays within [0, 1] and reaches exactly 1.

`t` may be a Python or NumPy real scalar, in which case three Python floats are
returned, or an array-like of any shape, in which case three float64 arrays of
that shape are returned. Both paths evaluate the same formulas in the same
order, so they agree exactly.

The profiles are made in `profiles` (the S-curve in `scurve`); this module is
their public face. `chapter` samples them as functions of time.
"""

import functools
import typing

from cx4_suite import errors
from cx4_suite import profiles
from cx4_suite import scurve
from cx4_suite.profiles import LinearProfile
from cx4_suite.profiles import QuinticProfile
from cx4_suite.profiles import SmoothstepProfile
from cx4_suite.profiles import StepProfile
from cx4_suite.profiles import TrapezoidProfile
from cx4_suite.profiles import quintic_interpolation
from cx4_suite.profiles import smoothstep
from cx4_suite.profiles import trapezoid_profile
from cx4_suite.scurve import SCurveProfile

__all__ = ['PROFILES', 'Profile', 'make_profile', 'LinearProfile', 'QuinticProfile',
           'SCurveProfile', 'SmoothstepProfile', 'StepProfile', 'TrapezoidProfile',
           'quintic_interpolation', 'smoothstep', 'trapezoid_profile']


class Profile(typing.Protocol):
  """The interface of every motion profile that `make_profile` returns."""

  @property
  def name(self) -> str:
    """Its key in `PROFILES`."""

  @property
  def distance(self) -> float:
    """Length of the segment, m, >= 0."""

  @property
  def duration(self) -> float:
    """Time from the start of the motion to its end, s, >= 0."""

  @property
  def peak_velocity(self) -> float:
    """Largest speed along the segment, m/s; `math.inf` if the position jumps."""

  @property
  def peak_acceleration(self) -> float:
    """Largest magnitude of the acceleration, m/s^2; `math.inf` if the velocity jumps."""

  @property
  def peak_jerk(self) -> float:
    """Largest magnitude of the jerk, m/s^3; `math.inf` if the acceleration jumps."""

  def sample(self, t) -> tuple:
    """Returns `(fraction, velocity, acceleration)` at time `t` (s); see the module docstring."""


def make_profile(name, distance, v_max, a_max, j_max, duration=None) -> Profile:
  """Returns the profile `name` over `distance`, as `PROFILES[name]` makes it.

  Args:
    name: A key of `PROFILES`.
    distance: Length of the segment, m, finite and >= 0.
    v_max: Speed limit, m/s, finite and > 0.
    a_max: Acceleration limit, m/s^2, finite and > 0.
    j_max: Jerk limit, m/s^3, finite and > 0.
    duration: None for the shortest duration within the limits the profile
      respects, else the duration, s, at least that shortest (0 or None for
      a step).

  Returns:
    The profile; see `Profile` and the module docstring.

  Raises:
    UnknownNameError (a ValueError): if `name` is not a key of `PROFILES`.
    InvalidParameterError (a ValueError): if a number is out of its allowed range.
  """
  if not isinstance(name, str) or name not in PROFILES:
    raise errors.UnknownNameError(
        f'profile {name!r} does not exist; available: {", ".join(PROFILES)}')
  return PROFILES[name](distance, v_max, a_max, j_max, duration)


# Profile names and their constructors, `constructor(distance, v_max, a_max, j_max, duration=None)`.
PROFILES = {
    'step': profiles.make_step,
    'linear': functools.partial(profiles.make_shaped, LinearProfile),
    'trapezoid': profiles.make_trapezoid,
    'quintic': functools.partial(profiles.make_shaped, QuinticProfile),
    'smoothstep': functools.partial(profiles.make_shaped, SmoothstepProfile),
    'scurve': scurve.make_scurve,
}
