"""Tasks of one's own: `register_task`, an installed package's `cx4_suite.tasks` entry
points and 'module:factory' names reach suite.load, dm_control.suite.load, evaluate,
sweeps (spawned workers, Dask workers), the command line and Gymnasium.

The package is built in a temporary folder: its module and a `.dist-info` folder
whose entry_points.txt is what pip writes from `[options.entry_points]`, found
through PYTHONPATH (and sys.path here), so the venv is left as it is. One test
installs it from a setup.cfg with pip, into a folder of its own too.
"""

import json
import os
import pathlib
import subprocess
import sys
import textwrap

import pytest
from dm_control import suite as dm_suite

import cx4_suite
import conftest  # pylint: disable=wrong-import-order
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import suite
from cx4_suite.sweeps import local_executor
from cx4_suite.sweeps import sweep
from cx4_suite.tasks import pick_place

SUBPROCESS_TIMEOUT = 120  # s
SORT_DEMO = '''\
"""A third-party package's cx4 task."""
from cx4_suite.tasks import pick_place


def sort_demo(v_max=0.5, time_limit=3.0, random=None, environment_kwargs=None):
  """The chapter's pick-and-place, quick: fast motions, no dwells (a package's task)."""
  return pick_place.pick_place(v_max=v_max, a_max=5.0, dwell=0.0, grip_time=0.1,
                               settle_time=0.0, time_limit=time_limit, random=random,
                               environment_kwargs=environment_kwargs)


sort_demo.tags = ('scripted',)
'''
SETUP_CFG = '''\
[metadata]
name = sortdemo
version = 0.1

[options]
py_modules = sortdemo

[options.entry_points]
cx4_suite.tasks =
    sort_demo = sortdemo:sort_demo
'''


def quick_pick_place(v_max=0.5, time_limit=3.0, random=None, environment_kwargs=None):
  """A quick scripted pick-and-place, the test's own task."""
  return pick_place.pick_place(**{**conftest.FAST_PICK_PLACE, 'v_max': v_max,
                                  'time_limit': time_limit},
                               random=random, environment_kwargs=environment_kwargs)


def _write_package(site, entry_points):
  """Writes sortdemo.py and a distribution with `entry_points` (name -> 'module:factory')."""
  site.mkdir(exist_ok=True)
  (site / 'sortdemo.py').write_text(SORT_DEMO)
  info = site / 'sortdemo-0.1.dist-info'
  info.mkdir()
  (info / 'METADATA').write_text('Metadata-Version: 2.1\nName: sortdemo\nVersion: 0.1\n')
  (info / 'entry_points.txt').write_text(
      '[cx4_suite.tasks]\n' + ''.join(f'{name} = {value}\n' for name, value in entry_points.items()))
  return site


def _environment(site):
  """Returns this process's environment with `site` first on PYTHONPATH."""
  paths = [str(site), os.environ.get('PYTHONPATH', '')]
  return {**os.environ, 'PYTHONPATH': os.pathsep.join(filter(None, paths))}


def _python(site, *args):
  """Runs `python args...` with `site` on its path; returns the CompletedProcess."""
  return subprocess.run([sys.executable, *args], env=_environment(site), capture_output=True,
                        text=True, timeout=SUBPROCESS_TIMEOUT, check=False)


@pytest.fixture
def registry(monkeypatch):
  """A task table of the built-in tasks alone for the test; the suite's own comes back after."""
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access


@pytest.fixture
def dm_tables():
  """dm_control's domain and task tables, restored after the test."""
  domains = dict(dm_suite._DOMAINS)  # pylint: disable=protected-access
  tables = dm_suite.ALL_TASKS, dm_suite.BENCHMARKING, dict(dm_suite.TASKS_BY_DOMAIN)
  yield
  dm_suite._DOMAINS.clear()  # pylint: disable=protected-access
  dm_suite._DOMAINS.update(domains)  # pylint: disable=protected-access
  dm_suite.ALL_TASKS, dm_suite.BENCHMARKING = tables[:2]
  dm_suite.TASKS_BY_DOMAIN.clear()
  dm_suite.TASKS_BY_DOMAIN.update(tables[2])


@pytest.fixture
def site(tmp_path):
  """A folder holding the sortdemo package, its entry point `sort_demo = sortdemo:sort_demo`."""
  return _write_package(tmp_path / 'site', {'sort_demo': 'sortdemo:sort_demo'})


@pytest.fixture
def installed(site, registry, monkeypatch):  # pylint: disable=redefined-outer-name,unused-argument
  """The sortdemo package installed for this process and the processes it starts."""
  monkeypatch.syspath_prepend(str(site))
  monkeypatch.setenv('PYTHONPATH', _environment(site)['PYTHONPATH'])
  return site


# register_task


@pytest.mark.usefixtures('registry')
def test_register_task_lists_loads_and_checks_the_task():
  assert cx4_suite.register_task is suite.register_task
  cx4_suite.register_task('quick', quick_pick_place, tags=('scripted', 'benchmarking'))
  cx4_suite.register_task('quick', quick_pick_place, tags=['benchmarking', 'scripted'])  # a no-op
  assert suite.ALL_TASKS[-1] == ('cx4', 'quick') and suite.ALL_TASKS.count(('cx4', 'quick')) == 1
  assert ('cx4', 'quick') in suite.BENCHMARKING
  assert suite.TASKS_BY_DOMAIN['cx4'][-1] == 'quick'
  assert 'quick' in suite.SUITE.tagged('scripted') and 'quick' not in suite.SUITE.tagged('agent')
  assert suite.tunable_parameters('quick') == {'v_max': 0.5, 'time_limit': 3.0}
  assert suite.task_description('quick') == 'A quick scripted pick-and-place, the test\'s own task.'
  result = evaluation.run_episode(suite.load('cx4', 'quick'))
  assert result.success and result.steps == conftest.FAST_STEPS
  with pytest.raises(errors.UnknownParameterError,
                     match="^task 'quick' has no parameter 'speed'; valid parameters: v_max,"):
    suite.load('cx4', 'quick', task_kwargs={'speed': 0.1})


def _spread(*args, **kwargs):  # pylint: disable=unused-argument
  return None


def _needs(time_limit, random=None, environment_kwargs=None):  # pylint: disable=unused-argument
  return None


def _unseeded(environment_kwargs=None):  # pylint: disable=unused-argument
  return None


def _positional(v_max=0.5, /, random=None, environment_kwargs=None):  # pylint: disable=unused-argument
  return None


@pytest.mark.usefixtures('registry')
@pytest.mark.parametrize('name, factory, tags, message', [
    ('pick_place', quick_pick_place, (), "task name 'pick_place' is taken by a built-in task"),
    ('quick pick', quick_pick_place, (), "must be a Python identifier .*, got 'quick pick'"),
    ('mod:quick', quick_pick_place, (), "identifier .*, got 'mod:quick'"),
    (7, quick_pick_place, (), 'identifier .*, got 7'),
    ('quick', 'quick_pick_place', (), "factory of task 'quick' must be callable"),
    ('quick', quick_pick_place, 'scripted', "tags of task 'quick' must be a list or tuple"),
    ('quick', quick_pick_place, ('scripted', 3), r"got \('scripted', 3\)"),
    ('quick', quick_pick_place, ('', ), "got \\('',\\)"),
    ('quick', _spread, (), r'test_registry:_spread, takes \*args: every parameter must be a'
                           ' keyword with a default'),
    ('quick', _needs, (), 'has no default for time_limit'),
    ('quick', _positional, (), 'takes v_max by position only'),
    ('quick', _unseeded, (), r'must take random=None \(evaluate and sweeps pass random'),
])
def test_register_task_refuses(name, factory, tags, message):
  before = suite.ALL_TASKS
  with pytest.raises(errors.TaskRegistrationError, match=message):
    cx4_suite.register_task(name, factory, tags=tags)
  assert suite.ALL_TASKS == before


@pytest.mark.usefixtures('registry')
def test_register_task_refuses_a_second_factory_or_other_tags_under_one_name():
  cx4_suite.register_task('quick', quick_pick_place, tags=('scripted',))
  with pytest.raises(errors.TaskRegistrationError,
                     match="'quick' is taken by test_registry:quick_pick_place"
                           r" \(tags \('scripted',\)\)"):
    cx4_suite.register_task('quick', _needs)
  with pytest.raises(errors.TaskRegistrationError, match="'quick' is taken"):
    cx4_suite.register_task('quick', quick_pick_place, tags=('agent',))
  assert suite.SUITE['quick'].__wrapped__ is quick_pick_place


@pytest.mark.usefixtures('registry', 'dm_tables')
def test_register_task_after_register_reaches_dm_control():
  suite.register()
  cx4_suite.register_task('quick', quick_pick_place, tags=('benchmarking', 'scripted'))
  assert ('cx4', 'quick') in dm_suite.ALL_TASKS and ('cx4', 'quick') in dm_suite.BENCHMARKING
  assert dm_suite.TASKS_BY_DOMAIN['cx4'] == suite.TASKS_BY_DOMAIN['cx4']
  assert evaluation.run_episode(dm_suite.load('cx4', 'quick')).success
  with pytest.raises(errors.UnknownParameterError, match="'quick' has no parameter 'gain'"):
    dm_suite.load('cx4', 'quick', task_kwargs={'gain': 1})


@pytest.mark.slow
@pytest.mark.usefixtures('registry')
def test_sweep_registers_a_task_of_this_process_in_its_spawned_workers(tmp_path):
  cx4_suite.register_task('quick', quick_pick_place, tags=('scripted',))
  with local_executor(2) as pool:
    records = sweep('quick', {'v_max': [0.4, 0.5]}, executor=pool, out=tmp_path / 'quick.jsonl')
  assert [(r['task'], r['params'], r['error'], r['metrics']['success']) for r in records] == [
      ('quick', {'v_max': 0.4}, None, True), ('quick', {'v_max': 0.5}, None, True)]


@pytest.mark.usefixtures('registry')
def test_sweep_refuses_a_registered_task_its_workers_cannot_import():
  def local_task(random=None, environment_kwargs=None):
    return quick_pick_place(random=random, environment_kwargs=environment_kwargs)

  cx4_suite.register_task('local', local_task)
  with local_executor(1) as pool, pytest.raises(
      errors.InvalidParameterError,
      match="task 'local' cannot be sent to the sweep's worker processes .*top level"):
    sweep('local', {}, executor=pool)


# 'module:factory'


@pytest.mark.slow
def test_module_factory_is_a_task_name_everywhere(tmp_path, monkeypatch, registry):  # pylint: disable=redefined-outer-name,unused-argument
  site = _write_package(tmp_path / 'site', {})
  monkeypatch.syspath_prepend(str(site))
  assert evaluation.run_episode(suite.load('cx4', 'sortdemo:sort_demo')).steps == conftest.FAST_STEPS
  assert ('cx4', 'sortdemo:sort_demo') in suite.ALL_TASKS
  assert 'sortdemo:sort_demo' in suite.SUITE.tagged('scripted')  # the factory's tags attribute
  assert [r.success for r in evaluation.evaluate('sortdemo:sort_demo', episodes=2)] == [True, True]
  with local_executor(1) as pool:  # a spawned worker imports the module itself
    records = sweep('sortdemo:sort_demo', {'v_max': [0.4]}, executor=pool)
  assert [(r['task'], r['error'], r['metrics']['success']) for r in records] == [
      ('sortdemo:sort_demo', None, True)]
  gym = pytest.importorskip('cx4_suite.gym')
  gym_env = gym.make_gym_env('sortdemo:sort_demo')
  assert gym_env.spec.id == 'cx4/sortdemo:sort_demo-v0'
  gym_env.reset(seed=0)
  with pytest.raises(errors.UnknownParameterError,
                     match="task 'sortdemo:sort_demo' has no parameter 'speed'"):
    suite.load('cx4', 'sortdemo:sort_demo', task_kwargs={'speed': 1})


@pytest.mark.usefixtures('registry')
@pytest.mark.parametrize('name, message', [
    ('no_such_module:sort', "task 'no_such_module:sort': cannot import sort from module"
                            " no_such_module \\(ModuleNotFoundError"),
    ('cx4_suite.suite:no_such_factory', 'cannot import no_such_factory from module'
                                        ' cx4_suite.suite \\(AttributeError'),
    ('cx4_suite:suite:load', "'cx4_suite:suite:load' is neither a task's name nor"
                             " 'module:factory'"),
    ('cx4_suite.suite:DOMAIN', "factory of task 'cx4_suite.suite:DOMAIN' must be callable"),
])
def test_module_factory_that_cannot_be_loaded_is_named(name, message):
  with pytest.raises(errors.TaskRegistrationError, match=message):
    suite.load('cx4', name)


@pytest.mark.slow
def test_module_factory_on_the_command_line(tmp_path):
  site = _write_package(tmp_path / 'site', {})
  result = _python(site, '-m', 'cx4_suite.cli', 'eval', 'sortdemo:sort_demo', '--set',
                   'v_max=0.4')
  assert result.returncode == 0, result.stderr
  assert 'success rate 100% (1 of 1), 0 with an error' in result.stdout


# entry points


SCRIPT = textwrap.dedent('''\
    import json
    import cx4_suite
    from dm_control import suite as dm_suite
    from cx4_suite import errors, evaluation, suite
    out = {'params': suite.tunable_parameters('sort_demo')}
    out['steps'] = evaluation.run_episode(suite.load('cx4', 'sort_demo')).steps
    try:
        suite.load('cx4', 'sort_demo', task_kwargs={'speed': 1})
    except errors.UnknownParameterError as error:
        out['error'] = str(error)
    cx4_suite.register()
    out['dm_listed'] = ('cx4', 'sort_demo') in dm_suite.ALL_TASKS
    out['dm_success'] = evaluation.run_episode(dm_suite.load('cx4', 'sort_demo')).success
    out['evaluate'] = [r.success for r in cx4_suite.evaluate('sort_demo', episodes=2)]
    print(json.dumps(out))
''')


@pytest.mark.slow
def test_entry_point_task_in_a_fresh_process(site):  # pylint: disable=redefined-outer-name
  result = _python(site, '-c', SCRIPT)
  assert result.returncode == 0, result.stderr
  assert json.loads(result.stdout) == {
      'params': {'v_max': 0.5, 'time_limit': 3.0}, 'steps': conftest.FAST_STEPS,
      'error': "task 'sort_demo' has no parameter 'speed'; valid parameters: v_max,"
               ' time_limit, random, environment_kwargs',
      'dm_listed': True, 'dm_success': True, 'evaluate': [True, True]}


@pytest.mark.slow
def test_entry_point_task_on_the_command_line(site, tmp_path):  # pylint: disable=redefined-outer-name
  listing = _python(site, '-m', 'cx4_suite.cli', 'list')
  assert listing.returncode == 0 and listing.stderr == ''
  lines = listing.stdout.splitlines()
  index = next(i for i, line in enumerate(lines) if line.startswith('sort_demo '))
  assert 'quick: fast motions, no dwells' in lines[index]
  assert lines[index + 1].split() == ['v_max=0.5', 'time_limit=3.0']
  evaluated = _python(site, '-m', 'cx4_suite.cli', 'eval', 'sort_demo', '--episodes', '2',
                      '--out', str(tmp_path / 'eval.json'))
  assert evaluated.returncode == 0, evaluated.stderr
  assert json.loads((tmp_path / 'eval.json').read_text())['task'] == 'sort_demo'
  swept = _python(site, '-m', 'cx4_suite.cli', 'sweep', 'sort_demo', '--grid', 'v_max=0.4,0.5',
                  '--workers', '2', '--out', str(tmp_path / 'sweep.jsonl'))
  assert swept.returncode == 0, swept.stderr
  assert '2 runs (0 with an error)' in swept.stdout


@pytest.mark.slow
def test_entry_point_task_sweeps_on_spawned_workers(installed, tmp_path):  # pylint: disable=redefined-outer-name,unused-argument
  with local_executor(2) as pool:
    records = sweep('sort_demo', {'v_max': [0.4, 0.5]}, episodes=2, executor=pool,
                    out=tmp_path / 'sort.jsonl')
  assert 'sort_demo' in suite.SUITE.packaged  # not sent along: each worker found it itself
  assert [(r['params'], r['seed'], r['error'], r['metrics']['success']) for r in records] == [
      ({'v_max': v_max}, seed, None, True) for v_max in (0.4, 0.5) for seed in (0, 1)]


@pytest.mark.slow
def test_entry_point_task_sweeps_on_a_dask_worker(installed, tmp_path):  # pylint: disable=redefined-outer-name,unused-argument
  distributed = pytest.importorskip('distributed')
  try:
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
  except (OSError, TimeoutError, RuntimeError) as failure:
    pytest.skip(f'a Dask LocalCluster does not start here: {failure}')
  with cluster, distributed.Client(cluster) as client:
    records = sweep('sort_demo', {'v_max': [0.4, 0.5]}, executor=client.get_executor(),
                    out=tmp_path / 'dask.jsonl')
  assert [(r['params'], r['error'], r['metrics']['success']) for r in records] == [
      ({'v_max': 0.4}, None, True), ({'v_max': 0.5}, None, True)]


GYM_SCRIPT = textwrap.dedent('''\
    import gymnasium, numpy as np
    env = gymnasium.make('cx4_suite.gym:cx4/sort_demo-v0')
    observation, info = env.reset(seed=0)
    done = False
    while not done:
        observation, reward, terminated, truncated, info = env.step(np.zeros(0))
        done = terminated or truncated
    print(env.spec.id, env.spec.max_episode_steps, info['is_success'])
''')


@pytest.mark.slow
def test_entry_point_task_has_a_gymnasium_id(site):  # pylint: disable=redefined-outer-name
  pytest.importorskip('gymnasium')
  result = _python(site, '-c', GYM_SCRIPT)
  assert result.returncode == 0, result.stderr
  assert result.stdout.split() == ['cx4/sort_demo-v0', '150', 'True']


@pytest.mark.slow
def test_broken_entry_point_is_named_and_costs_no_other_task(tmp_path, monkeypatch, registry):  # pylint: disable=redefined-outer-name,unused-argument
  site = _write_package(tmp_path / 'site', {'sort_demo': 'sortdemo:sort_demo',
                                            'ghost': 'no_such_module:factory',
                                            'bad-name': 'sortdemo:sort_demo',
                                            'pick_place': 'sortdemo:sort_demo'})
  monkeypatch.syspath_prepend(str(site))
  with pytest.warns(errors.TaskEntryPointWarning) as warned:
    names = list(suite.SUITE)
  assert names == [factory.__name__ for factory, *_ in suite.BUILT_IN] + ['sort_demo']
  reasons = sorted(str(warning.message) for warning in warned)
  assert reasons == [
      "task 'bad-name' of entry point 'bad-name' = 'sortdemo:sort_demo' in group"
      " 'cx4_suite.tasks' of package 'sortdemo' failed to load: TaskRegistrationError: a task"
      " name must be a Python identifier (letters, digits and _), got 'bad-name'",
      "task 'ghost' of entry point 'ghost' = 'no_such_module:factory' in group"
      " 'cx4_suite.tasks' of package 'sortdemo' failed to load: ModuleNotFoundError: No"
      " module named 'no_such_module'",
      "task 'pick_place' of entry point 'pick_place' = 'sortdemo:sort_demo' in group"
      " 'cx4_suite.tasks' of package 'sortdemo' failed to load: TaskRegistrationError: task"
      " name 'pick_place' is taken by a built-in task: choose another name"]
  with pytest.raises(errors.TaskRegistrationError, match=f'^{reasons[1][:40]}'):
    suite.load('cx4', 'ghost')
  assert evaluation.run_episode(suite.load('cx4', 'pick_place', task_kwargs=conftest.FAST_PICK_PLACE)).success
  listing = _python(site, '-m', 'cx4_suite.cli', 'list')
  assert listing.returncode == 0
  assert sorted(listing.stderr.splitlines()) == [f'cx4-suite: warning: {reason}'
                                                 for reason in reasons]
  evaluated = _python(site, '-m', 'cx4_suite.cli', 'eval', 'ghost')
  assert (evaluated.returncode, evaluated.stderr) == (1, f'cx4-suite: error: {reasons[1]}\n')


@pytest.mark.slow
def test_package_installed_by_pip_from_its_setup_cfg(tmp_path):
  package = tmp_path / 'sortdemo'
  package.mkdir()
  (package / 'setup.cfg').write_text(SETUP_CFG)
  (package / 'pyproject.toml').write_text(
      '[build-system]\nrequires = ["setuptools"]\nbuild-backend = "setuptools.build_meta"\n')
  (package / 'sortdemo.py').write_text(SORT_DEMO)
  target = tmp_path / 'target'
  install = subprocess.run(
      [sys.executable, '-m', 'pip', 'install', '--quiet', '--no-deps', '--no-build-isolation',
       '--no-index', '--target', str(target), str(package)],
      capture_output=True, text=True, timeout=SUBPROCESS_TIMEOUT, check=False)
  assert install.returncode == 0, install.stderr
  assert (pathlib.Path(next(target.glob('sortdemo-*.dist-info'))) / 'entry_points.txt').exists()
  evaluated = _python(target, '-m', 'cx4_suite.cli', 'eval', 'sort_demo')
  assert evaluated.returncode == 0, evaluated.stderr
