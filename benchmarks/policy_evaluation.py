"""Policies evaluated as the learning recipes report them: one episode on each held-out seed,
deterministic actions, success judged at the episode's last step."""

import typing

import numpy as np

EVALUATION_SEEDS = tuple(range(1000, 1020))  # held out from training and from the demos


class Evaluation(typing.NamedTuple):
  """A policy's episodes on the evaluation seeds."""
  success: float  # fraction of episodes whose last step succeeded
  mean_return: float
  mean_steps: float


class CurvePoint(typing.NamedTuple):
  steps: int  # environment steps trained
  evaluation: Evaluation


def evaluate(env, policy, seeds=EVALUATION_SEEDS):
  """Runs `policy(observation) -> action` for one episode per seed of `env` and returns an
  `Evaluation`."""
  successes, returns, steps = [], [], []
  for seed in seeds:
    observation, info = env.reset(seed=seed)
    total, count, done = 0.0, 0, False
    while not done:
      observation, reward, terminated, truncated, info = env.step(policy(observation))
      total += float(reward)
      count += 1
      done = terminated or truncated
    successes.append(bool(info['is_success']))
    returns.append(total)
    steps.append(count)
  return Evaluation(float(np.mean(successes)), float(np.mean(returns)), float(np.mean(steps)))


def describe(evaluation):
  return (f'success {evaluation.success:.0%}, mean return {evaluation.mean_return:.1f},'
          f' mean episode {evaluation.mean_steps:.0f} steps')
