"""Writes LEARNING.md: SAC on reach and behaviour cloning of the expert, trained and evaluated.

    .venv/bin/python benchmarks/learning.py --out LEARNING.md     (or: make learning)
    .venv/bin/python benchmarks/learning.py --sac-steps 2000 --demos 5 --out /tmp/LEARNING.md

Needs the `learning` extra (stable-baselines3, torch, matplotlib, Minari).

1. SAC (stable-baselines3's defaults, seed 0) on `reach` in ee_delta mode,
   through `cx4_suite.gym.make_gym_env(..., flatten_observation=True)`,
   evaluated with deterministic actions on the held-out seeds before training,
   every `--eval-every` steps and at the end of `--sac-steps`.
2. Behaviour cloning: `--demos` expert episodes (seeds 0 .. N-1) recorded as a
   Minari dataset through `cx4_suite.demos.record`, for `pick_place` (agent,
   ee_delta, randomised scenes) and for `reach`; a 3x256 ReLU MLP fitted to
   them by mean squared error with Adam, a tenth of the episodes held out for
   validation; the clone evaluated in the dataset's own recovered environment.
   Observations are flattened by `gymnasium.spaces.flatten` with that
   environment's observation space, in training and in evaluation alike.
3. LEARNING.md with the curves as PNG (docs/learning_*.png), the results
   before, during and after training, wall times and steps per second, and
   the machine.

Everything about the tasks (rewards, horizons, the expert, the action scale)
is read through the public API, so the report follows the package's code.
Nothing here renders, so no GL driver is loaded before torch builds its
optimisers (see README, Troubleshooting).
"""

import argparse
import datetime
import importlib.metadata
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time
import typing

import gymnasium
import numpy as np
from cx4_suite import demos
from cx4_suite import gym as cx4_gym

ROOT = pathlib.Path(__file__).resolve().parent.parent
SAC_TASK = 'reach'
SAC_TASK_KWARGS = {'action': 'ee_delta'}
CLONE_TASKS = {'pick_place': {'controller': 'agent', 'action': 'ee_delta', 'randomize': True},
               'reach': {'action': 'ee_delta'}}
# The demos' action noise (DART, `demos.record(action_noise=)`): reach's clone, cloned from
# clean demos, drifted around its target (35% on the evaluation seeds; noise 0.1 and 0.3: 100%).
# pick_place's, under ee_delta's differential IK: 70% from clean demos, 85% at noise 0.02, 95%
# at 0.03, 90% at 0.05, 60% at 0.1 (clone_expert runs, one each).
DEMO_NOISE = {'pick_place': 0.03, 'reach': 0.1}
SEED = 0  # of SAC, of the clones' initialisation and batches; demos use seeds 0 .. N-1
EVALUATION_SEEDS = tuple(range(1000, 1020))  # held out from training and from the demos
SAC_GOAL = 0.9  # the goal: success on the held-out seeds within 50k steps
SAC_GOAL_STEPS = 50_000
CLONE_GOAL = 0.8  # the goal for the clones: success on 20 held-out seeds from 80 demos
HIDDEN = (256, 256, 256)
LEARNING_RATE = 1e-3
BATCH = 256
VALIDATION_FRACTION = 0.1  # of the demo episodes, held out to pick the clone's best epoch
# Observation entries are scaled by their spread over the demos, but never by less than this
# (m, rad, m/s, rad/s): a joint the expert hardly moves (spread 2e-7 rad on reach) would
# otherwise turn the clone's own small deviations into huge inputs, and it failed every seed.
MIN_STD = 0.01
VERSIONED = ('torch', 'stable-baselines3', 'mujoco', 'dm-control', 'gymnasium', 'minari',
             'numpy')


class Evaluation(typing.NamedTuple):
  """A policy's episodes on the evaluation seeds."""
  success: float  # fraction of episodes whose last step succeeded
  mean_return: float
  mean_steps: float


class CurvePoint(typing.NamedTuple):
  steps: int  # environment steps trained
  evaluation: Evaluation


class SacRun(typing.NamedTuple):
  curve: list  # of CurvePoint, the first before training
  train_seconds: float  # in model.learn, evaluations left out
  evaluation_seconds: float
  train_episodes: int
  time_limit_steps: int  # the environment's max_episode_steps


class Fit(typing.NamedTuple):
  """How the clone's fitting went."""
  train_losses: list  # mean squared error per epoch
  validation_losses: list
  best_epoch: int  # 1-based, the one whose weights are kept
  samples: int  # demo steps trained on (the validation episodes' left out)
  validation_samples: int


class CloneRun(typing.NamedTuple):
  task: str
  task_kwargs: dict
  demos: int
  demo_successes: int
  fit: Fit
  record_seconds: float
  train_seconds: float
  clone: Evaluation
  expert: Evaluation  # the expert on the same evaluation seeds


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


def train_sac(total_steps, eval_every, seed=SEED):
  """Trains SAC on `SAC_TASK`, evaluating before, every `eval_every` steps and at the end."""
  # pylint: disable=import-outside-toplevel  # torch only where training needs it
  import stable_baselines3
  from stable_baselines3.common.monitor import Monitor
  train_env = Monitor(cx4_gym.make_gym_env(SAC_TASK, SAC_TASK_KWARGS, flatten_observation=True))
  eval_env = cx4_gym.make_gym_env(SAC_TASK, SAC_TASK_KWARGS, flatten_observation=True)
  model = stable_baselines3.SAC('MlpPolicy', train_env, seed=seed, verbose=0)

  def act(observation):
    return model.predict(observation, deterministic=True)[0]

  start = time.perf_counter()
  curve = [CurvePoint(0, evaluate(eval_env, act))]
  evaluation_seconds = time.perf_counter() - start
  train_seconds = 0.0
  while model.num_timesteps < total_steps:
    start = time.perf_counter()
    model.learn(min(eval_every, total_steps - model.num_timesteps), reset_num_timesteps=False)
    train_seconds += time.perf_counter() - start
    start = time.perf_counter()
    curve.append(CurvePoint(model.num_timesteps, evaluate(eval_env, act)))
    evaluation_seconds += time.perf_counter() - start
    print(f'SAC {SAC_TASK}: {model.num_timesteps} steps, {_describe(curve[-1].evaluation)}',
          flush=True)
  return SacRun(curve, train_seconds, evaluation_seconds, len(train_env.get_episode_rewards()),
                eval_env.spec.max_episode_steps)


def demo_arrays(dataset, space):
  """Returns a Minari dataset's (observations, actions, episode indices), one row per step:
  the observation the action answered, flattened by `gymnasium.spaces.flatten` with `space`,
  and the expert's action there (its `expert_action` info, else the action recorded)."""
  observations, actions, indices = [], [], []
  for index, episode in enumerate(dataset.iterate_episodes()):
    for step in range(len(episode)):
      observations.append(gymnasium.spaces.flatten(
          space, {key: episode.observations[key][step] for key in space.spaces}))
    labels = episode.infos.get('expert_action') if isinstance(episode.infos, dict) else None
    # The label of a step is the expert's own action (infos[0] is the reset's): under
    # action noise the environment was given another.
    actions.append(np.asarray(episode.actions if labels is None else labels[1:]))
    indices.append(np.full(len(episode), index))
  return np.stack(observations), np.concatenate(actions), np.concatenate(indices)


def flat_policy(env, act):
  """Returns `policy(observation)` for `env` that calls `act` on the flattened observation."""
  return lambda observation: act(gymnasium.spaces.flatten(env.observation_space, observation))


class Clone:
  """The fitted MLP as a policy of flat observations: standardised inputs, outputs clipped to
  the action bounds (the environment refuses actions beyond them)."""

  def __init__(self, forward, mean, std, action_space):
    self._forward = forward  # the network, numpy in and out
    self._mean = mean
    self._std = std
    self._space = action_space

  def __call__(self, observation):
    action = self._forward((observation - self._mean) / self._std)
    return np.clip(action, self._space.low, self._space.high).astype(self._space.dtype)


def fit_clone(observations, actions, indices, action_space, epochs, seed=SEED):
  """Fits the MLP to the demo steps, a `VALIDATION_FRACTION` of the episodes held out; returns
  the `Clone` of the epoch with the lowest validation error, and its `Fit`."""
  import torch  # pylint: disable=import-outside-toplevel
  torch.manual_seed(seed)
  rng = np.random.default_rng(seed)
  episodes = np.unique(indices)
  held_out = rng.choice(episodes, max(1, round(VALIDATION_FRACTION * len(episodes))),
                        replace=False)
  validation = np.isin(indices, held_out)
  mean = observations[~validation].mean(axis=0)
  std = np.maximum(observations[~validation].std(axis=0), MIN_STD)

  def tensor(array):
    return torch.as_tensor(array, dtype=torch.float32)

  train_x, train_y = tensor((observations[~validation] - mean) / std), tensor(actions[~validation])
  val_x, val_y = tensor((observations[validation] - mean) / std), tensor(actions[validation])
  layers, width = [], observations.shape[1]
  for hidden in HIDDEN:
    layers += [torch.nn.Linear(width, hidden), torch.nn.ReLU()]
    width = hidden
  network = torch.nn.Sequential(*layers, torch.nn.Linear(width, actions.shape[1]))
  optimiser = torch.optim.Adam(network.parameters(), lr=LEARNING_RATE)
  loss = torch.nn.MSELoss()
  train_losses, validation_losses = [], []
  best_state, best_epoch = None, 0
  for epoch in range(1, epochs + 1):
    order = torch.as_tensor(rng.permutation(len(train_x)))
    total = 0.0
    for batch in order.split(BATCH):
      optimiser.zero_grad()
      error = loss(network(train_x[batch]), train_y[batch])
      error.backward()
      optimiser.step()
      total += error.item() * len(batch)
    train_losses.append(total / len(train_x))
    with torch.no_grad():
      validation_losses.append(loss(network(val_x), val_y).item())
    if validation_losses[-1] <= min(validation_losses):
      best_state = {key: value.clone() for key, value in network.state_dict().items()}
      best_epoch = epoch
  network.load_state_dict(best_state)

  def forward(inputs):
    with torch.no_grad():
      return network(torch.as_tensor(inputs, dtype=torch.float32)).numpy()

  return (Clone(forward, mean, std, action_space),
          Fit(train_losses, validation_losses, best_epoch, len(train_x), len(val_x)))


def clone_expert(task, task_kwargs, demo_count, epochs, datasets, noise=0.0):
  """Records `demo_count` expert demos of `task` into the Minari folder `datasets`, fits a
  clone to them and evaluates it and the expert on the evaluation seeds."""
  import minari  # pylint: disable=import-outside-toplevel
  os.environ['MINARI_DATASETS_PATH'] = str(datasets)
  dataset_id = f'cx4/{task}/learning-v0'
  start = time.perf_counter()
  recording = demos.record(task, dataset_id, episodes=demo_count, seed=0,
                           task_kwargs=task_kwargs, action_noise=noise)
  record_seconds = time.perf_counter() - start
  dataset = minari.load_dataset(dataset_id)
  env = dataset.recover_environment()
  observations, actions, indices = demo_arrays(dataset, env.observation_space)
  start = time.perf_counter()
  clone, fit = fit_clone(observations, actions, indices, env.action_space, epochs)
  train_seconds = time.perf_counter() - start
  run = CloneRun(task, task_kwargs, demo_count, recording.successes, fit, record_seconds,
                 train_seconds, evaluate(env, flat_policy(env, clone)),
                 evaluate(env, cx4_gym.expert_policy(env)))
  print(f'clone {task}: {demo_count} demos, kept epoch {fit.best_epoch}, validation MSE'
        f' {fit.validation_losses[fit.best_epoch - 1]:.3g}, {_describe(run.clone)}'
        f' (expert: {_describe(run.expert)})', flush=True)
  return run


def _describe(evaluation):
  return (f'success {evaluation.success:.0%}, mean return {evaluation.mean_return:.1f},'
          f' mean episode {evaluation.mean_steps:.0f} steps')


def machine():
  """Returns the lines that describe this machine and the software versions."""
  with open('/proc/cpuinfo', encoding='utf-8') as cpuinfo:
    models = [line.split(':', 1)[1].strip() for line in cpuinfo if line.startswith('model name')]
  import torch  # pylint: disable=import-outside-toplevel
  versions = ', '.join(f'{name} {importlib.metadata.version(name)}' for name in VERSIONED)
  commit = subprocess.run(['git', 'describe', '--always', '--dirty'], cwd=ROOT,
                          capture_output=True, text=True, check=False).stdout.strip()
  threads = torch.get_num_threads()
  return [f'- {os.cpu_count()} cores (nproc), {models[0] if models else platform.machine()},'
          f' torch on {threads} thread{"" if threads == 1 else "s"}, no GPU used',
          f'- Python {platform.python_version()}, {versions}',
          f'- cx4_suite {commit or "(not a git checkout)"}',
          f'- MUJOCO_GL={os.environ.get("MUJOCO_GL")}, run {datetime.date.today().isoformat()}']


def plot_sac(run, path):
  import matplotlib  # pylint: disable=import-outside-toplevel
  matplotlib.use('Agg')
  from matplotlib import pyplot  # pylint: disable=import-outside-toplevel
  steps = [point.steps for point in run.curve]
  figure, (success, returns) = pyplot.subplots(1, 2, figsize=(10, 3.6))
  success.plot(steps, [100 * point.evaluation.success for point in run.curve], marker='o')
  success.axhline(100 * SAC_GOAL, color='grey', linestyle='--', label='goal')
  success.set(xlabel='environment steps', ylabel='success (%)', ylim=(-5, 105),
              title=f'SAC on {SAC_TASK}: success, {len(EVALUATION_SEEDS)} held-out seeds')
  success.legend()
  returns.plot(steps, [point.evaluation.mean_return for point in run.curve], marker='o')
  returns.set(xlabel='environment steps', ylabel='mean return',
              title='mean return, deterministic actions')
  figure.tight_layout()
  figure.savefig(path, dpi=100)
  pyplot.close(figure)


def plot_clone(run, path):
  import matplotlib  # pylint: disable=import-outside-toplevel
  matplotlib.use('Agg')
  from matplotlib import pyplot  # pylint: disable=import-outside-toplevel
  fit = run.fit
  epochs = range(1, len(fit.train_losses) + 1)
  figure, axes = pyplot.subplots(figsize=(6, 3.6))
  axes.semilogy(epochs, fit.train_losses, label='train')
  axes.semilogy(epochs, fit.validation_losses, label='validation')
  axes.axvline(fit.best_epoch, color='grey', linestyle='--', label='kept')
  axes.set(xlabel='epoch', ylabel='mean squared error',
           title=f'behaviour cloning on {run.task}, {run.demos} demos')
  axes.legend()
  figure.tight_layout()
  figure.savefig(path, dpi=100)
  pyplot.close(figure)


def _row(label, evaluation):
  return (f'| {label} | {evaluation.success:.0%} | {evaluation.mean_return:.1f} |'
          f' {evaluation.mean_steps:.0f} |')


def sac_section(run, figure):
  final = run.curve[-1]
  trained = final.steps
  seeds = f'{EVALUATION_SEEDS[0]}-{EVALUATION_SEEDS[-1]}'
  lines = [f'## SAC on `{SAC_TASK}`', '',
           f'`make_gym_env({SAC_TASK!r}, {SAC_TASK_KWARGS}, flatten_observation=True)`,'
           f" stable-baselines3's SAC with its defaults (`MlpPolicy`), seed {SEED},"
           f' {trained} environment steps; episodes of at most {run.time_limit_steps} steps,'
           f' {run.train_episodes} of them in training. Evaluated with deterministic'
           f' actions on seeds {seeds}, one episode each.', '',
           f'![SAC on {SAC_TASK}]({figure})', '',
           '| environment steps | success | mean return | mean episode (steps) |',
           '|---|---|---|---|']
  lines += [_row(f'{point.steps}' + (' (before)' if point.steps == 0 else ''),
                 point.evaluation) for point in run.curve]
  met = [point.steps for point in run.curve
         if point.evaluation.success >= SAC_GOAL and point.steps <= SAC_GOAL_STEPS]
  if met:
    verdict = (f'The goal, {SAC_GOAL:.0%} success within {SAC_GOAL_STEPS} steps, is met at'
               f' {met[0]} steps.')
  elif trained < SAC_GOAL_STEPS:
    verdict = (f'This run trained {trained} steps, fewer than the goal\'s {SAC_GOAL_STEPS}:'
               f' it shows the harness runs, not whether the goal is met.')
  else:
    best = max(run.curve, key=lambda point: point.evaluation.success)
    verdict = (f'The goal, {SAC_GOAL:.0%} success within {SAC_GOAL_STEPS} steps, is not met:'
               f' the best evaluation is {best.evaluation.success:.0%} at {best.steps} steps.')
  lines += ['', verdict, '',
            f'Wall time: {run.train_seconds:.0f} s training ({trained / run.train_seconds:.0f}'
            f' environment steps per second, gradient steps included), {run.evaluation_seconds:.0f}'
            f' s evaluating.']
  return lines


def clone_section(runs, figures):
  seeds = f'{EVALUATION_SEEDS[0]}-{EVALUATION_SEEDS[-1]}'
  lines = ['## Behaviour cloning', '',
           f'The expert (`cx4_suite.gym.expert_policy`) recorded on seeds 0 to N-1 as a Minari'
           f' dataset (`cx4_suite.demos.record`); an MLP of {len(HIDDEN)} hidden layers of'
           f' {HIDDEN[0]} ReLU units, inputs centred and scaled by their spread over the demos'
           f' (at least {MIN_STD}), fitted by mean squared error with Adam (learning rate'
           f' {LEARNING_RATE}, batches of {BATCH}, seed {SEED}), the weights'
           f' of the epoch with the lowest validation error kept ({VALIDATION_FRACTION:.0%} of'
           f' the episodes held out). Observations flattened by `gymnasium.spaces.flatten` with'
           f" the dataset's recovered environment's observation space, in training and"
           f' evaluation alike; the clone evaluated in that environment on seeds {seeds},'
           f' outputs clipped to the action bounds. The demos\' action noise (DART: the'
           f' environment is given the expert\'s action plus Gaussian noise of that standard'
           f' deviation, and the clone learns the expert\'s own action, kept in the infos) is'
           f' {", ".join(f"{task} {noise:g}" for task, noise in DEMO_NOISE.items())}. The goal:'
           f' {CLONE_GOAL:.0%} success from 80 demos.', '',
           '| task | task_kwargs | demos (successes) | train / validation steps | kept epoch |'
           ' validation MSE | clone success | clone mean return | expert success |'
           ' expert mean return | recording (s) | fitting (s) |',
           '|---|---|---|---|---|---|---|---|---|---|---|---|']
  for run in runs:
    fit = run.fit
    lines.append(
        f'| `{run.task}` | `{run.task_kwargs}` | {run.demos} ({run.demo_successes}) |'
        f' {fit.samples} / {fit.validation_samples} | {fit.best_epoch} of'
        f' {len(fit.train_losses)} | {fit.validation_losses[fit.best_epoch - 1]:.3g} |'
        f' {run.clone.success:.0%} | {run.clone.mean_return:.1f} | {run.expert.success:.0%} |'
        f' {run.expert.mean_return:.1f} | {run.record_seconds:.0f} | {run.train_seconds:.0f} |')
  lines.append('')
  for run, figure in zip(runs, figures):
    lines += [f'![behaviour cloning on {run.task}]({figure})', '']
  return lines


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--sac-steps', type=int, default=SAC_GOAL_STEPS,
                      help='SAC environment steps (default: %(default)s)')
  parser.add_argument('--eval-every', type=int, default=5000,
                      help='SAC steps between evaluations (default: %(default)s)')
  parser.add_argument('--demos', type=int, default=80,
                      help='expert demos per cloned task, at least 2 (default: %(default)s)')
  parser.add_argument('--epochs', type=int, default=200,
                      help='behaviour-cloning epochs (default: %(default)s)')
  parser.add_argument('--threads', type=int, default=1,
                      help='torch threads (default: %(default)s; on 2 cores, 2 threads trained'
                      ' SAC about as fast as 1 on a quiet machine, 6x slower on a busy one)')
  parser.add_argument('--out', default='LEARNING.md', help='the report (default: %(default)s)')
  parser.add_argument('--figures', default='docs',
                      help='folder of the PNG curves, relative to the report (default: %(default)s)')
  args = parser.parse_args()
  if min(args.sac_steps, args.eval_every, args.epochs, args.threads) < 1 or args.demos < 2:
    parser.error('--sac-steps, --eval-every, --epochs and --threads must be positive,'
                 ' --demos at least 2')
  import torch  # pylint: disable=import-outside-toplevel
  torch.set_num_threads(args.threads)
  out = pathlib.Path(args.out)
  figures = out.parent / args.figures
  figures.mkdir(parents=True, exist_ok=True)
  start = time.perf_counter()
  sac = train_sac(args.sac_steps, args.eval_every)
  sac_figure = f'{args.figures}/learning_sac_{SAC_TASK}.png'
  plot_sac(sac, out.parent / sac_figure)
  with tempfile.TemporaryDirectory(prefix='cx4-learning-') as datasets:
    clones = [clone_expert(task, kwargs, args.demos, args.epochs, datasets, DEMO_NOISE[task])
              for task, kwargs in CLONE_TASKS.items()]
  clone_figures = [f'{args.figures}/learning_bc_{run.task}.png' for run in clones]
  for run, figure in zip(clones, clone_figures):
    plot_clone(run, out.parent / figure)
  command = ' '.join(['python', 'benchmarks/learning.py'] + sys.argv[1:])
  lines = ['# Learning', '',
           f'Written by `{command}` (`make learning`) in {time.perf_counter() - start:.0f} s.'
           ' Seeds are fixed; torch on the CPU is not bit for bit repeatable across machines'
           ' or thread counts, so expect numbers near these, not equal.', '',
           '## Machine', ''] + machine() + ['']
  lines += sac_section(sac, sac_figure) + [''] + clone_section(clones, clone_figures)
  out.write_text('\n'.join(lines).rstrip() + '\n', encoding='utf-8')
  print(f'wrote {out}')


if __name__ == '__main__':
  main()
