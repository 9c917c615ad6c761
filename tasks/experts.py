"""The packaged experts of the agent tasks: the scripted machines as policies.

An expert is a policy, `expert(time_step) -> action`, bound to one
environment's task and physics: it reads the simulation's state (it is a
privileged, scripted teacher, not a learner), so any argument serves, a
dm_env `TimeStep` or a Gymnasium observation. It notices a new episode by the
task's `episode_index` and starts its machine over. Actions are in the task's
action mode and always within the action spec.
"""

from cx4_suite import fsm
from cx4_suite import ik
from cx4_suite import motion
from cx4_suite.tasks import common


class PickPlaceExpert:
  """The chapter's fourteen-state machine driving an agent pick-and-place task."""

  def __init__(self, task, physics):
    self._task = task
    self._physics = physics
    self._machine = fsm.PickPlaceMachine(task.params, common.CONTROL_TIMESTEP)
    self._follower = None
    if task.actions.mode == 'joint':
      self._follower = fsm.IkFollower(ik.arm_solver(physics), task.params.tool_axis)
    self._episode = None

  @property
  def machine(self):
    """The expert's `fsm.PickPlaceMachine`."""
    return self._machine

  def __call__(self, time_step=None):
    del time_step  # the expert reads the physics
    physics = self._physics
    if self._episode != self._task.episode_index:
      self._episode = self._task.episode_index
      self._machine.reset(physics, self._task.open_width(physics))
      if self._follower is not None:
        self._follower.reset(physics.arm_joint_positions())
    command = self._machine.step(physics)
    joints = self._follower.follow(command) if self._follower is not None else None
    return self._task.actions.expert_action(joints, command, physics)


class ReachExpert:
  """One profiled straight motion from the tool point's start to the target, then holding it."""

  def __init__(self, task, physics):
    self._task = task
    self._physics = physics
    self._follower = None
    if task.actions.mode == 'joint':
      self._follower = fsm.IkFollower(ik.arm_solver(physics), task.tool_axis)
    self._episode = None
    self._segment = None
    self._step = 0

  def __call__(self, time_step=None):
    del time_step  # the expert reads the physics
    physics = self._physics
    if self._episode != self._task.episode_index:
      self._episode = self._task.episode_index
      start = physics.end_effector_position()
      self._segment = motion.Segment(start, self._task.target - start, self._task.profile,
                                     self._task.limits, common.CONTROL_TIMESTEP)
      self._step = 0
      if self._follower is not None:
        self._follower.reset(physics.arm_joint_positions())
    self._step += 1
    moving = self._step <= self._segment.n_steps
    command = fsm.Command(self._segment.position(self._step), moving, self._step == 1,
                          self._segment, self._step, None, 0.0, False, False)
    joints = self._follower.follow(command) if self._follower is not None else None
    return self._task.actions.expert_action(joints, command, physics)
