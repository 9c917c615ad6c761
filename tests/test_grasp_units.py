"""The grasp strategies at their edges, on a stand-in physics that answers by object name.

Each object of the stand-in has its own pads' contacts, penetration, place between the
fingers and rotation, so a strategy made for 'red' that read the default object (or any
other) answers wrongly here.
"""

import numpy as np
import pytest

from cx4_suite import grasp

DT = 0.02  # s, the control step
STALL_STEP = 1e-3 * DT  # m: the fingers' 1 mm/s stall speed over one control step
PAD_HALF_THICKNESS = 0.006  # m


class NamedObject:
  """What the stand-in knows of one object."""

  def __init__(self):
    self.contacts = (False, False)
    self.penetration = 0.0  # m, the deeper pad's
    self.between = True
    self.rotation = np.eye(3)
    self.position = np.array([0.2, 0.3, 0.0075])


class NamedPhysics:
  """The accessors a grasp reads, each object answering for itself by name."""

  pad_half_thickness = PAD_HALF_THICKNESS

  def __init__(self, *names):
    self.objects = {name: NamedObject() for name in (None, *names)}
    self.opening = 0.012  # m, each finger's
    self.finger = np.array([1.0, 0.0, 0.0])

  def finger_opening(self):
    return self.opening

  def finger_axis(self):
    return self.finger.copy()

  def pad_contacts(self, name=None):
    entity = self.objects[name]
    return (*entity.contacts, entity.penetration)

  def finger_contacts(self, name=None):
    return self.objects[name].contacts

  def finger_penetration(self, name=None):
    return self.objects[name].penetration

  def object_between_fingers(self, name=None):
    return self.objects[name].between

  def object_rotation(self, name=None):
    return self.objects[name].rotation.copy()

  def object_position(self, name=None):
    return self.objects[name].position.copy()


def _closing(strategy, physics, openings):
  """Returns what `strategy.holding` answers at each finger opening in turn."""
  return _closing_over(strategy, physics, openings, DT)


def _closing_over(strategy, physics, openings, control_timestep):
  """Returns what `strategy.holding` answers at each finger opening in turn, a control step
  of `control_timestep` (s) apart."""
  answers = []
  for opening in openings:
    physics.opening = opening
    answers.append(strategy.holding(physics, control_timestep))
  return answers


# The strategies' table and their constants

def test_the_strategies_by_name():
  assert set(grasp.GRASPS) == {'weld', 'friction'}
  weld, friction = grasp.make('weld', 'red'), grasp.make('friction', 'blue')
  assert type(weld) is grasp.WeldGrasp and weld.object_name == 'red'
  assert type(friction) is grasp.FrictionGrasp and friction.object_name == 'blue'
  assert grasp.make('weld').object_name is None
  assert weld.welds and not friction.welds
  assert (weld.name, friction.name) == ('weld', 'friction')
  with pytest.raises(KeyError):
    grasp.make('magnet')


def test_the_stated_waits_and_limits():
  assert grasp.FrictionGrasp.hold_timeout == 0.5  # s, the friction GRASP's wait to hold
  assert grasp.WeldGrasp.hold_timeout == 0.0
  assert grasp.STALL_SPEED == 1e-3  # m/s
  assert grasp.MIN_HOLD_OPENING == 5e-4  # m


# The weld: holds as soon as the fingers close, never loses what it holds

def test_the_weld_holds_at_once_and_never_loses():
  physics = NamedPhysics('red')
  strategy = grasp.make('weld', 'red')
  strategy.reset(physics)
  physics.objects['red'].between = False
  physics.objects['red'].penetration = 0.05
  assert strategy.holding(physics, DT) is True
  assert strategy.lost(physics) is None
  assert strategy.finger_axis(physics) is None
  assert strategy.missed(physics) == 'grasp_missed: the weld grasp did not close'


# The friction grasp's hold: both pads, or fingers stalled on the object

def test_one_pad_touching_while_the_fingers_still_move_is_no_hold():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  physics.objects['red'].contacts = (True, False)
  assert _closing(strategy, physics, [0.010, 0.009, 0.008]) == [False, False, False]
  physics.objects['red'].contacts = (False, True)
  assert _closing(strategy, physics, [0.007, 0.006]) == [False, False]


def test_both_pads_touching_hold_even_while_the_fingers_move():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  physics.objects['red'].contacts = (True, True)
  assert _closing(strategy, physics, [0.010, 0.008]) == [True, True]


def test_the_pads_of_another_object_are_not_this_ones():
  physics = NamedPhysics('red', 'blue')
  strategy = grasp.make('friction', 'red')
  physics.objects[None].contacts = (True, True)
  physics.objects['blue'].contacts = (True, True)
  assert _closing(strategy, physics, [0.010, 0.008]) == [False, False]
  physics.objects['red'].contacts = (True, True)
  assert strategy.holding(physics, DT) is True
  default = grasp.make('friction')
  physics.objects[None].contacts = (False, False)
  assert _closing(default, physics, [0.006, 0.004]) == [False, False]


def test_fingers_stall_just_below_the_stall_speed_and_not_just_above():
  physics = NamedPhysics('red')
  physics.objects['red'].contacts = (True, False)  # one pad: only a stall can hold
  slow, fast = grasp.make('friction', 'red'), grasp.make('friction', 'red')
  assert _closing(slow, physics, [0.010, 0.010 - 0.99 * STALL_STEP]) == [False, True]
  assert _closing(fast, physics, [0.010, 0.010 - 1.01 * STALL_STEP]) == [False, False]
  # Opening as fast counts as moving too.
  wider = grasp.make('friction', 'red')
  assert _closing(wider, physics, [0.010, 0.010 + 1.01 * STALL_STEP]) == [False, False]


def test_fingers_at_exactly_the_stall_speed_still_move():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  step = 2.0  # s: a control step that makes the numbers exact in binary
  stall = grasp.STALL_SPEED * step
  assert _closing_over(strategy, physics, [2 * stall, stall], step) == [False, False]
  assert abs(stall - 2 * stall) == stall


def test_the_stall_speed_scales_with_the_control_step():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  physics.opening = 0.010
  strategy.holding(physics, 2 * DT)
  physics.opening = 0.010 - 1.5 * STALL_STEP  # over two steps' time: below the stall speed
  assert strategy.holding(physics, 2 * DT) is True


def test_a_stall_holds_only_wider_than_the_least_hold_opening():
  physics = NamedPhysics('red')
  wide, shut, at = (grasp.make('friction', 'red') for _ in range(3))
  assert _closing(wide, physics, [5.1e-4, 5.1e-4]) == [False, True]
  assert _closing(shut, physics, [4.9e-4, 4.9e-4]) == [False, False]
  assert _closing(at, physics, [5e-4, 5e-4]) == [False, False]


def test_the_first_look_is_never_a_stall_and_reset_forgets():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  assert _closing(strategy, physics, [0.008, 0.008]) == [False, True]
  strategy.reset(physics)
  assert _closing(strategy, physics, [0.008]) == [False]


# Where the fingers face

@pytest.mark.parametrize('yaw, finger, expected', [
    (0.0, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
    (0.0, (-0.9, 0.1, 0.0), (-1.0, 0.0, 0.0)),
    (0.0, (0.1, -0.9, 0.0), (0.0, -1.0, 0.0)),
    (0.0, (0.2, 0.8, 0.0), (0.0, 1.0, 0.0)),
    (0.0, (-0.8, 0.5, 0.0), (-1.0, 0.0, 0.0)),
    (0.0, (0.5, -0.8, 0.0), (0.0, -1.0, 0.0)),
    (np.pi / 4, (1.0, 0.0, 0.0), (np.sqrt(0.5), np.sqrt(0.5), 0.0)),
    (np.pi / 4, (0.0, 1.0, 0.0), (-np.sqrt(0.5), np.sqrt(0.5), 0.0)),
])
def test_the_fingers_face_the_object_face_nearest_their_axis(yaw, finger, expected):
  physics = NamedPhysics('red')
  c, s = np.cos(yaw), np.sin(yaw)
  physics.objects['red'].rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
  physics.finger = np.array(finger)
  np.testing.assert_allclose(grasp.make('friction', 'red').finger_axis(physics), expected,
                             atol=1e-12)


def test_the_finger_axis_is_horizontal_and_of_unit_length_for_a_tilted_cube():
  physics = NamedPhysics('red')
  tilt = 0.3  # rad about y: the cube's x axis points partly up
  c, s = np.cos(tilt), np.sin(tilt)
  physics.objects['red'].rotation = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
  axis = grasp.make('friction', 'red').finger_axis(physics)
  np.testing.assert_allclose(axis, (1.0, 0.0, 0.0), atol=1e-12)


def test_the_finger_axis_reads_the_named_objects_rotation():
  physics = NamedPhysics('red')
  half = np.sqrt(0.5)
  physics.objects[None].rotation = np.array([[half, -half, 0.0], [half, half, 0.0], [0, 0, 1.0]])
  physics.finger = np.array([0.9, 0.1, 0.0])
  np.testing.assert_allclose(grasp.make('friction', 'red').finger_axis(physics), (1, 0, 0))
  np.testing.assert_allclose(grasp.make('friction').finger_axis(physics), (half, half, 0),
                             atol=1e-12)


# Why a friction grasp missed or lost its object

def test_a_missed_friction_grasp_names_the_opening_and_the_named_objects_pads():
  physics = NamedPhysics('red')
  physics.opening = 0.00734
  physics.objects['red'].contacts = (True, False)
  assert grasp.make('friction', 'red').missed(physics) == (
      'grasp_missed: the fingers do not hold the object (opening 7.3 mm, contact left True,'
      ' right False)')
  physics.opening = 0.0999  # m to mm, where a factor off by a thousandth would show
  assert '(opening 99.9 mm,' in grasp.make('friction', 'red').missed(physics)


def test_an_object_that_left_the_pads_is_dropped_where_it_is():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  physics.objects[None].between = False
  assert strategy.lost(physics) is None
  physics.objects['red'].between = False
  physics.objects['red'].position = np.array([0.123456, -0.2, 0.05])
  assert strategy.lost(physics) == ('dropped: the object left the grasp at'
                                    ' [0.1235, -0.2, 0.05] m')


def test_a_pad_may_sink_half_its_thickness_and_no_more():
  physics = NamedPhysics('red')
  strategy = grasp.make('friction', 'red')
  physics.objects['red'].penetration = PAD_HALF_THICKNESS
  assert strategy.lost(physics) is None
  physics.objects[None].penetration = 0.01
  assert strategy.lost(physics) is None
  physics.objects['red'].penetration = PAD_HALF_THICKNESS + 1e-5
  assert strategy.lost(physics) == ('fingers_in_object: a finger pad is 6.0 mm inside the'
                                    ' object (allowed 6 mm, half the pad\'s thickness)')
  physics.objects['red'].penetration = 0.0999
  assert strategy.lost(physics).startswith('fingers_in_object: a finger pad is 99.9 mm inside')
