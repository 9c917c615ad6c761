"""The cx4-suite command line: its output, its files, and one-line errors for user mistakes."""

import concurrent.futures
import json
import os
import re
import subprocess
import sys
import tempfile
import textwrap

import hypothesis
from hypothesis import strategies as st
import pytest

from cx4_suite import cli
from cx4_suite import episodes
from cx4_suite import evaluation
from cx4_suite import suite
from cx4_suite.results import read_records
import conftest  # pylint: disable=wrong-import-order

POLICY_MODULE = textwrap.dedent('''
    import numpy as np
    from cx4_suite import physics

    _PHYSICS = physics.build_physics()
    _LOW, _HIGH = _PHYSICS.model.actuator_ctrlrange[:6].T
    ACTION = np.append(2 * (_PHYSICS.home_arm_pose() - _LOW) / (_HIGH - _LOW) - 1, -1.0)
    NOT_CALLABLE = 3
    _EPISODES = []


    def hold(time_step):
      return ACTION


    def wrong_shape(time_step):
      return ACTION[:3]


    def exits(time_step):
      raise SystemExit(3)


    def first_episode_only(time_step):
      """Holds in the first episode, then gives actions of the wrong shape."""
      _EPISODES.append(time_step.first())
      return ACTION if sum(_EPISODES) == 1 else ACTION[:3]
''')


def _run(capsys, *argv):
  status = cli.main(list(argv))
  out, err = capsys.readouterr()
  return status, out, err


def _no_reads(descriptor, *args):
  raise AssertionError(f'read from descriptor {descriptor}')  # /dev/zero would never end


def _rows(out, first_cell):
  """Returns the table rows of `out` whose first cell is `first_cell`, split into cells."""
  return [line.split() for line in out.splitlines() if line.split()[:1] == [first_cell]]


@pytest.fixture
def policy_module(tmp_path, monkeypatch):
  (tmp_path / 'cli_policy.py').write_text(POLICY_MODULE)
  monkeypatch.syspath_prepend(str(tmp_path))
  monkeypatch.delitem(sys.modules, 'cli_policy', raising=False)  # another test's, used
  return 'cli_policy'


def test_list_shows_every_task_with_description_and_defaults(capsys):
  status, out, err = _run(capsys, 'list')
  assert status == 0 and err == ''
  lines = out.splitlines()
  for name in suite.SUITE.keys():
    line, = [line for line in lines if line.split()[0] == name]
    assert evaluation.task_description(name) in line
  assert "kp=800.0 action='joint' time_limit=5.0 scene=()" in out
  assert "object_xy=(0.18, 0.3)" in out and "controller='scripted'" in out
  assert 'random=' not in out and 'environment_kwargs=' not in out


def test_eval_prints_episodes_and_summary_and_writes_json(capsys, tmp_path):
  out_file = tmp_path / 'eval.json'
  status, out, err = _run(capsys, 'eval', 'pick_place', '--episodes', '2', '--seed', '3',
                          *conftest.settings(conftest.FAST_PICK_PLACE), '--out', str(out_file))
  assert status == 0 and err == ''
  expected = evaluation.evaluate('pick_place', conftest.FAST_PICK_PLACE, episodes=2, seed=3)
  steps = str(conftest.FAST_STEPS)
  assert [row[:3] for row in _rows(out, '3') + _rows(out, '4')] == [
      ['3', 'yes', steps], ['4', 'yes', steps]]
  assert 'success rate 100% (2 of 2), 0 with an error' in out
  distance = expected[0].metrics['final_distance']
  assert _rows(out, 'final_distance') == [['final_distance', f'{distance:.4g}', f'{distance:.4g}']]
  written = json.loads(out_file.read_text())
  assert written['task'] == 'pick_place'
  assert written['task_kwargs'] == conftest.FAST_PICK_PLACE
  assert [e['seed'] for e in written['episodes']] == [3, 4]
  assert [e['metrics'] for e in written['episodes']] == [r.metrics for r in expected]
  assert written['summary']['runs'] == 2


def test_eval_of_the_default_pick_place_succeeds(capsys):
  status, out, _ = _run(capsys, 'eval', 'pick_place')
  assert status == 0
  assert 'success rate 100% (1 of 1), 0 with an error' in out


@pytest.mark.parametrize('task_name', sorted(set(suite.SUITE.tagged('scripted')) - {'pick_place'}))
def test_eval_runs_every_other_scripted_task(task_name, capsys):
  status, out, err = _run(capsys, 'eval', task_name)
  assert status == 0, err
  assert ', 0 with an error' in out


@pytest.mark.slow
def test_eval_and_sweep_take_the_packaged_expert(capsys, tmp_path):
  status, out, err = _run(capsys, 'eval', 'reach', '--episodes', '2', '--policy', 'expert')
  assert status == 0, err
  assert 'success rate 100% (2 of 2), 0 with an error' in out
  status, out, err = _run(capsys, 'sweep', 'reach', '--grid', "action='joint','ee_delta'",
                          '--policy', 'expert', '--workers', '1',
                          '--out', str(tmp_path / 'reach.jsonl'))
  assert status == 0, err
  assert [row[2:4] for row in _rows(out, 'joint') + _rows(out, 'ee_delta')] == [
      ['0', '100%'], ['0', '100%']]


def test_eval_of_an_agent_task_with_a_policy(capsys, policy_module):
  status, out, err = _run(capsys, 'eval', 'hold', '--set', 'time_limit=0.5',
                          '--policy', f'{policy_module}:hold')
  assert status == 0, err
  assert _rows(out, '0')[0][:3] == ['0', 'yes', '25']


@pytest.mark.slow
def test_sweep_prints_a_summary_grouped_by_the_grid(capsys, tmp_path):
  out_file = tmp_path / 'runs.jsonl'
  fixed = dict(conftest.FAST_PICK_PLACE)
  del fixed['v_max']
  status, out, err = _run(capsys, 'sweep', 'pick_place', '--grid', 'v_max=0.5,0.6',
                          '--grid', 'object_xy=(0.18,0.3),(0.2,0.28)', *[
                              item for key, value in fixed.items()
                              for item in ('--grid', f'{key}={value!r}')],
                          '--episodes', '2', '--workers', '1', '--out', str(out_file))
  assert status == 0, err
  records = read_records(str(out_file))
  assert len(records) == 8
  assert '8 runs (0 with an error)' in out
  keys = ['v_max', 'object_xy', *fixed]
  header = out.splitlines()[2].split()
  assert header[:len(keys) + 3] == keys + ['runs', 'errors', 'success']
  summaries = evaluation.summarize(records, keys)
  rows = _rows(out, '0.5') + _rows(out, '0.6')
  assert len(rows) == len(summaries) == 4
  for row, summary in zip(rows, summaries):
    assert row[-15:-12] == ['2', '0', '100%']  # then 6 metrics x (mean, worst)
    assert row[-1] == f'{summary["metrics"]["cycle_time"]["worst"]:.4g}'


@pytest.mark.slow
def test_sweep_resume_reports_the_whole_sweep(capsys, tmp_path):
  out_file = tmp_path / 'runs.jsonl'
  argv = ['sweep', 'track', '--grid', 'kp=1600', '--workers', '1', '--out', str(out_file)]
  assert _run(capsys, *argv, '--episodes', '1')[0] == 0
  status, out, _ = _run(capsys, *argv, '--episodes', '3', '--resume')
  assert status == 0
  assert '3 runs (0 with an error)' in out
  assert [r['seed'] for r in read_records(str(out_file))] == [0, 1, 2]


@pytest.mark.parametrize('argv, message', [
    ([], 'the following arguments are required: COMMAND'),
    (['frobnicate'], "invalid choice: 'frobnicate'"),
    (['eval'], 'the following arguments are required: TASK'),
    (['eval', 'pick'], "task 'pick' does not exist in domain 'cx4'; available: pick_place"),
    (['eval', 'pick_place', '--set', 'speed=1'], "no parameter 'speed'"),
    (['eval', 'pick_place', '--set', 'v_max=5'], r'v_max must be a finite number in [0.01, 2]'),
    (['eval', 'pick_place', '--set', 'v_max'], "--set expects KEY=VALUE, got 'v_max'"),
    (['eval', 'pick_place', '--set', 'v_max='], '--set v_max: empty value'),
    (['eval', 'pick_place', '--set', 'v_max=1', '--set', 'v_max=2'], "gives 'v_max' more"),
    (['eval', 'pick_place', '--set', 'random=3'], 'must not set random'),
    (['eval', 'pick_place', '--episodes', '0'], "must be an integer >= 1, got '0'"),
    (['eval', 'pick_place', '--episodes', 'two'], "must be an integer, got 'two'"),
    (['eval', 'pick_place', '--seed', '-1'], "must be an integer >= 0, got '-1'"),
    (['eval', 'hold'], "'hold' takes an action of shape (7,)"),
    (['eval', 'hold', '--policy', 'nowhere_at_all:hold'], "cannot import 'nowhere_at_all'"),
    (['eval', 'hold', '--policy', 'json'], "--policy must be MODULE:NAME or 'expert', got 'json'"),
    (['eval', 'hold', '--policy', 'json:nothing'], "module 'json' has no 'nothing'"),
    (['eval', 'pick_place', '--policy', 'json:dumps'], "'pick_place' is scripted"),
    (['eval', 'pick_place', '--out', '/nonexistent/dir/x.json'],
     '--out /nonexistent/dir/x.json: cannot write there'),
    (['sweep', 'pick_place', '--grid', 'v_max=0.1'], 'the following arguments are required: --out'),
    (['sweep', 'pick_place', '--grid', 'v_max=0.1,', '--out', 'x.jsonl'], 'empty value'),
    (['sweep', 'pick_place', '--grid', 'v_max=0.1,0.1', '--out', 'x.jsonl'], 'more than once'),
    (['sweep', 'pick_place', '--grid', 'v_max=0.1', '--grid', 'v_max=0.2', '--out', 'x.jsonl'],
     "--grid gives 'v_max' more than once"),
    (['sweep', 'pick_place', '--grid', 'seed=1,2', '--out', 'x.jsonl'], "no parameter 'seed'"),
    (['sweep', 'pick_place', '--grid', 'random=1,2', '--out', 'x.jsonl'], 'cannot be a grid key'),
    (['sweep', 'pick_place', '--workers', '0', '--out', 'x.jsonl'], "got '0'"),
    (['sweep', 'pick_place', '--workers', '2', '--scheduler', 'tcp://127.0.0.1:1',
      '--out', 'x.jsonl'], 'not allowed with argument'),
    (['sweep', 'pick_place', '--out', 'x.jsonl', '--resume', '--grid', 'kp=-1'],
     'kp must be'),
    (['eval', 'track', '--set', 'scene=[set_gravity(0)]'],
     "--set scene: composer 'set_gravity' does not exist; available: add_goal, add_object, add_obstacle,"),
    (['sweep', 'track', '--grid', 'scene=[],[set_gravity(0)]', '--out', 'x.jsonl'],
     "--grid scene: composer 'set_gravity' does not exist; available: add_goal, add_object,"),
    (['eval', 'track', '--set', "scene=[set_object_mass(**{'mass': 0.05})]"],
     '--set scene: set_object_mass(...) must list its arguments, not unpack them with * or **,'
     " got set_object_mass(**{'mass': 0.05})"),
    (['eval', 'track', '--set', 'scene=[set_object_mass(*[0.05])]'],
     'must list its arguments, not unpack them'),
    (['eval', 'track', '--set', 'scene=[set_object_mass(mass)]'],
     '--set scene: the arguments of set_object_mass(...) must be literals (numbers, strings,'
     ' lists, tuples, composer calls), got set_object_mass(mass)'),
    (['eval', 'track', '--set', 'scene=[set_object_mass(0.05, 0.1)]'],
     "--set scene: composer 'set_object_mass': "),
    (['eval', 'track', '--set', 'scene=[set_object_mass(weight=0.05)]'],
     "unexpected keyword argument 'weight'; its arguments: mass"),
])
def test_user_errors_print_one_line_and_exit_non_zero(argv, message, capsys, tmp_path,
                                                      monkeypatch):
  monkeypatch.chdir(tmp_path)
  status, out, err = _run(capsys, *argv)
  assert status != 0
  assert out == ''
  assert err.count('\n') == 1 and err.endswith('\n')
  assert err.startswith('cx4-suite')
  assert message in err
  assert not (tmp_path / 'x.jsonl').exists()


def test_policy_that_is_not_callable(capsys, policy_module):
  status, _, err = _run(capsys, 'eval', 'hold', '--policy', f'{policy_module}:NOT_CALLABLE')
  assert status == 1
  assert err == f'cx4-suite: error: --policy {policy_module}:NOT_CALLABLE: 3 is not callable\n'


def test_sweep_into_an_existing_file_needs_resume(capsys, tmp_path):
  out_file = tmp_path / 'runs.jsonl'
  argv = ['sweep', 'track', '--grid', 'kp=1600', '--workers', '1', '--out', str(out_file)]
  assert _run(capsys, *argv)[0] == 0
  status, out, err = _run(capsys, *argv)
  assert status == 1 and out == ''
  assert err == (f'cx4-suite: error: {out_file} already holds results: resume that sweep'
                 ' (resume=True, --resume) or choose a new file\n')


def test_the_installed_command_prints_one_line_without_traceback(tmp_path):
  result = subprocess.run([sys.executable, '-m', 'cx4_suite.cli', 'eval', 'pick_place',
                           '--set', 'goal=(0.18,0.0)'], cwd=tmp_path, capture_output=True,
                          text=True, timeout=60, check=False)
  assert result.returncode == 1
  assert result.stdout == ''
  assert result.stderr.count('\n') == 1, result.stderr
  assert 'goal must be 3 finite real numbers' in result.stderr


@pytest.mark.parametrize('device, extra', [('/dev/full', []), ('/dev/zero', ['--resume']),
                                           ('/dev/null', [])])
def test_a_sweep_into_a_device_is_refused_naming_it_before_any_read(device, extra, capsys,
                                                                    monkeypatch):
  monkeypatch.setattr(os, 'pread', _no_reads)
  status, out, err = _run(capsys, 'sweep', 'track', '--grid', 'kp=800', '--out', device, *extra)
  assert (status, out) == (1, '')
  assert err == (f'cx4-suite: error: --out {device} is a character device, not a regular file:'
                 ' outputs are written to regular files (or links to them)\n')


@pytest.fixture
def threads_for_workers(monkeypatch):
  """Runs a CLI sweep on one thread of this process: quick, and a policy module on
  sys.path is found."""
  monkeypatch.setattr(cli, 'local_executor',
                      lambda workers=None: concurrent.futures.ThreadPoolExecutor(1))


@pytest.mark.parametrize('policy', ['sys:exit', 'cli_policy:exits'])
@pytest.mark.parametrize('command', [
    ['eval', 'hold', '--set', 'time_limit=0.1'],
    ['sweep', 'hold', '--grid', 'time_limit=0.1', '--out', 'runs.jsonl']])
def test_a_policy_that_exits_is_reported_as_the_policys_in_one_line(
    command, policy, policy_module, threads_for_workers, capsys, tmp_path, monkeypatch):
  del policy_module, threads_for_workers  # used for their effects
  monkeypatch.chdir(tmp_path)
  status, _, err = _run(capsys, *command, '--policy', policy)
  assert status == 1 and err.count('\n') == 1
  code = '3' if policy.endswith('exits') else 'TimeStep(step_type=<StepType.FIRST: 0>'
  assert err.startswith(f'cx4-suite: error: policy {policy} raised SystemExit: {code}')
  assert len(err) < 200  # a TimeStep's observations are not printed


def test_a_policy_that_exits_in_a_sweeps_worker_process_is_reported_as_the_policys(
    capsys, tmp_path, monkeypatch):
  monkeypatch.chdir(tmp_path)
  status, _, err = _run(capsys, 'sweep', 'hold', '--grid', 'time_limit=0.1', '--workers', '1',
                        '--policy', 'sys:exit', '--out', 'runs.jsonl')
  assert status == 1
  assert err.startswith('cx4-suite: error: policy sys:exit raised SystemExit: TimeStep(')
  assert err.count('\n') == 1


@pytest.mark.parametrize('policy, first', [
    ('cli_policy:wrong_shape', 'InvalidActionError: action must have shape (7,), got shape'
                               ' (3,)'),
    ('builtins:print', 'InvalidActionError: action must be 7 real numbers')])
@pytest.mark.parametrize('command', [
    ['eval', 'hold', '--set', 'time_limit=0.1', '--episodes', '2', '--out', 'eval.json'],
    ['sweep', 'hold', '--grid', 'time_limit=0.1,0.2', '--out', 'runs.jsonl']])
def test_a_policy_that_never_gives_a_valid_action_fails_the_command(
    command, policy, first, policy_module, threads_for_workers, capsys, tmp_path, monkeypatch):
  del policy_module, threads_for_workers  # used for their effects
  monkeypatch.chdir(tmp_path)
  status, _, err = _run(capsys, *command, '--policy', policy)
  assert status == 1
  assert err == (f'cx4-suite: error: --policy {policy} gave an invalid action in every'
                 f' episode (2 of 2), the first: {first}' + err.split(first)[1])
  assert err.count('\n') == 1
  assert not (tmp_path / 'eval.json').exists()
  if command[0] == 'sweep':
    assert len(read_records(str(tmp_path / 'runs.jsonl'))) == 2  # the runs are kept


def test_a_policy_that_drives_one_episode_of_several_passes(policy_module, capsys):
  status, out, err = _run(capsys, 'eval', 'hold', '--set', 'time_limit=0.1', '--episodes', '3',
                          '--policy', f'{policy_module}:first_episode_only')
  assert (status, err) == (0, '')
  assert 'success rate 33% (1 of 3), 2 with an error' in out


def test_render_and_plot_refuse_an_out_that_holds_anything_before_any_work(
    capsys, tmp_path, monkeypatch):
  from cx4_suite import plots  # pylint: disable=import-outside-toplevel
  from cx4_suite import render  # pylint: disable=import-outside-toplevel
  out = tmp_path / 'picture.png'
  out.write_bytes(b'a picture to keep')
  monkeypatch.setattr(render, 'render_episode', _no_work)
  monkeypatch.setattr(plots, 'sweep_figure', _no_work)
  (tmp_path / 'runs.jsonl').write_text('')
  for command in (['render', 'track'], ['plot', str(tmp_path / 'runs.jsonl'), '--x', 'kp',
                                        '--y', 'success']):
    status, stdout, err = _run(capsys, *command, '--out', str(out))
    assert (status, stdout) == (1, '')
    assert err == (f'cx4-suite: error: --out {out} is not empty: choose a new file (nothing is'
                   ' overwritten)\n')
  assert out.read_bytes() == b'a picture to keep'


def test_render_writes_an_existing_empty_out_and_a_refused_render_leaves_none(
    capsys, tmp_path):
  empty = tmp_path / 'frame.png'
  empty.write_bytes(b'')
  status, out, err = _run(capsys, 'render', 'track', '--width', '64', '--height', '48',
                          '--out', str(empty))
  assert (status, out) == (0, f'written to {empty}\n') and 'error' not in err
  assert empty.read_bytes().startswith(b'\x89PNG')
  refused = tmp_path / 'episode.avi'
  status, _, err = _run(capsys, 'render', 'track', '--out', str(refused))
  assert status == 1 and '.avi' in err
  assert not refused.exists()


def _no_work(*args, **kwargs):
  raise AssertionError(f'work was done: {args} {kwargs}')


CLI_PROPERTY = hypothesis.settings(max_examples=120, deadline=None, derandomize=True,
                                   database=None,
                                   suppress_health_check=list(hypothesis.HealthCheck))
TASKS = (('track', 'move', 'hold', 'reach'), ('pick', ''))  # (usual, rare), as below
KEYS = (('kp', 'v_max', 'profile', 'scene', 'a_max'), ('random', 'speed', '', '1x'))
VALUES = (('800', '1600.0', "'trapezoid'", 'scurve', '0.1', '[set_joint_damping(2.0)]', '[]'),
          ('-1', '1e400', '9' * 400, '10**400', 'nan', '[set_gravity(0)]',
           "[set_object_mass(**{'mass': 0.05})]", '[set_object_mass(mass)]', '[', '(1,', 'None',
           'True', '', "{'a': 1}", '()', "__import__('os').getcwd()", '"a,b"'))
POLICIES = ((None, 'expert', 'cli_policy:hold'),
            ('sys:exit', 'builtins:print', 'json', 'json:nothing', 'nowhere:x',
             'cli_policy:wrong_shape', 'cli_policy:exits', ':'))
OUTS = ((None, 'new.out', 'empty.out', 'link.out'),
        ('full.out', '/dev/null', '/dev/zero', '/dev/full', '.', 'missing/x.out', 'runs.jsonl'))
NUMBERS = ((None, '1', '2'), ('0', '-1', 'x', '', '4294967296', '1e3'))
UNEXPECTED = re.compile(r'cx4-suite: error: ([A-Z]\w*(Error|Exception|Exit)\b|\[Errno \d+\][^:]*$)')


def _usually(choices, odds=3):
  """Draws from choices[0] `odds` times as often as from choices[1]."""
  usual, rare = choices
  return st.sampled_from(list(usual) * odds + list(rare))


@st.composite
def command_lines(draw):
  """Draws a command line: a subcommand, mostly a task, and options mostly well formed."""
  command = draw(_usually((('eval', 'sweep', 'plot'), ('list', 'bogus'))))
  argv = [command]
  if command in ('eval', 'sweep'):
    argv.append(draw(_usually(TASKS)))
    option = '--set' if command == 'eval' else '--grid'
    for _ in range(draw(st.integers(0, 2))):
      values = draw(st.lists(st.one_of(_usually(VALUES), st.text(max_size=5)),
                             min_size=1, max_size=1 if command == 'eval' else 2))
      argv += [option, f'{draw(_usually(KEYS))}={",".join(values)}']
    out = ('new.jsonl', 'link.out') if command == 'sweep' else OUTS[0]
    for flag, choices in (('--episodes', NUMBERS), ('--seed', NUMBERS),
                          ('--policy', POLICIES), ('--out', (out, OUTS[1]))):
      value = draw(_usually(choices))
      if value is not None:
        argv += [flag, value]
    if command == 'sweep' and draw(st.booleans()):
      argv.append('--resume')
  elif command == 'plot':
    argv += [draw(_usually((('runs.jsonl',), ('full.out', 'missing.jsonl', '/dev/zero', '.')))),
             '--x', draw(_usually((('kp', 'seed', 'policy'), ('scene', 'speed')))),
             '--y', draw(_usually((('max_tracking_error', 'success'), ('nope',)))),
             '--out', draw(_usually((('plot.png', 'plot.svg'), ('plot.jpg', 'full.out',
                                                               'missing/p.png'))))]
  return argv + draw(_usually((([],), (['--bogus'], ['extra'], ['-x'], ['--set'])), odds=20))


def _one_step_episode(env, policy=None):
  """Stands in for `evaluation.run_episode`: the policy is checked and acts once, so the
  command's own paths run without a whole episode's physics."""
  episode = episodes.steps(env, policy)
  try:
    next(episode)
    next(episode)
  except evaluation.EPISODE_FAILURES as failure:
    return evaluation.EpisodeResult(False, {'success': False}, 0, 0.0, 0.0,
                                    error=f'{type(failure).__name__}: {failure}')
  return evaluation.EpisodeResult(True, {'success': True, 'max_tracking_error': 0.001}, 1,
                                  env.control_timestep(), 0.0)


def _files_for_the_command_line(folder):
  """Makes the files the drawn command lines name in `folder`."""
  with open(os.path.join(folder, 'full.out'), 'w', encoding='utf-8') as full:
    full.write('something to keep\n')
  open(os.path.join(folder, 'empty.out'), 'w', encoding='utf-8').close()
  os.symlink(os.path.join(folder, 'made later'), os.path.join(folder, 'link.out'))
  with open(os.path.join(folder, 'runs.jsonl'), 'w', encoding='utf-8') as runs:
    for kp in (800, 1600):
      runs.write(json.dumps({'task': 'track', 'params': {'kp': kp}, 'seed': 0, 'policy': None,
                             'metrics': {'success': True, 'max_tracking_error': kp / 1e6},
                             'wall_time': 0.1, 'error': None}) + '\n')


@pytest.mark.slow
@CLI_PROPERTY
@hypothesis.given(argv=command_lines())
def test_property_a_command_line_succeeds_or_prints_one_error_line(
    argv, policy_module, threads_for_workers, capsys, monkeypatch):
  del policy_module, threads_for_workers  # used for their effects
  monkeypatch.setattr(evaluation, 'run_episode', _one_step_episode)
  with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
    patch.chdir(folder)
    _files_for_the_command_line(folder)
    status, _, err = _run(capsys, *argv)
    assert open('full.out', encoding='utf-8').read() == 'something to keep\n'
  assert 'Traceback' not in err
  if status == 0:
    assert err == ''
    return
  assert status in (cli.EXIT_ERROR, cli.EXIT_USAGE), (status, err)
  assert err.count('\n') == 1 and err.endswith('\n'), err
  assert re.match(r'cx4-suite( [a-z]+)?: error: ', err), err
  assert not UNEXPECTED.match(err), err


def test_eval_out_through_a_link_to_a_file_not_yet_made_writes_the_file(capsys, tmp_path):
  link, target = tmp_path / 'eval.json', tmp_path / 'results' / 'eval.json'
  target.parent.mkdir()
  link.symlink_to(target)
  status, out, _ = _run(capsys, 'eval', 'track', '--out', str(link))
  assert status == 0 and f'results written to {link}' in out
  assert link.is_symlink() and json.loads(target.read_text())['task'] == 'track'
  refused = tmp_path / 'refused.json'
  refused.symlink_to(tmp_path / 'results' / 'refused.json')
  assert _run(capsys, 'eval', 'track', '--set', 'kp=-1', '--out', str(refused))[0] == 1
  assert refused.is_symlink() and not (tmp_path / 'results' / 'refused.json').exists()
