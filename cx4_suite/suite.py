"""The cx4 domain, loaded the dm_control way.

    from cx4_suite import suite
    env = suite.load('cx4', 'pick_place', task_kwargs={'v_max': 0.1})

`load` has `dm_control.suite.load`'s signature and semantics. `register()` adds
the domain to dm_control's own domain table, so that research code calling
`dm_control.suite.load('cx4', ...)` reaches it too; importing this module does
not do that by itself.
"""

import functools
import inspect
import sys

from dm_control.utils import containers

from cx4_suite import errors
from cx4_suite import validation
from cx4_suite.tasks import hold
from cx4_suite.tasks import move
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import reach
from cx4_suite.tasks import stack
from cx4_suite.tasks import track

DOMAIN = 'cx4'
NOT_TUNABLE = ('random', 'environment_kwargs')  # task kwargs that are not task settings

SUITE = containers.TaggedTasks()


def _add(factory, *tags):
  """Registers `factory` under its own name, rejecting unknown kwargs with their list."""
  parameters = inspect.signature(factory).parameters

  @functools.wraps(factory)
  def checked(**kwargs):
    unknown = sorted(set(kwargs) - set(parameters))
    if unknown:
      raise errors.UnknownParameterError(
          f'task {factory.__name__!r} has no parameter {", ".join(map(repr, unknown))};'
          f' valid parameters: {", ".join(parameters)}')
    return factory(**kwargs)

  SUITE.add(*tags)(checked)


_add(pick_place.pick_place, 'benchmarking', 'scripted')
_add(pick_place.pick_place_friction, 'scripted')
_add(stack.stack, 'scripted')
_add(move.move, 'benchmarking', 'scripted')
_add(move.move_step, 'scripted')
_add(move.move_linear, 'scripted')
_add(move.move_trapezoid, 'scripted')
_add(track.track, 'benchmarking', 'scripted')
_add(hold.hold, 'agent')
_add(reach.reach, 'agent')

_DOMAINS = {DOMAIN: sys.modules[__name__]}


def _tasks(tag=None):
  """Returns (domain, task) pairs, all of them or those with `tag`."""
  names = SUITE.keys() if tag is None else SUITE.tagged(tag).keys()
  return tuple((DOMAIN, name) for name in names)


ALL_TASKS = _tasks()
BENCHMARKING = _tasks('benchmarking')
TASKS_BY_DOMAIN = {DOMAIN: tuple(name for _, name in ALL_TASKS)}


def load(domain_name, task_name, task_kwargs=None, environment_kwargs=None,
         visualize_reward=False):
  """Returns an environment from a domain name, task name and optional settings.

  Args:
    domain_name: 'cx4'.
    task_name: a task of the domain, see `ALL_TASKS`.
    task_kwargs: optional dict of keyword arguments for the task.
    environment_kwargs: optional dict of keyword arguments for
      `control.Environment` (for example `flat_observation=True`).
    visualize_reward: if True, the arm's and the goal's colours follow the reward.

  Raises:
    UnknownNameError: for a domain or task that does not exist (a ValueError).
    UnknownParameterError: for a task keyword argument the task does not take.
    InvalidParameterError: for a task keyword argument out of its range.
  """
  if not isinstance(domain_name, str) or domain_name not in _DOMAINS:
    raise errors.UnknownNameError(
        f'domain {domain_name!r} does not exist; available: {", ".join(_DOMAINS)}')
  factory = task_factory(task_name)
  if task_kwargs is not None and not isinstance(task_kwargs, dict):
    raise errors.InvalidParameterError(
        f'task_kwargs must be a dict of the task\'s parameters, got {task_kwargs!r}')
  visualize_reward = validation.boolean('visualize_reward', visualize_reward)
  task_kwargs = dict(task_kwargs or {})
  if environment_kwargs is not None:
    task_kwargs['environment_kwargs'] = environment_kwargs
  env = factory(**task_kwargs)
  env.task.visualize_reward = visualize_reward
  return env


def task_factory(task_name):
  """Returns the function that makes task `task_name`.

  Raises:
    UnknownNameError: for a task that does not exist.
  """
  if not isinstance(task_name, str) or task_name not in SUITE:
    raise errors.UnknownNameError(
        f'task {task_name!r} does not exist in domain {DOMAIN!r};'
        f' available: {", ".join(SUITE.keys())}')
  return SUITE[task_name]


def tunable_parameters(task_name):
  """Returns the task's user-settable keyword arguments and their defaults, in order.

  Raises:
    UnknownNameError: for a task that does not exist.
  """
  parameters = inspect.signature(task_factory(task_name)).parameters
  return {name: p.default for name, p in parameters.items() if name not in NOT_TUNABLE}


def task_description(task_name):
  """Returns the first line of the task factory's docstring ('' without one).

  Raises:
    UnknownNameError: for a task that does not exist.
  """
  return (inspect.getdoc(task_factory(task_name)) or '').partition('\n')[0]


def register():
  """Adds the cx4 domain to `dm_control.suite` where research code looks (idempotent).

  dm_control has no public registry: this writes `dm_control.suite._DOMAINS`,
  which `dm_control.suite.load` reads, and appends the cx4 tasks to its
  `ALL_TASKS`, `TASKS_BY_DOMAIN` and, for the benchmarking tag, `BENCHMARKING`,
  which code often checks before loading.
  """
  from dm_control import suite as dm_suite  # pylint: disable=import-outside-toplevel
  dm_suite._DOMAINS[DOMAIN] = sys.modules[__name__]  # pylint: disable=protected-access
  dm_suite.ALL_TASKS = _with(dm_suite.ALL_TASKS, ALL_TASKS)
  dm_suite.BENCHMARKING = _with(dm_suite.BENCHMARKING, BENCHMARKING)
  dm_suite.TASKS_BY_DOMAIN[DOMAIN] = TASKS_BY_DOMAIN[DOMAIN]


def _with(tasks, more):
  """Returns the tuple `tasks` followed by those of `more` it does not hold yet."""
  return tuple(tasks) + tuple(task for task in more if task not in tasks)
