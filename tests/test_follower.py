"""The IK follower: commands of the state machine turned into joint targets, on the machine's
kinematic stand-in for the physics and a linear stand-in for the IK."""

import math

import numpy as np
import pytest

from cx4_suite import follower
from cx4_suite import ik

from test_fsm import START, _machine  # the machine on its kinematic stand-in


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
