"""The cx4 domain, loaded the dm_control way.

    from cx4_suite import suite
    env = suite.load('cx4', 'pick_place', task_kwargs={'v_max': 0.1})

`load` has `dm_control.suite.load`'s signature and semantics. `register()` adds
the domain to dm_control's own domain table, so that research code calling
`dm_control.suite.load('cx4', ...)` reaches it too; importing this module does
not do that by itself.

`SUITE` is the domain's task table, a `dm_control.utils.containers.TaggedTasks`
(task name -> factory, with tags such as 'benchmarking', 'scripted' and
'agent'); `ALL_TASKS`, `BENCHMARKING` and `TASKS_BY_DOMAIN` are read from it
each time they are asked for (the module's `__getattr__`, PEP 562), so that
they list the installed packages' tasks, which load at the first listing,
without this module importing every such package when it is imported.
Tasks of your own reach it three ways (see `register_task`): registered in this
process, as entry points of the group `cx4_suite.tasks` in an installed
package's metadata (`sort = mytasks:sort`), which every process finds, and as
'module:factory' names:

    cx4_suite.register_task('sort', sort, tags=('scripted',))
    env = suite.load('cx4', 'mytasks:sort')
"""

import functools
import importlib
import importlib.metadata
import inspect
import re
import sys
import typing
import warnings

from dm_control.rl import control
from dm_control.utils import containers

from cx4_suite import _dm_control
from cx4_suite import errors
from cx4_suite import validation
from cx4_suite.tasks import hold
from cx4_suite.tasks import move
from cx4_suite.tasks import pick_place
from cx4_suite.tasks import reach
from cx4_suite.tasks import sort
from cx4_suite.tasks import stack
from cx4_suite.tasks import track

DOMAIN = 'cx4'
NOT_TUNABLE = ('random', 'environment_kwargs')  # task kwargs that are not task settings
ENTRY_POINT_GROUP = 'cx4_suite.tasks'  # installed packages' tasks: `name = module:factory`
_DOTTED = r'[^\W\d]\w*(?:\.[^\W\d]\w*)*'  # a dotted Python name
TASK_SPEC = re.compile(f'({_DOTTED}):({_DOTTED})')  # 'module:factory' as a task name

# The built-in tasks and their tags, in the order the tables list them.
BUILT_IN = ((pick_place.pick_place, 'benchmarking', 'scripted'),
            (pick_place.pick_place_friction, 'scripted'),
            (stack.stack, 'scripted'),
            (sort.sort, 'scripted'),
            (move.move, 'benchmarking', 'scripted'),
            (move.move_step, 'scripted'),
            (move.move_linear, 'scripted'),
            (move.move_trapezoid, 'scripted'),
            (track.track, 'benchmarking', 'scripted'),
            (hold.hold, 'agent'),
            (reach.reach, 'agent'),
            (reach.reach_easy, 'agent'))


class Tasks(containers.TaggedTasks):
  """dm_control's task container, which also finds the tasks it does not hold yet.

  Listing it (iterating, `len`, `tagged`, `tags`) or looking up a name it lacks
  first loads the tasks of the installed packages' `cx4_suite.tasks` entry
  points, once per process; looking up a 'module:factory' name imports the
  module and registers the factory under that name. So a fresh process (a
  sweep's worker, a Dask worker, the command line) finds them as this one does.
  The first listing warns (`TaskEntryPointWarning`) of each entry point that
  failed to load; looking one up raises `TaskRegistrationError` with the reason. Add tasks
  with `register_task`, not `add`, which skips its checks.

  Attributes:
    registered: name -> (factory, tags) of every task that is not built in.
    packaged: the names of those that came from entry points.
    broken: entry point name -> why it failed to load.
  """

  def __init__(self):
    super().__init__()
    self.registered = {}
    self.packaged = set()
    self.broken = {}
    self._entry_points_loaded = False
    self._warned = set()  # the broken entry points a listing has warned of
    self._adding = None  # the name `put` is adding

  def __getitem__(self, name):
    if name != self._adding and not self.holds(name):
      self._find(name)
    return super().__getitem__(name)

  def holds(self, name):
    """Whether the table holds `name` now, looking for no task it lacks."""
    try:
      super().__getitem__(name)
    except (KeyError, TypeError):  # TypeError: a name that cannot be a key
      return False
    return True

  def __iter__(self):
    self._list()
    return super().__iter__()

  def __len__(self):
    self._list()
    return super().__len__()

  def tagged(self, *tags):
    self._list()
    return super().tagged(*tags)

  def tags(self):
    self._list()
    return super().tags()

  def register(self, name, factory, tags):
    """Adds `factory` under `name` with `tags`, wrapped to check its keyword arguments.

    The same factory and tags again are a no-op. `name` is taken as it is.

    Raises:
      TaskRegistrationError: for a name taken, a factory that is not a task
        factory, or bad tags.
    """
    tags = _checked_tags(name, tags)
    if self.registered.get(name) == (factory, tags):
      return
    if self.holds(name):
      held = self.registered.get(name)
      raise errors.TaskRegistrationError(
          f'task name {name!r} is taken by a built-in task: choose another name' if held is None
          else f'task name {name!r} is taken by {_described(held[0])} (tags {held[1]!r}):'
               ' choose another name')
    _check_factory(name, factory)
    self.registered[name] = (factory, tags)
    self.put(name, _checked(name, factory), tags)
    _update_dm_control()

  def put(self, name, factory, tags):
    """Stores `factory`, whose `__name__` is `name`, with `tags` (dm_control's `add`)."""
    self._adding = name  # `add` asks whether the table holds the name: look nothing up
    try:
      self.add(*tags)(factory)
    finally:
      self._adding = None

  def load_entry_points(self):
    """Registers the tasks of the installed packages' entry points, the first time only.

    One that fails to load (its import raises, its name or factory is refused)
    is kept in `broken` with the reason; the others load.
    """
    if self._entry_points_loaded:
      return
    self._entry_points_loaded = True
    for entry_point in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
      try:
        _check_name(entry_point.name)
        factory = entry_point.load()
        self.register(entry_point.name, factory, getattr(factory, 'tags', ()))
        self.packaged.add(entry_point.name)
      # A package's import may raise anything; it must not cost the other tasks.
      except Exception as failure:  # pylint: disable=broad-except
        distribution = getattr(entry_point.dist, 'name', None)
        reason = (f'task {entry_point.name!r} of entry point'
                  f' {entry_point.name!r} = {entry_point.value!r} in group'
                  f' {ENTRY_POINT_GROUP!r}'
                  f'{"" if distribution is None else f" of package {distribution!r}"}'
                  f' failed to load: {type(failure).__name__}: {failure}')
        self.broken.setdefault(entry_point.name, reason)

  def _list(self):
    """Loads the entry points before a listing, warning once of each that failed to load."""
    self.load_entry_points()
    for name, reason in self.broken.items():
      if name not in self._warned:
        warnings.warn(reason, errors.TaskEntryPointWarning, stacklevel=3)
        self._warned.add(name)

  def _find(self, name):
    """Registers the task `name` stands for, if it is 'module:factory' or an entry point's.

    Raises:
      TaskRegistrationError: for a 'module:factory' that cannot be imported or
        registered, or an entry point that failed to load.
    """
    if isinstance(name, str) and ':' in name:
      self.register(name, *_imported(name))
      return
    self.load_entry_points()
    if name in self.broken:
      raise errors.TaskRegistrationError(self.broken[name])


def _built_in_tasks():
  """Returns a task table holding the built-in tasks alone."""
  tasks = Tasks()
  for factory, *tags in BUILT_IN:
    tasks.put(factory.__name__, _checked(factory.__name__, factory), tags)
  return tasks


def _checked(name, factory):
  """Returns `factory` wrapped to refuse a keyword argument it does not take (naming them
  and those it takes), to name the task in an error of the factory's own (chained), and to
  refuse what is not a `control.Environment`."""
  parameters = inspect.signature(factory).parameters

  @functools.wraps(factory)
  def checked(**kwargs):
    validation.keywords(f'task {name!r}', kwargs, parameters)
    try:
      env = factory(**kwargs)
    except errors.Cx4Error:
      raise
    except Exception as failure:  # a factory of one's own may raise anything
      raise errors.TaskFactoryError(
          f'task {name!r}: its factory {_described(factory)} raised'
          f' {type(failure).__name__}: {failure}') from failure
    if not isinstance(env, control.Environment):
      raise errors.TaskFactoryError(
          f'task {name!r}: its factory {_described(factory)} must return a'
          f' dm_control.rl.control.Environment, got {validation.shown(env)}')
    return env

  checked.__name__ = name
  return checked


SUITE = _built_in_tasks()
_DOMAINS = {DOMAIN: sys.modules[__name__]}
_TABLES = ('ALL_TASKS', 'BENCHMARKING', 'TASKS_BY_DOMAIN')  # read from SUITE when asked for


def __getattr__(name):
  """Returns `ALL_TASKS`, `BENCHMARKING` or `TASKS_BY_DOMAIN` as `SUITE` holds them now.

  ALL_TASKS: every (domain, task) pair. BENCHMARKING: those tagged 'benchmarking'.
  TASKS_BY_DOMAIN: {'cx4': the task names}. Each includes the tasks registered so
  far and those of the installed packages' entry points.
  """
  if name == 'ALL_TASKS':
    return _tasks()
  if name == 'BENCHMARKING':
    return _tasks('benchmarking')
  if name == 'TASKS_BY_DOMAIN':
    return {DOMAIN: tuple(task for _, task in _tasks())}
  raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


def __dir__():
  """Lists the module's names, the tables `__getattr__` makes among them."""
  return sorted([*globals(), *_TABLES])


def _tasks(tag=None):
  """Returns (domain, task) pairs, all of them or those with `tag`."""
  names = SUITE.keys() if tag is None else SUITE.tagged(tag).keys()
  return tuple((DOMAIN, name) for name in names)


def register_task(name, factory, tags=()):
  """Adds a task of your own to the cx4 domain, in this process.

  Afterwards `load('cx4', name)`, `evaluate`, `sweep` (whose worker processes
  register it too, so `factory` must be importable there: a function at a
  module's top level), the Gymnasium ids (`cx4_suite.gym.register_gym_envs()`
  again) and, after `register()`, `dm_control.suite.load('cx4', name)` find it;
  `ALL_TASKS`, `TASKS_BY_DOMAIN`, `SUITE` and, for the tag 'benchmarking',
  `BENCHMARKING` list it. Its keyword arguments are checked as the built-in
  tasks' are: one it does not take raises `UnknownParameterError` naming it.

  A task that other processes (the command line) should find belongs in a
  package's metadata, as an entry point of the group `cx4_suite.tasks`:

      [options.entry_points]            # setup.cfg; pyproject.toml:
      cx4_suite.tasks =                 # [project.entry-points."cx4_suite.tasks"]
          sort = mytasks:sort           # sort = "mytasks:sort"

  Every process loads those on its first listing of the tasks, or lookup of a
  task it lacks; their tags are the factory's `tags` attribute, if it has one.
  And 'module:factory' (`mytasks:sort`, `mytasks:Tasks.sort`) is a task name
  wherever one is taken: the module is imported and the factory registered
  under that whole name, 'mytasks:sort', the name records and lists keep.

  Args:
    name: a Python identifier that no other task has.
    factory: `factory(**task_kwargs) -> control.Environment`, as the built-in
      factories are: every parameter a keyword with a default (no *args or
      **kwargs), among them `random` (the seed `evaluate` and sweeps pass) and
      `environment_kwargs` (what `load` passes). Its docstring's first line is
      the task's description in `cx4-suite list`.
    tags: a list or tuple of tags, identifiers such as 'benchmarking',
      'scripted' (no actions) or 'agent' (takes actions).

  Registering the same name with the same factory and tags again does nothing.

  Raises:
    TaskRegistrationError: for a name that is not an identifier or is taken (a
      built-in task's, another factory's), a factory that is not callable or
      whose parameters are not as above, or bad tags.
  """
  _check_name(name)
  SUITE.register(name, factory, tags)


def load(domain_name, task_name, task_kwargs=None, environment_kwargs=None,
         visualize_reward=False):
  """Returns an environment from a domain name, task name and optional settings.

  Args:
    domain_name: 'cx4'.
    task_name: a task of the domain (see `ALL_TASKS`), or 'module:factory'.
    task_kwargs: optional dict of keyword arguments for the task.
    environment_kwargs: optional dict of keyword arguments for
      `control.Environment` (for example `flat_observation=True`).
    visualize_reward: if True, the arm's and the goal's colours follow the reward.

  Raises:
    UnknownNameError: for a domain or task that does not exist (a ValueError).
    TaskRegistrationError: for a 'module:factory' or an installed package's task
      that cannot be loaded.
    UnknownParameterError: for a task keyword argument the task does not take.
    InvalidParameterError: for a task keyword argument out of its range.
  """
  if not isinstance(domain_name, str) or domain_name not in _DOMAINS:
    raise errors.UnknownNameError(
        f'domain {domain_name!r} does not exist; available: {", ".join(_DOMAINS)}')
  factory = task_factory(task_name)
  task_kwargs = validation.keyword_dict('task_kwargs', task_kwargs)
  visualize_reward = validation.boolean('visualize_reward', visualize_reward)
  if environment_kwargs is not None:
    if task_kwargs.get('environment_kwargs') is not None:
      raise errors.InvalidParameterError(
          'environment_kwargs must be given once, as load(..., environment_kwargs=...) or as'
          f" task_kwargs['environment_kwargs'], got both: {environment_kwargs!r} and"
          f" {task_kwargs['environment_kwargs']!r}", parameter='environment_kwargs',
          value=environment_kwargs)
    task_kwargs['environment_kwargs'] = environment_kwargs
  env = factory(**task_kwargs)
  env.task.visualize_reward = visualize_reward
  return env


def task_factory(task_name):
  """Returns the function that makes task `task_name` (a name, or 'module:factory').

  Raises:
    UnknownNameError: for a task that does not exist.
    TaskRegistrationError: for a 'module:factory' or an installed package's task
      that cannot be loaded.
  """
  if not isinstance(task_name, str) or task_name not in SUITE:
    raise errors.UnknownNameError(
        f'task {task_name!r} does not exist in domain {DOMAIN!r};'
        f' available: {", ".join(SUITE.keys())} (or one of your own: see'
        " cx4_suite.register_task, or 'module:factory')")
  return SUITE[task_name]


class Registration(typing.NamedTuple):
  """A task that `register_task` added in this process, as another process receives it:
  `registered_name` registers it there (its factory travels by reference)."""
  name: str
  factory: typing.Callable
  tags: tuple


def portable_task(task_name):
  """Returns what a worker process should receive of the task `task_name`: the
  `Registration` of one that `register_task` added here (unknown to a fresh process),
  else the name itself (built-in, entry point and 'module:factory' tasks are found by
  name alone; anything but a task's name is returned as it is, for `load` to refuse)."""
  if not isinstance(task_name, str) or task_name in SUITE.packaged:
    return task_name
  registration = SUITE.registered.get(task_name)
  if registration is None or not task_name.isidentifier():
    return task_name
  return Registration(task_name, *registration)


def registered_name(task):
  """Returns the name of `task` (a `portable_task`), registering a `Registration` first."""
  if isinstance(task, Registration):
    register_task(*task)
    return task.name
  return task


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

  dm_control has no public registry: this writes its domain table
  (`_dm_control.add_suite_domain`), which `dm_control.suite.load` reads, and
  appends the cx4 tasks to its
  `ALL_TASKS`, `TASKS_BY_DOMAIN` and, for the benchmarking tag, `BENCHMARKING`,
  which code often checks before loading. The tasks of installed packages'
  entry points are among them, and a task registered afterwards (by
  `register_task`, or first looked up as 'module:factory') is appended then.
  """
  from dm_control import suite as dm_suite  # pylint: disable=import-outside-toplevel
  _dm_control.add_suite_domain(DOMAIN, sys.modules[__name__])
  dm_suite.ALL_TASKS = _with(dm_suite.ALL_TASKS, _tasks())
  dm_suite.BENCHMARKING = _with(dm_suite.BENCHMARKING, _tasks('benchmarking'))
  dm_suite.TASKS_BY_DOMAIN[DOMAIN] = tuple(task for _, task in _tasks())


def _update_dm_control():
  """Lists the tasks anew in dm_control's tables, if `register()` has put the domain there."""
  if _dm_control.suite_domain(DOMAIN) is sys.modules[__name__]:
    register()


def _with(tasks, more):
  """Returns the tuple `tasks` followed by those of `more` it does not hold yet."""
  return tuple(tasks) + tuple(task for task in more if task not in tasks)


def _check_name(name):
  if not isinstance(name, str) or not name.isidentifier():
    raise errors.TaskRegistrationError(
        f'a task name must be a Python identifier (letters, digits and _), got'
        f' {validation.shown(name)}')


def _checked_tags(name, tags):
  """Returns `tags` as a sorted tuple without repeats, after checking they are identifiers."""
  if not isinstance(tags, (list, tuple)) or not all(
      isinstance(tag, str) and tag.isidentifier() for tag in tags):
    raise errors.TaskRegistrationError(
        f"the tags of task {name!r} must be a list or tuple of identifiers such as"
        f" ('scripted',) or ['agent', 'benchmarking'], got {validation.shown(tags)}")
  return tuple(sorted(set(tags)))


def _check_factory(name, factory):
  """Checks that `factory` takes the keyword arguments `load` and `evaluate` pass, and no
  others without a default, so that the checked wrapper and the task lists can read them."""
  if not callable(factory):
    raise errors.TaskRegistrationError(
        f'the factory of task {name!r} must be callable, factory(**task_kwargs) ->'
        f' control.Environment, got {validation.shown(factory)}')
  try:
    parameters = inspect.signature(factory).parameters.values()
  except (TypeError, ValueError) as failure:
    raise errors.TaskRegistrationError(
        f'the factory of task {name!r}, {_described(factory)}, has no signature to read'
        f' ({failure})') from None
  for parameter in parameters:
    if parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
      stars = '*' if parameter.kind == parameter.VAR_POSITIONAL else '**'
      problem = f'takes {stars}{parameter.name}'
    elif parameter.kind == parameter.POSITIONAL_ONLY:
      problem = f'takes {parameter.name} by position only'
    elif parameter.default is parameter.empty:
      problem = f'has no default for {parameter.name}'
    else:
      continue
    raise errors.TaskRegistrationError(
        f'the factory of task {name!r}, {_described(factory)}, {problem}: every parameter must'
        ' be a keyword with a default, so that unknown ones are refused by name and the'
        ' task lists show them')
  missing = [key for key in NOT_TUNABLE if key not in {p.name for p in parameters}]
  if missing:
    raise errors.TaskRegistrationError(
        f'the factory of task {name!r}, {_described(factory)}, must take'
        f' {" and ".join(f"{key}=None" for key in missing)} (evaluate and sweeps pass random,'
        ' load passes environment_kwargs), as the built-in factories do')


def _imported(spec):
  """Returns (factory, tags) of the task 'module:factory' `spec`, importing its module.

  Raises:
    TaskRegistrationError: for a malformed spec, or a module or factory that cannot be
      imported.
  """
  match = TASK_SPEC.fullmatch(spec)
  if match is None:
    raise errors.TaskRegistrationError(
        f"task {spec!r} is neither a task's name nor 'module:factory' (a module and the"
        " factory in it, such as 'mytasks:sort')")
  module_name, path = match.groups()
  try:
    factory = importlib.import_module(module_name)
    for attribute in path.split('.'):
      factory = getattr(factory, attribute)
  except Exception as failure:  # pylint: disable=broad-except  # an import may raise anything
    raise errors.TaskRegistrationError(
        f'task {spec!r}: cannot import {path} from module {module_name}'
        f' ({type(failure).__name__}: {failure})') from failure
  return factory, getattr(factory, 'tags', ())


def _described(factory):
  """Returns 'module:qualname' of a function, or its repr."""
  module, qualname = getattr(factory, '__module__', None), getattr(factory, '__qualname__', None)
  return f'{module}:{qualname}' if module and qualname else repr(factory)
