"""Success pays best: measured with policies, on every agent task.

The reward is Markov (`rewards.paid`): 1 while the task succeeds, a shaping below 1
otherwise, one less where the episode ends on success. So, from any prefix of an episode,
succeeding earns more than any continuation that does not, with or without termination,
undiscounted and discounted: each test below drives a policy that succeeds and adversaries
that exploit the shaping without succeeding (hovering just outside the tolerance, oscillating
in and out of it, never releasing, squeezing without lifting, throwing) from the same state,
and the fastest successes (a full-speed reach, a push of the cube across the floor) against
the failures. A push is a success where the cube comes to rest on its goal, as in
Gymnasium-Robotics' and Meta-World's pick-and-place; it never engages the weld.
"""

import copy

import numpy as np
import pytest

import cx4_suite
from cx4_suite import suite
from cx4_suite.tasks import experts
from cx4_suite.tasks import reach

GAMMAS = (1.0, 0.99)
STAY_CLOSED = np.array([0.0, 0.0, 0.0, 0.0, -1.0])  # ee_delta: keep still, fingers closed
STAY_OPEN = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
PICK_PLACE = {'controller': 'agent', 'action': 'ee_delta', 'randomize': True}
PICK_PLACE_TASKS = ('pick_place', 'pick_place_friction', 'stack')
CLOSED_GAP = 0.04  # m between the closed fingers' pads (the chapter's 21.4)


def _load(task_name, kwargs, seed, terminate):
  return suite.load('cx4', task_name,
                    task_kwargs={**kwargs, 'random': seed, 'terminate_on_success': terminate})


def _run(env, policy, time_step):
  """Steps `env` from `time_step` to its end under `policy(env, time_step)`; returns the
  rewards and whether the last step succeeded."""
  rewards = []
  while not time_step.last():
    time_step = env.step(policy(env, time_step))
    rewards.append(time_step.reward)
  return np.array(rewards), bool(env.task.success(env.physics))


def _discounted(rewards, gamma):
  return float(np.sum(rewards * gamma ** np.arange(len(rewards))))


def _expert(env, time_step):
  return cx4_suite.expert_policy(env)(time_step)


class _Expert:
  """The task's packaged expert, bound to the environment it is first called with."""

  def __init__(self):
    self.policy = None

  def __call__(self, env, time_step):
    if self.policy is None:
      self.policy = cx4_suite.expert_policy(env)
    return self.policy(time_step)


class _HoverOutside(_Expert):
  """Reach's expert aimed 1.2 cm above the target: just outside the 1 cm tolerance."""

  def __call__(self, env, time_step):
    if self.policy is None:
      self.policy = cx4_suite.expert_policy(env)
    observation = env.task.get_observation(env.physics)
    observation['target_position'] = observation['target_position'] + [0.0, 0.0, 0.012]
    return self.policy.act(observation)


class _Oscillate(_Expert):
  """Reach's expert, its target moved 2 cm up and back every 10 steps, and up for the last 20
  steps of the episode: in and out of the tolerance, out at the end."""

  def __init__(self):
    super().__init__()
    self.steps = 0

  def __call__(self, env, time_step):
    if self.policy is None:
      self.policy = cx4_suite.expert_policy(env)
    self.steps += 1
    observation = env.task.get_observation(env.physics)
    out = (self.steps // 10) % 2 or env.task.steps_left(env.physics) < 20
    if out:
      observation['target_position'] = observation['target_position'] + [0.0, 0.0, 0.02]
    return self.policy.act(observation)


class _NeverRelease(_Expert):
  """The expert until it would let go; then it holds the object where it is."""

  def __call__(self, env, time_step):
    action = super().__call__(env, time_step)
    return STAY_CLOSED if self.policy.phase in ('open', 'retreat') else action


class _StayStill(_Expert):
  """Holds whatever it holds where it is, the fingers closed: a squeeze without lifting."""

  def __call__(self, env, time_step):
    return STAY_CLOSED


class _Throw(_Expert):
  """Lets go at once, carrying on the expert's motion: the object falls where it is."""

  def __call__(self, env, time_step):
    action = super().__call__(env, time_step).copy()
    action[4] = 1.0
    return action


def _full_speed_reach(env, time_step):
  """The reference driven at the full action straight at the target: faster than the
  expert's 0.15 m/s cruise."""
  observation = time_step.observation
  offset = (observation['target_position'] - observation['reference_position']) / (
      env.task.action_scale)
  return np.append(np.clip(offset, -1.0, 1.0), [0.0, -1.0])


class _Push:
  """Pushes the cube across the floor towards its goal with the fingers closed around nothing:
  over a point behind the cube (the fingers' axis along the push, the cube between the pads
  near the rear one), down to the grasp height, then across, steering so that the rear pad
  drives the cube at the goal, until the cube is within 5 mm of `reach_fraction` of the way
  there; then open and up. It never grasps."""

  def __init__(self, reach_fraction=1.0):
    self.reach_fraction = reach_fraction
    self.end = None
    self.phase = 'over'
    self.welded = False

  def _waypoint(self, env, observation):
    """Returns (phase's waypoint, fingers' axis (x, y), opening), the phase advanced."""
    cube = observation['object_position']
    if self.end is None:
      goal = np.append(observation['goal_xy'], cube[2])
      self.end = cube + self.reach_fraction * (goal - cube)
    offset = self.end - cube
    direction = offset / max(np.linalg.norm(offset), 1e-9)
    behind = 0.5 * CLOSED_GAP - env.physics.object_half_size()  # tool to cube, pad touching
    low = env.task.params.grasp_height
    tool = observation['end_effector_position']
    if self.phase == 'over':
      waypoint = cube + (behind - 0.004) * direction + [0.0, 0.0, 0.06]
      if np.linalg.norm(tool - waypoint) < 0.003:
        self.phase, self.axis = 'down', direction[:2]
    if self.phase == 'down':
      waypoint = cube + (behind - 0.004) * direction + [0.0, 0.0, low]
      if np.linalg.norm(tool - waypoint) < 0.003:
        self.phase = 'push'
    if self.phase == 'push':
      ahead = min(np.linalg.norm(offset), 0.01)
      waypoint = cube + (behind + ahead) * direction + [0.0, 0.0, low]
      if np.linalg.norm(offset[:2]) < 0.005:
        self.phase, self.last = 'up', tool + [0.0, 0.0, 0.06]
    if self.phase == 'up':
      return self.last, None, env.task.actions.travel
    axis = self.axis if self.phase != 'over' else direction[:2]
    return waypoint, tuple(axis), 0.0

  def __call__(self, env, time_step):
    observation = time_step.observation
    self.welded |= bool(observation['weld_active'][0])
    waypoint, axis, opening = self._waypoint(env, observation)
    reference = observation['reference_position'].tolist()
    return env.task.actions.action_for(experts.reference_step(reference, list(waypoint)), axis,
                                       opening, reference,
                                       tuple(observation['finger_reference'].tolist()))


def _prefix(env, phase):
  """Runs the expert to the first step it decides `phase`; returns that time step."""
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  while expert.phase != phase:
    assert not time_step.last(), phase
    time_step = env.step(expert(time_step))
    expert.act(env.task.get_observation(env.physics))  # the phase of the next decision
  return time_step


def _branches(task_name, kwargs, seed, terminate, phase, continuations):
  """Returns {name: (rewards, success)} of each continuation from the same prefix (the expert
  to `phase`), each from a copy of the environment there."""
  env = _load(task_name, kwargs, seed, terminate)
  time_step = _prefix(env, phase)
  return {name: _run(copy.deepcopy(env), make(), time_step)
          for name, make in continuations.items()}


def _assert_success_pays_best(branches, terminate):
  successes = {name: r for name, (r, success) in branches.items() if success}
  failures = {name: r for name, (r, success) in branches.items() if not success}
  assert 'expert' in successes and failures, {n: s for n, (_, s) in branches.items()}
  for gamma in GAMMAS:
    worst_success = min(_discounted(r, gamma) for r in successes.values())
    for name, rewards in failures.items():
      assert _discounted(rewards, gamma) < worst_success, (name, gamma, terminate)


REACH_CONTINUATIONS = {'expert': _Expert, 'hover_outside': _HoverOutside,
                       'full_speed': lambda: _full_speed_reach}
PICK_PLACE_CONTINUATIONS = {'expert': _Expert, 'never_release': _NeverRelease,
                            'stay_still': _StayStill, 'throw': _Throw}


@pytest.mark.parametrize('terminate', [True, False])
@pytest.mark.parametrize('seed', [0, 1])
def test_on_reach_succeeding_beats_hovering_from_the_same_state(seed, terminate):
  branches = _branches('reach', {'action': 'ee_delta'}, seed, terminate, 'reach',
                       REACH_CONTINUATIONS)
  assert branches['full_speed'][1] and not branches['hover_outside'][1]
  _assert_success_pays_best(branches, terminate)


@pytest.mark.slow
@pytest.mark.parametrize('terminate', [True, False])
@pytest.mark.parametrize('task_name', PICK_PLACE_TASKS)
def test_on_pick_and_place_succeeding_beats_every_exploit_from_the_same_carry(task_name,
                                                                              terminate):
  for seed in (0, 1):
    branches = _branches(task_name, PICK_PLACE, seed, terminate, 'carry',
                         PICK_PLACE_CONTINUATIONS)
    _assert_success_pays_best(branches, terminate)


@pytest.mark.slow
@pytest.mark.parametrize('terminate', [True, False])
def test_every_step_short_of_success_pays_less_than_every_succeeding_step(terminate):
  """With termination: at most -0.1 short of success (the shaping tops out at 0.9), 0 on it;
  without: below 1 short of it, 1 on it. Over the expert's and the exploits' episodes."""
  seen = {True: [], False: []}
  for task_name, kwargs, make in [('reach', {'action': 'ee_delta'}, _HoverOutside),
                                  ('reach', {'action': 'ee_delta'}, _Expert),
                                  ('pick_place', PICK_PLACE, _Expert),
                                  ('pick_place', PICK_PLACE, _NeverRelease)]:
    env = _load(task_name, kwargs, 0, terminate)
    policy, time_step = make(), env.reset()
    while not time_step.last():
      time_step = env.step(policy(env, time_step))
      seen[bool(env.task.success(env.physics))].append(time_step.reward)
  top = 0.0 if terminate else 1.0
  assert seen[True] and set(seen[True]) == {top}
  assert max(seen[False]) <= top - 0.1 and min(seen[False]) >= top - 1.0


@pytest.mark.slow
@pytest.mark.parametrize('task_name', ['reach', 'reach_easy'])
def test_a_full_speed_reach_succeeds_sooner_and_out_earns_the_expert(task_name):
  """The expert is scripted (0.15 m/s), not return-optimal: a faster success earns more, as a
  Markov reward in which success pays best must pay it."""
  for seed in (0, 1):
    for terminate in (True, False):
      returns, lengths = {}, {}
      for name, policy in (('expert', _Expert()), ('full_speed', _full_speed_reach)):
        env = _load(task_name, {'action': 'ee_delta'}, seed, terminate)
        rewards, success = _run(env, policy, env.reset())
        assert success, (name, seed)
        returns[name] = _discounted(rewards, 0.99)
        lengths[name] = env.task.success_metrics()['success_fraction']
      assert returns['full_speed'] > returns['expert'], (seed, terminate, returns)
      assert lengths['full_speed'] >= lengths['expert']


def test_an_oscillation_in_and_out_of_the_tolerance_earns_less_than_holding_it():
  """Without termination a return counts the steps in success: an agent that leaves the
  target and comes back earns less than one that stays, and ends failed though it succeeded
  on some steps (any_success)."""
  returns, metrics = {}, {}
  for name, make in (('expert', _Expert), ('oscillate', _Oscillate)):
    env = _load('reach', {'action': 'ee_delta'}, 0, False)
    rewards, _ = _run(env, make(), env.reset())
    returns[name] = rewards.sum()
    metrics[name] = env.task.episode_metrics(env.physics)
  assert metrics['expert']['success'] and metrics['expert']['any_success']
  assert not metrics['oscillate']['success'] and metrics['oscillate']['any_success']
  assert metrics['oscillate']['success_fraction'] < metrics['expert']['success_fraction']
  assert returns['oscillate'] < returns['expert']


@pytest.mark.slow
@pytest.mark.parametrize('seed', [0, 1])
def test_a_closed_finger_push_never_welds_and_succeeds_only_where_the_cube_rests_on_the_goal(
    seed):
  kwargs = {'controller': 'agent', 'action': 'ee_delta', 'randomize': True}
  pushed = {}
  for fraction in (1.0, 0.7):
    env = _load('pick_place', kwargs, seed, True)
    push = _Push(fraction)
    _, success = _run(env, push, env.reset())
    pushed[fraction] = (success, env.task.episode_metrics(env.physics), push.welded)
  on_goal, short = pushed[1.0], pushed[0.7]
  assert not on_goal[2] and not short[2]  # the weld never came on
  assert on_goal[0] and on_goal[1]['final_distance'] < 0.03
  assert not short[0] and short[1]['failure_reason'].startswith('timeout:')
  assert 'off_goal: the object rests' in short[1]['failure_reason']


def test_the_weld_engages_when_the_fingers_close_around_the_cube():
  """The expert's grasp: open fingers lowered around the cube, then closed: welded on the step
  the opening passes 20% of the travel, not before."""
  env = _load('pick_place', {'controller': 'agent', 'action': 'ee_delta'}, 0, True)
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  travel = env.task.actions.travel
  openings = []
  while not time_step.observation['weld_active'][0]:
    openings.append(env.physics.finger_opening())
    time_step = env.step(expert(time_step))
  assert openings[-1] >= 0.2 * travel > env.physics.finger_opening()
  assert env.physics.object_between_fingers()


def test_hold_pays_one_only_while_the_pose_is_held():
  env = suite.load('cx4', 'hold', task_kwargs={'time_limit': 0.2})
  time_step = env.reset()
  home = np.zeros(7)
  home[:6] = env.task.actions.action_for(env.physics.home_arm_pose(), 0.0)[:6]
  home[6] = -1.0
  time_step = env.step(home)
  assert time_step.reward == 1.0 and env.task.success(env.physics)
  bent = home.copy()
  bent[:3] += 0.05  # about 0.1 rad off home in the three large joints
  for _ in range(5):
    time_step = env.step(bent)
  assert not env.task.success(env.physics) and 0.0 < time_step.reward < 1.0


@pytest.mark.parametrize('steps', [25, 250])
def test_holding_the_pose_earns_more_than_holding_just_outside_it(steps):
  """hold (no expert, no termination): servo targets at home against targets 0.015 rad off in
  every joint, just outside the 0.01 rad success, over the same episode."""
  def returns(offset):
    env = suite.load('cx4', 'hold', task_kwargs={'time_limit': steps * 0.02})
    env.reset()
    action = env.task.actions.action_for(env.physics.home_arm_pose() + offset, 0.0)
    rewards = []
    time_step = env.reset()
    while not time_step.last():
      time_step = env.step(action)
      rewards.append(time_step.reward)
    return np.array(rewards), env.task.success(env.physics)
  home, held = returns(0.0)
  off, off_held = returns(0.015)
  assert held and not off_held
  for gamma in GAMMAS:
    assert _discounted(off, gamma) < _discounted(home, gamma)


def test_reach_tolerance_is_one_centimetre_and_reach_easy_five():
  """README: reach succeeds within 1 cm, reach_easy within 5 cm; just inside pays the success
  reward, just outside the shaping."""
  for task_name, tolerance in (('reach', 0.01), ('reach_easy', 0.05)):
    env = suite.load('cx4', task_name, task_kwargs={'action': 'ee_delta', 'random': 0})
    env.reset()
    target = env.physics.end_effector_position()
    for offset, succeeds in ((tolerance * 0.999, True), (tolerance * 1.001, False)):
      env.task.target = target + [0.0, 0.0, offset]
      assert env.task.success(env.physics) is succeeds, (task_name, offset)
      assert (env.task.get_reward(env.physics) == 0.0) is succeeds
  assert reach.TOLERANCE == 0.01
