"""The cx4 tasks as Gymnasium environments.

    import gymnasium
    env = gymnasium.make('cx4_suite.gym:cx4/reach-v0', task_kwargs={'time_limit': 2.0})

    from cx4_suite.gym import expert_policy, make_gym_env
    env = make_gym_env('pick_place', {'controller': 'agent'}, goal_conditioned=True)
    expert = expert_policy(env)

Needs the `cx4_suite[gym]` extra (gymnasium). Importing this module registers
`cx4/<task>-v0` for every task with Gymnasium (`register_gym_envs`); importing
`cx4_suite` alone registers nothing.

Spaces: the observation space is a `Dict` of the task's named observations
(`flatten_observation=True`: one flat `Box` of them in the task's order); the
action space is a float32 `Box` of the task's action spec (an agent's [-1, 1];
a scripted task's is empty, `Box(shape=(0,))`, stepped with `np.zeros(0)`).
Actions at the bounds are accepted in float32 and float64; an action outside
them raises `errors.InvalidActionError` (never clipped).

Goal-conditioned form (`goal_conditioned=True`, the agent pick-and-place tasks
and reach): Gymnasium-Robotics' dict observations, 'observation' (the flat
task observations), 'achieved_goal' and 'desired_goal' (each a position, m),
and `env.unwrapped.compute_reward(achieved_goal, desired_goal, info)`,
vectorised as stable-baselines3's `HerReplayBuffer` calls it and equal to the
step reward for the step's own goals. The pick-and-place reward needs each
step's info: give `HerReplayBuffer` `copy_info_dict=True`.

Seeds: `reset(seed=s)` reseeds the task's RandomState, so the same seed gives
the same episode bit for bit, the one `suite.load(..., task_kwargs={'random':
s})` gives; seeds of 2**32 and above (Minari's automatic ones) seed it with
their 32-bit words. Without a seed, the task's RandomState goes on.

Episode ends: `terminated` when the dm_control episode ends with discount 0
(a success termination, or a scripted pick-and-place's end); `truncated` when
it ends with a non-zero discount (the time limit, or the planned end of `move`
and `track`, whose tasks end with discount 1). A step after the end, before
`reset`, raises `gymnasium.error.ResetNeeded`; a diverging simulation raises
`dm_control.rl.control.PhysicsError`. `close()` frees the physics: a step,
reset or render after it raises `errors.EnvironmentClosedError`.

Info, at `reset` and every step, with the same keys throughout (as Minari's
`DataCollector` needs):
  'is_success': bool, the task's `success` so far.
  'failure_reason': str, why the episode has not succeeded so far, as
    'kind: detail' ('' once it has); at the last step, why it failed.
  goal-conditioned only: the task's `goal_info` (what `compute_reward` needs
    besides the goals: for pick-and-place `rewards.RewardTerms`' fields, for
    reach nothing).

Spec: every environment made here carries `env.spec`, an `EnvSpec` whose id is
`cx4/<task>-v0`, entry point `cx4_suite.gym:make_gym_env` and kwargs the JSON
form of this call's arguments, so `gymnasium.make(env.spec)` and Minari
rebuild it. Its `max_episode_steps` is the task's `time_limit` in control steps
(None for `move` and `track`, whose time limit follows their motion). The
registered ids leave `max_episode_steps` None, since `task_kwargs` may change
the time limit: the task's own time limit truncates either way.
"""

import collections

import numpy as np

from cx4_suite import errors

try:
  import gymnasium
except ImportError as missing:
  raise errors.MissingExtraError(
      "cx4_suite.gym needs gymnasium: pip install 'cx4_suite[gym]'") from missing

# pylint: disable=wrong-import-position
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from cx4_suite import cameras
from cx4_suite import episodes
from cx4_suite import results
from cx4_suite import suite
from cx4_suite import validation
from cx4_suite.tasks import common
from cx4_suite.tasks import time_limits

ID_FORMAT = 'cx4/{}-v0'  # Gymnasium id of each task
ENTRY_POINT = 'cx4_suite.gym:make_gym_env'
AGENT_ID_FORMAT = 'cx4/{}_agent-v0'  # the agent variant of each task with a controller
AGENT_ENTRY_POINT = 'cx4_suite.gym:make_agent_env'
# The agent variant's defaults: an agent acts, in the action mode people train and clone in.
AGENT_DEFAULTS = {'controller': 'agent', 'action': 'ee_delta'}
RENDER_MODES = ('rgb_array',)
RENDER_KWARGS = ('camera', 'width', 'height', 'overlay')  # `render.render_frame`'s options
GOAL_HOOKS = ('achieved_goal', 'desired_goal', 'goal_info', 'compute_reward')
SEED_WORD = 2 ** 32  # numpy.random.RandomState seeds are words below this
CLOSED_MESSAGE = 'this environment was closed (close()): it cannot step or reset; make a new one'


@validation.known_keywords('make_gym_env (the kwargs of gymnasium.make of a cx4 id)')
def make_gym_env(task_name, task_kwargs=None, environment_kwargs=None,
                 flatten_observation=False, goal_conditioned=False, render_mode=None,
                 render_kwargs=None):
  """Returns the cx4 task `task_name` as a `gymnasium.Env` (a `Cx4Env`) with its `spec`.

  Args:
    task_name: a task of the cx4 domain.
    task_kwargs: optional dict of the task's keyword arguments (`random` seeds
      the task; `reset(seed=...)` reseeds it).
    environment_kwargs: optional dict for `control.Environment`.
    flatten_observation: if True, the observation is one flat float vector.
    goal_conditioned: if True, Gymnasium-Robotics' goal-conditioned dict
      observations and `compute_reward` (a `Cx4GoalEnv`).
    render_mode: None, or 'rgb_array' for `render()` to return frames.
    render_kwargs: optional dict of `render.render_frame`'s camera, width,
      height and overlay.

  Every argument must have a JSON form (numbers, strings, bools, None, lists,
  dicts and composers): the spec holds it, and the environment is built from
  that form, so that the spec rebuilds exactly this environment.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: as
      `suite.load`, and for an argument this function does not take (as
      `gymnasium.make` passes its kwargs on), arguments without a JSON form,
      `goal_conditioned` with `flatten_observation` or with a task without goals,
      or a bad render mode or render kwargs.
  """
  goal_conditioned = validation.boolean('goal_conditioned', goal_conditioned)
  flatten_observation = validation.boolean('flatten_observation', flatten_observation)
  if goal_conditioned and flatten_observation:
    raise errors.InvalidParameterError(
        'flatten_observation must be False with goal_conditioned=True: the goal-conditioned'
        " observation's 'observation' entry is already flat, got flatten_observation=True")
  kwargs = _json_kwargs(task_name=task_name, task_kwargs=task_kwargs,
                        environment_kwargs=environment_kwargs,
                        flatten_observation=flatten_observation,
                        goal_conditioned=goal_conditioned, render_mode=render_mode,
                        render_kwargs=render_kwargs)
  dm_env = suite.load(suite.DOMAIN, task_name, task_kwargs=kwargs['task_kwargs'],
                      environment_kwargs=kwargs['environment_kwargs'])
  if goal_conditioned:
    env = Cx4GoalEnv(dm_env, render_mode=render_mode, render_kwargs=kwargs['render_kwargs'])
  else:
    env = Cx4Env(dm_env, flatten_observation=flatten_observation, render_mode=render_mode,
                 render_kwargs=kwargs['render_kwargs'])
  env.spec = EnvSpec(id=ID_FORMAT.format(task_name), entry_point=ENTRY_POINT, kwargs=kwargs,
                     max_episode_steps=_max_episode_steps(dm_env))
  return env


class Cx4Env(gymnasium.Env):
  """A cx4 dm_control environment as a `gymnasium.Env` (see the module docstring).

  Attributes:
    dm_env: the wrapped dm_control `control.Environment`.
    time_step: the dm_env `TimeStep` of the last reset or step (None before the first).
  """

  def __init__(self, dm_env, flatten_observation=False, render_mode=None, render_kwargs=None):
    """Args:
      dm_env: a cx4 `control.Environment` (from `suite.load`).
      flatten_observation: if True, the observation is one flat float vector.
      render_mode: None, or 'rgb_array'.
      render_kwargs: optional dict of `render.render_frame`'s camera, width, height, overlay.

    Raises:
      InvalidParameterError: for a `dm_env` that is not a cx4 environment, a bad
        flatten_observation or render mode.
      UnknownParameterError: for a render kwarg `render.render_frame` does not take.
      EnvironmentClosedError: for a `dm_env` whose physics was freed.
    """
    episodes.check_environment(dm_env, 'dm_env')
    self.dm_env = dm_env
    self._flatten = validation.boolean('flatten_observation', flatten_observation)
    self.render_mode = _render_mode(render_mode)
    self._render_kwargs = _render_kwargs(render_kwargs)
    self.metadata = {'render_modes': list(RENDER_MODES),
                     'render_fps': 1.0 / dm_env.control_timestep()}
    self.observation_space = self._observation_space(dm_env.observation_spec())
    action_spec = dm_env.action_spec()
    self.action_space = spaces.Box(action_spec.minimum.astype(np.float32),
                                   action_spec.maximum.astype(np.float32),
                                   shape=action_spec.shape, dtype=np.float32)
    self._ended = True
    self._closed = False
    self.time_step = None

  def reset(self, *, seed=None, options=None):
    """Starts an episode; a seed (an integer >= 0) reseeds the task's RandomState (the same
    seed, the same episode). `options` (None or a dict) are not used.

    Raises:
      EnvironmentClosedError: after `close()`.
      InvalidParameterError: for a bad seed or options.
    """
    if self._closed:
      raise errors.EnvironmentClosedError(CLOSED_MESSAGE)
    if seed is not None:
      validation.integer('seed', seed, 0)
    if options is not None and not isinstance(options, dict):
      raise validation.invalid('options', 'must be None or a dict', options)
    del options
    super().reset(seed=seed)
    if seed is not None:
      self.dm_env.task.random.seed(_task_seed(seed))
    time_step = self.dm_env.reset()
    self._ended = False
    self.time_step = time_step
    return self._observation(time_step.observation), self._info()

  def step(self, action):
    """Advances one control step with `action`; returns (observation, reward, terminated,
    truncated, info)."""
    if self._ended:  # one test a step: the closed case is found behind it
      if self._closed:
        raise errors.EnvironmentClosedError(CLOSED_MESSAGE)
      raise gymnasium.error.ResetNeeded(
          'the episode has ended (or not begun): call reset() before step()')
    time_step = self.dm_env.step(action)
    self._ended = time_step.last()
    self.time_step = time_step
    terminated = bool(self._ended and time_step.discount == 0.0)
    truncated = self._ended and not terminated
    return (self._observation(time_step.observation), float(time_step.reward), terminated,
            truncated, self._info())

  def render(self):
    """Returns the current frame, uint8 (height, width, 3), for render_mode 'rgb_array'
    (None without a render mode).

    Raises:
      EnvironmentClosedError: after `close()`.
    """
    if self._closed:
      raise errors.EnvironmentClosedError(CLOSED_MESSAGE)
    if self.render_mode is None:
      return None
    from cx4_suite import render  # pylint: disable=import-outside-toplevel
    return render.render_frame(self.dm_env, **self._render_kwargs)

  def close(self):
    """Frees the physics and its rendering contexts: `step`, `reset` and `render` raise
    `errors.EnvironmentClosedError` after; closing again does nothing."""
    if self._closed:
      return
    self._closed = self._ended = True
    self.dm_env.close()
    self.dm_env.physics.free()

  def _observation_space(self, observation_spec):
    if self._flatten:
      return _flat_box(observation_spec)
    return spaces.Dict(collections.OrderedDict(
        (key, spaces.Box(-np.inf, np.inf, shape=spec.shape, dtype=spec.dtype))
        for key, spec in observation_spec.items()))

  def _observation(self, observation):
    return _flatten(observation) if self._flatten else observation

  def _info(self):
    task, physics = self.dm_env.task, self.dm_env.physics
    return {'is_success': bool(task.success(physics)),
            'failure_reason': task.failure_reason(physics) if self._ended else '',
            **task.success_measures(physics)}


class Cx4GoalEnv(Cx4Env):
  """A goal-conditioned cx4 environment: Gymnasium-Robotics' dict observations and
  `compute_reward` (see the module docstring)."""

  def __init__(self, dm_env, render_mode=None, render_kwargs=None):
    """Args: as `Cx4Env`, for a task with goals (the agent pick-and-place tasks, reach).

    Raises:
      InvalidParameterError: for a task without goals, or a bad render mode.
      UnknownParameterError: for a render kwarg `render.render_frame` does not take.
    """
    episodes.check_environment(dm_env, 'dm_env')
    task = dm_env.task
    if not all(callable(getattr(task, hook, None)) for hook in GOAL_HOOKS):
      raise errors.InvalidParameterError(
          f'goal_conditioned=True needs a task with goals ({", ".join(GOAL_HOOKS)}):'
          f' {type(task).__name__} has none; the agent variants of pick_place,'
          " pick_place_friction and stack of two cubes (task_kwargs={'controller': 'agent'})"
          ' and reach have them (sort and taller stacks have several goals)')
    super().__init__(dm_env, render_mode=render_mode, render_kwargs=render_kwargs)
    self._goal_info_keys = tuple(task.goal_info(dm_env.physics))

  def compute_reward(self, achieved_goal, desired_goal, info):
    """Returns the reward for achieved and desired goals, (3,) with one info dict (a float)
    or (n, 3) with n of them (a list or an object array; an (n,) array): the step's reward
    for the step's own goals and info.

    Raises:
      InvalidParameterError: for goals that are not both (3,) or both (n, 3), goals
        that are not finite, infos that are not one dict for (3,) goals or n dicts for
        (n, 3) goals, or an info without the task's goal_info keys.
    """
    achieved_goal, desired_goal = _goals(achieved_goal, desired_goal)
    rows = None if achieved_goal.ndim == 1 else achieved_goal.shape[0]
    if rows is None and not isinstance(info, dict):
      raise errors.InvalidParameterError(
          f'compute_reward with (3,) goals takes one info dict, got {type(info).__name__}',
          parameter='info', value=info)
    if rows is not None:
      if not isinstance(info, (dict, list, tuple, np.ndarray)) or not all(
          isinstance(entry, dict) for entry in ([info] if isinstance(info, dict) else info)):
        raise errors.InvalidParameterError(
            f'compute_reward with ({rows}, 3) goals takes {rows} info dicts, one a row, got'
            f' {info!r}', parameter='info', value=info)
      if isinstance(info, dict) or len(info) != rows:
        count = 'one dict' if isinstance(info, dict) else f'{len(info)} infos'
        raise errors.InvalidParameterError(
            f'compute_reward with ({rows}, 3) goals takes {rows} infos, one a row, got'
            f' {count}', parameter='info', value=info)
    for entry in [info] if isinstance(info, dict) else info:
      missing = [key for key in self._goal_info_keys if key not in entry]
      if missing:
        raise errors.InvalidParameterError(
            f'compute_reward needs the info of each step, with the goal_info keys'
            f' {", ".join(self._goal_info_keys)}; got an info without {", ".join(missing)}'
            " (stable-baselines3's HerReplayBuffer: pass replay_buffer_kwargs="
            "{'copy_info_dict': True})")
    return self.dm_env.task.compute_reward(achieved_goal, desired_goal, info)

  def _observation_space(self, observation_spec):
    task, physics = self.dm_env.task, self.dm_env.physics
    goal = {key: spaces.Box(-np.inf, np.inf, shape=np.shape(value), dtype=np.float64)
            for key, value in (('achieved_goal', task.achieved_goal(physics)),
                               ('desired_goal', task.desired_goal(physics)))}
    return spaces.Dict(collections.OrderedDict(
        observation=_flat_box(self._without_goal(observation_spec)), **goal))

  def _without_goal(self, observation):
    """Returns `observation` (or its spec) without the entries that show the desired goal
    (the task's `goal_observations`): the goal is 'desired_goal', which hindsight relabelling
    replaces, and an 'observation' that still showed the episode's own goal would contradict
    every relabelled one."""
    hidden = self.dm_env.task.goal_observations
    return collections.OrderedDict((key, value) for key, value in observation.items()
                                   if key not in hidden)

  def _observation(self, observation):
    task, physics = self.dm_env.task, self.dm_env.physics
    return collections.OrderedDict(
        observation=_flatten(self._without_goal(observation)),
        achieved_goal=np.asarray(task.achieved_goal(physics), dtype=np.float64),
        desired_goal=np.asarray(task.desired_goal(physics), dtype=np.float64))

  def _info(self):
    return {**super()._info(), **self.dm_env.task.goal_info(self.dm_env.physics)}


def expert_policy(gym_env):
  """Returns the task's packaged expert for a cx4 Gymnasium environment (wrapped or not),
  `policy(observation) -> action`, float32 within the action space; `policy.expert` is
  the task's expert it calls.

  The task's expert keeps its contract (`Task.expert_policy`): it is called with
  the dm_env `TimeStep` of the environment's last reset or step, whatever
  observation the Gymnasium side passes, and follows the episodes across resets.

  Raises:
    InvalidParameterError: for an environment that is not a cx4 one.
    UnknownNameError: for a task without an expert (the scripted tasks, hold).
  """
  env = getattr(gym_env, 'unwrapped', None)
  if not isinstance(env, Cx4Env):
    raise errors.InvalidParameterError(
        'expert_policy needs a cx4 Gymnasium environment (from make_gym_env or'
        f' gymnasium.make of a cx4 id), got {gym_env!r}')
  expert = episodes.expert_policy(env.dm_env)
  dtype = env.action_space.dtype

  def policy(observation):
    del observation  # the expert's contract takes the dm_env time step it stands for
    return np.asarray(expert(env.time_step)).astype(dtype)

  policy.expert = expert
  return policy


def make_agent_env(task_name, task_kwargs=None, **kwargs):
  """Returns `make_gym_env` of the agent variant of `task_name`: `task_kwargs` over
  AGENT_DEFAULTS (controller='agent', action='ee_delta'), the other arguments as given."""
  task_kwargs = validation.keyword_dict('task_kwargs', task_kwargs)
  return make_gym_env(task_name, {**AGENT_DEFAULTS, **task_kwargs}, **kwargs)


def register_gym_envs():
  """Registers `cx4/<task>-v0` for every cx4 task with Gymnasium, and `cx4/<task>_agent-v0`
  for every task with a controller, and returns the ids.

  The tasks are those `suite.SUITE` lists: the built-in ones, the installed
  packages' (`cx4_suite.tasks` entry points, found by any process that imports
  this module) and those registered so far in this process. `cx4/<task>-v0` has
  entry point `cx4_suite.gym:make_gym_env`, kwargs `{'task_name': ...}` and the time
  limit of the task's default kwargs; `cx4/<task>_agent-v0` has `make_agent_env`
  (an agent acting in ee_delta unless `task_kwargs` says otherwise) and the agent's
  time limit. `gymnasium.make(id, **kwargs)` passes kwargs on. Calling this again,
  after `register_task`, adds the new ones and keeps the others.
  """
  ids = []
  for task_name in suite.SUITE.keys():
    registrations = [(ID_FORMAT, ENTRY_POINT, _default_episode_steps(task_name))]
    if 'controller' in suite.tunable_parameters(task_name):
      registrations.append((AGENT_ID_FORMAT, AGENT_ENTRY_POINT, _agent_episode_steps(task_name)))
    for id_format, entry_point, steps in registrations:
      env_id = id_format.format(task_name)
      if env_id not in gymnasium.registry:
        gymnasium.register(env_id, entry_point=entry_point, kwargs={'task_name': task_name},
                           max_episode_steps=steps)
      ids.append(env_id)
  return ids


def _json_kwargs(**kwargs):
  """Returns `kwargs` with each value in its JSON form (`results.json_form`)."""
  converted = {}
  for name, value in kwargs.items():
    try:
      converted[name] = results.json_form(value)
    except TypeError as error:
      raise errors.InvalidParameterError(
          f'{name} must hold only numbers, strings, bools, None, lists, dicts and composers'
          f' (the environment\'s spec keeps its JSON form): {error}; seed through'
          ' reset(seed=...) or an integer random', parameter=name, value=value) from None
  return converted


def _max_episode_steps(dm_env):
  """Returns the environment's time limit in control steps, or None for a task without one."""
  horizon = dm_env.task.horizon
  if horizon == float('inf'):
    return None
  return int(round(horizon / dm_env.control_timestep()))


def _default_episode_steps(task_name):
  """Returns the time limit of the task's default kwargs in control steps, or None for a
  task without the parameter; a default of None (the controller's: pick_place, stack, sort)
  is the scripted one, the longer, so the agent's own time limit ends its episodes first:
  the factory's `default_time_limit` (s) where it has one, else `time_limits.TIME_LIMIT`."""
  parameters = suite.tunable_parameters(task_name)
  if 'time_limit' not in parameters:
    return None
  time_limit = parameters['time_limit']
  if time_limit is None:
    time_limit = getattr(suite.SUITE[task_name], 'default_time_limit', time_limits.TIME_LIMIT)
  return int(round(time_limit / common.CONTROL_TIMESTEP))


def _agent_episode_steps(task_name):
  """Returns the agent's time limit of the task's default kwargs in control steps: the
  factory's `agent_time_limit` (s) where it has one (a plan of several placements), else
  `time_limits.AGENT_TIME_LIMIT`."""
  time_limit = getattr(suite.SUITE[task_name], 'agent_time_limit', time_limits.AGENT_TIME_LIMIT)
  return int(round(time_limit / common.CONTROL_TIMESTEP))


def _goals(achieved_goal, desired_goal):
  """Returns both goals as float arrays, if they are finite and both (3,) or both (n, 3)."""
  arrays = []
  for name, goal in (('achieved_goal', achieved_goal), ('desired_goal', desired_goal)):
    try:
      array = np.asarray(goal, dtype=float)
    except (TypeError, ValueError):
      raise errors.InvalidParameterError(
          f'{name} must be positions (m), (3,) or (n, 3) numbers, got {goal!r}',
          parameter=name, value=goal) from None
    if array.ndim not in (1, 2) or array.shape[-1] != 3:
      raise errors.InvalidParameterError(
          f'{name} must have shape (3,) or (n, 3), got shape {array.shape}',
          parameter=name, value=goal)
    if not np.all(np.isfinite(array)):
      raise errors.InvalidParameterError(
          f'{name} must be finite, got {array.tolist()}', parameter=name, value=goal)
    arrays.append(array)
  if arrays[0].shape != arrays[1].shape:
    raise errors.InvalidParameterError(
        f'achieved_goal and desired_goal must have the same shape, got {arrays[0].shape} and'
        f' {arrays[1].shape}', parameter='desired_goal', value=desired_goal)
  return arrays


def _task_seed(seed):
  """Returns a Gymnasium seed (an integer >= 0) as a RandomState seed: itself below 2**32,
  else its 32-bit words."""
  if seed < SEED_WORD:
    return seed
  words = []
  while seed:
    seed, word = divmod(seed, SEED_WORD)
    words.append(word)
  return words


def _flat_box(observation_spec):
  size = sum(int(np.prod(spec.shape)) for spec in observation_spec.values())
  return spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)


def _flatten(observation):
  return np.concatenate([np.ravel(value) for value in observation.values()]).astype(
      np.float64, copy=False)


def _render_mode(render_mode):
  if render_mode is not None and render_mode not in RENDER_MODES:
    raise errors.InvalidParameterError(
        f'render_mode must be None or one of {", ".join(map(repr, RENDER_MODES))},'
        f' got {render_mode!r}', parameter='render_mode', value=render_mode)
  return render_mode


def _render_kwargs(render_kwargs):
  if render_kwargs is None:
    return {}
  if not isinstance(render_kwargs, dict):
    raise errors.InvalidParameterError(
        f'render_kwargs must be a dict of {", ".join(RENDER_KWARGS)}, got {render_kwargs!r}',
        parameter='render_kwargs', value=render_kwargs)
  unknown = sorted(set(render_kwargs) - set(RENDER_KWARGS))
  if unknown:
    raise errors.UnknownParameterError(
        f'render_kwargs has no setting {", ".join(map(repr, unknown))}; valid settings:'
        f' {", ".join(RENDER_KWARGS)}')
  if 'camera' in render_kwargs:
    cameras.get(render_kwargs['camera'])
  for side in ('width', 'height'):
    if render_kwargs.get(side) is not None:
      cameras.image_side(f'render_kwargs[{side!r}]', render_kwargs[side])
  if 'overlay' in render_kwargs:
    validation.boolean("render_kwargs['overlay']", render_kwargs['overlay'])
  return dict(render_kwargs)


register_gym_envs()
