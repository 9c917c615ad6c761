"""Hashes of whole episodes, to show that a change keeps them bit for bit.

    .venv/bin/python benchmarks/golden.py --out /tmp/golden.json          # record
    .venv/bin/python benchmarks/golden.py --check /tmp/golden.json        # compare

Each case is a task, its kwargs and a seed, run to its end (scripted tasks alone,
agent tasks under their packaged expert). Two hashes a case: `motion`, of every
step's joint positions, object poses, actions and observations, and `reward`, of
every step's reward and the episode's metrics. A change to a reward changes only
`reward`; a change to what happens in the episode changes `motion`. Hashes hold for
one MuJoCo and numpy build (see README, Determinism).
"""

import argparse
import hashlib
import json
import sys

import numpy as np

import cx4_suite
from cx4_suite import suite

AGENT = {'controller': 'agent', 'randomize': True}
CASES = (
    ('pick_place', {}, 0),
    ('pick_place', {'randomize': True}, 3),
    ('pick_place', {'profile': 'quintic'}, 0),
    ('pick_place', {'profile': 'scurve'}, 0),
    ('pick_place_friction', {}, 0),
    ('pick_place_friction', {'randomize': True}, 1),
    ('stack', {}, 0),
    ('stack', {'cubes': 3, 'randomize': True}, 2),
    ('stack', {'grasp': 'friction'}, 0),
    ('sort', {}, 0),
    ('sort', {'grasp': 'friction', 'randomize': True}, 1),
    ('move', {'profile': 'step'}, 0),
    ('move', {'profile': 'linear'}, 0),
    ('move', {'profile': 'trapezoid'}, 0),
    ('track', {'kp': 800, 'v_max': 0.12}, 0),
    ('track', {}, 0),
    ('pick_place', {**AGENT, 'action': 'joint'}, 0),
    ('pick_place', {**AGENT, 'action': 'ee_delta'}, 1),
    ('pick_place_friction', {**AGENT, 'action': 'ee_delta'}, 0),
    ('stack', {**AGENT, 'action': 'joint'}, 0),
    ('sort', {**AGENT, 'action': 'ee_delta'}, 0),
    ('reach', {'action': 'joint'}, 0),
    ('reach', {'action': 'ee_delta'}, 1),
)


def _feed(digest, value):
  if isinstance(value, dict):
    for key in sorted(value):
      digest.update(key.encode())
      _feed(digest, value[key])
  elif value is None:
    digest.update(b'None')
  elif isinstance(value, (str, bool, int)):
    digest.update(repr(value).encode())
  else:
    digest.update(np.ascontiguousarray(np.asarray(value, dtype=float)).tobytes())


def episode_hashes(task_name, kwargs, seed):
  """Returns {'motion': hex, 'reward': hex, 'steps': n} of one episode."""
  env = suite.load('cx4', task_name, task_kwargs={**kwargs, 'random': seed})
  agent = kwargs.get('controller') == 'agent' or task_name in ('reach', 'hold')
  policy = cx4_suite.expert_policy(env) if agent else None
  motion, reward = hashlib.sha256(), hashlib.sha256()
  time_step = env.reset()
  steps = 0
  while True:
    _feed(motion, dict(time_step.observation))
    _feed(motion, env.physics.data.qpos)
    if time_step.reward is not None:
      _feed(reward, time_step.reward)
    if time_step.last():
      break
    action = policy(time_step) if policy else np.zeros(0)
    _feed(motion, action)
    time_step = env.step(action)
    steps += 1
  metrics = env.task.episode_metrics(env.physics)
  _feed(reward, {key: value for key, value in metrics.items()
                 if isinstance(value, (bool, int, float, str))})
  return {'motion': motion.hexdigest()[:16], 'reward': reward.hexdigest()[:16], 'steps': steps}


def main(argv=None):
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--out', help='write the hashes to this JSON file')
  parser.add_argument('--check', help='compare with the hashes in this JSON file')
  args = parser.parse_args(argv)
  hashes = {}
  for task_name, kwargs, seed in CASES:
    key = f'{task_name} {json.dumps(kwargs, sort_keys=True)} seed={seed}'
    hashes[key] = episode_hashes(task_name, kwargs, seed)
    print(key, hashes[key], flush=True)
  if args.out:
    with open(args.out, 'w', encoding='utf-8') as out:
      json.dump(hashes, out, indent=1)
  if args.check:
    with open(args.check, encoding='utf-8') as reference_file:
      reference = json.load(reference_file)
    changed = 0
    for key, value in hashes.items():
      before = reference.get(key)
      for part in ('motion', 'reward', 'steps'):
        if before is None or before[part] != value[part]:
          changed += 1
          print(f'CHANGED {part}: {key}: {None if before is None else before[part]} ->'
                f' {value[part]}')
    print('identical' if not changed else f'{changed} differences')
    return 1 if changed else 0
  return 0


if __name__ == '__main__':
  sys.exit(main())
