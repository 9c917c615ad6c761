"""The state machine's rules at their edges, on the kinematic stand-in: its parameters at
each bound (the bound accepted, just past it refused by name), the lift's judgement on both
sides of half the gripper's rise, and the release's steps counted."""

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import fsm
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
  with pytest.raises(errors.InvalidParameterError, match=r'^tool_axis'):
    fsm.PickPlaceParams(tool_axis=(0.0, 1.0))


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
                                          (0.49, 'rose 58.8'), (-0.01, 'sank 1.2')])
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
