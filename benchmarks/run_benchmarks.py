"""Where the time goes in the cx4 episodes, measured side by side in one run.

    .venv/bin/python benchmarks/run_benchmarks.py [--repeats 7]    (or: make benchmark)

Per scripted task (pick_place, pick_place_friction, stack, sort, move, track), three
timings, CPU time, interleaved so that a change in the machine's load falls on all alike:
  episode   the episode through `suite.load` and `env.step`: everything a user pays;
  physics   its own controls and weld switches replayed through bare `mj_step`;
  floor     the same replay through dm_control's `control.Environment` with a
            task that only writes the recorded controls: dm_control's own cost.
Medians are printed with the ratios episode / physics, floor / physics and episode /
floor (the median of each repetition's own), the last against its goal.
Then the agent pick_place in its two action modes (benchmarks/agents.py: joint and
ee_delta, the latter's IK before and after, under its expert and a random policy);
the chapter's own algorithm on the same model (CPU time too); a cProfile table of the
scripted pick_place's per-step costs; how far the joint targets of the IK
knots' interpolation put the tool point from its command, per profile; the bytes
our per-step code allocates (tracemalloc); every built-in task's load time against its
episode, and a sweep's throughput on 1 and 2 workers and a Dask LocalCluster of 2
(benchmarks/scaling.py); memory per environment; and last every goal beside its figure.
"""

import argparse
import collections
import cProfile
import pathlib
import pstats
import statistics
import subprocess
import sys
import time
import tracemalloc

import mujoco
import numpy as np

from cx4_suite import episodes
from cx4_suite import follower
from cx4_suite import fsm
from cx4_suite import suite
from cx4_suite.tasks import common
from cx4_suite.tasks import segment

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
# pylint: disable=wrong-import-position
import agents
import chapter_baseline
import scaling
from timing import Replay, SUBSTEPS, floor_environment, machine, make_policy, run, run_floor, timed
# pylint: enable=wrong-import-position

TASKS = [
    ('pick_place', {}, None),
    ('pick_place_friction', {}, None),
    ('stack', {}, None),
    ('sort', {}, None),
    ('move', {}, None),
    ('track', {}, None),
]
FLOOR_GOAL = 1.1  # a scripted episode at most this times dm_control's floor
MEMORY_EPISODES = 20
PROFILE_EPISODES = 5
PROFILE_ROWS = 10
DEVIATION_PROFILES = ('trapezoid', 'scurve', 'quintic', 'smoothstep', 'linear')


def label(task, kwargs, policy=None):
  name = task + (' ' + ' '.join(f'{k}={v}' for k, v in kwargs.items()) if kwargs else '')
  return name + ' (random policy)' if policy == 'random' else name


def task_timings(repeats):
  """Returns {label: (steps, episode s, physics s, floor s, episode / floor, (least, most)
  episode / floor, replay gap m)}, interleaved: the times' medians, the median of each
  repetition's own ratio, and the range of those ratios."""
  setups = []
  for task, kwargs, policy in TASKS:
    env = suite.load('cx4', task, task_kwargs=kwargs)
    act = make_policy(env, policy)
    replay = Replay(env, act)
    floor = floor_environment(env, replay)
    gap = float(np.abs(replay.physics_only() - replay.final_qpos).max())
    floor_gap = float(np.abs(run_floor(floor) - replay.final_qpos).max())
    setups.append((label(task, kwargs, policy), env, act, replay, floor, max(gap, floor_gap)))
  times = {name: ([], [], []) for name, *_ in setups}
  for _ in range(repeats):
    for name, env, act, replay, floor, _ in setups:
      episode, physics, floored = times[name]
      episode.append(timed(lambda: run(env, act)))
      physics.append(timed(replay.physics_only))
      floored.append(timed(lambda: run_floor(floor)))
  ratios = {name: [e / f for e, _, f in zip(*times[name])] for name in times}
  return {name: (len(replay.inputs), *(statistics.median(t) for t in times[name]),
                 statistics.median(ratios[name]), (min(ratios[name]), max(ratios[name])), gap)
          for name, env, act, replay, floor, gap in setups}


def profile_table():
  """Returns the top PROFILE_ROWS functions of the scripted pick_place by own time, per step."""
  env = suite.load('cx4', 'pick_place')
  run(env, None)
  profiler = cProfile.Profile()
  profiler.enable()
  steps = sum(run(env, None) for _ in range(PROFILE_EPISODES))
  profiler.disable()
  stats = pstats.Stats(profiler)
  rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:PROFILE_ROWS]
  table = ['| function | calls per step | own time per step (us) | with callees (us) |',
           '|---|---|---|---|']
  for (filename, line, name), (_, calls, own, cumulative, _) in rows:
    where = name if filename == '~' else f'{pathlib.Path(filename).name}:{line} {name}'
    table.append(f'| `{where}` | {calls / steps:.2f} | {own / steps * 1e6:.1f} |'
                 f' {cumulative / steps * 1e6:.1f} |')
  return table


def allocations():
  """Returns (mean, median) of the bytes allocated at the peak of each per-step piece of the
  scripted pick_place over an episode's steps (tracemalloc; MuJoCo's own memory is not
  Python's). The mean carries what a segment allocates once, at its first step; the median
  is a step's."""
  env = suite.load('cx4', 'pick_place')
  run(env, None)
  task, physics = env.task, env.physics
  pieces = collections.OrderedDict(
      before_step=lambda: task.before_step(common.NO_ACTION.generate_value(), physics),
      physics_step=lambda: physics.step(SUBSTEPS),
      after_step=lambda: task.after_step(physics),
      get_reward=lambda: task.get_reward(physics),
      get_termination=lambda: task.get_termination(physics),
      get_observation=lambda: task.get_observation(physics))
  peaks = {name: [] for name in pieces}
  env.reset()
  tracemalloc.start()
  for _ in range(900):
    for name, piece in pieces.items():
      before = tracemalloc.get_traced_memory()[0]
      tracemalloc.reset_peak()
      piece()
      peaks[name].append(tracemalloc.get_traced_memory()[1] - before)
  tracemalloc.stop()
  return {name: (float(np.mean(values)), float(np.median(values)))
          for name, values in peaks.items()}


def deviation(task, kwargs, spacing):
  """Returns the largest distance (m) between the tool point that a step's joint targets put
  the arm at (their forward kinematics) and the point commanded, over an episode's motions,
  with IK knots `spacing` apart (None: solved every step)."""
  env = suite.load('cx4', task, task_kwargs=kwargs)
  env.reset()
  follower = env.task.follower
  follower._spacing = spacing  # pylint: disable=protected-access
  physics = env.physics
  data = mujoco.MjData(physics.model.ptr)
  worst = 0.0
  for time_step in episodes.steps(env):
    if time_step.first() or env.task.state not in fsm.MOTIONS + (segment.MOVING,):
      continue
    data.qpos[:6] = physics.data.ctrl[:6]
    mujoco.mj_kinematics(physics.model.ptr, data)
    worst = max(worst, float(np.linalg.norm(data.site_xpos[physics.end_effector_id]
                                            - env.task.commanded_position)))
  return worst


def deviations():
  """Returns rows of (task, profile, deviation with knots, with every step solved), in m."""
  rows = []
  for task in ('pick_place', 'track'):
    for profile in DEVIATION_PROFILES:
      kwargs = {'profile': profile}
      rows.append((task, profile, deviation(task, kwargs, follower.KNOT_SPACING),
                   deviation(task, kwargs, None)))
  return rows


MEMORY_SCRIPT = """
from cx4_suite import episodes, suite
def rss_mb():
  with open('/proc/self/status') as status:
    return next(int(line.split()[1]) for line in status if line.startswith('VmRSS')) / 1024
def episode(env):
  for _ in episodes.steps(env):
    pass
episode(suite.load('cx4', 'pick_place'))
base = rss_mb()
envs = [suite.load('cx4', 'pick_place') for _ in range({count})]
for env in envs:
  episode(env)
loaded = rss_mb()
for _ in range({episodes}):
  for env in envs:
    episode(env)
print(base, loaded, rss_mb())
"""
MEMORY_ENVIRONMENTS = 10


def memory():
  """Returns (resident MB after one episode, the MB each of MEMORY_ENVIRONMENTS more
  environments adds, the MB they grow by over MEMORY_EPISODES more episodes each)."""
  script = MEMORY_SCRIPT.format(count=MEMORY_ENVIRONMENTS, episodes=MEMORY_EPISODES)
  output = subprocess.run([sys.executable, '-c', script], check=True, capture_output=True,
                          text=True).stdout
  base, loaded, last = map(float, output.split())
  return base, (loaded - base) / MEMORY_ENVIRONMENTS, last - loaded


def report_scripted(timings, repeats):
  """Prints the scripted tasks' timings (`task_timings`); returns their goals as (goal,
  figure, met)."""
  print(f'medians of {repeats} interleaved runs (episode/floor: the median of each run\'s own'
        ' ratio, and their range); each replay ends within the printed gap (largest qpos'
        ' difference) of its episode')
  print(f'  {"task":<22} {"steps":>5} {"episode":>9} {"physics":>9} {"floor":>9}'
        f' {"episode/physics":>16} {"floor/physics":>14} {"episode/floor":>14} {"range":>13}'
        f' {"gap":>8}   goal <= {FLOOR_GOAL:g}x floor')
  goals = []
  for name, (steps, episode, physics, floor, ratio, spread, gap) in timings.items():
    met = ratio <= FLOOR_GOAL
    goals.append((f'scripted {name} at most {FLOOR_GOAL:g}x the floor', ratio, spread, met))
    print(f'  {name:<22} {steps:>5} {episode * 1000:>7.1f}ms {physics * 1000:>7.1f}ms'
          f' {floor * 1000:>7.1f}ms {episode / physics:>15.2f}x {floor / physics:>13.2f}x'
          f' {ratio:>13.3f}x {spread[0]:>6.3f}-{spread[1]:.3f} {gap:>8.1g}'
          f'   {"met" if met else "NOT met"}')
  return goals


def report_chapter(scripted):
  """Prints the chapter's algorithm's episode time (median of three) against `scripted`, our
  pick_place's (s)."""
  chapter_times, chapter = [], None
  for _ in range(3):
    start = time.process_time()
    chapter = chapter_baseline.run_episode()
    chapter_times.append(time.process_time() - start)
  chapter_s = statistics.median(chapter_times)
  print(f'chapter algorithm on the same model: {chapter_s * 1000:.1f} ms, {chapter_s / scripted:.2f}x'
        f' ours (it succeeds={chapter[2]} at {chapter[1]:.4f} m in {chapter[0]} steps)')


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=7)
  args = parser.parse_args()

  print(machine())
  timings = task_timings(args.repeats)
  goals = report_scripted(timings, args.repeats)
  for row in agents.report(args.repeats):
    if row.label == 'joint':
      goals.append((f'agent joint mode, {row.policy} policy, at most {agents.JOINT_GOAL:g}x its'
                    ' physics', row.ratio, row.ratio_range, row.ratio <= agents.JOINT_GOAL))
    elif row.label == 'ee_delta':
      goals.append((f'ee_delta, {row.policy} policy, at most {agents.EE_DELTA_GOAL:g}x joint'
                    " mode's ratio", row.to_joint, row.to_joint_range,
                    row.to_joint <= agents.EE_DELTA_GOAL))

  report_chapter(timings['pick_place'][1])

  print(f'cProfile of the scripted pick_place, {PROFILE_EPISODES} episodes, top {PROFILE_ROWS}'
        ' by own time:')
  print('\n'.join(profile_table()))

  print(f'joint targets against the commanded line, IK knots {follower.KNOT_SPACING * 1000:g} mm apart'
        ' (every step solved): the largest distance of their tool point from the command')
  for task, profile, knots, every in deviations():
    print(f'  {task:<12} {profile:<11} {knots * 1000:.3f} mm ({every * 1000:.3f} mm)')

  print('bytes allocated per control step, at the peak of each piece (tracemalloc):')
  print(f'  {"":<16} {"mean":>8} {"median":>8}')
  for name, (mean, median) in allocations().items():
    print(f'  {name:<16} {mean:8.0f} {median:8.0f}')

  rates = scaling.report(scaling.LOAD_REPEATS)
  for setting in ('2 workers', 'Dask LocalCluster of 2', 'Dask, lean workers'):
    speedup = rates[setting] / rates['1 worker']
    goals.append((f'sweep speed-up on {setting} at least {scaling.SPEEDUP_GOAL:g}x one'
                  " worker's", speedup, None, speedup >= scaling.SPEEDUP_GOAL))
  base, each, growth = memory()
  print(f'memory: {base:.0f} MB resident after one pick_place episode; each further'
        f' environment adds {each:.1f} MB; {MEMORY_ENVIRONMENTS} of them grow by {growth:.1f} MB'
        f' over {MEMORY_EPISODES} more episodes each')
  print('goals, on this machine (the figure; in parentheses the range of the repetitions\''
        ' own ratios, of which the figure is the median; a sweep runs once a setting):')
  for goal, figure, spread, met in goals:
    within = '' if spread is None else f'({spread[0]:.3f}-{spread[1]:.3f})'
    print(f'  {goal:<68} {figure:>6.3f}x {within:>13}   {"met" if met else "NOT met"}')


if __name__ == '__main__':
  main()
