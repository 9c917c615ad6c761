"""Pieces shared by the cx4 tasks: the control step, the start of an episode, argument checks."""

import inspect
import math

import numpy as np
from dm_control.rl import control
from dm_env import specs

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import physics as physics_lib
from cx4_suite import validation

CONTROL_TIMESTEP = 0.02  # s, one action every 10 physics steps of 2 ms (the chapter's)
MAX_TIME_LIMIT = 600.0  # s of simulated time an episode may last
NO_ACTION = specs.BoundedArray((0,), float, np.zeros(0), np.zeros(0), name='none')  # scripted
# control.Environment's keyword arguments a user may set; the tasks set the others.
ENVIRONMENT_KWARGS = ('flat_observation', 'legacy_step')
_TASK_SET = {
    'time_limit': "pass it as a task parameter, task_kwargs={'time_limit': ...}, to a task that"
                  ' takes one; move and track end their episodes after their motion',
    'control_timestep': f'the cx4 tasks act every {CONTROL_TIMESTEP:g} s, the chapter\'s'
                        ' control step, which their timing is built on',
    'n_sub_steps': f'the cx4 tasks act every {CONTROL_TIMESTEP:g} s (10 physics steps)',
}


def build_physics(edits, scene):
  """Returns the physics of the base scene changed by the task's `edits`, then the user's `scene`.

  Args:
    edits: the task's own composers.
    scene: the user's composers or composer dicts (the task's `scene=` argument).
  """
  return physics_lib.build_physics(tuple(edits) + composers.resolve(scene))


def environment(physics, task, time_limit, environment_kwargs):
  """Returns the `control.Environment` of a cx4 task, after checking `environment_kwargs`.

  The task is set up on `physics` (`Task.set_up`) first.

  Raises:
    InvalidParameterError: for environment kwargs that are not a dict, name a
      setting the task fixes (time_limit, control_timestep, n_sub_steps), or
      have a value of the wrong type; for a scene that varies per episode (a composer
      with a distribution) given to a task that does not draw it (`varies_scene`).
    UnknownParameterError: for a name `control.Environment` does not take.
  """
  kwargs = check_environment_kwargs(environment_kwargs)
  if physics.variation and not getattr(task, 'varies_scene', False):
    raise errors.InvalidParameterError(
        f'{", ".join(map(repr, physics.variation.composers))} would vary per episode, which'
        f' {type(task).__name__} does not draw (the pick-and-place tasks do): give it fixed'
        ' values (a sweep over fixed values varies them from run to run)', parameter='scene')
  task.horizon = time_limit
  task.set_up(physics)
  return control.Environment(physics, task, control_timestep=CONTROL_TIMESTEP,
                             time_limit=time_limit, **kwargs)


def check_environment_kwargs(environment_kwargs):
  """Returns `environment_kwargs` (None: {}) as a dict of settings a user may give."""
  if environment_kwargs is None:
    return {}
  if not isinstance(environment_kwargs, dict):
    raise errors.InvalidParameterError(
        f'environment_kwargs must be a dict (of {", ".join(ENVIRONMENT_KWARGS)}),'
        f' got {environment_kwargs!r}')
  for key, value in environment_kwargs.items():
    if key in _TASK_SET:
      raise errors.InvalidParameterError(
          f'environment_kwargs cannot set {key!r} ({value!r}): {_TASK_SET[key]}')
    if key not in ENVIRONMENT_KWARGS:
      raise errors.UnknownParameterError(
          f'environment_kwargs has no setting {key!r}; valid settings:'
          f' {", ".join(ENVIRONMENT_KWARGS)}')
    validation.boolean(f'environment_kwargs[{key!r}]', value)
  return dict(environment_kwargs)


def time_limit(value):
  """Returns the episode length `value` (s) if it is a whole number of control steps."""
  return validation.duration('time_limit', value, CONTROL_TIMESTEP, MAX_TIME_LIMIT)


def duration(name, value, high, allow_zero=False):
  """Returns `value` (s) if it is a whole number of control steps in [0 or one step, high]."""
  return validation.duration(name, value, CONTROL_TIMESTEP, high, allow_zero)


def robot_observations(physics):
  """Returns the observations hold and reach begin with, each a new array: the eight robot
  joints' positions and velocities, and the tool point (m). Pick-and-place's, on the
  scripted tasks' per-step path, spell them out in one dict literal, which is cheaper."""
  views = physics.views
  return {'joint_positions': views.joint_positions.copy(),
          'joint_velocities': views.joint_velocities.copy(),
          'end_effector_position': views.end_effector_position.copy()}


def start_arm(physics, joint_positions, finger_opening):
  """Puts the arm at rest at `joint_positions` with the fingers at `finger_opening`.

  The servo targets are set to the same values so the first step holds the pose.
  """
  data = physics.data
  data.qpos[physics.arm_qpos_adr] = joint_positions
  data.qpos[physics.finger_qpos_adr] = finger_opening
  data.qvel[:] = 0.0
  physics.set_arm_targets(joint_positions)
  physics.set_gripper_opening(finger_opening)


class ActionCheck:
  """`check_action` against one spec, with a fast path for the per-step case.

  A float array of the spec's shape is checked as plain floats against the
  spec's bounds (all agent specs are [-1, 1]); anything else, and any action
  that fails, goes through `check_action` for its error.
  """

  def __init__(self, spec):
    self.spec = spec
    self._empty = spec.shape == (0,)
    low, high = spec.minimum.tolist(), spec.maximum.tolist()
    self._bounds = (min(low), max(high)) if len(set(low)) == len(set(high)) == 1 else None

  def __call__(self, action):
    """Returns `action` as a float array if it matches the spec, else raises."""
    if type(action) is np.ndarray and action.shape == self.spec.shape:  # pylint: disable=unidiomatic-typecheck
      if self._empty and action.dtype.kind in 'iuf':
        return action
      if action.dtype.kind == 'f' and self._bounds is not None:
        values = action.tolist()
        low, high = self._bounds
        # A NaN or an infinity makes the sum non-finite; min and max check the rest.
        if math.isfinite(sum(values)) and low <= min(values) and max(values) <= high:
          return action if action.dtype == np.float64 else action.astype(np.float64)
    return check_action(action, self.spec)


def check_action(action, spec):
  """Returns `action` as a float array if it matches `spec` exactly (see `ActionCheck`).

  Python and numpy real numbers are accepted in any float or integer precision,
  and a value at a bound is inside it; strings, bools and complex numbers are not.

  Raises:
    InvalidActionError: on a wrong type or shape, a non-finite entry, or an entry
      outside the spec's bounds (actions are never clipped).
  """
  allowed = f'action must be {spec.shape[0]} real numbers within the action spec'
  if np.ma.isMaskedArray(action):
    raise errors.InvalidActionError(
        f'{allowed}, got a masked array (its masked entries would hide values the arm'
        f' would still be given): pass np.ma.getdata(action) or a plain array')
  if isinstance(action, np.ndarray):
    if action.dtype.kind not in 'iuf':
      raise errors.InvalidActionError(f'{allowed}, got an array of dtype {action.dtype}')
    array = action.astype(float)
  else:
    if isinstance(action, (str, bytes)) or not all(
        validation.is_real(entry) for entry in np.ravel(np.asarray(action, dtype=object))):
      raise errors.InvalidActionError(f'{allowed}, got {action!r}')
    array = np.asarray(action, dtype=float)
  if array.shape != spec.shape:
    raise errors.InvalidActionError(
        f'action must have shape {spec.shape}, got shape {array.shape}')
  if not np.all(np.isfinite(array)):
    raise errors.InvalidActionError(f'action must be finite, got {array.tolist()}')
  outside = (array < spec.minimum) | (array > spec.maximum)
  if np.any(outside):
    i = int(np.argmax(outside))
    raise errors.InvalidActionError(
        f'action[{i}] = {float(array[i])!r} is outside its range'
        f' [{spec.minimum[i]:g}, {spec.maximum[i]:g}]')
  return array


def variant(factory, name, doc, fixed=(), **defaults):
  """Returns `factory` under another name, with some kwargs fixed and others re-defaulted.

  Args:
    factory: a task factory.
    name: the variant's task name.
    doc: its one-line description.
    fixed: kwarg names whose values in `defaults` cannot be overridden; they are
      left out of the variant's signature.
    **defaults: new default values.
  """
  signature = inspect.signature(factory)
  parameters = [parameter.replace(default=defaults.get(key, parameter.default))
                for key, parameter in signature.parameters.items() if key not in fixed]

  def build(**kwargs):
    return factory(**{**defaults, **kwargs})

  build.__signature__ = signature.replace(parameters=parameters)
  build.__name__ = build.__qualname__ = name
  build.__doc__ = doc
  return build


CHECK_NO_ACTION = ActionCheck(NO_ACTION)  # a scripted task's check
