"""The state machine's rules at their edges, on the kinematic stand-in: its parameters at
each bound (the bound accepted, just past it refused by name), the lift's judgement on both
sides of half the gripper's rise (and of a friction grasp lost in LIFT), the release's steps
counted, and the object a pick names, on a stand-in with two cubes."""

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import plans
from kinematic import DT, OPEN  # pylint: disable=wrong-import-order
from kinematic import KinematicPhysics  # pylint: disable=wrong-import-order
from kinematic import new_machine  # pylint: disable=wrong-import-order

EPSILON = 1e-9

# field, its bounds' text, values accepted, values refused
BOUNDS = [
    ('approach_height', r'in \[0, 0\.5\]', (0.0, 0.5), (-EPSILON, 0.5 + EPSILON)),
    ('grasp_height', r'in \[-0\.1, 0\.2\]', (-0.1, 0.2), (-0.1 - EPSILON, 0.2 + EPSILON)),
    ('lift_height', r'in \(0, 0\.5\]', (EPSILON, 0.5), (0.0, 0.5 + EPSILON)),
    ('carry_height', r'in \(0, 0\.5\]', (EPSILON, 0.5), (0.0, 0.5 + EPSILON)),
    ('dwell', r'in \[0, 10\]', (0.0, 10.0), (-EPSILON, 10.0 + EPSILON)),
    ('grip_time', r'in \(0, 10\]', (EPSILON, 10.0), (0.0, 10.0 + EPSILON)),
    ('v_max', r'in \[0\.01, 2\]', (0.01, 2.0), (0.01 - EPSILON, 2.0 + EPSILON)),
    ('a_max', r'in \[0\.05, 50\]', (0.05, 50.0), (0.05 - EPSILON, 50.0 + EPSILON)),
    ('j_max', r'in \[0\.5, 5000\]', (0.5, 5000.0), (0.5 - EPSILON, 5000.0 + EPSILON)),
]


@pytest.mark.parametrize('field, text, accepted, refused', BOUNDS, ids=[b[0] for b in BOUNDS])
def test_each_parameter_takes_its_bounds_and_refuses_just_past_them(field, text, accepted,
                                                                     refused):
  assert fsm.MAX_LIFT_HEIGHT == 0.5  # m
  for value in accepted:
    assert getattr(fsm.PickPlaceParams(**{field: value}), field) == value
  for value in refused:
    with pytest.raises(errors.InvalidParameterError,
                       match=rf'^{field} must be a finite number {text}, got') as error:
      fsm.PickPlaceParams(**{field: value})
    assert error.value.parameter == field


def test_the_defaults_are_the_chapters():
  params = fsm.PickPlaceParams()
  assert (params.approach_height, params.grasp_height) == (0.055, 0.015)  # m
  assert (params.lift_height, params.carry_height) == (0.12, 0.12)  # m
  assert (params.dwell, params.grip_time) == (0.5, 0.6)  # s
  assert params.limits == (0.07, 0.9, 5.0)  # m/s, m/s^2, m/s^3
  assert params.profile == 'trapezoid' and params.grasp == 'weld'
  assert params.tool_axis == (0.0, 0.0, -1.0)


def test_the_grasp_profile_and_tool_axis_are_checked_by_name():
  with pytest.raises(errors.InvalidParameterError, match=r"^grasp must be one of 'weld',"
                     r" 'friction', got 'glue'"):
    fsm.PickPlaceParams(grasp='glue')
  with pytest.raises(errors.InvalidParameterError, match=r'^profile must be one of'):
    fsm.PickPlaceParams(profile='jerky')
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^a friction grasp needs a tool_axis, got None$'):
    fsm.PickPlaceParams(grasp='friction', tool_axis=None)
  assert fsm.PickPlaceParams(grasp='weld', tool_axis=None).tool_axis is None
  with pytest.raises(errors.InvalidParameterError,
                     match=r'^tool_axis must be non-zero, got \(1e-10, 0\.0, 0\.0\)$'):
    fsm.PickPlaceParams(tool_axis=(1e-10, 0.0, 0.0))
  assert fsm.PickPlaceParams(tool_axis=(1e-8, 0.0, 0.0)).tool_axis == (1e-8, 0.0, 0.0)
  assert fsm.PickPlaceParams(tool_axis=(1e-9, 0.0, 0.0)).tool_axis == (1e-9, 0.0, 0.0)
  with pytest.raises(errors.InvalidParameterError, match=r'^tool_axis must be non-zero'):
    fsm.PickPlaceParams(tool_axis=(np.nextafter(1e-9, 0.0), 0.0, 0.0))
  with pytest.raises(errors.InvalidParameterError, match=r'^tool_axis'):
    fsm.PickPlaceParams(tool_axis=(0.0, 1.0))


def _run(machine, physics, until=None, limit=10000):
  """Steps `machine` on `physics` until DONE or FAILED (or `until(machine)`); returns every
  (state stepped, command)."""
  stepped = []
  for _ in range(limit):
    if machine.done or machine.failed or (until is not None and until(machine)):
      break
    state, command = machine.state, machine.step(physics)
    stepped.append((state, command))
    physics.apply(command)
  return stepped


class _Lagging(KinematicPhysics):
  """The stand-in, a held object rising by `share` of the tool's rise since the grasp; the
  object starts at height 0, so that its rise is the very number the machine compares."""

  def __init__(self, share):
    super().__init__()
    self.share = share
    self.object[2] = 0.0
    self.grasped_at = None  # (tool z, object z) when the weld came on

  def apply(self, command):
    super().apply(command)
    if self.held and self.grasped_at is None:
      self.grasped_at = (self.tool[2], self.object[2])
    if self.held:
      self.object[2] = self.grasped_at[1] + self.share * (self.tool[2] - self.grasped_at[0])


def _lift(share):
  machine = fsm.Machine(fsm.PickPlaceParams(), DT)
  physics = _Lagging(share)
  machine.reset(physics, OPEN)
  for _ in range(5000):
    if machine.state == fsm.DWELL_D or machine.failed:
      break
    physics.apply(machine.step(physics))
  return machine


def test_an_object_that_rises_half_as_far_as_the_gripper_came_along():
  assert fsm.LIFT_FOLLOW_FRACTION == 0.5
  assert _lift(0.5).state == fsm.DWELL_D


@pytest.mark.parametrize('share, moved', [(np.nextafter(0.5, 0.0), 'rose 60.0'),
                                          (0.499, 'rose 59.8'), (0.49, 'rose 58.8'),
                                          (-0.01, 'sank 1.2')])
def test_an_object_that_rises_less_is_not_lifted_by_how_far(share, moved):
  """Judged at the lift's last command, the tool then a step short of its 120 mm."""
  machine = _lift(share)
  assert machine.failed and machine.visited[-2:] == [fsm.LIFT, fsm.FAILED]
  assert machine.failure_reason == (f'not_lifted: the object {moved} mm while the gripper rose'
                                    ' 119.9 mm in LIFT')


def test_the_release_opens_along_the_grip_and_unwelds_at_its_first_step():
  machine, physics = new_machine()
  commands = []
  while not machine.done:
    assert not machine.failed
    state, command = machine.state, machine.step(physics)
    physics.apply(command)
    if state == fsm.RELEASE:
      commands.append(command)
  assert len(commands) == 30
  assert [c.release_weld for c in commands] == [True] + [False] * 29
  openings = [c.gripper_opening for c in commands]
  assert openings[-1] == pytest.approx(OPEN) and 0.0 < openings[0] < 0.01 * OPEN
  assert all(b > a for a, b in zip(openings, openings[1:]))
  assert machine.visited[-2:] == [fsm.RELEASE, fsm.DONE]
  np.testing.assert_allclose(machine.commanded_position, machine.commanded_values)


class _Slipping(KinematicPhysics):
  """The stand-in under a friction grasp, both pads on the cube from the start: once `base`
  is set (the tool's height when LIFT starts) the cube, starting at height 0, rises by `share`
  of the tool's rise."""

  def __init__(self, share):
    super().__init__()
    self.share = share
    self.object[2] = 0.0
    self.contacts = (True, True)
    self.follows = False
    self.base = None

  def apply(self, command):
    super().apply(command)
    if self.base is not None:
      self.object[2] = self.share * (self.tool[2] - self.base)


def _lost_in_lift(share, steps=10, sink=0.0):
  """Runs a friction grasp into LIFT and loses the cube (out from between the pads) after
  `steps` steps of it; returns the machine and the tool's rise then (m)."""
  machine = fsm.Machine(fsm.PickPlaceParams(grasp='friction'), DT)
  physics = _Slipping(share)
  machine.reset(physics, OPEN)
  lifted = 0
  while not machine.failed:
    assert not machine.done
    if machine.state == fsm.LIFT:
      if physics.base is None:
        physics.base = physics.tool[2]
        physics.object[2] -= sink
      lifted += 1
      if lifted > steps:
        physics.between = False
    rise = physics.tool[2] - (physics.base or 0.0)
    physics.apply(machine.step(physics))
  return machine, rise


@pytest.mark.parametrize('share, moved', [(np.nextafter(0.5, 0.0), 'rose'), (0.1, 'rose'),
                                          (-0.1, 'sank')])
def test_a_cube_lost_in_lift_that_rose_under_half_the_gripper_was_never_lifted(share, moved):
  machine, rise = _lost_in_lift(share)
  assert rise > 0.001
  assert machine.failure_reason == (
      f'not_lifted: the object {moved} {abs(share * rise) * 1000:.1f} mm while the gripper rose'
      f' {rise * 1000:.1f} mm in LIFT before it left the grasp')


def test_a_cube_lost_in_lift_that_rose_half_as_far_was_dropped():
  machine, _ = _lost_in_lift(0.5)
  assert machine.failure_reason.startswith('dropped: ')
  assert machine.failure_reason.endswith(' in LIFT')


def test_a_cube_lost_before_the_gripper_rose_was_dropped_though_it_sank():
  machine, rise = _lost_in_lift(1.0, steps=0, sink=0.001)
  assert rise == 0.0
  assert machine.failure_reason.startswith('dropped: ')
  assert machine.failure_reason.endswith(' in LIFT')


class _TwoCubes(KinematicPhysics):
  """The stand-in with a second cube, 'red', by name: the scene's own cube rests where it is,
  and 'red' is the one the tool carries."""

  def __init__(self):
    super().__init__()
    self.default = self.object.copy() + [0.05, 0.05, 0.0]

  def object_position(self, name=None):
    return self.object.copy() if name == 'red' else self.default.copy()


def test_the_lift_judges_the_cube_being_picked_by_its_name():
  machine = fsm.Machine(fsm.PickPlaceParams(), DT, plans.pick('red') + plans.place('red'))
  physics = _TwoCubes()
  machine.reset(physics, OPEN)
  _run(machine, physics, limit=5000)
  assert machine.done, machine.failure_reason


@pytest.mark.parametrize('between', [
    plans.Plan(()), plans.retreat(0.05), plans.wait(0.5),
    plans.wait(0.5, until='at_rest', object='red')], ids=repr)
def test_a_second_pick_turns_the_fingers_for_its_cube_whatever_comes_before(between):
  """After a release, a wait or a retreat, the next pick's grasp reads the physics for the
  fingers' axis."""
  plan = plans.pick_and_place() + between + plans.pick('red') + plans.place('red', 'bin')
  machine = fsm.Machine(fsm.PickPlaceParams(), DT, plan)
  physics = KinematicPhysics()
  machine.reset(physics, OPEN)
  _run(machine, physics)
  assert machine.done, machine.failure_reason
  assert machine.grasp.object_name == 'red'
  assert machine.visited.count(fsm.APPROACH) == 2


# The commands, field by field, and the per-episode state

def test_a_machine_before_its_first_episode_has_commanded_nothing():
  machine = fsm.Machine(fsm.PickPlaceParams(), DT)
  assert machine.state == fsm.APPROACH and machine.visited == [fsm.APPROACH]
  assert machine.commanded_position is None and machine.commanded_values is None
  assert machine.failure_reason is None and machine.moving and not machine.done


def test_a_reset_starts_from_the_tool_point_read_only_and_clears_a_failure():
  machine, physics = new_machine(grasp='friction')
  _run(machine, physics)  # no pad touches: the grasp misses
  assert machine.failed and machine.failure_reason.startswith('grasp_missed: ')
  physics = KinematicPhysics()
  physics.tool = np.array([0.2, 0.1, 0.25])
  machine.reset(physics, OPEN)
  assert machine.failure_reason is None and machine.visited == [fsm.APPROACH]
  assert machine.commanded_values == [0.2, 0.1, 0.25]
  np.testing.assert_array_equal(machine.commanded_position, [0.2, 0.1, 0.25])
  with pytest.raises(ValueError, match='read-only'):
    machine.commanded_position[0] = 0.0


def test_a_plan_without_a_pick_runs_to_done():
  plan = plans.move_to((0.2, 0.1, 0.2)) + plans.wait(0.1)
  machine = fsm.Machine(fsm.PickPlaceParams(grasp='friction'), DT, plan)
  physics = KinematicPhysics()
  machine.reset(physics, OPEN)
  stepped = _run(machine, physics)
  assert machine.done and machine.grasp.object_name is None
  assert [state for state, _ in stepped].count(fsm.WAIT) == 5
  np.testing.assert_allclose(physics.tool, [0.2, 0.1, 0.2])


def test_only_motions_are_moving():
  seen = {}
  machine, physics = new_machine()
  while machine.state != fsm.DWELL_D:
    seen[machine.state] = machine.moving
    physics.apply(machine.step(physics))
  assert seen == {fsm.APPROACH: True, fsm.DWELL_A: False, fsm.DESCEND: True,
                  fsm.DWELL_B: False, fsm.GRASP: False, fsm.DWELL_C: False, fsm.LIFT: True}


class _Squeezing(KinematicPhysics):
  """The stand-in under a friction grasp: both pads touch the cube whenever the fingers are
  closed from their open width, and only then does the cube lie between them."""

  def __init__(self):
    super().__init__()
    self.contacts = (True, True)

  @property
  def between(self):
    return self.opening < OPEN

  @between.setter
  def between(self, value):
    del value  # set by the opening


def _friction_machine(plan=None, physics=None):
  machine = fsm.Machine(fsm.PickPlaceParams(grasp='friction'), DT, plan)
  physics = _Squeezing() if physics is None else physics
  machine.reset(physics, OPEN)
  return machine, physics


def test_a_friction_grasp_is_watched_from_its_grasp_to_its_release_only():
  """The cube lies between the pads only while they are closed: outside the grasp the
  machine must not ask whether it was lost."""
  machine, physics = _friction_machine()
  _run(machine, physics)
  assert machine.done, machine.failure_reason


def test_a_lost_cube_fails_once_and_the_failure_stands():
  machine, physics = _friction_machine()
  _run(machine, physics, until=lambda m: m.state == fsm.MOVE)
  physics.contacts = (False, False)
  physics.penetration = 0.01  # a pad 10 mm in: lost while carried
  _run(machine, physics)
  reason = machine.failure_reason
  assert machine.failed and reason.startswith('fingers_in_object: ')
  for _ in range(5):
    physics.apply(machine.step(physics))
  assert machine.visited.count(fsm.FAILED) == 1 and machine.failure_reason == reason


def _field(commands, name):
  return [getattr(command, name) for command in commands]


def test_a_motion_too_short_to_travel_holds_in_one_command_of_its_whole_segment():
  plan = (plans.pick('red') + plans.move_to((0.2, 0.1, 0.2)) + plans.move_to((0.2, 0.1, 0.2))
          + plans.place('red'))
  machine, physics = _friction_machine(plan)
  stepped = _run(machine, physics)
  assert machine.done, machine.failure_reason
  moves = [command for state, command in stepped if state == fsm.MOVE_TO]
  first, still = moves[:-1], moves[-1]
  assert _field(first, 'step') == list(range(1, len(first) + 1))
  assert all(_field(first, 'solve')) and still.segment.n_steps == still.step
  assert still.segment.travelled and still.segment is not first[-1].segment
  np.testing.assert_array_equal(still.position, first[-1].position)
  assert (still.solve, still.activate_weld, still.release_weld) == (False, False, False)
  assert still.object_name == 'red' and still.gripper_opening == first[-1].gripper_opening
  np.testing.assert_allclose(still.finger_axis, [0.0, 1.0, 0.0])


def test_a_dwell_holds_the_last_target_with_the_grasps_axis_and_opening():
  machine, physics = _friction_machine(plans.pick('red') + plans.place('red'))
  stepped = _run(machine, physics)
  approach = [command for state, command in stepped if state == fsm.APPROACH]
  dwell = [command for state, command in stepped if state == fsm.DWELL_A]
  assert len(dwell) == 25
  for hold in dwell:
    np.testing.assert_array_equal(hold.position, approach[-1].position)
    assert (hold.solve, hold.segment, hold.step) == (False, None, 0)
    assert (hold.activate_weld, hold.release_weld, hold.object_name) == (False, False, 'red')
    assert hold.gripper_opening == OPEN
    np.testing.assert_allclose(hold.finger_axis, [0.0, 1.0, 0.0])


class _TurnedRed(_Squeezing):
  """The squeezing stand-in whose cube 'red' is turned 30 degrees about the vertical."""

  YAW = np.radians(30.0)

  def object_rotation(self, name=None):
    if name != 'red':
      return np.eye(3)
    c, s = np.cos(self.YAW), np.sin(self.YAW)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize('between', [
    plans.Plan(()), plans.retreat(0.05), plans.wait(0.5), plans.wait(0.0),
    plans.wait(0.5, until='at_rest')], ids=repr)
def test_a_second_friction_pick_turns_the_fingers_to_its_cubes_faces(between):
  """After a release, a retreat or a wait (of no steps too), the next pick's grasp reads
  the physics: the fingers turn from the first cube's face normal to the turned cube's."""
  plan = plans.pick_and_place() + between + plans.pick('red') + plans.place('red', 'bin')
  machine, physics = _friction_machine(plan, _TurnedRed())
  first_axis = machine.finger_axis.copy()
  _run(machine, physics, until=lambda m: m.grasp.object_name == 'red')
  assert not machine.failed, machine.failure_reason
  np.testing.assert_allclose(first_axis, [0.0, 1.0, 0.0])
  yaw = _TurnedRed.YAW
  np.testing.assert_allclose(machine.finger_axis, [-np.sin(yaw), np.cos(yaw), 0.0])


class _RedOffTheShelf(KinematicPhysics):
  """The stand-in whose default cube rests 5 cm away on a shelf 10 cm higher, and 'red' is
  the cube the tool carries: a machine reading the default's position for red's grasp would
  place red 5 cm off and judge its lift by the shelf's height."""

  def object_position(self, name=None):
    if name == 'red':
      return self.object.copy()
    return self.object + [0.05, 0.05, 0.10]


def test_a_grasp_measures_its_offset_and_heights_on_the_cube_it_picks():
  machine = fsm.Machine(fsm.PickPlaceParams(), DT, plans.pick('red') + plans.place('red'))
  physics = _RedOffTheShelf()
  machine.reset(physics, OPEN)
  _run(machine, physics)
  assert machine.done, machine.failure_reason
  np.testing.assert_allclose(physics.object[:2], physics.goal[:2], atol=1e-9)
