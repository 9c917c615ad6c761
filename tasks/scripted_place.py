"""The scripted pick-and-place: the chapter's state machine carries the object (21.5).

`before_step` runs the machine (`fsm.Machine`) through the task's plan and
follows its commands through IK (`follower.IkFollower`); the action spec is
empty. An episode ends once the machine is done and the object has settled
for the settle time, or when the machine fails, and is judged as
`manipulation.PickPlaceTask` judges it, its failures named in order: an obstacle
touched, the machine's own failure, the tool falling behind its command, the time
limit, and then where the object rests.
"""

import math

import numpy as np

from cx4_suite import failures
from cx4_suite import follower
from cx4_suite import fsm
from cx4_suite import motion
from cx4_suite.tasks import checks
from cx4_suite.tasks import common
from cx4_suite.tasks import manipulation
from cx4_suite.tasks import rewards
from cx4_suite.tasks import scenes

# The one-entry observations of each state and flag, copied into every observation.
_STATE_VALUES = {state: np.array([float(index)]) for state, index in fsm.STATE_INDEX.items()}
_FLAGS = {False: np.zeros(1), True: np.ones(1)}


class ScriptedPickPlace(manipulation.PickPlaceTask):
  """The chapter's state machine carries the object; the action spec is empty."""

  def __init__(self, params, tolerance, randomize=False, support=None,
               settle_time=manipulation.SETTLE_TIME, random=None, plan=None,
               separation=scenes.MIN_SEPARATION):
    super().__init__(params, tolerance, randomize, support, random, plan, separation)
    self._settle_steps = motion.steps_of(settle_time, common.CONTROL_TIMESTEP)
    self._machine = fsm.Machine(params, common.CONTROL_TIMESTEP, self.plan)
    self._follower = None
    self._obstacles = False  # whether the scene has obstacles to watch
    self._gripper_opening = None  # m, the fingers' target last set
    self._settled = 0
    self._worst_tracking = 0.0
    self._done_time = None

  states = tuple(fsm.STATE_INDEX)  # the chapter's fourteen, FAILED, the other primitives'

  @property
  def state(self):
    """The state machine's state (before the first episode, the plan's first: 'APPROACH'
    for a plan that starts with a pick, 'WAIT' for one that starts with a wait)."""
    return self._machine.state

  @property
  def commanded_position(self):
    return self._machine.commanded_position

  @property
  def follower(self):
    """The `follower.IkFollower` that turns the machine's commands into joint targets."""
    return self._follower

  @property
  def _finished(self):
    """Whether the machine is done and the object has had the settle time since."""
    return self._machine.done and self._settled >= self._settle_steps

  def set_up(self, physics):
    super().set_up(physics)
    self._follower = follower.IkFollower(self.solver, self.params.tool_axis)
    self._obstacles = bool(physics.obstacle_geom_ids)

  def start_episode(self, physics):
    if self.randomize:  # a fixed scene was checked when the task was made
      checks.check_plan_reachable(self.solver, self.params, physics, checks.Origins(), self.plan)
    self._follower.reset(physics.arm_joint_positions())
    self._machine.reset(physics, self.open_width(physics))
    self._gripper_opening = self.open_width(physics)  # as the episode's start set it
    self._settled = 0
    self._worst_tracking = 0.0
    self._done_time = None

  def action_spec(self, physics):
    return common.NO_ACTION

  def before_step(self, action, physics):
    common.CHECK_NO_ACTION(action)
    command = self._machine.step(physics)
    if command.solve:  # else the servos keep their targets
      physics.set_arm_targets(self._follower.follow(command))
    if command.gripper_opening != self._gripper_opening:
      self._gripper_opening = command.gripper_opening
      physics.set_gripper_opening(command.gripper_opening)
    if command.activate_weld:
      physics.activate_weld(command.object_name)
    if command.release_weld:
      physics.release_weld(command.object_name)

  def after_step(self, physics):
    if self._obstacles:
      self.watch_obstacles(physics)
    machine = self._machine
    if machine.moving:
      x, y, z = physics.views.end_effector_position.tolist()
      cx, cy, cz = machine.commanded_values
      x, y, z = x - cx, y - cy, z - cz
      error = (x * x + y * y + z * z) ** 0.5
      if error > self._worst_tracking:
        self._worst_tracking = error
    elif machine.done:
      if self._done_time is None:
        self._done_time = round(float(physics.data.time), 9)
      self._settled += 1
    if self.several_placements:
      self.watch_placements(physics)
    if self.visualize_reward:
      super().after_step(physics)

  def get_observation(self, physics):
    obs = self.scene_observations(physics)
    obs['state'] = _STATE_VALUES[self._machine.state].copy()
    obs['weld_active'] = _FLAGS[physics.weld_active()].copy()
    return obs

  def get_reward(self, physics):
    """The mean over the plan's placements of each object on its target
    (`rewards.object_on_goal`), measured from where the object rests once placed."""
    sites = physics.views.site_positions
    total = 0.0
    for place in self.resting:
      distance = math.dist(sites[place.object_site].tolist(),
                           manipulation.rest_position(sites, place))
      total += rewards.object_on_goal(distance, manipulation.TOLERANCE.xy)
    return total / len(self.resting)

  def get_termination(self, physics):
    if self._machine.failed or self._finished:
      return 0.0
    return None

  def success(self, physics):
    """Whether the machine is done, the object settled, and it rests on the goal, released."""
    return self._finished and super().success(physics)

  def failure_reason(self, physics):
    machine = self._machine
    facts = self.facts(physics)
    if self._finished and self._succeeded(facts):
      return ''
    if self.obstacles.collided:
      return self.obstacles.reason()
    if machine.failed:
      return machine.failure_reason
    if self._worst_tracking > manipulation.TRACKING_LIMIT:
      return failures.reason(
          failures.TRACKING, f'the tool point fell {self._worst_tracking * 1000:.1f} mm behind'
                             f' its command (allowed {manipulation.TRACKING_LIMIT * 1000:g} mm)')
    if not self._finished:
      return failures.reason(failures.TIMEOUT, f'in {machine.state} at {physics.data.time:.2f} s')
    return self._failure(facts)

  def episode_metrics(self, physics):
    metrics = super().episode_metrics(physics)
    machine = self._machine
    metrics.update(
        final_state=machine.state,
        states=','.join(machine.visited),
        ik_failures=int(self._follower.ik_failures),
        worst_ik_error_mm=1000.0 * self._follower.worst_ik_error,
        worst_tracking_error_mm=1000.0 * self._worst_tracking,
        cycle_time=self._done_time if self._done_time is not None else float('nan'))
    return metrics
