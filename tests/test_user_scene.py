"""A user's own composers and profiles reach every task: through suite.load, evaluate, sweeps
and the command line, checked exactly like the tasks' own."""

import json

import pytest

from cx4_suite import cli
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import suite
from cx4_suite import trajectory
from cx4_suite.results import read_records
from cx4_suite.sweeps import sweep
from serial_executor import SerialExecutor  # pylint: disable=wrong-import-order

HEAVY = composers.set_object_mass(0.05)
DAMPED = composers.set_joint_damping(2.0)


@pytest.mark.slow
@pytest.mark.parametrize('task_name', [name for _, name in suite.ALL_TASKS])
def test_every_task_takes_a_scene_of_composers_or_dicts(task_name):
  for scene in ([DAMPED], [DAMPED.to_dict()]):
    env = suite.load('cx4', task_name, task_kwargs={'scene': scene})
    assert env.physics.model.joint('joint_j3').damping[0] == 2.0


def test_the_scene_applies_after_the_tasks_own_edits():
  env = suite.load('cx4', 'pick_place', task_kwargs={
      'object_half': 0.01, 'scene': [composers.resize_object(0.009), HEAVY]})
  assert env.physics.object_half_size() == 0.009
  assert env.physics.model.body('target_object').mass[0] == pytest.approx(0.05)


def test_a_heavier_cube_with_more_damping_and_a_quintic_profile_is_still_placed(
    default_pick_place):
  """The researcher's request from the issue, said in one call."""
  result = evaluation.run_episode(suite.load('cx4', 'pick_place', task_kwargs={
      'profile': 'quintic', 'scene': [HEAVY, DAMPED]}))
  assert result.success, result.metrics
  plain = default_pick_place.result
  assert result.metrics['cycle_time'] > plain.metrics['cycle_time']  # the quintic is slower


@pytest.mark.parametrize('scene, error, message', [
    ([composers.resize_object(0.04)], errors.InfeasibleGraspError,
     r'scene\[0\] \(ResizeObject\(half_size=0.04\)\) = 0.04 m .*weld grasp: object too wide'),
    ([composers.place_object((1.0, 0.3))], errors.UnreachableTargetError,
     r'^scene\[0\] \(PlaceObject\(xy=\(1.0, 0.3\)\)\): the APPROACH waypoint'),
    ([composers.place_goal((0.18, 0.0, 0.1))], errors.InvalidParameterError,
     r'^scene\[0\] \(PlaceGoal.*the goal must lie on the floor'),
    ([{'composer': 'set_object_mass', 'mass': -1}], errors.InvalidParameterError,
     r'scene\[0\]: set_object_mass mass must be'),
    (['heavy'], errors.InvalidParameterError, r'scene\[0\] must be a composer'),
])
def test_a_users_scene_is_checked_like_the_tasks_own(scene, error, message):
  with pytest.raises(error, match=message):
    suite.load('cx4', 'pick_place', task_kwargs={'scene': scene})


def test_evaluate_takes_a_scene():
  result, = evaluation.evaluate('track', {'scene': [DAMPED.to_dict()]})
  plain, = evaluation.evaluate('track')
  assert result.success and plain.success
  assert result.metrics != plain.metrics  # damping changes the tracking


@pytest.mark.slow
def test_a_sweep_over_scene_variants_records_them_as_dicts(tmp_path):
  out = tmp_path / 'scenes.jsonl'
  variants = [[], [DAMPED], [composers.set_joint_damping(5.0), composers.set_arm_kp(1600)]]
  records = sweep('track', {'scene': variants}, out=str(out), executor=SerialExecutor())
  stored = read_records(str(out))
  assert [record['params']['scene'] for record in records] == [
      [composer.to_dict() for composer in variant] for variant in variants]
  assert sorted(map(json.dumps, stored)) == sorted(map(json.dumps, records))
  errors_mm = [record['metrics']['max_tracking_error_mm'] for record in records]
  assert len(set(errors_mm)) == 3
  # The same scene given as dicts is the same run: a resume finds them all.
  again = sweep('track', {'scene': [[c.to_dict() for c in v] for v in variants]}, out=str(out),
                resume=True, executor=SerialExecutor())
  assert [r['metrics'] for r in again] == [r['metrics'] for r in records]


@pytest.mark.slow
def test_the_command_line_takes_a_scene_of_composer_calls(capsys, tmp_path):
  status = cli.main(['eval', 'track', '--set', 'scene=[set_joint_damping(2.0)]',
                     '--out', str(tmp_path / 'eval.json')])
  assert status == 0, capsys.readouterr().err
  written = json.loads((tmp_path / 'eval.json').read_text())
  assert written['task_kwargs'] == {'scene': [DAMPED.to_dict()]}
  out_file = tmp_path / 'runs.jsonl'
  status = cli.main(['sweep', 'track', '--grid',
                     "scene=[set_joint_damping(2.0)],[{'composer': 'set_arm_kp', 'kp': 1600}]",
                     '--workers', '1', '--out', str(out_file)])
  assert status == 0
  assert sorted(json.dumps(r['params']['scene']) for r in read_records(str(out_file))) == sorted(
      json.dumps(scene) for scene in ([DAMPED.to_dict()], [{'composer': 'set_arm_kp', 'kp': 1600}]))
  assert cli.main(['eval', 'track', '--set', 'scene=[grow_object(2.0)]']) != 0
  assert "--set scene: composer 'grow_object' does not exist; available: add_goal, add_object," in (
      capsys.readouterr().err)


@pytest.mark.slow
@pytest.mark.parametrize('profile', ['trapezoid', 'quintic', 'smoothstep', 'scurve'])
def test_pick_place_succeeds_with_every_smooth_profile(profile):
  result = evaluation.run_episode(suite.load('cx4', 'pick_place', task_kwargs={
      'profile': profile}))
  assert result.success, result.metrics


@pytest.mark.slow
@pytest.mark.parametrize('task_name', ['move', 'track'])
def test_move_and_track_follow_the_profile_they_are_given(task_name):
  durations = {}
  for profile in ('trapezoid', 'scurve', 'quintic'):
    env = suite.load('cx4', task_name, task_kwargs={'profile': profile})
    result = evaluation.run_episode(env)
    assert result.error is None
    durations[profile] = env.task.move_steps
  assert durations['trapezoid'] <= durations['scurve'] < durations['quintic']


def test_unknown_profiles_are_refused_with_the_registry():
  with pytest.raises(errors.InvalidParameterError,
                     match="profile must be one of " + ", ".join(
                         repr(name) for name in trajectory.PROFILES)):
    suite.load('cx4', 'track', task_kwargs={'profile': 'bang_bang'})
