"""Round four of the hostile inputs (issue 28): each case that went wrong or read unclearly,
now right or refused by a `cx4_suite.errors` error that names the parameter, the value and
what is allowed; the output-file policy for every command that writes; closed environments.
"""

import contextlib
import errno
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import cx4_suite
import conftest  # pylint: disable=wrong-import-order
from cx4_suite import cli
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import outputs
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite import sweeps
from cx4_suite.tasks import pick_place

HANG_LIMIT = 30  # s a refusal may take before the test calls it a hang
SUBPROCESS_TIMEOUT = 180  # s
FIRST_RECORD_LIMIT = 60  # s to the first record of a sweep of a million runs (a loaded CI)
MEMORY_LIMIT = 600 * 2**20  # bytes of the sweeping process (1.4 GB before, at 120 s)


@contextlib.contextmanager
def _no_hang(seconds=HANG_LIMIT):
  """Fails the block if it takes longer than `seconds` (a FIFO opened for writing waits)."""
  def expire(*_):
    raise AssertionError(f'still running after {seconds} s')
  previous = signal.signal(signal.SIGALRM, expire)
  signal.alarm(seconds)
  try:
    yield
  finally:
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _run(capsys, *argv):
  with _no_hang():
    status = cli.main(list(argv))
  out, err = capsys.readouterr()
  return status, out, err


def _no_episodes(*args, **kwargs):
  raise AssertionError(f'an episode ran: {args} {kwargs}')


# The output-file policy: one policy, one place, for eval, sweep, plot, render and demos.

def _fifo(tmp_path):
  path = tmp_path / 'out.png'
  os.mkfifo(path)
  return path


def _link_to(tmp_path, target):
  path = tmp_path / 'out.png'
  path.symlink_to(target)
  return path


def _sweep_file(tmp_path):
  path = tmp_path / 'runs.jsonl'
  path.write_text(json.dumps({'task': 'track', 'params': {'kp': 800}, 'seed': 0,
                              'metrics': {'success': True, 'final_error_mm': 0.1},
                              'error': None}) + '\n')
  return path


COMMANDS = {  # each subcommand that writes --out, with the rest of its command line
    'eval': ['eval', 'track'],
    'sweep': ['sweep', 'track', '--grid', 'kp=800'],
    'render': ['render', 'track'],
    'plot': ['plot', 'RUNS', '--x', 'kp', '--y', 'success'],
}
SPECIAL = {  # what an --out may be that the policy refuses, and how it says so
    'fifo': (_fifo, 'is a named pipe, not a regular file'),
    'dev_null': (lambda tmp_path: _link_to(tmp_path, os.devnull),
                 'is a character device, not a regular file'),
    'dev_full': (lambda tmp_path: _link_to(tmp_path, '/dev/full'),
                 'is a character device, not a regular file'),
    'proc': (lambda tmp_path: _link_to(tmp_path, '/proc/self/status'),
             'is on a file system that keeps nothing written to it'),
    'missing_folder': (lambda tmp_path: tmp_path / 'missing' / 'out.png',
                       'cannot write there (No such file or directory)'),
}


@pytest.mark.parametrize('special', sorted(SPECIAL))
@pytest.mark.parametrize('command', sorted(COMMANDS))
def test_every_out_refuses_pipes_devices_proc_files_and_missing_folders_before_any_work(
    command, special, capsys, tmp_path, monkeypatch):
  make, reason = SPECIAL[special]
  out = make(tmp_path)
  if not os.path.exists(os.path.realpath(out).rsplit('/', 1)[0]) and special != 'missing_folder':
    pytest.skip(f'no {os.path.realpath(out)} here')
  monkeypatch.setattr(evaluation, 'evaluate', _no_episodes)
  monkeypatch.setattr(evaluation, 'run_episode', _no_episodes)
  monkeypatch.setattr(suite, 'load', _no_episodes)
  argv = [str(_sweep_file(tmp_path)) if word == 'RUNS' else word for word in COMMANDS[command]]
  status, out_text, err = _run(capsys, *argv, '--out', str(out))
  assert (status, out_text) == (cli.EXIT_ERROR, '')
  assert err.startswith(f'cx4-suite: error: --out {out} ') or err.startswith(
      f'cx4-suite: error: --out {out}:'), err
  assert reason in err and err.count('\n') == 1


def test_eval_out_dev_null_is_refused_as_sweep_out_is(capsys, monkeypatch):
  monkeypatch.setattr(evaluation, 'evaluate', _no_episodes)
  for command in (['eval', 'track'], ['sweep', 'track', '--grid', 'kp=800']):
    status, out, err = _run(capsys, *command, '--out', os.devnull)
    assert (status, out) == (cli.EXIT_ERROR, '')
    assert err == (f'cx4-suite: error: --out {os.devnull} is a character device, not a'
                   ' regular file: outputs are written to regular files (or links to them)\n')


@pytest.mark.parametrize('make', [
    lambda out: outputs.check(out), lambda out: outputs.open_output(out),
    lambda out: outputs.new_file(out).__enter__()])
def test_the_policy_names_a_fifo_without_opening_it_for_writing(make, tmp_path):
  fifo = tmp_path / 'pipe'
  os.mkfifo(fifo)
  with _no_hang(), pytest.raises(errors.InvalidParameterError,
                                 match=f'^out {fifo} is a named pipe, not a regular file'):
    make(fifo)


def test_a_write_that_fails_names_the_file_and_leaves_none(tmp_path):
  path = tmp_path / 'eval.json'
  with pytest.raises(errors.OutputFileError,
                     match=f'^--out {path}: writing failed \\(No space left on device\\)$'):
    with outputs.new_file(path, '--out'):
      raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
  assert not path.exists()
  path.write_bytes(b'')  # an empty file the user made is left empty, not removed
  with pytest.raises(errors.OutputFileError, match='writing failed'):
    with outputs.new_file(path, '--out') as name:
      pathlib.Path(name).write_text('half')
      raise OSError(errno.EIO, os.strerror(errno.EIO))
  assert path.read_bytes() == b''


def test_a_figure_write_that_fails_names_the_file(tmp_path, monkeypatch):
  pytest.importorskip('matplotlib')
  from cx4_suite import plots  # pylint: disable=import-outside-toplevel
  from matplotlib import figure  # pylint: disable=import-outside-toplevel

  def full_disk(self, *args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
  monkeypatch.setattr(figure.Figure, 'savefig', full_disk)
  out = tmp_path / 'profile.png'
  with pytest.raises(errors.OutputFileError, match=f'^out {out}: writing failed'):
    plots.profile_figure(out=out)
  assert not out.exists()


def test_render_and_plot_refuse_a_missing_folder_before_the_episode(tmp_path, monkeypatch):
  from cx4_suite import render  # pylint: disable=import-outside-toplevel
  env = suite.load('cx4', 'track')
  monkeypatch.setattr(render, '_record', _no_episodes)
  monkeypatch.setattr(render, '_run_episode', _no_episodes)
  for out in (tmp_path / 'missing' / 'episode.png', tmp_path / 'missing' / 'episode.gif'):
    with pytest.raises(errors.InvalidParameterError, match=f'^out {out}: cannot write there'):
      render.render_episode(env, out=out)


def test_a_dataset_folder_the_policy_refuses_is_named_before_any_episode(tmp_path, monkeypatch):
  pytest.importorskip('minari')
  from cx4_suite import demos  # pylint: disable=import-outside-toplevel
  blocker = tmp_path / 'datasets'
  blocker.write_text('a file where the datasets folder would be')
  monkeypatch.setenv('MINARI_DATASETS_PATH', str(blocker / 'inner'))
  monkeypatch.setattr(demos.cx4_gym, 'make_gym_env', _no_episodes)
  with pytest.raises(errors.Cx4Error, match='cannot write there|datasets'):
    demos.record('reach', 'cx4/reach/expert-v0')


# A huge --episodes streams.

class _CountingExecutor:
  """Runs each submitted run at once, on this thread, and counts what is pending."""

  def __init__(self):
    self.submitted = 0

  def submit(self, function, *args):
    import concurrent.futures  # pylint: disable=import-outside-toplevel
    self.submitted += 1
    future = concurrent.futures.Future()
    future.set_result(function(*args))
    return future

  def map(self, function, *iterables):
    return map(function, *iterables)

  def __enter__(self):
    return self

  def __exit__(self, *exception):
    return False


def _quick_record(task, params, seed, policy=None):
  return {'task': suite.registered_name(task), 'params': params, 'seed': seed,
          'policy': policy, 'metrics': {'success': True}, 'episode_return': 0.0,
          'wall_time': 0.0, 'error': None}


def test_a_sweep_of_a_million_episodes_hands_out_runs_as_it_goes(monkeypatch, tmp_path):
  monkeypatch.setattr(sweeps, 'run_one', _quick_record)
  executor = _CountingExecutor()
  records = sweeps.stream('track', {'kp': [800]}, episodes=10**6, executor=executor,
                          out=tmp_path / 'runs.jsonl')
  with contextlib.closing(records):
    first = [next(records) for _ in range(3)]
  assert [record['seed'] for record in first] == [0, 1, 2]
  assert executor.submitted <= sweeps.IN_FLIGHT + 3  # not a million futures up front
  assert len((tmp_path / 'runs.jsonl').read_bytes().splitlines()) == 3


@pytest.mark.slow
def test_the_command_line_streams_a_million_episodes_in_flat_memory(tmp_path):
  out = tmp_path / 'runs.jsonl'
  process = subprocess.Popen(  # pylint: disable=consider-using-with
      [sys.executable, '-m', 'cx4_suite.cli', 'sweep', 'track', '--grid', 'kp=800',
       '--episodes', '1000000', '--workers', '1', '--out', str(out)],
      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
  try:
    start = time.monotonic()
    while time.monotonic() - start < FIRST_RECORD_LIMIT and not (
        out.exists() and out.read_bytes().count(b'\n') >= 1):
      assert process.poll() is None
      time.sleep(0.05)
    assert out.read_bytes().count(b'\n') >= 1, 'no record within the limit'
    first = _resident_bytes(process.pid)
    while out.read_bytes().count(b'\n') < 20:
      assert time.monotonic() - start < SUBPROCESS_TIMEOUT and process.poll() is None
      time.sleep(0.1)
    later = _resident_bytes(process.pid)
  finally:
    process.kill()
    process.wait()
  assert later < MEMORY_LIMIT and later < first + 50 * 2**20, (first, later)


def _resident_bytes(pid):
  """Returns the resident set size of process `pid` (Linux)."""
  with open(f'/proc/{pid}/status', encoding='ascii') as status:
    for line in status:
      if line.startswith('VmRSS:'):
        return int(line.split()[1]) * 1024
  raise AssertionError('no VmRSS')


@pytest.mark.parametrize('resume', ['yes', 1, 0, None, 'False'])
def test_resume_is_true_or_false(resume, tmp_path):
  with pytest.raises(errors.InvalidParameterError,
                     match=f'^resume must be True or False, got {resume!r}$'):
    cx4_suite.sweep('track', {'kp': [800]}, out=tmp_path / 'runs.jsonl', resume=resume,
                    executor=_CountingExecutor())
  assert not (tmp_path / 'runs.jsonl').exists()


# Closed environments.

def test_a_closed_gymnasium_env_refuses_to_step_reset_and_render():
  gym = pytest.importorskip('cx4_suite.gym')
  env = gym.make_gym_env('reach', render_mode='rgb_array')
  env.reset(seed=0)
  env.step(env.action_space.sample() * 0)
  env.close()
  env.close()  # a second close does nothing
  for call in (lambda: env.step(np.zeros(env.action_space.shape, np.float32)),
               lambda: env.reset(seed=0), env.render):
    with pytest.raises(errors.EnvironmentClosedError, match='was closed'):
      call()


def test_an_env_whose_physics_was_freed_refuses_to_step_and_reset():
  env = suite.load('cx4', 'reach')
  action = np.zeros(env.action_spec().shape)
  env.reset()
  env.step(action)
  env.physics.free()
  for call in (lambda: env.step(action), env.reset,
               lambda: evaluation.run_episode(env, 'expert')):
    with pytest.raises(errors.EnvironmentClosedError, match='physics of this environment was'
                                                            ' freed'):
      call()


def test_an_env_that_was_not_freed_still_steps_after_reset_and_copies():
  env = suite.load('cx4', 'track')
  assert evaluation.run_episode(env).success
  assert evaluation.run_episode(env).success  # the check holds nothing back


def test_environment_kwargs_given_twice_are_refused_naming_both():
  with pytest.raises(errors.InvalidParameterError,
                     match="^environment_kwargs must be given once.*got both"):
    suite.load('cx4', 'track', task_kwargs={'environment_kwargs': {'flat_observation': True}},
               environment_kwargs={'legacy_step': True})
  env = suite.load('cx4', 'track', task_kwargs={'environment_kwargs': None},
                   environment_kwargs={'flat_observation': True})
  assert list(env.observation_spec()) == ['observations']


# A factory of one's own that fails.

def returns_none(random=None, environment_kwargs=None):
  del random, environment_kwargs


def returns_number(random=None, environment_kwargs=None):
  del random, environment_kwargs
  return 42


def raises_key_error(random=None, environment_kwargs=None):
  del random, environment_kwargs
  return {}['k']


@pytest.fixture
def registry(monkeypatch):
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access


@pytest.mark.usefixtures('registry')
@pytest.mark.parametrize('factory, got', [(returns_none, 'got None'), (returns_number, 'got 42')])
def test_a_factory_that_returns_no_environment_is_named(factory, got):
  cx4_suite.register_task('mine', factory)
  message = (f"^task 'mine': its factory {__name__}:{factory.__name__} must return a"
             f' dm_control.rl.control.Environment, {got}$')
  for call in (lambda: suite.load('cx4', 'mine'), lambda: cx4_suite.evaluate('mine'),
               lambda: suite.load('cx4', f'{__name__}:{factory.__name__}')):
    with pytest.raises(errors.TaskFactoryError, match=message.replace("'mine'", "'.*'")):
      call()


@pytest.mark.usefixtures('registry')
def test_a_factory_that_raises_its_own_error_is_named_with_the_error_chained():
  cx4_suite.register_task('mine', raises_key_error)
  with pytest.raises(errors.TaskFactoryError,
                     match=f"^task 'mine': its factory {__name__}:raises_key_error raised"
                           " KeyError: 'k'$") as raised:
    suite.load('cx4', 'mine')
  assert isinstance(raised.value.__cause__, KeyError)


def test_a_factorys_own_cx4_error_is_passed_on_as_it_is():
  with pytest.raises(errors.InvalidParameterError, match='^kp must be'):
    suite.load('cx4', 'track', task_kwargs={'kp': -1.0})


# Plans, kwargs and arguments that reached Python's own errors.

@pytest.mark.parametrize('data, start', [
    ([{'primitive': ['pick']}], 'plan[0] must be a primitive dict'),
    ([{'primitive': {'a': 1}}], 'plan[0] must be a primitive dict'),
    ([{'primitive': 'pick', 'colour': 'red'}], 'plan[0] must give pick no arguments but object'),
    ([{'primitive': 'pick', 1: 2}], 'plan[0] must give pick no arguments but object'),
    (None, 'plan must be a Plan (pick() + place()) or its to_dict() list'),
    ([plans.pick(), plans.place()], 'plan must be a Plan: join primitives with +'),
])
def test_plan_dicts_are_refused_naming_the_entry(data, start):
  with pytest.raises(errors.InvalidParameterError) as raised:
    plans.from_dict(data)
  assert str(raised.value).startswith(start), str(raised.value)


@pytest.mark.parametrize('primitives', [None, 3, 'pick'])
def test_a_plan_of_no_list_is_refused(primitives):
  with pytest.raises(errors.InvalidParameterError, match='^plan must be made of a list or tuple'):
    plans.Plan(primitives)


def test_plan_task_given_a_list_of_primitives_says_to_join_them():
  with pytest.raises(errors.InvalidParameterError, match=r'join primitives with \+'):
    pick_place.plan_task([plans.pick(), plans.place()])


def test_task_kwargs_with_a_key_that_is_not_a_string_are_refused():
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^task_kwargs must have parameter names \(str\) as keys, got the'
                           ' key 1$'):
    suite.load('cx4', 'pick_place', task_kwargs={1: 2})


def test_a_complex_condim_is_refused_naming_it():
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^set_grasp_contacts condim must be one of 3, 4, 6, got \(3\+0j\)$'):
    composers.set_grasp_contacts(1.0, 0.01, 3 + 0j)


@pytest.mark.parametrize('env', [None, 42, 'track'])
def test_run_episode_and_render_episode_refuse_what_is_not_an_environment(env):
  from cx4_suite import render  # pylint: disable=import-outside-toplevel
  for call in (evaluation.run_episode, render.render_episode, cx4_suite.expert_policy):
    with pytest.raises(errors.InvalidParameterError,
                       match=rf"^env must be a cx4 environment \(suite.load\('cx4', ...\)\),"
                             f' got {env!r}$'):
      call(env)


def test_gymnasium_make_names_an_unknown_kwarg_and_those_it_takes():
  gymnasium = pytest.importorskip('gymnasium')
  pytest.importorskip('cx4_suite.gym')
  with pytest.raises(errors.UnknownParameterError,
                     match=r"^make_gym_env \(the kwargs of gymnasium.make of a cx4 id\) has no"
                           r" parameter 'frobnicate'; valid parameters: task_name, task_kwargs,"
                           ' environment_kwargs, flatten_observation, goal_conditioned,'
                           ' render_mode, render_kwargs'):  # Gymnasium adds its context
    gymnasium.make('cx4_suite.gym:cx4/pick_place-v0', frobnicate=1)


def test_a_callable_that_is_no_policy_is_told_apart_from_a_policy_that_fails(capsys):
  status, _, err = _run(capsys, 'eval', 'reach', '--set', 'time_limit=0.1', '--policy',
                        'os:system')
  assert status == cli.EXIT_ERROR and err.count('\n') == 1
  assert err.startswith('cx4-suite: error: policy posix:system is not a policy(time_step) ->'
                        ' action: called with a time step, it raised TypeError: '), err

  def fails_at_step_two(time_step):
    if not time_step.first():
      raise ValueError('no more')
    return np.zeros(7)
  env = suite.load('cx4', 'reach', task_kwargs={'time_limit': 0.1})
  with pytest.raises(errors.PolicyError, match=r"raised ValueError: no more \(at its call 2\)$"):
    evaluation.run_episode(env, fails_at_step_two)


def test_plot_of_a_file_without_runs_says_so(capsys, tmp_path):
  pytest.importorskip('matplotlib')
  empty = tmp_path / 'empty.jsonl'
  empty.write_bytes(b'')
  status, _, err = _run(capsys, 'plot', str(empty), '--x', 'kp', '--y', 'success', '--out',
                        str(tmp_path / 'kp.png'))
  assert status == cli.EXIT_ERROR
  assert err == (f"cx4-suite: error: records must hold at least one run, got '{empty}', which"
                 ' holds none\n')
  assert not (tmp_path / 'kp.png').exists()


def test_view_names_an_unknown_task_before_the_missing_display(capsys, monkeypatch):
  monkeypatch.delenv('DISPLAY', raising=False)
  monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
  status, _, err = _run(capsys, 'view', 'nonesuch')
  assert status == cli.EXIT_ERROR
  assert err.startswith("cx4-suite: error: task 'nonesuch' does not exist in domain 'cx4'")
  status, _, err = _run(capsys, 'view', 'track')
  assert 'needs a display' in err


def test_a_registered_task_travels_to_a_worker_as_a_plain_registration(monkeypatch):
  import pickle  # pylint: disable=import-outside-toplevel
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
  cx4_suite.register_task('mine', conftest_quick, tags=('scripted',))
  task = suite.portable_task('mine')
  assert task == suite.Registration('mine', conftest_quick, ('scripted',))
  assert type(task.name) is str and pickle.loads(pickle.dumps(task)) == task
  assert suite.portable_task('track') == 'track'
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
  assert suite.registered_name(task) == 'mine' and 'mine' in suite.SUITE


def conftest_quick(random=None, environment_kwargs=None):
  """A quick scripted pick-and-place."""
  return pick_place.pick_place(**conftest.FAST_PICK_PLACE, random=random,
                               environment_kwargs=environment_kwargs)
