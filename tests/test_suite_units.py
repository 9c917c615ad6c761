"""The task table and `load` at their edges, in a table of the test's own: each refusal's
whole message, what travels to a worker of a registered task, the tables read when asked
for, and `load`'s checks of its own arguments."""

import functools
import importlib.metadata
import types
import warnings

import pytest

from cx4_suite import errors
from cx4_suite import suite
from cx4_suite.tasks import hold


def short_hold(kp=800.0, time_limit=0.1, random=None, environment_kwargs=None):
  """A hold of five control steps, the test's own task.

  More of its doc, not its description.
  """
  return hold.hold(kp=kp, time_limit=time_limit, random=random,
                   environment_kwargs=environment_kwargs)


class Factories:
  """Task factories as a class's static methods, named 'module:Class.method'."""

  @staticmethod
  def tagged(random=None, environment_kwargs=None):
    """A hold of its own, with tags of its own."""
    return short_hold(random=random, environment_kwargs=environment_kwargs)


Factories.tagged.tags = ('agent', 'benchmarking')


def undocumented(random=None, environment_kwargs=None):  # pylint: disable=missing-function-docstring
  return short_hold(random=random, environment_kwargs=environment_kwargs)


def raising(random=None, environment_kwargs=None):
  """A factory that fails with an error of its own."""
  del random, environment_kwargs
  raise RuntimeError('no arm today')


def not_an_environment(random=None, environment_kwargs=None):
  """A factory that returns something else."""
  del random, environment_kwargs
  return 'an environment'


@pytest.fixture(autouse=True)
def table(monkeypatch):
  """A task table of the built-in tasks alone for each test."""
  tasks = suite._built_in_tasks()  # pylint: disable=protected-access
  monkeypatch.setattr(suite, 'SUITE', tasks)
  return tasks


def _refusal(error, call, *args, **kwargs):
  with pytest.raises(error) as refused:
    call(*args, **kwargs)
  return refused.value


# load and task_factory

def test_an_unknown_domain_or_task_is_named_with_what_there_is():
  assert str(_refusal(errors.UnknownNameError, suite.load, 'cartpole', 'balance')) == (
      "domain 'cartpole' does not exist; available: cx4")
  assert str(_refusal(errors.UnknownNameError, suite.load, ['cx4'], 'hold')) == (
      "domain ['cx4'] does not exist; available: cx4")
  names = ', '.join(suite.SUITE.keys())
  assert str(_refusal(errors.UnknownNameError, suite.task_factory, 'pick')) == (
      f"task 'pick' does not exist in domain 'cx4'; available: {names} (or one of your own: see"
      " cx4_suite.register_task, or 'module:factory')")
  assert str(_refusal(errors.UnknownNameError, suite.task_factory, 3)).startswith(
      "task 3 does not exist in domain 'cx4'")


def test_environment_kwargs_given_twice_are_refused_naming_both():
  error = _refusal(errors.InvalidParameterError, suite.load, 'cx4', 'hold',
                   task_kwargs={'environment_kwargs': {'flat_observation': True}},
                   environment_kwargs={'flat_observation': False})
  assert str(error) == (
      "environment_kwargs must be given once, as load(..., environment_kwargs=...) or as"
      " task_kwargs['environment_kwargs'], got both: {'flat_observation': False} and"
      " {'flat_observation': True}")
  assert error.parameter == 'environment_kwargs'
  assert error.value == {'flat_observation': False}


def test_environment_kwargs_reach_the_environment_either_way():
  for env in (suite.load('cx4', 'hold', environment_kwargs={'flat_observation': True}),
              suite.load('cx4', 'hold', task_kwargs={
                  'environment_kwargs': {'flat_observation': True}}),
              suite.load('cx4', 'hold', task_kwargs={'environment_kwargs': None},
                         environment_kwargs={'flat_observation': True})):
    assert list(env.observation_spec()) == ['observations']


def test_visualize_reward_is_a_bool_the_task_keeps():
  assert suite.load('cx4', 'hold', visualize_reward=True).task.visualize_reward is True
  assert suite.load('cx4', 'hold').task.visualize_reward is False
  error = _refusal(errors.InvalidParameterError, suite.load, 'cx4', 'hold',
                   visualize_reward=1)
  assert str(error) == 'visualize_reward must be True or False, got 1'


def test_task_kwargs_are_a_dict_of_names():
  assert str(_refusal(errors.InvalidParameterError, suite.load, 'cx4', 'hold',
                      task_kwargs=[('kp', 1)])).startswith('task_kwargs must be None or a dict')


# register_task and the checked factory

def test_a_registered_task_is_listed_tagged_and_described():
  suite.register_task('short_hold', short_hold, tags=('agent', 'benchmarking', 'agent'))
  assert suite.SUITE.registered['short_hold'] == (short_hold, ('agent', 'benchmarking'))
  assert suite.ALL_TASKS[-1] == ('cx4', 'short_hold')
  assert suite.BENCHMARKING[-1] == ('cx4', 'short_hold')
  assert suite.TASKS_BY_DOMAIN == {'cx4': tuple(name for _, name in suite.ALL_TASKS)}
  assert suite.task_description('short_hold') == 'A hold of five control steps, the test\'s own task.'
  assert suite.tunable_parameters('short_hold') == {'kp': 800.0, 'time_limit': 0.1}
  suite.register_task('undocumented', undocumented)
  assert suite.task_description('undocumented') == ''
  assert suite.SUITE.registered['undocumented'] == (undocumented, ())


def test_the_tables_are_read_when_asked_for_and_listed_by_dir():
  assert {'ALL_TASKS', 'BENCHMARKING', 'TASKS_BY_DOMAIN', 'load', 'SUITE'} <= set(dir(suite))
  assert dir(suite) == sorted(dir(suite))
  before = suite.ALL_TASKS
  suite.register_task('short_hold', short_hold)
  assert suite.ALL_TASKS == before + (('cx4', 'short_hold'),)
  assert ('cx4', 'short_hold') not in suite.BENCHMARKING
  assert str(_refusal(AttributeError, getattr, suite, 'NO_TABLE')) == (
      "module 'cx4_suite.suite' has no attribute 'NO_TABLE'")


def test_a_name_taken_is_named_with_what_took_it():
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'hold', short_hold)) == (
      "task name 'hold' is taken by a built-in task: choose another name")
  suite.register_task('short_hold', short_hold, tags=('agent',))
  suite.register_task('short_hold', short_hold, tags=['agent'])  # the same again: no-op
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'short_hold',
                      undocumented)) == (
      "task name 'short_hold' is taken by test_suite_units:short_hold (tags ('agent',)):"
      ' choose another name')


@pytest.mark.parametrize('name, text', [
    ('two words', "a task name must be a Python identifier (letters, digits and _), got"
                  " 'two words'"),
    (10**400, 'a task name must be a Python identifier (letters, digits and _), got an'
              ' integer of 401 digits'),
])
def test_a_name_must_be_an_identifier(name, text):
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, name, short_hold)) == text


@pytest.mark.parametrize('tags', ['agent', ('agent', 'two words'), (3,), {'agent'}])
def test_tags_must_be_a_list_or_tuple_of_identifiers(tags):
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'short_hold',
                      short_hold, tags)) == (
      "the tags of task 'short_hold' must be a list or tuple of identifiers such as"
      f" ('scripted',) or ['agent', 'benchmarking'], got {tags!r}")


def test_a_factory_is_checked_for_what_load_and_sweeps_pass():
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'f', 3)) == (
      "the factory of task 'f' must be callable, factory(**task_kwargs) -> control.Environment,"
      ' got 3')
  def spread(**kwargs):
    del kwargs
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'f', spread)) == (
      "the factory of task 'f', test_suite_units:test_a_factory_is_checked_for_what_load_and_"
      "sweeps_pass.<locals>.spread, takes **kwargs: every parameter must be a keyword with a"
      ' default, so that unknown ones are refused by name and the task lists show them')
  def seeded_only(random=None):
    del random
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'f',
                      seeded_only)).endswith(
      ', must take environment_kwargs=None (evaluate and sweeps pass random, load passes'
      ' environment_kwargs), as the built-in factories do')
  def neither():
    pass
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'f', neither)) == (
      "the factory of task 'f', test_suite_units:test_a_factory_is_checked_for_what_load_and_"
      "sweeps_pass.<locals>.neither, must take random=None and environment_kwargs=None"
      ' (evaluate and sweeps pass random, load passes environment_kwargs), as the built-in'
      ' factories do')
  def more_after(random=None, environment_kwargs=None, **more):
    del random, environment_kwargs, more
  assert ', takes **more: every parameter' in str(
      _refusal(errors.TaskRegistrationError, suite.register_task, 'f', more_after))
  assert str(_refusal(errors.TaskRegistrationError, suite.register_task, 'f', max)) == (
      "the factory of task 'f', builtins:max, has no signature to read (no signature found for"
      ' builtin <built-in function max>)')


def test_a_factory_that_raises_or_returns_no_environment_is_named():
  suite.register_task('raising', raising)
  error = _refusal(errors.TaskFactoryError, suite.load, 'cx4', 'raising')
  assert str(error) == ("task 'raising': its factory test_suite_units:raising raised"
                        ' RuntimeError: no arm today')
  assert isinstance(error.__cause__, RuntimeError)
  suite.register_task('not_an_environment', not_an_environment)
  assert str(_refusal(errors.TaskFactoryError, suite.load, 'cx4', 'not_an_environment')) == (
      "task 'not_an_environment': its factory test_suite_units:not_an_environment must return"
      " a dm_control.rl.control.Environment, got 'an environment'")


def test_a_cx4_error_of_a_factory_passes_unchanged():
  suite.register_task('short_hold', short_hold)
  error = _refusal(errors.InvalidParameterError, suite.load, 'cx4', 'short_hold',
                   {'time_limit': -1.0})
  assert str(error).startswith('time_limit must be')


def test_an_unknown_keyword_of_a_registered_task_is_named_with_those_it_takes():
  suite.register_task('short_hold', short_hold)
  assert str(_refusal(errors.UnknownParameterError, suite.load, 'cx4', 'short_hold',
                      {'gain': 1})) == (
      "task 'short_hold' has no parameter 'gain'; valid parameters: kp, time_limit, random,"
      ' environment_kwargs')


# 'module:factory' names

def test_a_module_factory_name_registers_the_factory_under_that_name():
  env = suite.load('cx4', 'test_suite_units:short_hold')
  assert type(env.task) is type(suite.load('cx4', 'hold').task)
  assert suite.SUITE.registered['test_suite_units:short_hold'] == (short_hold, ())


@pytest.mark.parametrize('name, text', [
    ('no module:f', "task 'no module:f' is neither a task's name nor 'module:factory' (a module"
                    " and the factory in it, such as 'mytasks:sort')"),
    ('test_suite_units:missing', "task 'test_suite_units:missing': cannot import missing from"
                                 " module test_suite_units (AttributeError: module"
                                 " 'test_suite_units' has no attribute 'missing')"),
    ('no_such_module_here:f', "task 'no_such_module_here:f': cannot import f from module"
                              " no_such_module_here (ModuleNotFoundError: No module named"
                              " 'no_such_module_here')"),
])
def test_a_module_factory_that_cannot_be_imported_is_named(name, text):
  assert str(_refusal(errors.TaskRegistrationError, suite.task_factory, name)) == text


def test_a_module_factory_name_takes_dotted_paths():
  assert suite.TASK_SPEC.fullmatch('a.b:c.d')
  assert not suite.TASK_SPEC.fullmatch('a:b:c')
  assert not suite.TASK_SPEC.fullmatch('1a:b')


# What a worker receives of a task

def test_a_worker_gets_a_registration_of_a_task_registered_here_and_names_for_the_rest():
  suite.register_task('short_hold', short_hold, tags=('agent',))
  assert suite.portable_task('short_hold') == suite.Registration('short_hold', short_hold,
                                                                 ('agent',))
  assert suite.portable_task('hold') == 'hold'
  assert suite.portable_task(3) == 3
  suite.task_factory('test_suite_units:short_hold')
  assert suite.portable_task('test_suite_units:short_hold') == 'test_suite_units:short_hold'
  suite.SUITE.packaged.add('short_hold')
  assert suite.portable_task('short_hold') == 'short_hold'


def test_a_registration_registers_its_task_where_it_arrives(monkeypatch):
  registration = suite.Registration('short_hold', short_hold, ('agent',))
  assert suite.registered_name(registration) == 'short_hold'
  assert suite.SUITE.registered['short_hold'] == (short_hold, ('agent',))
  assert suite.registered_name('hold') == 'hold'
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
  assert 'short_hold' not in suite.SUITE.registered


# The table's lookups

def test_the_table_holds_only_what_it_has_looking_nothing_up():
  assert suite.SUITE.holds('hold')
  assert not suite.SUITE.holds('test_suite_units:short_hold')
  assert not suite.SUITE.holds(['hold'])  # not a key at all
  assert 'test_suite_units:short_hold' not in suite.SUITE.registered


def test_with_appends_only_the_tasks_not_held():
  assert suite._with((('cx4', 'a'),), [('cx4', 'a'), ('cx4', 'b')]) == (  # pylint: disable=protected-access
      ('cx4', 'a'), ('cx4', 'b'))
  assert suite._with([], ()) == ()  # pylint: disable=protected-access


def test_a_factory_is_described_by_its_module_and_qualified_name():
  assert suite._described(short_hold) == 'test_suite_units:short_hold'  # pylint: disable=protected-access
  assert suite._described(3) == '3'  # pylint: disable=protected-access
  partial = functools.partial(short_hold)  # a module, no qualified name
  assert suite._described(partial) == repr(partial)  # pylint: disable=protected-access


def test_a_module_factory_name_reaches_a_static_method_and_keeps_its_tags():
  suite.task_factory('test_suite_units:Factories.tagged')
  assert suite.SUITE.registered['test_suite_units:Factories.tagged'] == (
      Factories.tagged, ('agent', 'benchmarking'))
  assert ('cx4', 'test_suite_units:Factories.tagged') in suite.BENCHMARKING


# Installed packages' entry points, faked

class EntryPoints:
  """A stand-in for importlib.metadata.entry_points that counts its calls."""

  def __init__(self, *entry_points):
    self.entry_points, self.groups = entry_points, []

  def __call__(self, group):
    self.groups.append(group)
    return list(self.entry_points)


def _entry_point(name, value, package=None):
  entry = importlib.metadata.EntryPoint(name=name, value=value, group=suite.ENTRY_POINT_GROUP)
  if package is None:
    return entry
  return types.SimpleNamespace(name=name, value=value, load=entry.load,
                               dist=types.SimpleNamespace(name=package))


@pytest.fixture(name='entry_points')
def fake_entry_points(monkeypatch):
  fake = EntryPoints(_entry_point('good', 'test_suite_units:Factories.tagged'),
                     _entry_point('gone', 'no_such_module_here:f'),
                     _entry_point('two words', 'test_suite_units:short_hold', package='pkg'))
  monkeypatch.setattr(suite.importlib.metadata, 'entry_points', fake)
  return fake


def test_building_the_table_reads_no_entry_points(entry_points):
  tasks = suite._built_in_tasks()  # pylint: disable=protected-access
  assert entry_points.groups == []
  assert 'hold' in tasks.keys() and tasks.holds('hold')
  suite.register_task('short_hold', short_hold)
  assert entry_points.groups == []


GONE = ("task 'gone' of entry point 'gone' = 'no_such_module_here:f' in group"
        " 'cx4_suite.tasks' failed to load: ModuleNotFoundError: No module named"
        " 'no_such_module_here'")
TWO_WORDS = ("task 'two words' of entry point 'two words' = 'test_suite_units:short_hold' in"
             " group 'cx4_suite.tasks' of package 'pkg' failed to load: TaskRegistrationError:"
             ' a task name must be a Python identifier (letters, digits and _), got'
             " 'two words'")


def test_the_first_listing_loads_the_entry_points_once_and_warns_of_each_broken_one(
    entry_points):
  with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter('always')
    names = list(suite.SUITE)
    again = list(suite.SUITE)
  assert entry_points.groups == ['cx4_suite.tasks']
  assert names == again and names[-1] == 'good'
  assert suite.SUITE.registered['good'] == (Factories.tagged, ('agent', 'benchmarking'))
  assert suite.SUITE.packaged == {'good'}
  assert suite.SUITE.broken == {'gone': GONE, 'two words': TWO_WORDS}
  assert [(w.category, str(w.message), w.filename) for w in caught] == [
      (errors.TaskEntryPointWarning, GONE, __file__),
      (errors.TaskEntryPointWarning, TWO_WORDS, __file__)]


def test_a_listing_registers_the_good_entry_points_and_warns_once_of_each_broken_one(
    entry_points):
  """What the test above asserts but where the warning points (the mutation run leaves that
  one out: mutmut's trampolines put a frame of their own between), once and again."""
  with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter('always')
    list(suite.SUITE)
  with warnings.catch_warnings(record=True) as again:
    warnings.simplefilter('always')
    list(suite.SUITE)
  assert entry_points.groups == ['cx4_suite.tasks']
  assert suite.SUITE.registered['good'] == (Factories.tagged, ('agent', 'benchmarking'))
  assert suite.SUITE.packaged == {'good'}
  assert suite.SUITE.broken == {'gone': GONE, 'two words': TWO_WORDS}
  assert [(w.category, str(w.message)) for w in caught] == [
      (errors.TaskEntryPointWarning, GONE), (errors.TaskEntryPointWarning, TWO_WORDS)]
  assert not again


def test_an_entry_point_without_tags_is_registered_untagged(monkeypatch):
  fake = EntryPoints(_entry_point('plain', 'test_suite_units:short_hold', package='pkg'))
  monkeypatch.setattr(suite.importlib.metadata, 'entry_points', fake)
  assert 'plain' in list(suite.SUITE)
  assert suite.SUITE.registered['plain'] == (short_hold, ())
  assert suite.SUITE.packaged == {'plain'} and not suite.SUITE.broken


def test_a_lookup_of_a_broken_entry_point_raises_its_reason(entry_points):
  assert str(_refusal(errors.TaskRegistrationError, suite.SUITE.__getitem__, 'gone')) == GONE
  assert suite.portable_task('good') == 'good'  # a packaged task: found by name everywhere
  assert entry_points.groups == ['cx4_suite.tasks']
  with pytest.raises(KeyError):
    suite.SUITE['absent']
  assert entry_points.groups == ['cx4_suite.tasks']
