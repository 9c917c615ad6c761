"""The IK follower: commands of the state machine turned into joint targets, on the machine's
kinematic stand-in for the physics and a linear stand-in for the IK."""

import math

import numpy as np
import pytest

from cx4_suite import follower
from cx4_suite import ik
from cx4_suite import motion

from kinematic import DT, START  # pylint: disable=wrong-import-order
from kinematic import new_machine as _machine  # the machine on its kinematic stand-in


class LinearSolver:
  """A stand-in IK whose solution is the target's coordinates: joints = (x, y, z, 0, 0, 0)."""
  n_joints = 6

  def __init__(self):
    self.calls = 0

  def forget(self):
    """Nothing to forget: the stand-in keeps no Jacobian."""

  def solve(self, initial, target, axis=None, finger=None):
    del initial, axis, finger
    self.calls += 1
    joints = np.concatenate([target, np.zeros(3)])
    return ik.IkResult(joints, self.calls % 2 == 0, 1e-3 * self.calls, 0.0, 1)


@pytest.mark.parametrize('spacing', [None, 0.005, 0.01, 0.05])
def test_the_ik_follower_lands_every_step_on_the_line_and_holds_between_motions(spacing):
  solver = LinearSolver()
  ik_follower = follower.IkFollower(solver, (0.0, 0.0, -1.0), knot_spacing=spacing)
  machine, physics = _machine()
  ik_follower.reset(np.concatenate([START, np.zeros(3)]))
  held, solving_steps, segments = None, 0, {}
  while not machine.done:
    command = machine.step(physics)
    physics.apply(command)
    joints = ik_follower.follow(command).copy()
    if command.solve:
      # Interpolated or solved, the joints map onto the commanded point: the solver is linear.
      np.testing.assert_allclose(joints[:3], command.position, atol=1e-12)
      held = joints
      solving_steps += 1
      # The segment is kept with its id, so that a later one cannot reuse the id.
      segments[id(command.segment)] = (command.segment, command.segment.profile.distance)
    elif held is not None:
      np.testing.assert_array_equal(joints, held)  # dwells and grips keep the last targets
  if spacing is None:
    assert solver.calls == solving_steps
  else:
    # Each knot lies as far as it can within the spacing: more than half of it on, as a
    # control step travels at most 1.4 mm (0.07 m/s).
    assert solver.calls <= sum(math.ceil(2 * length / spacing) + 1
                               for _, length in segments.values())
    assert solver.calls < solving_steps / 2
  assert ik_follower.ik_failures == (solver.calls + 1) // 2
  assert ik_follower.worst_ik_error == pytest.approx(1e-3 * solver.calls)


@pytest.mark.parametrize('profile', ['trapezoid', 'scurve', 'step'])
def test_a_segments_positions_are_its_steps_positions_bit_for_bit(profile):
  segment = motion.Segment([0.1, 0.2, 0.3], [0.05, -0.02, 0.1], profile, (0.07, 0.9, 5.0), 0.02)
  positions = segment.positions(segment.n_steps + 5)  # and some steps past its end
  assert not positions.flags.writeable
  for step, row in enumerate(positions):
    np.testing.assert_array_equal(row, segment.position(step))
  knot, fraction = segment.knot_after(1, segment.fraction(1), 0.01)
  assert 1 <= knot <= segment.n_steps and fraction == segment.fraction(knot)
  assert segment.fraction(knot) - segment.fraction(1) <= 0.01 / segment.profile.distance
  assert (knot == segment.n_steps
          or segment.fraction(knot + 1) - segment.fraction(1) > 0.01 / segment.profile.distance)


def test_failures_count_only_as_far_as_the_commands_reached():
  solver = LinearSolver()
  ik_follower = follower.IkFollower(solver, (0.0, 0.0, -1.0), knot_spacing=0.01)
  ik_follower.reset(np.zeros(6))
  segment = motion.Segment(np.zeros(3), [0.1, 0.0, 0.0], 'trapezoid', (0.07, 0.9, 5.0), DT)
  table = ik_follower.follow_segment(segment, None)
  assert table.shape == (segment.n_steps + 1, 6) and not table.flags.writeable
  assert solver.calls >= 10  # every knot of the 10 cm solved at once, every 1 cm at most
  assert ik_follower.ik_failures == 0 and ik_follower.worst_ik_error == 0.0  # none reached
  ik_follower.reach(1)  # the first knot is solved at step 1: the stand-in's call 1 fails
  assert ik_follower.ik_failures == 1 and ik_follower.worst_ik_error == pytest.approx(1e-3)
  ik_follower.reach(segment.n_steps)
  assert ik_follower.ik_failures == (solver.calls + 1) // 2
  assert ik_follower.worst_ik_error == pytest.approx(1e-3 * solver.calls)
  np.testing.assert_array_equal(ik_follower.joints, table[-1])
