"""Expert demonstrations of the agent tasks, recorded as Minari datasets.

    from cx4_suite import demos
    recording = demos.record('pick_place', 'cx4/pick_place/expert-v0', episodes=10)

    import minari
    dataset = minari.load_dataset('cx4/pick_place/expert-v0')
    env = dataset.recover_environment()   # the same Gymnasium environment, in any process

or `cx4-suite demos pick_place --episodes 10 --out cx4/pick_place/expert-v0`.
Needs the `cx4_suite[demos]` extra (Minari with its HDF5 storage and the jax
its `DataCollector` needs).

Each episode is the task's packaged expert acting on `cx4_suite.gym`'s
environment, its dict observations, through Minari's `DataCollector`, infos
recorded (`is_success`, `failure_reason` and the distances success is judged
on: see `cx4_suite.gym`; and `expert_phase` and `expert_action`, the phase and the
action of the expert's decision at that step, `tasks.experts`); episode i is
reset with seed `seed + i`. Unless `task_kwargs` say otherwise, the task runs
with `controller='agent'`, randomised scenes (`randomize=True`) and Cartesian
actions (`action='ee_delta'`, the mode people clone) where it takes those
parameters. Dataset ids follow Minari's `namespace/name-vVERSION`
(the namespace optional and nestable), by convention `cx4/<task>/expert-v0`;
datasets live under `$MINARI_DATASETS_PATH` (default `~/.minari/datasets`).
"""

import importlib
import importlib.metadata
import json
import typing
import warnings

import gymnasium
import numpy as np

from cx4_suite import episodes as episodes_lib
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import gym as cx4_gym
from cx4_suite import outputs
from cx4_suite import suite
from cx4_suite import validation

ALGORITHM = 'cx4_suite expert'  # the dataset's algorithm_name
# Where the task takes them: an agent, randomised scenes, and the action mode people clone.
AGENT_DEFAULTS = {'controller': 'agent', 'randomize': True, 'action': 'ee_delta'}
# What the demos extra brings: Minari, its HDF5 storage (h5py, Pillow), its DataCollector's
# episode buffers (jax).
EXTRA_MODULES = ('minari', 'h5py', 'PIL', 'jax')
DATASET_ID_EXAMPLE = 'cx4/pick_place/expert-v0'
# Minari's advice on metadata left out, which `record` leaves to its caller.
OPTIONAL_METADATA_ADVICE = r'`(author|author_email|code_permalink)` is set to None'


class Recording(typing.NamedTuple):
  """What `record` wrote."""
  dataset_id: str
  path: str  # the dataset's folder
  episodes: int
  steps: int  # control steps over all episodes
  successes: int  # episodes whose last step succeeded
  action: str  # the action mode recorded


def record(task_name, dataset_id, episodes=1, seed=0, task_kwargs=None, action_noise=0.0,
           author=None, author_email=None, code_permalink=None):
  """Records expert episodes of an agent task as a new Minari dataset and returns a `Recording`.

  Args:
    task_name: an agent task of the cx4 domain (the agent pick-and-place tasks, reach).
    dataset_id: a new Minari dataset id, such as 'cx4/pick_place/expert-v0'.
    episodes: how many episodes, seeds `seed` .. `seed + episodes - 1`.
    seed: the first episode's seed.
    task_kwargs: optional dict of the task's keyword arguments, over `AGENT_DEFAULTS`.
    action_noise: standard deviation, in [0, 1], of Gaussian noise added to each action
      the environment is given (clipped to its bounds; seeded by the episode's seed),
      so that the demos show the expert correcting its own errors (DART); the expert's
      own action stays in the infos, `expert_action`, the label to clone.
    author, author_email, code_permalink: optional dataset metadata.

  Raises:
    MissingExtraError: without the demos extra.
    UnknownNameError: for an unknown task, or one without an expert (hold).
    InvalidParameterError: for a scripted task, a malformed or existing dataset
      id, a dataset folder the output-file policy refuses (`outputs`), bad
      episodes, seed, action noise or metadata, or task kwargs as `suite.load`
      refuses them, all before the first episode.
  """
  minari = _minari()
  seeds = evaluation.seeds(seed, episodes)
  action_noise = validation.number_in_range('action_noise', action_noise, 0.0, 1.0, True)
  for name, value in (('author', author), ('author_email', author_email),
                      ('code_permalink', code_permalink)):
    if value is not None and not isinstance(value, str):
      raise validation.invalid(name, 'must be None or a str', value)
  path = _new_dataset_path(dataset_id)
  kwargs = _task_kwargs(task_name, task_kwargs)
  env = cx4_gym.make_gym_env(task_name, kwargs)
  if not episodes_lib.needs_policy(env.dm_env):
    raise errors.InvalidParameterError(
        f'task {task_name!r} with task_kwargs {kwargs!r} is scripted (its action space is'
        ' empty): demonstrations need an agent task, such as pick_place with'
        " controller='agent', or reach")
  labelled = _ExpertInfo(env, cx4_gym.expert_policy(env))
  collector = minari.DataCollector(labelled, record_infos=True)
  try:
    steps, successes = _run_episodes(collector, labelled, seeds, action_noise)
    with warnings.catch_warnings():
      warnings.filterwarnings('ignore', message=OPTIONAL_METADATA_ADVICE, category=UserWarning)
      collector.create_dataset(
          dataset_id, eval_env=env.spec, algorithm_name=ALGORITHM, author=author,
          author_email=author_email, code_permalink=code_permalink,
          description=_description(task_name, env.spec.kwargs['task_kwargs'], seeds),
          requirements=[f'cx4_suite[gym]=={importlib.metadata.version("cx4_suite")}'])
  finally:
    collector.close()
  return Recording(dataset_id, str(path), len(seeds), steps, successes,
                   env.spec.kwargs['task_kwargs'].get('action', 'joint'))


def _run_episodes(collector, labelled, seeds, action_noise):
  """Runs the expert of `labelled` (an `_ExpertInfo`) for an episode a seed through the
  Minari `collector`, each action with `action_noise`; returns (steps, successes)."""
  space = labelled.action_space
  steps, successes = 0, 0
  for episode_seed in seeds:
    noise = np.random.RandomState(episode_seed)
    observation, info = collector.reset(seed=episode_seed)
    terminated = truncated = False
    while not (terminated or truncated):
      labelled.expert_action = labelled.policy(observation)
      action = labelled.expert_action
      if action_noise:
        action = np.clip(action + noise.normal(0.0, action_noise, action.shape), space.low,
                         space.high).astype(action.dtype)
      observation, _, terminated, truncated, info = collector.step(action)
      steps += 1
    successes += info['is_success']
  return steps, successes


class _ExpertInfo(gymnasium.Wrapper):
  """Adds the expert's decision to every info: 'expert_phase', the phase whose decision chose
  the step's action ('' at a reset, before any decision), and 'expert_action', the action
  the expert chose (zeros at a reset), which `_run_episodes` sets before each step from
  `policy`, the expert (`cx4_gym.expert_policy`)."""

  def __init__(self, env, policy):
    super().__init__(env)
    self.policy = policy
    self._expert = policy.expert
    self.expert_action = None

  @property
  def spec(self):
    """The wrapped environment's spec: the dataset rebuilds it without this wrapper."""
    return self.env.spec

  def reset(self, **kwargs):
    observation, info = self.env.reset(**kwargs)
    empty = np.zeros(self.action_space.shape, self.action_space.dtype)
    return observation, {**info, 'expert_phase': '', 'expert_action': empty}

  def step(self, action):
    observation, reward, terminated, truncated, info = self.env.step(action)
    phase = getattr(self._expert, 'phase', None) or ''
    return observation, reward, terminated, truncated, {
        **info, 'expert_phase': phase, 'expert_action': np.array(self.expert_action)}


def _minari():
  """Returns the `minari` module, after checking the whole demos extra is installed."""
  for name in EXTRA_MODULES:
    try:
      importlib.import_module(name)
    except ImportError:
      raise errors.MissingExtraError(
          f'recording demonstrations needs the demos extra ({name} is missing):'
          " pip install 'cx4_suite[demos]'") from None
  return importlib.import_module('minari')


def _new_dataset_path(dataset_id):
  """Returns the folder of the dataset `dataset_id`, if the id is well formed and unused."""
  # pylint: disable=import-outside-toplevel
  from minari.dataset.minari_dataset import parse_dataset_id
  from minari.storage import get_dataset_path
  requirement = (f'must be a Minari dataset id, (namespace/)name-vVERSION such as'
                 f' {DATASET_ID_EXAMPLE!r}')
  if not isinstance(dataset_id, str):
    raise errors.InvalidParameterError(f'dataset_id {requirement}, got {dataset_id!r}')
  try:
    parse_dataset_id(dataset_id)
  except (ValueError, TypeError):  # malformed; TypeError: no version
    raise errors.InvalidParameterError(f'dataset_id {requirement}, got {dataset_id!r}',
                                       parameter='dataset_id', value=dataset_id) from None
  try:
    path = get_dataset_path(dataset_id)  # makes the datasets folder if missing
  except OSError as failure:
    raise errors.InvalidParameterError(
        f'dataset_id {dataset_id!r}: cannot write there: the datasets folder cannot be made'
        f' ({failure.strerror}: {failure.filename}); set MINARI_DATASETS_PATH to a writable'
        ' folder', parameter='dataset_id', value=dataset_id) from None
  if path.exists():
    raise errors.InvalidParameterError(
        f'dataset_id {dataset_id!r} already exists (at {path}): choose a new name or version,'
        ' or delete it with minari.delete_dataset', parameter='dataset_id', value=dataset_id)
  outputs.check_new_folder(path, f'dataset_id {dataset_id!r}: its folder')
  return path


def _task_kwargs(task_name, task_kwargs):
  """Returns `AGENT_DEFAULTS` the task takes, updated with `task_kwargs`."""
  task_kwargs = validation.keyword_dict('task_kwargs', task_kwargs)
  parameters = suite.tunable_parameters(task_name)
  defaults = {key: value for key, value in AGENT_DEFAULTS.items() if key in parameters}
  kwargs = {**defaults, **task_kwargs}
  if kwargs.get('controller', 'agent') != 'agent' and 'action' not in task_kwargs:
    del kwargs['action']  # a scripted task takes no action mode: refused below as scripted
  return kwargs


def _description(task_name, task_kwargs, seeds):
  return (f"{len(seeds)} episodes of cx4_suite's packaged expert (a controller deciding from"
          f' the observation, acting through the action mode) on task {task_name!r}, task_kwargs'
          f' {json.dumps(task_kwargs)}, reset with seeds {seeds[0]} to {seeds[-1]}')
