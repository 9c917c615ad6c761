"""Writes LEARNING.md: the agent tasks learned by reinforcement learning and by imitation.

    .venv/bin/python benchmarks/learning.py --out LEARNING.md          (or: make learning)
    .venv/bin/python benchmarks/learning.py --scale 0.02 --out /tmp/LEARNING.md   (a smoke run)

Needs the `learning` extra (stable-baselines3, torch, matplotlib, Minari). Every recipe has
fixed seeds, goes through the public API only (`cx4_suite.gym.make_gym_env`,
`cx4_suite.demos.record`), and is evaluated with deterministic actions on the held-out
seeds `policy_evaluation.EVALUATION_SEEDS`:

1. SAC (`SAC_RECIPES`): stable-baselines3's SAC on `reach_easy` with its defaults, on
   `reach` and, goal-conditioned with hindsight experience replay, on `reach_easy` and
   `reach`, with the changes each names (and why), evaluated every so many steps.
2. Behaviour cloning (`CLONE_RECIPES`, `cloning.py`) of every agent pick-and-place task:
   demos recorded with DART noise, doubled from CLONE_LADDER[0] until the clone meets
   CLONE_GOAL (the demos each task needs) or CLONE_LADDER runs out.
3. Reinforcement learning from demos (`DEMO_RECIPE`, `demo_sac.py`) on `pick_place` in
   ee_delta: SAC with the demos in its batches, a cloned start and a cloning term, its
   curve beside the clone of the same demos.

LEARNING.md gets the curves as PNG (docs/learning_*.png), the results before, during and
after training, wall times and steps per second, and the machine and the commit. Nothing
here renders, so no GL driver is loaded before torch builds its optimisers (see README,
Troubleshooting).
"""

import argparse
import concurrent.futures
import datetime
import importlib.metadata
import multiprocessing
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time
import typing

from cx4_suite import gym as cx4_gym

import cloning
import demo_data
from policy_evaluation import CurvePoint, EVALUATION_SEEDS, describe, evaluate

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEED = 0  # of SAC, of the clones' initialisation and batches; demos use seeds 0 .. N-1
GOAL = 0.9  # the success every SAC recipe aims at, within its `goal_steps`
CLONE_GOAL = 0.8  # success a clone aims at
DEMO_GOAL = 0.8  # success reinforcement learning from demos aims at, within DEMO_GOAL_STEPS
DEMO_GOAL_STEPS = 200_000
PICK_PLACE_AGENT = {'controller': 'agent', 'action': 'ee_delta', 'randomize': True}
VERSIONED = ('torch', 'stable-baselines3', 'mujoco', 'dm-control', 'gymnasium', 'minari',
             'numpy')


class SacRecipe(typing.NamedTuple):
  """SAC on one task: what it trains on, for how long, and what differs from SB3's defaults."""
  name: str
  task: str
  task_kwargs: dict
  steps: int  # environment steps, also the goal's budget
  eval_every: int
  sac_kwargs: dict  # stable-baselines3 SAC arguments that differ from its defaults
  why: str  # why they differ ('' for none)
  her: bool = False  # goal-conditioned, hindsight experience replay


SAC_RECIPES = (
    SacRecipe('reach_easy', 'reach_easy', {}, 20_000, 2_000, {}, ''),
    SacRecipe('reach', 'reach', {'action': 'ee_delta'}, 100_000, 10_000,
              {'ent_coef': 'auto_0.1'},
              "the entropy coefficient starts at 0.1, not 1: SB3 learns its logarithm with Adam"
              " at 3e-4 a step, so from 1 it takes about 10k steps to fall where rewards of"
              " a few tenths a step can outweigh it (on reach_easy, with the defaults, SAC"
              " met nothing before 10k steps; started at 0.1, it met 100% at 5k)"),
    SacRecipe('reach_easy_her', 'reach_easy', {'reward': 'sparse'}, 20_000, 2_000,
              {'ent_coef': 'auto_0.1', 'learning_starts': 200},
              'the entropy coefficient as for reach; learning starts after 200 steps, above'
              " the 100-step episode (HER's buffer cannot sample before an episode ends)",
              her=True),
    SacRecipe('reach_her', 'reach', {'action': 'ee_delta', 'reward': 'sparse'}, 20_000, 2_000,
              {'ent_coef': 'auto_0.1', 'learning_starts': 1_000, 'gamma': 0.95,
               'learning_rate': 1e-3},
              'the entropy coefficient as for reach; learning starts after 1000 steps, above'
              ' the 300-step episode; gamma 0.95 and learning rate 1e-3, as the SB3 zoo\'s'
              ' recipe for Gymnasium-Robotics\' FetchReach',
              her=True),
)


class CloneRecipe(typing.NamedTuple):
  """Behaviour cloning of one task's expert."""
  task: str
  task_kwargs: dict
  noise: float  # DART action noise of the demos
  batches: int = 40_000  # the fit's budget (stack's clone of 160 demos still improved at 30k)


# The demos' action noise: reach's clone, cloned from clean demos, drifted around its target
# (35% on the evaluation seeds; noise 0.1 and 0.3: 100%). pick_place's, under ee_delta's
# differential IK: 70% from clean demos, 85% at noise 0.02, 95% at 0.03, 90% at 0.05, 60% at
# 0.1 (one run each, before the weld waited for the fingers to close).
CLONE_RECIPES = (
    CloneRecipe('pick_place', PICK_PLACE_AGENT, 0.03),
    CloneRecipe('pick_place_friction', PICK_PLACE_AGENT, 0.03),
    CloneRecipe('stack', PICK_PLACE_AGENT, 0.03),
    CloneRecipe('sort', PICK_PLACE_AGENT, 0.03),
    CloneRecipe('reach', {'action': 'ee_delta'}, 0.1),
)
# Demo counts tried, in turn, until a clone meets its goal (stack's clone: 30% from 80 demos,
# 40-45% from 160, 75% from 320, in trial runs).
CLONE_LADDER = (20, 40, 80, 160, 320, 640)


class DemoRecipe(typing.NamedTuple):
  """Reinforcement learning from demos (`demo_sac.DemoSAC`) on one task."""
  task: str
  task_kwargs: dict
  demos: int
  noise: float
  steps: int
  eval_every: int
  clone_steps: int  # batches of the actor's cloning before the agent acts
  warm_up_steps: int  # gradient steps on the demos alone before the agent acts
  bc_weight: float
  sac_kwargs: dict


# 50k of the goal's 200k steps: in a trial run the fine-tuned actor fell from the clone's 95% to
# 65% in its first 10k steps and was back at 90% by 15k.
DEMO_RECIPE = DemoRecipe('pick_place', PICK_PLACE_AGENT, demos=80, noise=0.03, steps=50_000,
                         eval_every=5_000, clone_steps=20_000, warm_up_steps=5_000,
                         bc_weight=1.0, sac_kwargs={'ent_coef': 'auto_0.01',
                                                    'learning_starts': 1_000})


class CurveRun(typing.NamedTuple):
  """A trained agent's curve and its costs."""
  curve: list  # of CurvePoint, the first before training
  train_seconds: float  # in training, evaluations left out
  evaluation_seconds: float
  train_episodes: int
  time_limit_steps: int  # the environment's max_episode_steps


class CloneRun(typing.NamedTuple):
  recipe: CloneRecipe
  demos: int
  demo_successes: int
  fit: cloning.Fit
  record_seconds: float
  train_seconds: float
  clone: typing.Any  # Evaluation
  expert: typing.Any  # Evaluation, the expert on the same seeds


def _curve(model, eval_env, act, steps, eval_every, label):
  """Trains `model` (its `learn`) for `steps`, evaluating `act` before and every `eval_every`
  steps; returns (curve, train seconds, evaluation seconds)."""
  start = time.perf_counter()
  curve = [CurvePoint(0, evaluate(eval_env, act))]
  evaluation_seconds = time.perf_counter() - start
  train_seconds = 0.0
  while model.num_timesteps < steps:
    start = time.perf_counter()
    model.learn(min(eval_every, steps - model.num_timesteps), reset_num_timesteps=False)
    train_seconds += time.perf_counter() - start
    start = time.perf_counter()
    curve.append(CurvePoint(model.num_timesteps, evaluate(eval_env, act)))
    evaluation_seconds += time.perf_counter() - start
    print(f'{label}: {model.num_timesteps} steps, {describe(curve[-1].evaluation)}', flush=True)
  return curve, train_seconds, evaluation_seconds


def train_sac(recipe, scale=1.0):
  """Trains `recipe`'s SAC for its steps times `scale` and returns its `CurveRun`."""
  # pylint: disable=import-outside-toplevel  # torch only where training needs it
  import stable_baselines3
  from stable_baselines3.common.monitor import Monitor
  kwargs = {'goal_conditioned': True} if recipe.her else {'flatten_observation': True}
  train_env = Monitor(cx4_gym.make_gym_env(recipe.task, recipe.task_kwargs, **kwargs))
  eval_env = cx4_gym.make_gym_env(recipe.task, recipe.task_kwargs, **kwargs)
  options = dict(recipe.sac_kwargs)
  if recipe.her:
    options.update(replay_buffer_class=stable_baselines3.HerReplayBuffer,
                   replay_buffer_kwargs={'copy_info_dict': True})
  policy = 'MultiInputPolicy' if recipe.her else 'MlpPolicy'
  model = stable_baselines3.SAC(policy, train_env, seed=SEED, verbose=0, **options)
  steps = max(1, round(recipe.steps * scale))
  curve, train_seconds, evaluation_seconds = _curve(
      model, eval_env, lambda observation: model.predict(observation, deterministic=True)[0],
      steps, max(1, round(recipe.eval_every * scale)), f'SAC {recipe.name}')
  return CurveRun(curve, train_seconds, evaluation_seconds,
                  len(train_env.get_episode_rewards()), eval_env.spec.max_episode_steps)


def clone_expert(recipe, demos, folder, scale=1.0):
  """Records `demos` expert demos of the recipe's task, fits a clone to them and evaluates it
  and the expert; returns the `CloneRun`."""
  recording = demo_data.record(recipe.task, recipe.task_kwargs, demos, recipe.noise, folder)
  env = recording.env
  start = time.perf_counter()
  clone, fit = cloning.fit_clone(recording.transitions, env.action_space,
                                 max(1, round(recipe.batches * scale)), SEED)
  train_seconds = time.perf_counter() - start
  run = CloneRun(recipe, demos, recording.successes, fit, recording.seconds, train_seconds,
                 evaluate(env, demo_data.flat_policy(env, clone)),
                 evaluate(env, cx4_gym.expert_policy(env)))
  print(f'clone {recipe.task}: {demos} demos, kept epoch {fit.best_epoch}, validation MSE'
        f' {fit.validation_losses[fit.best_epoch - 1]:.3g}, {describe(run.clone)}'
        f' (expert: {describe(run.expert)})', flush=True)
  return run


def clone_ladder(recipe, folder, scale=1.0):
  """Returns the `CloneRun`s of the recipe over CLONE_LADDER's demo counts, up to the first
  whose clone meets CLONE_GOAL."""
  runs = []
  for demos in sorted({max(2, round(demos * scale)) for demos in CLONE_LADDER}):
    runs.append(clone_expert(recipe, demos, folder, scale))
    if runs[-1].clone.success >= CLONE_GOAL:
      break
  return runs


def learn_from_demos(recipe, folder, scale=1.0):
  """Trains `recipe`'s `demo_sac.DemoSAC` and returns (its `CurveRun`, the clone of the same
  demos' `Evaluation`, the number of demos)."""
  # pylint: disable=import-outside-toplevel
  from stable_baselines3.common.monitor import Monitor
  import demo_sac
  recording = demo_data.record(recipe.task, recipe.task_kwargs, max(2, round(recipe.demos * scale)),
                               recipe.noise, folder)
  mean, std = cloning.standardisation(recording.transitions.observations)
  demos = recording.transitions._replace(
      observations=(recording.transitions.observations - mean) / std,
      next_observations=(recording.transitions.next_observations - mean) / std)

  def make():
    env = cx4_gym.make_gym_env(recipe.task, recipe.task_kwargs, flatten_observation=True)
    return demo_sac.Standardized(env, mean, std)

  train_env, eval_env = Monitor(make()), make()
  model = demo_sac.DemoSAC('MlpPolicy', train_env, seed=SEED, verbose=0, demos=demos,
                           bc_weight=recipe.bc_weight, **recipe.sac_kwargs)
  start = time.perf_counter()
  model.clone_actor(max(1, round(recipe.clone_steps * scale)))
  model.warm_up(max(1, round(recipe.warm_up_steps * scale)))
  pretrain_seconds = time.perf_counter() - start
  curve, train_seconds, evaluation_seconds = _curve(
      model, eval_env, lambda observation: model.predict(observation, deterministic=True)[0],
      max(1, round(recipe.steps * scale)), max(1, round(recipe.eval_every * scale)),
      f'SAC from demos {recipe.task}')
  clone_recipe = CloneRecipe(recipe.task, recipe.task_kwargs, recipe.noise)
  clone, _ = cloning.fit_clone(recording.transitions, recording.env.action_space,
                               max(1, round(clone_recipe.batches * scale)), SEED)
  bc = evaluate(recording.env, demo_data.flat_policy(recording.env, clone))
  run = CurveRun(curve, train_seconds + pretrain_seconds, evaluation_seconds,
                 len(train_env.get_episode_rewards()), eval_env.spec.max_episode_steps)
  return run, bc, recording.episodes


def machine(commit):
  """Returns the lines that describe this machine, the software versions and `commit`."""
  with open('/proc/cpuinfo', encoding='utf-8') as cpuinfo:
    models = [line.split(':', 1)[1].strip() for line in cpuinfo if line.startswith('model name')]
  versions = ', '.join(f'{name} {importlib.metadata.version(name)}' for name in VERSIONED)
  return [f'- {os.cpu_count()} cores (nproc), {models[0] if models else platform.machine()},'
          ' torch on 1 thread in each recipe\'s process, no GPU used',
          f'- Python {platform.python_version()}, {versions}',
          f'- cx4_suite {commit or "(not a git checkout)"}',
          f'- MUJOCO_GL={os.environ.get("MUJOCO_GL")}, run {datetime.date.today().isoformat()}']


def _pyplot():
  import matplotlib  # pylint: disable=import-outside-toplevel
  matplotlib.use('Agg')
  from matplotlib import pyplot  # pylint: disable=import-outside-toplevel
  return pyplot


def plot_curve(run, title, goal, path, baselines=()):
  """Plots a `CurveRun`'s success and mean return against environment steps, with the goal
  and any (label, Evaluation) baselines as lines."""
  pyplot = _pyplot()
  steps = [point.steps for point in run.curve]
  figure, (success, returns) = pyplot.subplots(1, 2, figsize=(10, 3.6))
  success.plot(steps, [100 * point.evaluation.success for point in run.curve], marker='o',
               label='trained')
  success.axhline(100 * goal, color='grey', linestyle='--', label='goal')
  returns.plot(steps, [point.evaluation.mean_return for point in run.curve], marker='o',
               label='trained')
  for label, evaluation in baselines:
    success.axhline(100 * evaluation.success, color='tab:orange', linestyle=':', label=label)
    returns.axhline(evaluation.mean_return, color='tab:orange', linestyle=':', label=label)
  success.set(xlabel='environment steps', ylabel='success (%)', ylim=(-5, 105),
              title=f'{title}: success, {len(EVALUATION_SEEDS)} held-out seeds')
  success.legend()
  returns.set(xlabel='environment steps', ylabel='mean return',
              title='mean return, deterministic actions')
  returns.legend()
  figure.tight_layout()
  figure.savefig(path, dpi=100)
  pyplot.close(figure)


def plot_clones(runs, path):
  """Plots each task's clone success against its demo count."""
  pyplot = _pyplot()
  figure, axes = pyplot.subplots(figsize=(6, 3.6))
  for task in dict.fromkeys(run.recipe.task for run in runs):
    mine = [run for run in runs if run.recipe.task == task]
    axes.plot([run.demos for run in mine], [100 * run.clone.success for run in mine],
              marker='o', label=task)
  axes.axhline(100 * CLONE_GOAL, color='grey', linestyle='--', label='goal')
  axes.set(xscale='log', xlabel='demos', ylabel='clone success (%)', ylim=(-5, 105),
           title=f'behaviour cloning, {len(EVALUATION_SEEDS)} held-out seeds')
  axes.legend(fontsize='small')
  figure.tight_layout()
  figure.savefig(path, dpi=100)
  pyplot.close(figure)


def _row(label, evaluation):
  return (f'| {label} | {evaluation.success:.0%} | {evaluation.mean_return:.1f} |'
          f' {evaluation.mean_steps:.0f} |')


def _curve_table(run):
  return (['| environment steps | success | mean return | mean episode (steps) |',
           '|---|---|---|---|']
          + [_row(f'{point.steps}' + (' (before)' if point.steps == 0 else ''), point.evaluation)
             for point in run.curve])


def _verdict(run, goal, budget):
  trained = run.curve[-1].steps
  met = [point.steps for point in run.curve
         if point.evaluation.success >= goal and point.steps <= budget]
  last, worst = run.curve[-1], min(run.curve, key=lambda point: point.evaluation.success)
  spread = (f' The last evaluation: {last.evaluation.success:.0%} at {last.steps} steps; the'
            f' lowest {worst.evaluation.success:.0%} at {worst.steps}.')
  if met:
    when = 'before any training (0 steps)' if met[0] == 0 else f'at {met[0]} steps'
    return f'The goal, {goal:.0%} success within {budget} steps, is met {when}.' + spread
  if trained < budget:
    return (f'This run trained {trained} steps, fewer than the goal\'s {budget}: it shows the'
            ' harness runs, not whether the goal is met.')
  best = max(run.curve, key=lambda point: point.evaluation.success)
  return (f'The goal, {goal:.0%} success within {budget} steps, is not met: the best'
          f' evaluation is {best.evaluation.success:.0%} at {best.steps} steps.')


def _costs(run):
  trained = run.curve[-1].steps
  return (f'Wall time: {run.train_seconds:.0f} s training ({trained / run.train_seconds:.0f}'
          f' environment steps per second, gradient steps included), {run.evaluation_seconds:.0f}'
          f' s evaluating; {run.train_episodes} training episodes of at most'
          f' {run.time_limit_steps} steps.')


def sac_section(recipe, run, figure):
  form = ('goal_conditioned=True' if recipe.her else 'flatten_observation=True')
  changes = ('its defaults' if not recipe.sac_kwargs else
             f'its defaults but `{recipe.sac_kwargs}`' + (' and hindsight experience replay'
                                                          ' (`HerReplayBuffer`, copy_info_dict)'
                                                          if recipe.her else ''))
  lines = [f'## SAC on `{recipe.name}`', '',
           f'`make_gym_env({recipe.task!r}, {recipe.task_kwargs}, {form})`, stable-baselines3\'s'
           f' SAC with {changes}, seed {SEED}, {run.curve[-1].steps} environment steps.']
  if recipe.why:
    lines[-1] += f' Why: {recipe.why}.'
  return lines + ['', f'![SAC on {recipe.name}]({figure})', ''] + _curve_table(run) + [
      '', _verdict(run, GOAL, recipe.steps), '', _costs(run)]


def clone_section(runs, figure):
  seeds = f'{EVALUATION_SEEDS[0]}-{EVALUATION_SEEDS[-1]}'
  lines = ['## Behaviour cloning', '',
           f'The expert (`cx4_suite.gym.expert_policy`) recorded on seeds 0 to N-1 as a Minari'
           f' dataset (`cx4_suite.demos.record`) with DART action noise (the environment is given'
           f' the expert\'s action plus Gaussian noise of that standard deviation, and the clone'
           f' learns the expert\'s own action, kept in the infos); an MLP of'
           f' {len(cloning.HIDDEN)} hidden layers of {cloning.HIDDEN[0]} ReLU units, inputs'
           f' centred and scaled by their spread over the demos (at least {cloning.MIN_STD}),'
           f' fitted by mean squared error with Adam (learning rate {cloning.LEARNING_RATE},'
           f' decayed along a cosine to a hundredth over about {CLONE_RECIPES[0].batches}'
           f' batches of {cloning.BATCH} in whole epochs, seed {SEED}),'
           f' the weights of the epoch with the lowest validation error kept'
           f' ({cloning.VALIDATION_FRACTION:.0%} of the episodes held out). Observations'
           f' flattened by `gymnasium.spaces.flatten` with the dataset\'s recovered'
           f' environment\'s observation space, in training and evaluation alike; the clone'
           f' evaluated in that environment on seeds {seeds}, outputs clipped to the action'
           f' bounds. Each task\'s demos are doubled from {CLONE_LADDER[0]} until its clone'
           f' meets the goal, {CLONE_GOAL:.0%} success (at most {CLONE_LADDER[-1]}): the'
           f' last row of a task is the demos it needs.', '',
           f'![behaviour cloning]({figure})', '',
           '| task | task_kwargs | noise | demos (successes) | train / validation steps |'
           ' kept epoch | validation MSE | clone success | clone mean return | expert success |'
           ' expert mean return | recording (s) | fitting (s) |',
           '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
  for run in runs:
    fit = run.fit
    lines.append(
        f'| `{run.recipe.task}` | `{run.recipe.task_kwargs}` | {run.recipe.noise:g} |'
        f' {run.demos} ({run.demo_successes}) | {fit.samples} / {fit.validation_samples} |'
        f' {fit.best_epoch} of {len(fit.train_losses)} |'
        f' {fit.validation_losses[fit.best_epoch - 1]:.3g} | {run.clone.success:.0%} |'
        f' {run.clone.mean_return:.1f} | {run.expert.success:.0%} |'
        f' {run.expert.mean_return:.1f} | {run.record_seconds:.0f} | {run.train_seconds:.0f} |')
  return lines


def demo_section(recipe, run, bc, demos, figure):
  import demo_sac  # pylint: disable=import-outside-toplevel
  lines = [f'## Reinforcement learning from demos on `{recipe.task}`', '',
           f'`make_gym_env({recipe.task!r}, {recipe.task_kwargs}, flatten_observation=True)`,'
           f' observations standardised by the demos\' statistics; `benchmarks/demo_sac.py`:'
           f" stable-baselines3's SAC (`{recipe.sac_kwargs}`, seed {SEED}) with {demos}"
           f' demos (DART noise {recipe.noise:g}) in half of every batch (RLPD\'s symmetric'
           f' sampling), its actor first cloned from them, its mean action by mean squared'
           f' error and its spread set to {demo_sac.CLONE_STD:g} ({recipe.clone_steps}'
           f' batches), its critic warmed up on them alone'
           f' ({recipe.warm_up_steps} gradient steps), and a cloning term of weight'
           f' {recipe.bc_weight:g} beside the Q term (scaled to magnitude 1, as TD3+BC) in the'
           f' actor\'s loss. The row of 0 steps is that start: the cloned actor after the'
           f' warm-up. The dotted line is the MLP clone of the same demos ({describe(bc)}).',
           '', f'![RL from demos on {recipe.task}]({figure})', '']
  return lines + _curve_table(run) + ['', _verdict(run, DEMO_GOAL, DEMO_GOAL_STEPS), '',
                                      _costs(run)]


def run_part(kind, recipe, scale, folder, out_parent, figures):
  """Runs one recipe of `kind` ('sac', 'clones' or 'demos') and returns its report lines,
  its figure saved under `out_parent / figures`."""
  import torch  # pylint: disable=import-outside-toplevel
  torch.set_num_threads(1)
  # Minari's datasets of one job apart from another's: the clones of a task and its RL from
  # demos record datasets of the same name.
  folder = pathlib.Path(folder) / f'{kind}-{getattr(recipe, "name", recipe.task)}'
  if kind == 'sac':
    run = train_sac(recipe, scale)
    figure = f'{figures}/learning_sac_{recipe.name}.png'
    plot_curve(run, f'SAC on {recipe.name}', GOAL, out_parent / figure)
    return sac_section(recipe, run, figure)
  if kind == 'clones':
    return clone_ladder(recipe, folder, scale)
  run, bc, demos = learn_from_demos(recipe, folder, scale)
  figure = f'{figures}/learning_demos_{recipe.task}.png'
  plot_curve(run, f'SAC from demos on {recipe.task}', DEMO_GOAL, out_parent / figure,
             baselines=[('clone of the demos', bc)])
  return demo_section(recipe, run, bc, demos, figure)


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--scale', type=float, default=1.0,
                      help='fraction of every budget (steps, demos, batches) to run: a smoke'
                      ' run at 0.02 (default: %(default)s)')
  parser.add_argument('--only', default='sac,clones,demos',
                      help='which parts to run, of sac, clones, demos (default: %(default)s)')
  parser.add_argument('--workers', type=int, default=2,
                      help='recipes run at once, each in a process of its own with torch on one'
                      ' thread (default: %(default)s, one a core here)')
  parser.add_argument('--out', default='LEARNING.md', help='the report (default: %(default)s)')
  parser.add_argument('--figures', default='docs',
                      help='folder of the PNG curves, relative to the report (default: %(default)s)')
  args = parser.parse_args()
  parts = args.only.split(',')
  if not 0.0 < args.scale <= 1.0 or args.workers < 1 or not set(parts) <= {'sac', 'clones',
                                                                            'demos'}:
    parser.error('--scale must be in (0, 1], --workers positive, --only of sac, clones, demos')
  out = pathlib.Path(args.out)
  (out.parent / args.figures).mkdir(parents=True, exist_ok=True)
  jobs = ([('sac', recipe) for recipe in SAC_RECIPES if 'sac' in parts]
          + [('clones', recipe) for recipe in CLONE_RECIPES if 'clones' in parts]
          + [('demos', DEMO_RECIPE)] * ('demos' in parts))
  # The tree that trains, read before the run writes its figures over the committed ones.
  commit = subprocess.run(['git', 'describe', '--always', '--dirty'], cwd=ROOT,
                          capture_output=True, text=True, check=False).stdout.strip()
  start = time.perf_counter()
  with tempfile.TemporaryDirectory(prefix='cx4-learning-') as folder:
    context = multiprocessing.get_context('spawn')
    with concurrent.futures.ProcessPoolExecutor(args.workers, mp_context=context) as pool:
      futures = [pool.submit(run_part, kind, recipe, args.scale, folder, out.parent,
                             args.figures) for kind, recipe in jobs]
      results = [future.result() for future in futures]
  sections = []
  for (kind, _), result in zip(jobs, results):
    if kind != 'clones':
      sections += result + ['']
  clones = [run for (kind, _), result in zip(jobs, results) if kind == 'clones' for run in result]
  if clones:
    figure = f'{args.figures}/learning_bc.png'
    plot_clones(clones, out.parent / figure)
    sections += clone_section(clones, figure) + ['']
  command = ' '.join(['python', 'benchmarks/learning.py'] + sys.argv[1:])
  lines = ['# Learning', '',
           f'Written by `{command}` (`make learning`) in {time.perf_counter() - start:.0f} s,'
           f' {args.workers} recipes at a time. Seeds are fixed; torch on the CPU is not bit'
           ' for bit repeatable across machines or thread counts, so expect numbers near'
           ' these, not equal.', '', '## Machine', ''] + machine(commit) + [''] + sections
  out.write_text('\n'.join(lines).rstrip() + '\n', encoding='utf-8')
  print(f'wrote {out}')


if __name__ == '__main__':
  main()
