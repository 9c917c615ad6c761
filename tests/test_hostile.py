"""A hostile user's inputs: each is refused by the package, naming what was typed, or works.

One test per item of the issue, named after it, in its three parts: types and
names, tasks that cannot be won, and copies.
"""

import copy
import pickle
import re
import sys
import textwrap

import numpy as np
import pytest

from cx4_suite import cli
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import failures
from cx4_suite import ik
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import suite
from cx4_suite.sweeps import local_executor
from cx4_suite.sweeps import plan
from cx4_suite.sweeps import sweep
from cx4_suite.tasks import checks
import conftest  # pylint: disable=wrong-import-order

FAST = conftest.FAST_PICK_PLACE  # a 111-step scripted pick_place that succeeds
OUT_OF_REACH_XY = (0.0, 0.15)  # m, 0.48 m from the base axis: outside the top-down workspace
STEPS = 200  # control steps each copy is compared over
COPY_AT = 60  # the control step a mid-episode copy is taken at: the object is being grasped
TIMEOUT_STEPS = 10  # control steps of an episode cut short


def _load(task, environment_kwargs=None, **task_kwargs):
  return suite.load('cx4', task, task_kwargs=task_kwargs, environment_kwargs=environment_kwargs)


def _refusal(error, task, environment_kwargs=None, **task_kwargs):
  """Returns the error of type `error` that loading the task raises."""
  with pytest.raises(error) as caught:
    _load(task, environment_kwargs, **task_kwargs)
  return caught.value


# Types and names.


@pytest.mark.parametrize('name, value', [
    ('goal', ['0.18', '0', '0']), ('goal', np.array([0.18, 0.0, 0.0]) + 0j),
    ('goal', [0.18, 0.0, 1j]), ('object_xy', (True, False)), ('object_xy', np.array([1, 0], bool)),
    ('object_xy', np.array(['0.18', '0.3'])), ('object_xy', '0.18, 0.3')])
def test_vectors_refuse_strings_bools_and_complex_numbers(name, value):
  error = _refusal(errors.InvalidParameterError, 'pick_place', **{name: value})
  size = 3 if name == 'goal' else 2
  assert str(error).startswith(f'{name} must be {size} finite real numbers, got ')
  assert error.parameter == name


@pytest.mark.parametrize('task, name, value, shown', [
    ('track', 'kp', 10**400, 'an integer of 401 digits'),
    ('track', 'kp', 2**1100, 'an integer of 332 digits'),
    ('hold', 'kp', -10**5000, 'an integer of 5001 digits'),  # too long even for repr
    ('pick_place', 'object_xy', (10**400, 0), '(an integer of 401 digits, 0)'),
    ('pick_place', 'goal', [0.18, 0.3, 2**1024], '[0.18, 0.3, an integer of 309 digits]')],
    ids=['10**400', '2**1100', '-10**5000', 'xy 10**400', 'goal 2**1024'])
def test_a_number_too_large_for_a_float_is_refused_naming_the_parameter(task, name, value,
                                                                        shown):
  error = _refusal(errors.InvalidParameterError, task, **{name: value})
  assert error.parameter == name
  assert str(error).startswith(f'{name} must be ') and str(error).endswith(f', got {shown}')


def test_a_composer_refuses_a_number_too_large_for_a_float_naming_its_argument():
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^set_object_mass mass must be a finite number in \[0.001, 5\], got'
                           ' an integer of 401 digits$'):
    composers.set_object_mass(10**400)
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^add_obstacle half_size must be 3 finite real numbers, got'
                           r' \(0.01, 0.01, an integer of 401 digits\)$'):
    composers.add_obstacle('post', (0.01, 0.01, 10**400), (0.1, 0.1, 0.1))


def test_the_cli_refuses_a_400_digit_kp_in_one_line(capsys):
  status, out, err = _cli(capsys, 'eval', 'track', '--set', f'kp={10**400}')
  assert (status, out) == (cli.EXIT_ERROR, '')
  assert err == ('cx4-suite: error: kp must be a finite number in (0, 50000], got an integer'
                 ' of 401 digits\n')


def test_vectors_take_numpy_reals():
  env = _load('pick_place', object_xy=np.array([0.18, 0.3], np.float32),
              goal=[np.float64(0.18), np.int64(0), 0])
  np.testing.assert_allclose(env.physics.goal_position(), [0.18, 0.0, 0.0])


@pytest.mark.parametrize('action', ['joint', 'ee_delta'])
def test_actions_refuse_strings_bools_and_complex_numbers(action):
  env = _load('hold', action=action, time_limit=1.0)
  env.reset()
  size = env.action_spec().shape[0]
  for bad in (np.array(['0.1'] * size), np.zeros(size) + 5j, np.zeros(size, bool), ['0.1'] * size,
              [True] * size, [0.0] * (size - 1) + [1j]):
    with pytest.raises(errors.InvalidActionError, match=f'^action must be {size} real numbers'):
      env.step(bad)
  for good in (np.zeros(size), np.zeros(size, np.float32), np.zeros(size, np.int64), [0] * size):
    env.step(good)


@pytest.mark.parametrize('task, name', [('pick_place', 'randomize'),
                                        ('pick_place', 'terminate_on_success'),
                                        ('reach', 'terminate_on_success')])
@pytest.mark.parametrize('value', [1.0, 1, 0, 'yes', np.float64(1.0), None])
def test_randomize_and_other_flags_are_true_or_false_not_numbers(task, name, value):
  error = _refusal(errors.InvalidParameterError, task, **{name: value})
  assert str(error) == f'{name} must be True or False, got {value!r}'


def test_a_numpy_bool_is_a_bool():
  env = _load('pick_place', randomize=np.bool_(True), random=0)
  assert env.task.randomize is True


@pytest.mark.slow
@pytest.mark.parametrize('task', sorted(suite.SUITE.tagged('scripted').keys()))
def test_a_scripted_task_refuses_any_action_but_an_empty_one(task):
  env = _load(task)
  env.reset()
  env.step(np.zeros(0))
  time = env.physics.data.time
  for garbage in ('garbage', None, np.zeros(1), [0.0], {}, np.zeros(0, str)):
    with pytest.raises(errors.InvalidActionError, match='^action must'):
      env.step(garbage)
  assert env.physics.data.time == time  # a refused action takes no step
  env.step([])


@pytest.mark.parametrize('kwargs, start', [
    ({'object_half': -0.01}, 'object_half must be a finite number in [0.005, 0.05], got -0.01'),
    ({'finger_travel': 0.5}, 'finger_travel must be a finite number in (0, 0.03], got 0.5'),
    ({'object_xy': (2.0, 0.3)}, 'object_xy must lie within [-1.5, 1.5], [-1.5, 1.5] per entry'),
    ({'goal': (0.18, 0.0, -0.1)}, 'goal must lie within [-1.5, 1.5], [-1.5, 1.5], [0, 1]'),
    ({'kp': 0}, 'kp must be a finite number in (0, 50000], got 0'),
    ({'finger_kp': -1.0}, 'finger_kp must be a finite number in (0, 5000], got -1.0'),
    ({'friction': 9}, 'friction must be a finite number in (0, 5], got 9')])
def test_errors_name_the_parameter_not_an_internal_description(kwargs, start):
  error = _refusal(errors.InvalidParameterError, 'pick_place', **kwargs)
  assert str(error).startswith(start)
  assert error.parameter == next(iter(kwargs))
  for internal in composers.available() + ['half_size', 'max_opening', 'xyz']:
    assert internal not in str(error)


@pytest.mark.slow
@pytest.mark.parametrize('kwargs, name', [
    ({'object_xy': OUT_OF_REACH_XY}, 'object_xy'),
    ({'goal': (*OUT_OF_REACH_XY, 0.0)}, 'goal'),
    ({'scene': [composers.place_object(OUT_OF_REACH_XY)]},
     'scene[0] (PlaceObject(xy=(0.0, 0.15)))')])
def test_an_unreachable_object_xy_or_goal_names_it_and_the_region_the_arm_reaches(kwargs, name):
  error = _refusal(errors.UnreachableTargetError, 'pick_place', **kwargs)
  assert str(error).startswith(f'{name}: the ')
  assert str(error).endswith(f'the arm reaches {model.workspace_text()}')


@pytest.mark.slow
@pytest.mark.parametrize('task, value, bound', [
    ('pick_place', -0.02, 'at least 0.0086'), ('pick_place', 0.0, 'at least 0.0086'),
    ('pick_place_friction', 0.1, 'at most 0.0359')])
def test_a_grasp_height_the_gripper_cannot_grasp_at_names_it_and_the_heights_that_work(
    task, value, bound):
  error = _refusal(errors.InvalidParameterError, task, grasp_height=value)
  assert str(error).startswith(f'grasp_height = {value:g} m ')
  assert str(error).endswith(f': grasp_height must be {bound} m')
  assert error.parameter == 'grasp_height'
  _load(task, grasp_height=float(bound.split()[-1]))


def test_a_tiny_object_half_is_refused_by_the_package_not_by_the_mujoco_compiler():
  error = _refusal(errors.InvalidParameterError, 'pick_place', object_half=1e-4)
  assert str(error) == 'object_half must be a finite number in [0.005, 0.05], got 0.0001'
  with pytest.raises(errors.InvalidParameterError, match=r'^resize_object half_size must be'):
    composers.resize_object(1e-4)
  with pytest.raises(errors.InvalidParameterError, match=r'^scene\[0\]: resize_object half_size'):
    _load('pick_place', scene=[{'composer': 'resize_object', 'half_size': 1e-4}])
  assert _load('pick_place', object_half=composers.MIN_OBJECT_HALF).physics.object_half_size() == (
      composers.MIN_OBJECT_HALF)


@pytest.mark.slow
@pytest.mark.parametrize('task', ['pick_place', 'move', 'hold'])
@pytest.mark.parametrize('environment_kwargs, error, message', [
    ({'foo': 1}, errors.UnknownParameterError,
     "environment_kwargs has no setting 'foo'; valid settings: flat_observation, legacy_step"),
    ({'time_limit': 3}, errors.InvalidParameterError,
     "environment_kwargs cannot set 'time_limit' (3): pass it as a task parameter"),
    ({'control_timestep': 0.003}, errors.InvalidParameterError,
     "environment_kwargs cannot set 'control_timestep' (0.003): the cx4 tasks act every 0.02 s"),
    ({'n_sub_steps': 3}, errors.InvalidParameterError,
     "environment_kwargs cannot set 'n_sub_steps' (3)"),
    ([('flat_observation', True)], errors.InvalidParameterError,
     'environment_kwargs must be a dict (of flat_observation, legacy_step)'),
    ({'flat_observation': 1}, errors.InvalidParameterError,
     "environment_kwargs['flat_observation'] must be True or False, got 1")])
def test_environment_kwargs_are_checked_by_the_package(task, environment_kwargs, error, message):
  assert str(_refusal(error, task, environment_kwargs)).startswith(message)


@pytest.mark.parametrize('task_name', [['pick_place'], ('pick_place',), None, 3])
def test_a_task_name_that_is_not_a_string_is_refused(task_name):
  with pytest.raises(errors.UnknownNameError,
                     match=f"^task {re.escape(repr(task_name))} does not exist in domain 'cx4'"):
    suite.load('cx4', task_name)


@pytest.mark.parametrize('task_kwargs', ['v_max=0.1', [('v_max', 0.1)], 0.1])
def test_task_kwargs_that_are_not_a_dict_are_refused(task_kwargs):
  with pytest.raises(errors.InvalidParameterError, match="^task_kwargs must be None or a dict of keyword arguments"):
    suite.load('cx4', 'pick_place', task_kwargs=task_kwargs)


@pytest.mark.parametrize('value', [1, 1.0, 'yes', None])
def test_visualize_reward_is_true_or_false_not_a_number(value):
  message = f'visualize_reward must be True or False, got {value!r}'
  with pytest.raises(errors.InvalidParameterError, match=f'^{re.escape(message)}$'):
    suite.load('cx4', 'hold', visualize_reward=value)
  assert suite.load('cx4', 'hold', visualize_reward=np.bool_(True)).task.visualize_reward is True


class _NoRuns:
  """An executor that fails the test if anything is run on it."""

  def map(self, *args, **kwargs):
    raise AssertionError(f'a run started: {args} {kwargs}')

  submit = map


@pytest.mark.parametrize('where', ['missing folder', 'sysfs', 'procfs'])
def test_a_sweep_out_in_a_missing_folder_or_on_a_read_only_filesystem_is_refused(where, tmp_path):
  out = {'missing folder': tmp_path / 'missing' / 'runs.jsonl', 'sysfs': '/sys/runs.jsonl',
         'procfs': '/proc/1/runs.jsonl'}[where]  # read-only for root too
  reason = {'missing folder': r'\(No such file or directory\)',
            'sysfs': 'is on a file system that keeps nothing written to it',
            'procfs': r'\(/proc/1 is not writable\)'}[where]
  with pytest.raises(errors.InvalidParameterError, match=re.escape(f'out {out}') + '.*'
                     + reason):
    sweep('track', {'kp': [800.0]}, executor=_NoRuns(), out=out)
  assert not (tmp_path / 'missing').exists()


def _hold_still(time_step):
  del time_step
  return conftest.HOME_ACTION


@pytest.mark.slow
def test_numpy_integers_are_accepted_wherever_an_int_is():
  targets = set()
  for seed in (3, np.int64(3), np.uint32(3), np.int8(3)):
    env = _load('reach', random=seed)
    env.reset()
    targets.add(tuple(env.task.target))
  assert len(targets) == 1
  with pytest.raises(errors.InvalidParameterError, match=r'^random must be None, an integer'):
    _load('reach', random=np.int64(-1))
  with pytest.raises(errors.InvalidParameterError, match=r'^random must be None, an integer'):
    _load('reach', random=np.bool_(True))
  kwargs = {'time_limit': 0.1}
  numpy_results = evaluation.evaluate('hold', kwargs, episodes=np.int64(2), seed=np.int64(5),
                                      policy=_hold_still)
  plain_results = evaluation.evaluate('hold', kwargs, episodes=2, seed=5, policy=_hold_still)
  assert [r.metrics for r in numpy_results] == [r.metrics for r in plain_results]
  runs = plan('hold', {'time_limit': [0.1]}, episodes=np.int64(2), seed=np.int64(7),
              policy=_hold_still)
  assert [run.seed for run in runs] == [7, 8] and all(type(run.seed) is int for run in runs)
  assert composers.set_grasp_contacts(1.0, 0.01, np.int64(4)).condim == 4
  local_executor(np.int64(1)).shutdown()


def _cli(capsys, *argv):
  status = cli.main(list(argv))
  out, err = capsys.readouterr()
  return status, out, err


@pytest.mark.parametrize('argv, message', [
    (['eval', 'pick_place', '--set', 'object_half=1e-4'],
     'object_half must be a finite number in [0.005, 0.05], got 0.0001'),
    (['eval', 'pick_place', '--set', "environment_kwargs={'foo':1}"],
     "environment_kwargs has no setting 'foo'; valid settings: flat_observation, legacy_step"),
    (['sweep', 'track', '--grid', 'kp=800', '--scheduler', 'nonsense', '--out', 'runs.jsonl'],
     "'nonsense'")])
def test_the_cli_prints_one_line_not_a_traceback_for_what_a_user_typed(argv, message, capsys,
                                                                       tmp_path, monkeypatch):
  monkeypatch.chdir(tmp_path)
  status, out, err = _cli(capsys, *argv)
  assert (status, out) == (cli.EXIT_ERROR, '')
  assert err.startswith('cx4-suite: error: ') and err.count('\n') == 1 and message in err
  assert not (tmp_path / 'runs.jsonl').exists()


BROKEN_POLICY = textwrap.dedent('''
    def broken(time_step):
      raise RuntimeError('the policy broke')
''')


@pytest.fixture
def broken_policy(tmp_path, monkeypatch):
  (tmp_path / 'hostile_policy.py').write_text(BROKEN_POLICY)
  monkeypatch.syspath_prepend(str(tmp_path))
  monkeypatch.delitem(sys.modules, 'hostile_policy', raising=False)  # another test's
  monkeypatch.setenv('PYTHONPATH', str(tmp_path))  # for a sweep's workers
  monkeypatch.chdir(tmp_path)
  return 'hostile_policy:broken'


@pytest.mark.slow
@pytest.mark.parametrize('command', [
    ['eval', 'hold', '--set', 'time_limit=0.1'],
    ['sweep', 'hold', '--grid', 'time_limit=0.1', '--workers', '1', '--out', 'runs.jsonl']])
def test_the_cli_reports_a_policy_that_raises_in_one_line(command, broken_policy, capsys):
  status, out, err = _cli(capsys, *command, '--policy', broken_policy)
  assert status == cli.EXIT_ERROR and 'Traceback' not in out + err
  assert err == (f'cx4-suite: error: policy {broken_policy} raised RuntimeError: the policy broke'
                 ' (at its first call)\n')


def test_the_cli_reports_any_other_failure_in_one_line(capsys, monkeypatch):
  def fail(*args, **kwargs):
    raise KeyError('somewhere')
  monkeypatch.setattr(evaluation, 'evaluate', fail)
  status, _, err = _cli(capsys, 'eval', 'track')
  assert status == cli.EXIT_ERROR
  assert err == "cx4-suite: error: KeyError: 'somewhere'\n"


# Tasks that cannot be won.


def test_a_weld_grasp_of_a_cube_the_open_fingers_cannot_pass_around_is_refused():
  error = _refusal(errors.InfeasibleGraspError, 'pick_place', object_half=0.025,
                   finger_travel=0.001)
  assert str(error).startswith('object_half = 0.025 m with finger_travel = 0.001 m: weld grasp:'
                               ' object too wide to pass between the open fingers')
  assert str(error).endswith('; finger_travel must be at least 0.0061 m (at most 0.03), or'
                             ' object_half must be at most 0.0199 m')
  _load('pick_place', object_half=0.025, finger_travel=0.0061)
  _load('pick_place', object_half=0.0199, finger_travel=0.001)


_ADVICE = re.compile(r'(object_half|finger_travel) (?:must be )?at (?:least|most) ([0-9.]+) m')


@pytest.mark.slow
@pytest.mark.parametrize('grasp, half, travel', [
    ('weld', 0.025, 0.001), ('weld', 0.0203, 0.001), ('weld', 0.045, 0.012), ('weld', 0.05, 0.03),
    ('friction', 0.01, 0.012), ('friction', 0.02, 0.012), ('friction', 0.0315, 0.012),
    ('friction', 0.03, 0.004), ('friction', 0.01, 0.001), ('friction', 0.05, 0.03)])
def test_every_refused_grasp_names_sizes_that_the_gripper_can_grasp(grasp, half, travel):
  def grasp_check(object_half, finger_travel):
    physics = physics_lib.build_physics([composers.resize_object(object_half),
                                         composers.limit_finger_travel(finger_travel)])
    checks.check_grasp(physics, grasp, checks.Origins())

  with pytest.raises(errors.InfeasibleGraspError) as caught:
    grasp_check(half, travel)
  options = str(caught.value).partition(' margin required 2.0 mm; ')[2].split(', or ')
  assert options
  for option in options:
    values = {'object_half': half, 'finger_travel': travel}
    values.update((name, float(value)) for name, value in _ADVICE.findall(option))
    assert values != {'object_half': half, 'finger_travel': travel}, option
    grasp_check(**values)


@pytest.mark.parametrize('object_half, finger_travel, grasp_height', [
    (composers.MIN_OBJECT_HALF, 0.012, 0.015), (0.0075, 0.012, 0.015), (0.035, 0.02, 0.015),
    (0.049, 0.03, 0.025)])
def test_an_object_set_down_on_the_goal_succeeds_for_every_size_the_task_accepts(
    object_half, finger_travel, grasp_height):
  env = _load('pick_place', controller='agent', terminate_on_success=False, time_limit=2.0,
              object_half=object_half, finger_travel=finger_travel, grasp_height=grasp_height)
  env.reset()
  physics, task = env.physics, env.task
  physics.set_object_pose(task.desired_position(physics), 0.3)
  physics.forward()
  assert task.success(physics) and task.failure_reason(physics) == ''
  hold_open = conftest.home_action(physics.model)
  hold_open[6] = 1.0
  for _ in range(50):  # the object settles into its soft contact with the floor
    env.step(hold_open)
  assert task.success(physics) and task.failure_reason(physics) == ''


def test_a_grasp_height_below_the_floor_is_refused_at_load():
  error = _refusal(errors.InvalidParameterError, 'pick_place', grasp_height=-0.02)
  assert str(error) == ('grasp_height = -0.02 m puts the finger tips at z = -0.0275 m, less'
                        ' than 1 mm above the floor: grasp_height must be at least 0.0086 m')
  _load('pick_place', grasp_height=0.0086)


@pytest.mark.parametrize('task, kwargs, start', [
    ('pick_place', {'goal': (0.18, 0.0, 0.1)},
     'goal = [0.18, 0.0, 0.1] m: the goal must lie on the floor (z = 0 m)'),
    ('pick_place', {'scene': [composers.place_goal((0.18, 0.0, 0.1))]},
     'scene[0] (PlaceGoal(xyz=(0.18, 0.0, 0.1))) = [0.18, 0.0, 0.1] m: the goal must lie on'),
    ('stack', {'scene': [composers.place_goal((0.18, 0.0, 0.2))]},
     'scene[0] (PlaceGoal(xyz=(0.18, 0.0, 0.2))) = [0.18, 0.0, 0.2] m: the goal must lie on the'
     ' top of base_cube (z = 0.025 m)')])
def test_a_goal_in_the_air_is_refused_at_load(task, kwargs, start):
  assert str(_refusal(errors.InvalidParameterError, task, **kwargs)).startswith(start)


@pytest.mark.parametrize('kwargs', [
    {'v_max': 0.01, 'time_limit': 1}, {'settle_time': 60, 'time_limit': 5},
    {'randomize': True, 'time_limit': 10}, {'dwell': 10.0}])
def test_a_plan_longer_than_the_time_limit_is_refused_naming_the_time_that_works(kwargs):
  error = _refusal(errors.InvalidParameterError, 'pick_place', **kwargs)
  assert error.parameter == 'time_limit'
  needed = float(re.search(r'time_limit must be at least ([0-9.]+) s$', str(error)).group(1))
  _load('pick_place', **{**kwargs, 'time_limit': needed})


@pytest.mark.parametrize('kwargs', [{'profile': 'step'}, {'lift_height': 1e-6},
                                    {'lift_height': 0.002, 'v_max': 2.0, 'a_max': 50.0}])
@pytest.mark.parametrize('task', ['pick_place', 'pick_place_friction'])
def test_a_lift_that_ends_before_the_tool_can_rise_is_refused_at_load(task, kwargs):
  error = _refusal(errors.InvalidParameterError, task, **kwargs)
  if 'profile' in kwargs:
    assert str(error).startswith("profile = 'step' ends every motion in one control step")
    assert str(error).endswith("profile must be one of 'linear', 'trapezoid', 'quintic',"
                               " 'smoothstep', 'scurve'")
    return
  assert error.parameter == 'lift_height'
  needed = float(re.search(r'lift_height must be at least ([0-9.]+) m$', str(error)).group(1))
  _load(task, **{**kwargs, 'lift_height': needed})


def test_a_stack_with_a_step_profile_is_refused_at_load():
  error = _refusal(errors.InvalidParameterError, 'stack', profile='step')
  assert error.parameter == 'profile'


def _agent(task, **kwargs):
  return _load(task, time_limit=0.5, random=0, **kwargs)


@pytest.mark.parametrize('make, policy', [
    (lambda: _agent('pick_place', controller='agent'), lambda time_step: np.zeros(7)),
    (lambda: _agent('pick_place_friction', controller='agent', action='ee_delta'),
     lambda time_step: np.zeros(5)),
    (lambda: _agent('reach'), lambda time_step: np.zeros(7)),
    (lambda: _agent('hold'), lambda time_step: -np.ones(7)),
    (lambda: _load('track', kp=20.0), None),
    (lambda: _load('pick_place', scene=[composers.set_arm_force_limits(0.5)], **FAST), None)],
    ids=['pick_place agent', 'pick_place_friction agent ee_delta', 'reach', 'hold',
         'track soft servos', 'pick_place weak servos'])
def test_an_episode_that_times_out_or_fails_says_why_in_a_documented_kind(make, policy):
  env = make()
  result = evaluation.run_episode(env, policy)
  assert result.error is None and not result.success
  reason = env.task.failure_reason(env.physics)
  assert reason.partition(':')[0] in failures.KINDS, reason
  assert reason.partition(':')[2].strip()


def test_a_scripted_episode_cut_short_is_a_timeout_in_its_state():
  env = _load('pick_place')
  env.reset()
  for _ in range(TIMEOUT_STEPS):
    env.step(np.zeros(0))
  assert env.task.failure_reason(env.physics) == 'timeout: in APPROACH at 0.20 s'


@pytest.mark.parametrize('task', ['move', 'track', 'pick_place'])
@pytest.mark.parametrize('name, value, bounds', [
    ('v_max', 1e-6, '[0.01, 2]'), ('v_max', 1e-4, '[0.01, 2]'), ('a_max', 0.049, '[0.05, 50]'),
    ('j_max', 0.49, '[0.5, 5000]')])
def test_speeds_and_accelerations_below_their_lower_bounds_are_refused(task, name, value, bounds):
  error = _refusal(errors.InvalidParameterError, task, **{name: value})
  assert str(error) == f'{name} must be a finite number in {bounds}, got {value!r}'


@pytest.mark.parametrize('profile', ['step', 'linear', 'trapezoid', 'quintic', 'smoothstep',
                                     'scurve'])
def test_a_move_at_its_lowest_limits_lasts_less_than_a_minute(profile):
  env = _load('move', profile=profile, v_max=0.01, a_max=0.05, j_max=0.5)
  assert env.task.time_limit() < 60.0  # s; v_max = 1e-6 once gave 14.6 million steps


@pytest.mark.parametrize('task, name, value, start', [
    ('pick_place', 'time_limit', 1e-9, 'time_limit must be a finite number in [0.02, 600]'),
    ('hold', 'time_limit', 1e-9, 'time_limit must be a finite number in [0.02, 600]'),
    ('reach', 'time_limit', 0.03, 'time_limit must be a whole number of 0.02 s control steps'
                                  ' (for example 0.02 or 0.04)'),
    ('pick_place', 'grip_time', 1e-9, 'grip_time must be a finite number in [0.02, 10]'),
    ('pick_place', 'settle_time', 0.005, 'settle_time must be a whole number of 0.02 s control'
                                         ' steps (for example 0 or 0.02)'),
    ('stack', 'settle_time', 0.005, 'settle_time must be a whole number of 0.02 s control steps'),
    ('pick_place', 'dwell', 0.005, 'dwell must be a whole number of 0.02 s control steps')])
def test_durations_shorter_than_a_control_step_are_refused_not_rounded(task, name, value, start):
  error = _refusal(errors.InvalidParameterError, task, **{name: value})
  assert str(error).startswith(start) and error.parameter == name


# Copies.


class _Policy:
  """The task's expert, or a seeded random action for a task without one (an empty one for a
  scripted task); copied with its environment, a copy acts as the original would."""

  def __init__(self, env):
    self._spec = env.action_spec()
    self._random = np.random.RandomState(0)
    try:
      self._expert = env.task.expert_policy(env.physics)
    except errors.UnknownNameError:
      self._expert = None

  def __call__(self, time_step):
    if self._expert is not None:
      return self._expert(time_step)
    return self._random.uniform(self._spec.minimum, self._spec.maximum) * 0.001


def _trace(env, policy, time_step, steps):
  """Returns the qpos and reward of up to `steps` control steps from `time_step`, and the last."""
  trace = []
  for _ in range(steps):
    if time_step.last():
      break
    time_step = env.step(policy(time_step))
    trace += [env.physics.data.qpos.copy(), [time_step.reward]]
  return np.concatenate(trace), time_step


COPIED = {'deepcopy': copy.deepcopy, 'pickle': lambda value: pickle.loads(pickle.dumps(value))}
ENVIRONMENTS = [  # (task, task kwargs, environment kwargs): every task, action mode and stepping
    ('pick_place', FAST, None), ('pick_place', FAST, {'legacy_step': False}),
    ('pick_place', {**FAST, 'randomize': True}, {'flat_observation': True}),
    ('pick_place_friction', {}, None), ('stack', {}, None), ('move', {}, None),
    ('move_step', {}, {'legacy_step': False}), ('track', {}, None),
    ('hold', {'action': 'joint'}, None), ('hold', {'action': 'ee_delta'}, {'legacy_step': False}),
    ('reach', {'action': 'joint', 'terminate_on_success': False}, None),
    ('reach', {'action': 'ee_delta', 'terminate_on_success': False}, None),
    ('pick_place', {'controller': 'agent', 'action': 'joint'}, None),
    ('pick_place', {'controller': 'agent', 'action': 'ee_delta'}, {'legacy_step': False}),
    ('pick_place_friction', {'controller': 'agent', 'action': 'ee_delta'}, None),
    ('stack', {'controller': 'agent', 'action': 'joint'}, None)]


@pytest.mark.slow
@pytest.mark.parametrize('task, kwargs, environment_kwargs', ENVIRONMENTS)
def test_every_environment_survives_deepcopy_and_pickle_and_runs_the_same_episode(
    task, kwargs, environment_kwargs):
  env = _load(task, environment_kwargs, random=3, **kwargs)
  policy = _Policy(env)
  fresh = {name: copied((env, policy)) for name, copied in COPIED.items()}
  original, _ = _trace(env, policy, env.reset(), STEPS)
  for name, (copied_env, copied_policy) in fresh.items():
    np.testing.assert_array_equal(_trace(copied_env, copied_policy, copied_env.reset(), STEPS)[0],
                                  original, err_msg=f'a fresh {name}')

  env = _load(task, environment_kwargs, random=3, **kwargs)
  policy = _Policy(env)
  _, time_step = _trace(env, policy, env.reset(), COPY_AT)
  mid = {name: copied((env, policy, time_step)) for name, copied in COPIED.items()}
  rest, _ = _trace(env, policy, time_step, STEPS - COPY_AT)
  for name, (copied_env, copied_policy, copied_step) in mid.items():
    np.testing.assert_array_equal(
        _trace(copied_env, copied_policy, copied_step, STEPS - COPY_AT)[0], rest,
        err_msg=f'a {name} taken mid-episode')


@pytest.mark.parametrize('copied', list(COPIED.values()), ids=list(COPIED))
def test_a_copied_ik_solver_keeps_its_state_and_solves_as_the_original(copied, base_physics):
  tracker = ik.TrackingSolver(ik.arm_solver(base_physics))
  tracker.reset(base_physics.home_arm_pose())
  start = model.workspace_point(0.33, 0.0, 0.08)
  targets = [start + [0.002 * step, 0.001 * step, 0.0] for step in range(20)]
  for target in targets[:10]:
    tracker.solve(target, model.TOP_DOWN_AXIS)
  twin = copied(tracker)
  solver, twin_solver = tracker.solver, twin.solver
  assert np.shares_memory(twin_solver._qpos, twin_solver._data.qpos)  # pylint: disable=protected-access
  assert not np.shares_memory(twin_solver._qpos, solver._qpos)  # pylint: disable=protected-access
  np.testing.assert_array_equal(twin.joints, tracker.joints)
  for target in targets[10:]:
    expected, result = tracker.solve(target, model.TOP_DOWN_AXIS), twin.solve(
        target, model.TOP_DOWN_AXIS)
    np.testing.assert_array_equal(result.joint_positions, expected.joint_positions)
    assert result.iterations == expected.iterations and result.converged
