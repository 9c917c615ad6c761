"""Scenes that vary every episode: distributions as values, drawn from the task's random, written
into the model as the compiler would, checked over their range at load, recorded in the metrics."""

import hashlib
import json

import numpy as np
import pytest

from cx4_suite import cli_values
from cx4_suite import composers
from cx4_suite import distributions
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import physics as physics_lib
from cx4_suite import suite
from cx4_suite.sweeps import sweep
import conftest  # pylint: disable=wrong-import-order
from serial_executor import SerialExecutor  # pylint: disable=wrong-import-order

Uniform, LogUniform, Choice = distributions.Uniform, distributions.LogUniform, distributions.Choice
# Two added cubes, one on the other, so a resize or a move must carry the tower.
TOWER = [composers.add_object('red', 0.01, (0.25, 0.35)),
         composers.add_object('blue', 0.012, on='red')]


@pytest.mark.parametrize('value', [Uniform(0.02, 0.5), LogUniform(0.1, 3.0),
                                   Choice([0.006, 0.01, 0.02])], ids=repr)
def test_a_distribution_is_a_value_that_round_trips_through_json(value):
  data = json.loads(json.dumps(value.to_dict()))
  rebuilt = distributions.from_dict(data)
  assert rebuilt == value and hash(rebuilt) == hash(value) and repr(rebuilt) == repr(value)
  first, again = (np.random.RandomState(7) for _ in range(2))
  draws = [value.draw(first) for _ in range(50)]
  assert draws == [value.draw(again) for _ in range(50)]
  assert min(value.extremes) <= min(draws) and max(draws) <= max(value.extremes)


def test_log_uniform_draws_each_factor_of_ten_alike():
  draws = np.log10([LogUniform(0.01, 1.0).draw(np.random.RandomState(seed)) for seed in range(400)])
  assert 0.4 < np.mean(draws < -1.0) < 0.6  # as many below 0.1 as above


@pytest.mark.parametrize('make, message', [
    (lambda: Uniform(0.5, 0.1), 'Uniform high must be above low = 0.5, got 0.1'),
    (lambda: Uniform(0.1, 0.1), 'Uniform high must be above low'),
    (lambda: LogUniform(0.0, 1.0), 'LogUniform low must be above 0'),
    (lambda: Choice([]), 'Choice values must be a non-empty list of numbers'),
    (lambda: Choice(['heavy']), r'Choice values\[0\] must be a finite number'),
    (lambda: composers.set_object_mass(Uniform(0.0005, 0.1)),
     r'set_object_mass mass must be a finite number in \[0.001, 5\], got 0.0005'),
    (lambda: composers.place_object((Uniform(0.1, 2.0), 0.3)),
     r'place_object xy\[0\] must be a finite number in \[-1.5, 1.5\], got 2.0'),
    (lambda: composers.set_contact_solver('elliptic', Uniform(1.0, 10.0)),
     'set_contact_solver impratio cannot vary per episode'),
])
def test_a_bad_distribution_or_one_out_of_its_composers_range_is_refused(make, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    make()


def test_a_varying_composer_round_trips_through_json_and_the_command_line():
  composer = composers.place_object((Uniform(0.15, 0.2), 0.3), object='red')
  data = json.loads(json.dumps(composer.to_dict()))
  assert data == {'composer': 'place_object', 'object': 'red',
                  'xy': [{'distribution': 'Uniform', 'low': 0.15, 'high': 0.2}, 0.3]}
  assert composers.from_dict(data) == composer
  parsed = cli_values.parse_value(
      "[place_object((Uniform(0.15, 0.2), 0.3), object='red'), set_object_mass(Choice([1, 2]))]",
      '--set scene')
  assert parsed == [composer, composers.set_object_mass(Choice([1.0, 2.0]))]
  # A fixed composer's dict keeps its earlier form: the new arguments stay out at their default.
  assert composers.set_object_mass(0.05).to_dict() == {'composer': 'set_object_mass', 'mass': 0.05}


def _model_arrays(physics):
  raw = physics.model.ptr
  arrays = {name: getattr(raw, name) for name in dir(raw)
            if not name.startswith('_') and isinstance(getattr(raw, name, None), np.ndarray)}
  arrays.update({f'stat.{name}': np.asarray(getattr(raw.stat, name))
                 for name in ('meaninertia', 'meanmass', 'meansize', 'extent', 'center')})
  return arrays


@pytest.mark.parametrize('varying', [
    composers.set_object_mass(Uniform(0.02, 0.5)),
    composers.resize_object(Uniform(0.005, 0.03)),
    composers.resize_object(Uniform(0.005, 0.03), object='red'),
    composers.set_object_friction(LogUniform(0.3, 3.0), Uniform(0.0, 0.02)),
    composers.set_arm_kp(Uniform(800.0, 3200.0)),
    composers.set_finger_kp(Choice([100.0, 500.0])),
    composers.set_joint_damping(Uniform(0.0, 5.0)),
    composers.set_arm_force_limits(Uniform(10.0, 80.0)),
    composers.place_object((Uniform(0.15, 0.2), Uniform(0.25, 0.32))),
    composers.place_object((Uniform(0.22, 0.28), 0.35), object='red'),
    composers.place_goal((Uniform(0.15, 0.2), 0.0, 0.0)),
    composers.set_grasp_contacts(Uniform(0.5, 2.0), 0.01, 3),
], ids=repr)
def test_a_draw_written_in_place_is_the_model_a_fresh_compile_of_it_gives(varying):
  physics = physics_lib.build_physics(TOWER + [composers.set_object_mass(0.1, object='red'),
                                               varying])
  random = np.random.RandomState(0)
  for _ in range(3):
    (fixed,), drawn = physics.variation.draw(random)
    physics.variation.apply(physics, [fixed])
    compiled = physics_lib.build_physics(TOWER + [composers.set_object_mass(0.1, object='red'),
                                                  fixed])
    assert drawn and not fixed.varying
    edited, fresh = _model_arrays(physics), _model_arrays(compiled)
    assert [name for name in fresh if not np.array_equal(edited[name], fresh[name])] == []


def test_a_resized_object_carries_the_cube_on_it():
  physics = physics_lib.build_physics(TOWER + [composers.resize_object(0.02, object='red')])
  np.testing.assert_allclose(physics.object_position('red'), [0.25, 0.35, 0.02])
  np.testing.assert_allclose(physics.object_position('blue'), [0.25, 0.35, 0.052])


def _episode(env):
  """Runs an episode of a scripted task; returns the hash of every step's joint positions and
  observations, and the episode's metrics."""
  digest = hashlib.sha256()
  time_step = env.reset()
  while True:
    digest.update(env.physics.data.qpos.tobytes())
    for value in time_step.observation.values():
      digest.update(np.asarray(value, float).tobytes())
    if time_step.last():
      return digest.hexdigest(), env.task.episode_metrics(env.physics)
    time_step = env.step(np.zeros(0))


def _drawn(metrics):
  return {key: value for key, value in metrics.items() if '.' in key}


def _fast(scene, random=None):
  return suite.load('cx4', 'pick_place', task_kwargs={**conftest.FAST_PICK_PLACE, 'scene': scene,
                                                      'random': random})


# The extremes of four ranges, each a Choice of its two ends.
RANGE = [composers.set_object_mass(Choice([0.005, 0.3])),
         composers.resize_object(Choice([0.006, 0.01])),
         composers.place_object((Choice([0.17, 0.19]), 0.30)),
         composers.set_arm_kp(Choice([2000.0, 3200.0]))]


def _fixed(drawn):
  """The scene of RANGE fixed at the values `drawn`."""
  return [composers.set_object_mass(drawn['set_object_mass.mass']),
          composers.resize_object(drawn['resize_object.half_size']),
          composers.place_object((drawn['place_object.xy[0]'], 0.30)),
          composers.set_arm_kp(drawn['set_arm_kp.kp'])]


def test_a_ranges_extremes_each_give_the_fixed_composers_episode_hash_for_hash():
  """Every episode of a scene varying over extremes is, bit for bit, the first episode of the
  scene fixed at the values it drew, however many episodes came before it."""
  env = _fast(RANGE, random=5)
  seen = set()
  for _ in range(6):
    motion, metrics = _episode(env)
    drawn = _drawn(metrics)
    fixed_motion, fixed_metrics = _episode(_fast(_fixed(drawn)))
    assert motion == fixed_motion
    assert metrics == {**fixed_metrics, **drawn}
    seen.add(tuple(sorted(drawn.items())))
  assert len(seen) > 2  # the draws did vary


def test_the_same_seed_gives_the_same_episodes_and_another_seed_other_draws():
  first, again, other = (_fast([composers.set_object_mass(Uniform(0.01, 0.3)),
                                composers.set_arm_kp(Uniform(2000.0, 3200.0))], random=seed)
                         for seed in (1, 1, 2))
  runs = [[_episode(env) for _ in range(3)] for env in (first, again, other)]
  assert runs[0] == runs[1]
  assert [_drawn(m) for _, m in runs[0]] != [_drawn(m) for _, m in runs[2]]
  assert len({m['set_object_mass.mass'] for _, m in runs[0]}) == 3


def test_a_scene_that_does_not_vary_draws_nothing():
  env = _fast([composers.set_object_mass(0.05)])
  assert not env.physics.variation
  assert _drawn(_episode(env)[1]) == {}


def test_the_values_drawn_are_in_a_sweeps_records():
  scene = [composers.set_object_mass(Uniform(0.01, 0.3)), composers.set_arm_kp(Choice([2e3, 3e3]))]
  grid = {'scene': [scene], **{key: [value] for key, value in conftest.FAST_PICK_PLACE.items()}}
  records = sweep('pick_place', grid, episodes=2, executor=SerialExecutor())
  masses = [record['metrics']['set_object_mass.mass'] for record in records]
  assert len(masses) == 2 and all(0.01 <= mass <= 0.3 for mass in masses)
  assert {record['metrics']['set_arm_kp.kp'] for record in records} <= {2000.0, 3000.0}
  assert all(record['params']['scene'][0]['mass'] == {'distribution': 'Uniform', 'low': 0.01,
                                                      'high': 0.3} for record in records)


@pytest.mark.parametrize('high, refused', [(0.031, False), (0.0311, True)])
def test_the_load_time_checks_hold_a_range_to_its_ends(high, refused):
  """The weld grasp's 12 mm finger travel passes around a cube of half-size 0.031 m at most."""
  scene = [composers.resize_object(Uniform(0.005, high))]
  if not refused:
    suite.load('cx4', 'pick_place', task_kwargs={'scene': scene})
    return
  with pytest.raises(errors.InfeasibleGraspError,
                     match=r"^at the end of the scene's range where resize_object.half_size ="
                           r' 0.0311: scene\[0\] .*too wide to pass between the open fingers'):
    suite.load('cx4', 'pick_place', task_kwargs={'scene': scene})


def test_a_range_of_starts_is_checked_at_each_corner():
  """The goal lies 0.30 m from the chapter's start: a start range reaching within 3 cm of it
  would succeed before anything moved there."""
  near = [composers.place_object((0.18, Uniform(0.02, 0.30)))]
  with pytest.raises(errors.InvalidParameterError,
                     match=r"where place_object.xy\[1\] = 0.02: the goal .* within the success"):
    suite.load('cx4', 'pick_place', task_kwargs={'scene': near})
  suite.load('cx4', 'pick_place', task_kwargs={'scene': [
      composers.place_object((0.18, Uniform(0.25, 0.30)))]})


def test_a_randomised_task_refuses_a_start_that_varies_but_takes_a_mass_that_does():
  with pytest.raises(errors.InvalidParameterError, match='randomize=True draws itself'):
    suite.load('cx4', 'pick_place', task_kwargs={
        'randomize': True, 'scene': [composers.place_object((Uniform(0.15, 0.2), 0.3))]})
  env = suite.load('cx4', 'pick_place', task_kwargs={
      'randomize': True, 'random': 0, 'scene': [composers.set_object_mass(Uniform(0.01, 0.1))]})
  assert 0.01 <= evaluation.run_episode(env).metrics['set_object_mass.mass'] <= 0.1


def test_a_task_that_does_not_draw_refuses_a_varying_scene():
  with pytest.raises(errors.InvalidParameterError, match='which Track does not draw'):
    suite.load('cx4', 'track', task_kwargs={'scene': [composers.set_arm_kp(Uniform(800., 3200.))]})


def test_two_composers_varying_one_value_are_refused():
  with pytest.raises(errors.InvalidParameterError, match='both vary set_object_mass.mass'):
    physics_lib.build_physics([composers.set_object_mass(Uniform(0.01, 0.1)),
                               composers.set_object_mass(Uniform(0.2, 0.3))])
