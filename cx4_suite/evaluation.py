"""Viewer-free episodes of cx4 tasks: one loaded environment, or a task name and seeds.

    from cx4_suite import evaluation
    results = evaluation.evaluate('pick_place', {'v_max': 0.1}, episodes=3)
    evaluation.summarize([r.to_dict() for r in results])

An episode that fails inside the simulation - the physics diverges (MuJoCo's
warnings, NaN or inf in the state, `dm_control.rl.control.PhysicsError`), or
the task raises one of cx4_suite's errors during reset or a step (for example
an unreachable target, or an agent's out-of-range action) - ends as a failure
whose `error` names the reason; every other exception propagates.
"""

import dataclasses
import json
import math
import numbers
import time
from typing import Optional

import numpy as np
from dm_control.rl import control

from cx4_suite import episodes as episodes_lib
from cx4_suite import errors
from cx4_suite import suite
from cx4_suite import validation
from cx4_suite.tasks.base import SEED_LIMIT

# Re-exported: where the task parameters were first looked up.
NOT_TUNABLE, tunable_parameters, task_description = (
    suite.NOT_TUNABLE, suite.tunable_parameters, suite.task_description)
DIVERGENCE = (control.PhysicsError, errors.SimulationDivergedError)
EPISODE_FAILURES = DIVERGENCE + (errors.Cx4Error,)
RECORD_EXCERPT = 80  # characters of a refused record quoted in its error


@dataclasses.dataclass(frozen=True)
class EpisodeResult:
  """The outcome of one episode.

  Attributes:
    success: whether the task judged the episode a success (never with an error).
    metrics: the task's `episode_metrics` as plain bools, ints, floats and strings;
      only `{'success': False}` when the episode ended with an error.
    steps: control steps completed (a step that fails does not count).
    sim_time: simulated time at the last completed step (s).
    wall_time: wall-clock time of the reset and all steps (s).
    episode_return: the sum of the rewards of the completed steps.
    error: None, or the reason the episode failed, as 'ErrorType: message'.
  """
  success: bool
  metrics: dict
  steps: int
  sim_time: float
  wall_time: float
  episode_return: float = 0.0
  error: Optional[str] = None

  def to_dict(self):
    """Returns the result as a JSON-ready dict; a non-finite float metric becomes None."""
    return {'success': self.success, 'metrics': json_ready(self.metrics),
            'steps': self.steps, 'sim_time': self.sim_time, 'wall_time': self.wall_time,
            'episode_return': self.episode_return, 'error': self.error}


def run_episode(env, policy=None):
  """Runs one episode of a loaded environment to its end and returns an `EpisodeResult`.

  Args:
    env: a cx4 `control.Environment`, for example from `suite.load`.
    policy: `policy(time_step) -> action` for a task that takes actions, or
      'expert' for the task's packaged expert; None for a scripted task (empty
      action spec), which is stepped with an empty action.

  Raises:
    InvalidParameterError: for an `env` that is not a cx4 environment, or a policy
      missing on an agent task, or given to a scripted task.
    EnvironmentClosedError: for an environment whose physics was freed.
    PolicyError: for a policy that raised (see `episodes`).
  """
  episodes_lib.check_environment(env)
  episode = episodes_lib.steps(env, policy)
  steps, sim_time, total, error = -1, 0.0, 0.0, None
  start = time.perf_counter()
  try:
    for time_step in episode:
      _check_finite(env.physics)
      steps += 1
      sim_time = float(env.physics.data.time)
      total += time_step.reward or 0.0
  except errors.PolicyError:
    raise
  except EPISODE_FAILURES as failure:
    error = f'{type(failure).__name__}: {failure}'
  wall_time = time.perf_counter() - start
  if error is None:
    metrics = plain_metrics(env.task.episode_metrics(env.physics))
  else:
    metrics = {'success': False}
  return EpisodeResult(success=metrics['success'] is True, metrics=metrics,
                       steps=max(steps, 0), sim_time=sim_time if steps > 0 else 0.0,
                       wall_time=wall_time, episode_return=float(total), error=error)


def evaluate(task_name, task_kwargs=None, episodes=1, seed=0, policy=None):
  """Runs `episodes` episodes of a task, seeds `seed .. seed + episodes - 1`.

  Each episode loads its own environment with `random` set to its seed, so an
  episode's result depends only on the task, its kwargs and its seed.

  Args:
    task_name: a task of the cx4 domain, or 'module:factory' (see `suite.register_task`).
    task_kwargs: optional dict of the task's keyword arguments, without `random`.
    episodes: number of episodes, at least 1.
    seed: seed of the first episode.
    policy: as in `run_episode`.

  Returns:
    A list of `EpisodeResult`, in seed order.

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: for a task,
      keyword argument or value the task does not accept, or bad `episodes`/`seed`.
  """
  task_kwargs = validation.keyword_dict('task_kwargs', task_kwargs)
  if 'random' in task_kwargs:
    raise errors.InvalidParameterError(
        f'task_kwargs must not set random (got {task_kwargs["random"]!r}):'
        ' episodes are seeded from seed')
  results = []
  for episode_seed in seeds(seed, episodes):
    env = load(task_name, task_kwargs, episode_seed)
    episodes_lib.check_policy(env, policy, task_name)
    results.append(run_episode(env, policy))
  return results


def load(task_name, task_kwargs, seed):
  """Returns the cx4 environment of `task_name` with `task_kwargs`, seeded with `seed`."""
  return suite.load(suite.DOMAIN, task_name, task_kwargs={**task_kwargs, 'random': seed})


def seeds(seed, episodes):
  """Returns the seeds `seed .. seed + episodes - 1` after checking both arguments."""
  validation.integer('episodes', episodes, 1, SEED_LIMIT)
  if (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)
      or not 0 <= seed <= SEED_LIMIT - episodes):
    raise errors.InvalidParameterError(
        f'seed must be an integer in [0, {SEED_LIMIT - episodes}] for {episodes}'
        f' episode(s), got {validation.shown(seed)}', parameter='seed', value=seed)
  return range(int(seed), int(seed) + int(episodes))


def plain_metrics(metrics):
  """Returns `metrics` with numpy scalars turned into Python bools, ints and floats.

  Raises:
    TypeError: for a metric that is not a bool, number or string (a task's bug).
  """
  plain = {}
  for name, value in metrics.items():
    if isinstance(value, (bool, np.bool_)):
      plain[name] = bool(value)
    elif isinstance(value, numbers.Integral):
      plain[name] = int(value)
    elif isinstance(value, numbers.Real):
      plain[name] = float(value)
    elif isinstance(value, str):
      plain[name] = value
    else:
      raise TypeError(f'metric {name!r} must be a bool, number or string,'
                      f' got {type(value).__name__} {value!r}')
  return plain


def json_ready(metrics):
  """Returns plain metrics with each non-finite float replaced by None (JSON has no NaN)."""
  return {name: None if isinstance(value, float) and not math.isfinite(value) else value
          for name, value in metrics.items()}


def is_numeric(value):
  """Returns whether a plain metric value is a number (not a bool) or None (not finite)."""
  return value is None or (isinstance(value, numbers.Real) and not isinstance(value, bool))


def summarize(records, keys=(), order=()):
  """Aggregates run records into one summary per combination of `keys`' values.

  Args:
    records: an iterable of dicts with 'metrics' (a dict holding 'success'),
      'error' (None or a string) and, when `keys` is not empty, 'params' (a dict
      holding `keys`). Only the sums a summary needs are kept, so any number of
      records (a streamed sweep's) summarise in flat memory.
    keys: the parameter names to group by, in the order the summary lists them.
    order: optional params dicts (of `keys`) of the groups to list first, in this
      order (a sweep's grid order, whatever order its runs finish in).

  Returns:
    A list, in `order` and then in order of each group's first record, of dicts
    with 'params' (the group's values of `keys`), 'runs', 'errors', 'successes',
    'success_rate' (successes / runs) and 'metrics': for every numeric metric other
    than 'success', its 'mean' and 'worst', the largest value, over the group's runs
    that report it: the worst run's for an error or a count of failures, but only
    the highest for the other metrics (peak speeds, cycle times). A metric stored
    as None (not finite) makes both NaN.
  """
  if not isinstance(keys, (list, tuple)) or not all(isinstance(key, str) for key in keys):
    raise validation.invalid('keys', 'must be a list or tuple of parameter names (str)', keys)
  groups = {_group_key(params): _Group(params) for params in order}
  for record in records:
    _check_record(record, keys)
    params = {key: record['params'][key] for key in keys}
    key = _group_key(params)
    if key not in groups:
      groups[key] = _Group(params)
    groups[key].add(record)
  return [group.summary() for group in groups.values() if group.runs]


def _check_record(record, keys):
  """Raises `InvalidParameterError` unless `record` is a run record `summarize` can count."""
  if not (isinstance(record, dict) and isinstance(record.get('metrics'), dict)
          and 'error' in record and (not keys or (isinstance(record.get('params'), dict)
                                                   and all(key in record['params'] for key in keys)))):
    text = repr(record)
    raise validation.invalid(
        'records', "must be run records: dicts with 'metrics', 'error' and, to group by keys,"
                   " 'params' holding them", record,
        f'an entry {text[:RECORD_EXCERPT]}{"..." if len(text) > RECORD_EXCERPT else ""}')


def _group_key(params):
  return json.dumps(params, sort_keys=True)


class _Group:
  """The running sums of one summary's records."""

  def __init__(self, params):
    self.params = params
    self.runs = self.errors = self.successes = 0
    self.sums, self.counts, self.worst = {}, {}, {}

  def add(self, record):
    """Counts one run record in."""
    self.runs += 1
    if record['error'] is not None:
      self.errors += 1
    elif record['metrics'].get('success') is True:
      self.successes += 1
    for name, value in record['metrics'].items():
      if name != 'success' and is_numeric(value):
        number = math.nan if value is None else float(value)
        self.sums[name] = self.sums.get(name, 0.0) + number
        self.counts[name] = self.counts.get(name, 0) + 1
        worst = self.worst.get(name, -math.inf)
        self.worst[name] = math.nan if math.isnan(number) or math.isnan(worst) else max(
            worst, number)

  def summary(self):
    """Returns the summary dict `summarize` lists."""
    metrics = {name: {'mean': total / self.counts[name], 'worst': self.worst[name]}
               for name, total in self.sums.items()}
    return {'params': self.params, 'runs': self.runs, 'errors': self.errors,
            'successes': self.successes, 'success_rate': self.successes / self.runs,
            'metrics': metrics}


def _check_finite(physics):
  """Raises SimulationDivergedError if qpos, qvel or qacc holds NaN or inf."""
  data = physics.data
  for name in ('qpos', 'qvel', 'qacc'):
    bad = np.flatnonzero(~np.isfinite(getattr(data, name)))
    if bad.size:
      raise errors.SimulationDivergedError(
          f'{name}[{bad[0]}] = {getattr(data, name)[bad[0]]} at t = {data.time:.4f} s')
