"""The cx4 tasks as Gymnasium environments, through Shimmy's dm_control wrapper.

    from cx4_suite.gym import make_gym_env
    env = make_gym_env('hold', {'time_limit': 2.0})

or, after an explicit `register_gym_envs()`, `gymnasium.make('cx4/hold-v0')`.
Needs the `cx4_suite[gym]` extra (gymnasium and shimmy).

Spaces: the observation space is a `gymnasium.spaces.Dict` of the task's named
observations (`flatten_observation=True` gives one flat `Box` instead); the
action space is a `Box` of the task's action spec. Scripted tasks are supported:
their action space is the empty `Box(shape=(0,))`, so `env.step(np.zeros(0))`
(or `env.action_space.sample()`) advances them. Episodes end by the task's own
time limit or termination (`truncated` / `terminated`); a diverging simulation
raises `dm_control.rl.control.PhysicsError` from `step`.
"""

try:
  import gymnasium
  from gymnasium.wrappers import FlattenObservation
  from shimmy.dm_control_compatibility import DmControlCompatibilityV0
except ImportError as missing:
  raise ImportError(
      "cx4_suite.gym needs gymnasium and shimmy: pip install 'cx4_suite[gym]'") from missing

from cx4_suite import suite

ID_FORMAT = 'cx4/{}-v0'  # Gymnasium id of each task
ENTRY_POINT = 'cx4_suite.gym:make_gym_env'


def make_gym_env(task_name, task_kwargs=None, environment_kwargs=None,
                 flatten_observation=False, render_mode=None, render_kwargs=None):
  """Returns the cx4 task `task_name` as a `gymnasium.Env`.

  Args:
    task_name: a task of the cx4 domain.
    task_kwargs: optional dict of the task's keyword arguments (`random` seeds
      the task; `reset(seed=...)` reseeds it too).
    environment_kwargs: optional dict for `control.Environment`.
    flatten_observation: if True, the observations are one flat float vector.
    render_mode, render_kwargs: passed to Shimmy's `DmControlCompatibilityV0`.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: as `suite.load`.
  """
  dm_env = suite.load(suite.DOMAIN, task_name, task_kwargs=task_kwargs,
                      environment_kwargs=environment_kwargs)
  env = DmControlCompatibilityV0(dm_env, render_mode=render_mode, render_kwargs=render_kwargs)
  return FlattenObservation(env) if flatten_observation else env


def register_gym_envs():
  """Registers `cx4/<task>-v0` for every cx4 task with Gymnasium and returns the ids.

  `gymnasium.make(id, **kwargs)` passes kwargs on to `make_gym_env`. Calling
  this again keeps the existing registrations.
  """
  ids = []
  for task_name in suite.SUITE.keys():
    env_id = ID_FORMAT.format(task_name)
    if env_id not in gymnasium.registry:
      gymnasium.register(env_id, entry_point=ENTRY_POINT, kwargs={'task_name': task_name})
    ids.append(env_id)
  return ids
