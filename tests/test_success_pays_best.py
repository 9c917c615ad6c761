"""Success pays best: on every agent task, adversarial policies that exploit the dense reward
without succeeding (hover just outside the tolerance, never release, squeeze or push without
lifting, throw) earn less than the expert on the same seeds, with and without termination on
success, undiscounted and discounted."""

import numpy as np
import pytest

import cx4_suite
from cx4_suite import suite
from cx4_suite.tasks import reach

SEEDS = (0, 1)
GAMMAS = (1.0, 0.99)
STAY_CLOSED = np.array([0.0, 0.0, 0.0, 0.0, -1.0])  # ee_delta: keep still, fingers closed
STAY_OPEN = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
CARRYING = ('lift', 'carry', 'lower', 'open', 'retreat')


def _never_release(expert, time_step):
  """The expert until it would let go; then it holds the object where it is."""
  action = expert(time_step)
  return STAY_CLOSED if expert.phase in ('open', 'retreat') else action


def _squeeze_without_lifting(expert, time_step):
  """The expert until the grasp holds; then it squeezes on the spot."""
  action = expert(time_step)
  return STAY_CLOSED if expert.phase in CARRYING else action


def _push_with_closed_fingers(expert, time_step):
  """The expert's motions with the fingers always closed: it cannot grasp, only push."""
  action = expert(time_step).copy()
  action[4] = -1.0
  return action


class _Thrower:
  """The expert until it has carried the object halfway; then it lets go on the move."""

  def __init__(self):
    self.thrown = False

  def __call__(self, expert, time_step):
    action = expert(time_step).copy()
    if expert.phase == 'carry' and np.linalg.norm(time_step.observation['object_to_goal'][:2]) < 0.08:
      self.thrown = True
    if self.thrown:
      return STAY_OPEN if expert.phase not in CARRYING else np.append(action[:4], 1.0)
    return action


def _hover_outside(expert, time_step):
  """Reach's expert aimed 1.2 cm above the target: just outside the 1 cm tolerance."""
  del time_step
  observation = expert._task.get_observation(expert._physics)  # pylint: disable=protected-access
  observation['target_position'] = observation['target_position'] + [0.0, 0.0, 0.012]
  return expert.act(observation)


def _returns(task_name, kwargs, adversary, seed):
  """Returns the episode's rewards under `adversary(expert, time_step)` (None: the expert)."""
  env = suite.load('cx4', task_name, task_kwargs={**kwargs, 'random': seed})
  expert = cx4_suite.expert_policy(env)
  time_step = env.reset()
  rewards = []
  while not time_step.last():
    action = expert(time_step) if adversary is None else adversary(expert, time_step)
    time_step = env.step(action)
    rewards.append(time_step.reward)
  return np.array(rewards), env.task.success(env.physics)


def _discounted(rewards, gamma):
  return float(np.sum(rewards * gamma ** np.arange(len(rewards))))


PICK_PLACE_ADVERSARIES = {'never_release': lambda: _never_release,
                          'squeeze_without_lifting': lambda: _squeeze_without_lifting,
                          'push_with_closed_fingers': lambda: _push_with_closed_fingers,
                          'throw': _Thrower}
CASES = [('reach', {'action': 'ee_delta'}, 'hover_outside', lambda: _hover_outside)] + [
    (task_name, {'controller': 'agent', 'action': 'ee_delta', 'randomize': True}, name, make)
    for task_name in ('pick_place', 'pick_place_friction', 'stack')
    for name, make in PICK_PLACE_ADVERSARIES.items()]


@pytest.mark.slow
@pytest.mark.parametrize('terminate', [True, False])
@pytest.mark.parametrize('task_name, kwargs, name, make', CASES,
                         ids=[f'{case[0]}-{case[2]}' for case in CASES])
def test_no_adversary_earns_what_the_expert_earns(task_name, kwargs, name, make, terminate):
  kwargs = {**kwargs, 'terminate_on_success': terminate}
  for seed in SEEDS:
    expert_rewards, expert_success = _returns(task_name, kwargs, None, seed)
    adversary_rewards, adversary_success = _returns(task_name, kwargs, make(), seed)
    assert expert_success and not adversary_success, (name, seed)
    for gamma in GAMMAS:
      expert_return = _discounted(expert_rewards, gamma)
      adversary_return = _discounted(adversary_rewards, gamma)
      assert adversary_return < expert_return, (name, seed, gamma, adversary_return,
                                                expert_return)


@pytest.mark.parametrize('task_name, kwargs', [
    ('reach', {'action': 'ee_delta'}),
    ('pick_place', {'controller': 'agent', 'action': 'ee_delta'}),
])
def test_a_success_that_ends_the_episode_pays_every_step_left(task_name, kwargs):
  rewards, success = _returns(task_name, kwargs, None, 0)
  horizon = (reach.TIME_LIMIT if task_name == 'reach' else 12.0) / 0.02
  assert success and rewards[-1] == 1.0 + (horizon - len(rewards))
  assert np.all(rewards[:-1] < 1.0)


def test_without_termination_success_pays_one_every_step_it_holds():
  rewards, success = _returns('reach', {'action': 'ee_delta', 'terminate_on_success': False},
                              None, 0)
  assert success and len(rewards) == reach.TIME_LIMIT / 0.02
  first = int(np.argmax(rewards == 1.0))
  assert first > 0 and np.all(rewards[first:] == 1.0) and np.all(rewards[:first] < 1.0)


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
