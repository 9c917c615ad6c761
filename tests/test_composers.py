"""Composers validate their arguments when called and change exactly what they say."""

import dataclasses
import json
import typing

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import feasibility
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import suite
import conftest  # pylint: disable=wrong-import-order


def test_chapter_composition_matches_21_5(chapter_physics):
  raw = chapter_physics.model.ptr
  np.testing.assert_allclose(raw.geom('object_geom').size, [0.0075] * 3)
  np.testing.assert_allclose(raw.body('target_object').pos, [0.18, 0.30, 0.0075])
  for joint in model.FINGER_JOINTS:
    np.testing.assert_allclose(raw.joint(joint).range, [0.0, 0.012])
  for actuator in model.FINGER_ACTUATORS:
    np.testing.assert_allclose(raw.actuator(actuator).ctrlrange, [0.0, 0.012])
  for actuator in model.ARM_ACTUATORS:
    assert raw.actuator(actuator).gainprm[0] == 3200


def test_set_arm_kp_keeps_the_servo_a_position_servo():
  raw = physics_lib.build_physics([composers.set_arm_kp(2500)]).model.ptr
  for i in range(6):
    assert raw.actuator_gainprm[i, 0] == 2500
    np.testing.assert_array_equal(raw.actuator_biasprm[i, :3], [0, -2500, -80])
  assert raw.actuator_gainprm[6, 0] == 200  # the fingers keep theirs


def test_servo_holds_its_target_after_a_kp_change():
  physics = physics_lib.build_physics([composers.set_arm_kp(5000)])
  target = np.array(conftest.HOME_POSE) + [0.1, -0.1, -0.1, 0.1, 0.1, 0.1]  # up, off the floor
  physics.data.qpos[:6] = conftest.HOME_POSE
  physics.set_arm_targets(target)
  physics.step(1500)
  np.testing.assert_allclose(physics.arm_joint_positions(), target, atol=1e-3)


def test_resized_object_rests_on_the_floor():
  physics = physics_lib.build_physics([composers.resize_object(0.03)])
  assert physics.object_half_size() == 0.03
  physics.step(500)
  assert physics.object_position()[2] == pytest.approx(0.03, abs=5e-4)


def test_place_object_and_goal():
  physics = physics_lib.build_physics([composers.place_object((0.2, 0.25)),
                                       composers.place_goal((0.25, 0.05, 0.0))])
  np.testing.assert_allclose(physics.object_position(), [0.2, 0.25, 0.02])
  np.testing.assert_allclose(physics.goal_position(), [0.25, 0.05, 0.0])


def test_composers_apply_in_order():
  physics = physics_lib.build_physics([composers.resize_object(0.01),
                                       composers.resize_object(0.015)])
  assert physics.object_half_size() == 0.015


def test_limit_finger_travel_narrows_the_widest_gap():
  physics = physics_lib.build_physics([composers.limit_finger_travel(0.012)])
  assert feasibility.check_grasp(physics).open_gap == pytest.approx(0.064)


@pytest.mark.parametrize('factory, value, message', [
    (composers.shrink_object, 0.0, r'shrink_object half_size .*\[0.005, 0.02\].*0.0'),
    (composers.shrink_object, 0.021, r'shrink_object half_size .*\[0.005, 0.02\]'),
    (composers.resize_object, -0.01, r'resize_object half_size .*\[0.005, 0.05\]'),
    (composers.resize_object, 1e-4, r'resize_object half_size .*\[0.005, 0.05\].*0.0001'),
    (composers.resize_object, float('nan'), 'resize_object half_size'),
    (composers.limit_finger_travel, 0.031,
     r'limit_finger_travel max_opening .*\(0, 0.03\].*0.031'),
    (composers.limit_finger_travel, 0, 'limit_finger_travel max_opening'),
    (composers.set_arm_kp, -800, r'set_arm_kp kp .*\(0, 50000\].*-800'),
    (composers.set_arm_kp, float('inf'), 'set_arm_kp kp'),
    (composers.set_arm_kp, True, 'set_arm_kp kp'),
    (composers.set_arm_kp, '800', 'set_arm_kp kp'),
    (composers.set_arm_kp, 800 + 0j, 'set_arm_kp kp'),
    (composers.place_object, (0.1,), 'place_object xy must be 2 finite real numbers'),
    (composers.place_object, (0.1, float('nan')), 'place_object xy must be 2 finite'),
    (composers.place_object, (2.0, 0.0), r'place_object xy must lie within \[-1.5, 1.5\]'),
    (composers.place_object, (True, False), 'place_object xy must be 2 finite real numbers'),
    (composers.place_object, ('0.18', '0'), 'place_object xy must be 2 finite real numbers'),
    (composers.place_object, [[0.18, 0.3], 0.0],
     r'place_object xy must be 2 finite real numbers, got \[\[0.18, 0.3\], 0.0\]'),
    (composers.place_goal, (0.1, 0.2, -0.01), 'place_goal xyz must lie within'),
    (composers.place_goal, 'top', 'place_goal xyz must be 3 finite real numbers'),
    (composers.set_object_mass, 0.0, r'set_object_mass mass .*\[0.001, 5\]'),
    (composers.set_object_friction, -1.0, r'set_object_friction sliding .*\(0, 5\]'),
    (composers.set_joint_damping, -0.5, r'set_joint_damping damping .*\[0, 100\]'),
    (composers.set_arm_force_limits, 0.0, r'set_arm_force_limits limit .*\(0, 1000\]'),
])
def test_bad_arguments_raise_when_the_factory_is_called(factory, value, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    factory(value)


@pytest.mark.parametrize('make, message', [
    (lambda: composers.set_joint_damping(1.0, joints=('joint_j9',)),
     'set_joint_damping joints must be a non-empty list of distinct names from joint_j1'),
    (lambda: composers.set_joint_damping(1.0, joints='joint_j1'), 'set_joint_damping joints'),
    (lambda: composers.set_arm_force_limits(10.0, actuators=()), 'set_arm_force_limits actuators'),
    (lambda: composers.add_object('target_object', 0.01, (0.2, 0.2)),
     'add_object body must be an identifier that names nothing in the scene yet'),
    (lambda: composers.add_object('second cube', 0.01, (0.2, 0.2)), 'add_object body'),
    (lambda: composers.add_obstacle('wall', (0.1, 0.0, 0.1), (0.2, 0.2, 0.1)),
     r'add_obstacle half_size must lie within \[0.001, 0.5\]'),
    (lambda: composers.set_grasp_contacts(1.0, 0.01, 5), 'set_grasp_contacts condim must be one'),
    (lambda: composers.set_contact_solver('round', 1.0), 'set_contact_solver cone must be one'),
])
def test_bad_sequences_and_names_raise_when_made(make, message):
  with pytest.raises(errors.InvalidParameterError, match=message):
    make()


@pytest.mark.parametrize('body, clash', [
    ('object', 'object_geom'), ('object', 'object_center'), ('object', 'object_joint'),
    ('link1', 'link1_geom')])
def test_an_added_object_whose_derived_names_clash_is_refused_when_made(body, clash):
  assert clash in model.scene_names()
  message = ('add_object body must be an identifier that names nothing in the scene yet, even'
             ' with any of _joint, _geom, _center, _grasp appended')
  with pytest.raises(errors.InvalidParameterError, match=message) as caught:
    composers.add_object(body, 0.01, (0.2, 0.2))
  assert caught.value.parameter == 'add_object body' and caught.value.value == body


def test_composers_that_clash_with_each_other_are_refused_when_the_scene_is_built():
  with pytest.raises(errors.InvalidParameterError,
                     match="does not compile .*Duplicated identifier 'cube_geom'"):
    physics_lib.build_physics([composers.add_object('cube', 0.01, (0.2, 0.2)),
                               composers.add_obstacle('cube_geom', (0.01, 0.01, 0.01),
                                                      (0.3, 0.2, 0.01))])


def test_errors_are_value_errors():
  with pytest.raises(ValueError):
    composers.set_arm_kp(0)


EVERY_COMPOSER = [
    composers.resize_object(0.01), composers.shrink_object(0.0075),
    composers.set_object_mass(0.05), composers.set_object_friction(0.8, 0.01, 0.0002),
    composers.limit_finger_travel(0.02), composers.set_arm_kp(1600),
    composers.set_finger_kp(500), composers.set_joint_damping(2.0),
    composers.set_joint_damping(0.2, joints=('joint_j5', 'joint_left_finger')),
    composers.set_arm_force_limits(40.0), composers.set_arm_force_limits(5.0, ('pos_j6',)),
    composers.set_grasp_contacts(1.5, 0.02, 4), composers.set_contact_solver('elliptic', 10.0),
    composers.place_object((0.2, 0.25)), composers.place_goal((0.2, 0.0, 0.0)),
    composers.add_object('base_cube', 0.0125, (0.18, 0.0)),
    composers.add_obstacle('wall', (0.01, 0.1, 0.05), (0.3, 0.15, 0.05)),
]


@pytest.mark.parametrize('composer', EVERY_COMPOSER, ids=repr)
def test_composers_are_values_that_round_trip_through_json(composer):
  data = json.loads(json.dumps(composer.to_dict()))
  assert data['composer'] == composer.name
  rebuilt = composers.from_dict(data)
  assert rebuilt == composer and hash(rebuilt) == hash(composer)
  assert repr(rebuilt) == repr(composer)
  with pytest.raises(dataclasses.FrozenInstanceError):
    setattr(composer, dataclasses.fields(composer)[0].name, 1.0)


def test_values_compare_by_value_across_int_and_float():
  assert composers.set_arm_kp(800) == composers.set_arm_kp(800.0)
  assert composers.set_arm_kp(800) != composers.set_arm_kp(801)
  assert composers.resize_object(0.01) != composers.shrink_object(0.01)
  assert composers.place_object([0.2, 0.25]) == composers.place_object((0.2, 0.25))


def test_every_composer_builds_a_scene_that_compiles():
  physics = physics_lib.build_physics(EVERY_COMPOSER)
  physics.step(10)
  assert np.all(np.isfinite(physics.data.qpos))


def test_new_composers_change_what_they_say():
  physics = physics_lib.build_physics([
      composers.set_object_mass(0.05), composers.set_object_friction(0.8, 0.01, 0.0002),
      composers.set_joint_damping(2.0), composers.set_joint_damping(0.3, ('joint_left_finger',)),
      composers.set_arm_force_limits(40.0), composers.set_arm_force_limits(5.0, ('pos_j6',))])
  raw = physics.model.ptr
  assert raw.body('target_object').mass[0] == pytest.approx(0.05)
  np.testing.assert_allclose(raw.geom('object_geom').friction, [0.8, 0.01, 0.0002])
  for joint in model.ARM_JOINTS:
    assert raw.joint(joint).damping[0] == 2.0
  assert raw.joint('joint_left_finger').damping[0] == 0.3
  assert raw.joint('joint_right_finger').damping[0] == 0.5  # the model's, untouched
  np.testing.assert_allclose(raw.actuator('pos_j1').forcerange, [-40.0, 40.0])
  np.testing.assert_allclose(raw.actuator('pos_j6').forcerange, [-5.0, 5.0])


def test_a_force_limit_caps_the_servo_torque_and_slows_the_joint():
  """Gravity is compensated apart (actuatorgravcomp), so the cap acts on the servo alone."""
  target = np.array(conftest.HOME_POSE) + [0, -0.5, 0, 0, 0, 0]
  progress = {}
  for limit in (2.0, None):
    physics = physics_lib.build_physics(
        [composers.set_arm_force_limits(limit, ('pos_j2',))] if limit else [])
    physics.data.qpos[:6] = conftest.HOME_POSE
    physics.set_arm_targets(target)
    worst = 0.0
    for _ in range(50):
      physics.step()
      worst = max(worst, abs(float(physics.data.actuator_force[1])))
    progress[limit] = 0.52 - physics.arm_joint_positions()[1]
    if limit:
      assert worst <= limit + 1e-9
  assert progress[2.0] < 0.5 * progress[None]


def test_a_second_object_and_an_obstacle_are_in_the_scene():
  physics = physics_lib.build_physics([
      composers.add_object('base_cube', 0.0125, (0.18, 0.0)),
      composers.add_obstacle('wall', (0.01, 0.1, 0.05), (0.3, 0.15, 0.05))])
  raw = physics.model.ptr
  # The second cube's free joint follows the arm's eight joints and the target object's.
  assert raw.nq == 8 + 7 + 7
  assert raw.jnt_qposadr[raw.body('base_cube').jntadr[0]] == 15
  physics.step(300)
  np.testing.assert_allclose(physics.body_position('base_cube'), [0.18, 0.0, 0.0125], atol=5e-4)
  assert raw.geom('wall').bodyid[0] == 0  # static: on the world body
  np.testing.assert_allclose(raw.geom('wall').size, [0.01, 0.1, 0.05])


def test_from_dict_errors_name_the_bad_part():
  with pytest.raises(errors.UnknownNameError, match="composer 'grow_object' does not exist"):
    composers.from_dict({'composer': 'grow_object', 'half_size': 0.01})
  with pytest.raises(errors.UnknownParameterError, match="has no argument 'size'"):
    composers.from_dict({'composer': 'resize_object', 'size': 0.01})
  with pytest.raises(errors.InvalidParameterError, match='a composer dict must be'):
    composers.from_dict({'half_size': 0.01})
  with pytest.raises(errors.InvalidParameterError, match="composer 'resize_object'.*half_size"):
    composers.from_dict({'composer': 'resize_object'})


def test_resolve_takes_composers_and_dicts_and_names_a_bad_entry():
  scene = composers.resolve([composers.set_arm_kp(900), {'composer': 'set_object_mass',
                                                         'mass': 0.05}])
  assert scene == (composers.set_arm_kp(900), composers.set_object_mass(0.05))
  with pytest.raises(errors.InvalidParameterError, match=r'scene\[1\] must be a composer'):
    composers.resolve([composers.set_arm_kp(900), 'heavy'])
  with pytest.raises(errors.InvalidParameterError, match=r'scene\[0\]: set_object_mass mass'):
    composers.resolve([{'composer': 'set_object_mass', 'mass': -1}])
  with pytest.raises(errors.InvalidParameterError, match='scene must be a list'):
    composers.resolve(composers.set_arm_kp(900))


@dataclasses.dataclass(frozen=True)
class _GrowObject(composers.Composer):
  """A composer of a user's own that resizes the object and says so."""
  name: typing.ClassVar[str] = 'grow_object'
  changes: typing.ClassVar[tuple] = ('object_half',)
  half_size: float

  def apply(self, root):
    composers.resize_object(self.half_size).apply(root)


def test_a_composer_that_declares_what_it_changes_is_named_by_the_load_time_checks():
  with pytest.raises(errors.InfeasibleGraspError,
                     match=r"^scene\[1\] \(_GrowObject\(half_size=0.04\)\) = 0.04 m"):
    suite.load('cx4', 'pick_place', task_kwargs={
        'scene': [composers.set_object_mass(0.05), _GrowObject(0.04)]})
  assert composers.shrink_object.changes == ('object_half', 'object_mass')
  assert composers.set_object_mass.changes == ('object_mass',)


def test_every_composer_declares_the_scene_facts_it_changes():
  for name in composers.available():
    changes = composers.factory(name).changes
    assert changes and set(changes) <= set(composers.FACTS), name


def test_the_object_composers_change_the_object_they_name():
  physics = physics_lib.build_physics([
      composers.add_object('red_1', 0.01, (0.25, 0.35)),
      composers.set_object_mass(0.2, object='red_1'),
      composers.set_object_friction(0.4, object='red_1'),
      composers.resize_object(0.012, object='red_1'),
      composers.place_object((0.26, 0.36), object='red_1')])
  raw = physics.model.ptr
  assert raw.body('red_1').mass[0] == 0.2
  assert raw.body('target_object').mass[0] == pytest.approx(0.032)  # its density's, untouched
  assert raw.geom('red_1_geom').friction[0] == 0.4 and raw.geom('object_geom').friction[0] == 1.0
  np.testing.assert_allclose(physics.object_position('red_1'), [0.26, 0.36, 0.012])
  with pytest.raises(errors.InvalidParameterError, match="the scene has no object 'ghost'"):
    physics_lib.build_physics([composers.set_object_mass(0.2, object='ghost')])
  with pytest.raises(TypeError):
    composers.set_object_mass(0.05, 0.1)  # object= is a keyword


def test_an_object_starts_on_another_and_rises_with_it():
  physics = physics_lib.build_physics([
      composers.add_object('cap', 0.008, on='target_object'),
      composers.add_object('lid', 0.005, on='cap'),
      composers.resize_object(0.03)])
  np.testing.assert_allclose(physics.object_position('cap'), [0.18, 0.30, 0.068])
  np.testing.assert_allclose(physics.object_position('lid'), [0.18, 0.30, 0.081])
  assert physics.object_starts() == {'cap': 'target_object', 'lid': 'cap'}
  assert physics.tower() == ['target_object', 'cap', 'lid']
  composer = composers.add_object('cap', 0.008, on='target_object')
  assert composers.from_dict(json.loads(json.dumps(composer.to_dict()))) == composer
  with pytest.raises(errors.InvalidParameterError, match='give no xy with it'):
    composers.add_object('cap', 0.008, (0.2, 0.3), on='target_object')
  with pytest.raises(errors.InvalidParameterError, match='rest on each other'):
    physics_lib.build_physics([composers.add_object('a', 0.01, (0.25, 0.35)),
                               composers.add_object('b', 0.01, on='a'),
                               composers.place_object(object='a', on='b')])


@dataclasses.dataclass(frozen=True)
class _TiltGoal(composers.Composer):
  """A composer of a user's own: raises the scene's goal by `height` (m)."""
  name: typing.ClassVar[str] = 'raise_goal'
  changes: typing.ClassVar[tuple] = ('goal',)
  height: float

  def apply(self, root):
    site = root.find('site', model.GOAL_SITE)
    site.pos = [site.pos[0], site.pos[1], self.height]


def test_a_registered_composer_of_ones_own_is_a_value_like_the_built_in_ones(monkeypatch):
  monkeypatch.setattr(composers, '_COMPOSERS', dict(composers._COMPOSERS))  # pylint: disable=protected-access
  assert composers.register(_TiltGoal) is _TiltGoal
  assert composers.register(_TiltGoal) is _TiltGoal  # again: nothing happens
  composer = _TiltGoal(0.02)
  assert composers.from_dict(json.loads(json.dumps(composer.to_dict()))) == composer
  from cx4_suite import cli_values  # pylint: disable=import-outside-toplevel
  assert cli_values.parse_value('[raise_goal(0.02)]', '--set scene') == [composer]
  assert physics_lib.build_physics([composer]).goal_position()[2] == 0.02
  assert 'raise_goal' in composers.available()


@pytest.mark.parametrize('cls, message', [
    (dict, 'register takes a frozen dataclass deriving from composers.Composer'),
    (dataclasses.dataclass(frozen=True)(type('Taken', (composers.Composer,), {
        'name': 'set_object_mass', '__annotations__': {}})), "composer name 'set_object_mass' is taken"),
    (dataclasses.dataclass(frozen=True)(type('Odd', (composers.Composer,), {
        'name': 'odd', 'changes': ('weather',), '__annotations__': {}})), "changes 'weather'"),
])
def test_a_composer_that_cannot_be_registered_is_refused(cls, message, monkeypatch):
  monkeypatch.setattr(composers, '_COMPOSERS', dict(composers._COMPOSERS))  # pylint: disable=protected-access
  with pytest.raises(errors.InvalidParameterError, match=message):
    composers.register(cls)


class _EntryPoint:
  """An installed package's entry point, as importlib.metadata gives it."""

  def __init__(self, name, value, loaded):
    self.name, self.value, self._loaded = name, value, loaded

  def load(self):
    if isinstance(self._loaded, Exception):
      raise self._loaded
    return self._loaded


def test_an_installed_packages_composers_are_found_and_a_broken_one_named(monkeypatch):
  monkeypatch.setattr(composers, '_COMPOSERS', dict(composers._COMPOSERS))  # pylint: disable=protected-access
  monkeypatch.setattr(composers, '_ENTRY_POINTS', {'read': False, 'broken': {}})
  points = [_EntryPoint('raise_goal', 'mypackage:TiltGoal', _TiltGoal),
            _EntryPoint('bend_arm', 'mypackage:BendArm', ImportError('no module mypackage'))]
  monkeypatch.setattr(composers.importlib.metadata, 'entry_points',
                      lambda group: points if group == 'cx4_suite.composers' else [])
  assert composers.factory('raise_goal') is _TiltGoal
  with pytest.raises(errors.UnknownNameError,
                     match='bend_arm = mypackage:BendArm does not load: ImportError'):
    composers.factory('bend_arm')
  assert composers.factory('set_arm_kp') is composers.SetArmKp
