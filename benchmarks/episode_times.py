"""The least CPU time of whole episodes, for setting two trees side by side.

    .venv/bin/python benchmarks/episode_times.py [episodes]    (default 4)

Prints the least CPU time (ms) of `episodes` episodes (after one more that pays the
first calls) of the scripted `pick_place` and `sort` and of the agent `pick_place` in
joint mode under 600 seeded uniform random actions. Run it with each tree's venv in
turn, alternating, and compare the least of each: the step's cost with the physics in it,
which is the same in both trees.
"""

import sys
import time

import numpy as np

from cx4_suite import suite

EMPTY = np.zeros(0)  # a scripted task's action
AGENT_STEPS = 600


def scripted(name):
  """Returns a function that runs one episode of the scripted task `name`."""
  env = suite.load('cx4', name, task_kwargs={'random': 0})

  def run():
    time_step = env.reset()
    while not time_step.last():
      time_step = env.step(EMPTY)

  return run


def agent():
  """Returns a function that runs one agent pick_place episode of seeded random actions."""
  env = suite.load('cx4', 'pick_place', task_kwargs={'random': 0, 'controller': 'agent'})
  spec = env.action_spec()
  random = np.random.RandomState(0)
  actions = [random.uniform(spec.minimum, spec.maximum) for _ in range(AGENT_STEPS)]

  def run():
    env.reset()
    for action in actions:
      if env.step(action).last():
        break

  return run


def least_time(run, episodes):
  """Returns the least CPU time (s) of `episodes` runs of `run`, after one more."""
  run()
  best = float('inf')
  for _ in range(episodes):
    start = time.process_time()
    run()
    best = min(best, time.process_time() - start)
  return best


def main():
  episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 4
  rows = (('pick_place', scripted('pick_place')), ('sort', scripted('sort')),
          ('agent joint random', agent()))
  print(' '.join(f'{label}={least_time(run, episodes) * 1000:.1f}' for label, run in rows))


if __name__ == '__main__':
  main()
