"""Writes REPRODUCTION.md: our model's numbers beside chapter 21's, and why they differ.

    .venv/bin/python benchmarks/reproduction.py --out REPRODUCTION.md   (or: make reproduction)

Runs the 21.1 moves, the 21.2 profiles, the 21.5 pick-and-place (ours and the
chapter's own algorithm on our model), the 21.6 tracking table, and the
success rates of randomised weld and friction pick-and-place.
"""

import argparse
import collections
import datetime
import math
import pathlib
import sys

import mujoco
import numpy as np

from cx4_suite import episodes
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import fsm
from cx4_suite import ik
from cx4_suite import motion
from cx4_suite import suite
from cx4_suite import trajectory
from cx4_suite.sweeps import local_executor
from cx4_suite.sweeps import sweep
from cx4_suite.tasks import common
from cx4_suite.tasks import move

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import chapter_baseline  # pylint: disable=wrong-import-position

# The chapter's published numbers (measured on the author's model).
CHAPTER_21_1 = {'step': (1.9060, 43.641, 9.4739), 'linear': (0.9987, 34.956, 8.9246),
                'trapezoid': (0.9484, 39.154, 8.4181)}
CHAPTER_21_2_DURATIONS = {0.30: ('trapezoid', 1.867), 0.10: ('trapezoid', 0.756),
                          0.03: ('triangle', 0.365)}
CHAPTER_21_2_FRACTIONS = {0.0: 0.0, 0.1: 0.0523, 0.2: 0.1640, 0.3: 0.2760, 0.5: 0.5000,
                          0.8: 0.8360, 0.9: 0.9477, 1.0: 1.0}
CHAPTER_21_6 = {(800, 0.12): '11.2 (upper end of 6.7-11.2)', (800, 0.07): '6.7 (lower end)',
                (1600, 0.07): 'not stated', (3200, 0.12): 'not stated',
                (3200, 0.07): '~1.5 (final ~0.6)'}
TRACK_SETTINGS = [(800, 0.12), (800, 0.07), (1600, 0.07), (3200, 0.12), (3200, 0.07)]
SUCCESS_SEEDS = 50


def metrics_of(task, **kwargs):
  result = evaluation.run_episode(suite.load('cx4', task, task_kwargs=kwargs))
  return result.metrics, result.steps


def section_21_1():
  rows = ['| command | peak speed (m/s) | peak acceleration (m/s²) | peak joint speed (rad/s) |'
          ' final error (mm) |', '|---|---|---|---|---|']
  for profile, chapter in CHAPTER_21_1.items():
    ours, _ = metrics_of('move', profile=profile)
    rows.append(f'| {profile} | {ours["peak_speed"]:.4f} ({chapter[0]}) |'
                f' {ours["peak_acceleration"]:.3f} ({chapter[1]}) |'
                f' {ours["peak_joint_speed"]:.4f} ({chapter[2]}) |'
                f' {ours["final_error"] * 1000:.3f} |')
  return rows


class MeasuredStart:
  """An IK follower that solves every control step of a motion from the measured joints, as
  the chapter does, where `follower.IkFollower` solves a segment ahead from its own
  solutions."""

  def __init__(self, physics, max_iterations):
    self._solver = ik.arm_solver(physics, max_iterations=max_iterations)
    self._physics = physics
    self._positions = None

  def reset(self, joints):
    del joints  # every solve starts from the measured joints
    self._positions = None

  def follow_segment(self, segment, finger_axis):
    del finger_axis  # the move tasks solve for position only
    self._positions = segment.positions()

  def reach(self, step):
    """Returns the joint targets (rad) of the motion's step `step` (its last: a hold's)."""
    step = min(step, len(self._positions) - 1)
    return self._solver.solve(self._physics.arm_joint_positions(),
                              self._positions[step]).joint_positions


def measured_start_final_error():
  """Returns the step move's final error (mm) when the IK starts from the measured joints."""
  env = suite.load('cx4', 'move_step')
  env.reset()
  follower = MeasuredStart(env.physics, move.IK_ITERATIONS)
  env.task._follower = follower  # pylint: disable=protected-access
  time_step, step = env.reset(), 0
  while not time_step.last():
    step += 1
    # The task sets the motion's targets; in its holds, which keep the last targets, the
    # chapter solves on from the measured joints.
    env.physics.set_arm_targets(follower.reach(step))
    time_step = env.step(np.zeros(0))
  return 1000 * env.task.motion_summary()['final_error']


def section_21_2():
  rows = ['| distance (m) | profile, chapter | duration, chapter (s) | profile, ours |'
          ' duration, ours (s) |', '|---|---|---|---|---|']
  for distance, (kind, duration) in CHAPTER_21_2_DURATIONS.items():
    profile = trajectory.trapezoid_profile(distance, 0.18, 0.9)
    ours = 'triangle' if profile.is_triangle else 'trapezoid'
    rows.append(f'| {distance:.2f} | {kind} | {duration:.3f} | {ours} | {profile.duration:.3f} |')
  rows += ['', '0.30 m at 0.18 m/s and 0.9 m/s², fraction of the distance covered:', '',
           '| progress | chapter | ours |', '|---|---|---|']
  profile = trajectory.trapezoid_profile(0.30, 0.18, 0.9)
  for progress, chapter in CHAPTER_21_2_FRACTIONS.items():
    fraction = profile.sample(progress * profile.duration)[0]
    rows.append(f'| {progress:.1f} | {chapter:.4f} | {fraction:.4f} |')
  return rows


def section_21_5():
  ours, steps = metrics_of('pick_place')
  chapter_steps, chapter_distance, chapter_success, _ = chapter_baseline.run_episode()
  return [
      '| | control steps (with 150 settling) | final distance (m) | success (< 0.03 m) |',
      '|---|---|---|---|',
      f'| ours (`pick_place`) | {steps} | {ours["final_distance"]:.4f} | {ours["success"]} |',
      f'| the chapter\'s algorithm on our model | {chapter_steps} | {chapter_distance:.4f} |'
      f' {chapter_success} |', '',
      f'States visited: {ours["states"].replace(",", " > ")}; IK steps that did not converge:'
      f' {ours["ik_failures"]}.']


def section_21_6():
  rows = ['| kp | v_max (m/s) | worst tracking error, ours (mm) | final error, ours (mm) |'
          ' chapter (mm) |', '|---|---|---|---|---|']
  for kp, v_max in TRACK_SETTINGS:
    ours, _ = metrics_of('track', kp=kp, v_max=v_max)
    rows.append(f'| {kp} | {v_max:.2f} | {ours["max_tracking_error_mm"]:.2f} |'
                f' {ours["final_error_mm"]:.3f} | {CHAPTER_21_6[(kp, v_max)]} |')
  return rows


PROFILE_ORDER = ('trapezoid', 'scurve', 'quintic', 'smoothstep', 'linear', 'step')
CARRYING = (fsm.LIFT, fsm.MOVE, fsm.PLACE)


def tool_motion(task, **kwargs):
  """Runs one episode; returns its metrics and the tool point's peak acceleration and jerk
  (m/s^2, m/s^3) while it carries the object (LIFT, MOVE, PLACE): finite differences of its
  position sampled every control step, each counted where all the samples it uses are in
  those states."""
  env = suite.load('cx4', task, task_kwargs=kwargs)
  samples = [(env.physics.end_effector_position(), env.task.state in CARRYING)
             for _ in episodes.steps(env)]
  positions = np.array([position for position, _ in samples])
  moving = np.array([flag for _, flag in samples])
  dt = env.control_timestep()
  acceleration = np.diff(positions, n=2, axis=0) / dt ** 2
  jerk = np.diff(positions, n=3, axis=0) / dt ** 3
  in_motion = [np.all(np.lib.stride_tricks.sliding_window_view(moving, n), axis=1)
               for n in (3, 4)]
  metrics = env.task.episode_metrics(env.physics)
  return (metrics, _largest(acceleration[in_motion[0]]), _largest(jerk[in_motion[1]]))


def _largest(vectors):
  """The largest norm of `vectors`, NaN for none."""
  return float(np.linalg.norm(vectors, axis=1).max()) if len(vectors) else math.nan


def section_profiles():
  """pick_place with every profile at the chapter's limits, and what the numbers show."""
  rows = ['| profile | planned peak acceleration (m/s²) | planned peak jerk (m/s³) |'
          ' success | cycle time (s) | peak acceleration carrying (m/s²) |'
          ' peak jerk carrying (m/s³) | worst tracking error (mm) | final distance (m) |',
          '|---|---|---|---|---|---|---|---|---|']
  limits = (0.07, 0.9, motion.J_MAX)
  measured, refusals = {}, {}
  for profile in PROFILE_ORDER:
    planned = trajectory.make_profile(profile, 0.3, *limits)
    try:
      metrics, acceleration, jerk = tool_motion('pick_place', profile=profile)
    except errors.InvalidParameterError as refused:
      refusals[profile] = str(refused)
      rows.append(f'| {profile} | {_peak(planned.peak_acceleration)} |'
                  f' {_peak(planned.peak_jerk)} | refused at load (below) |||||')
      continue
    measured[profile] = (metrics, acceleration, jerk)
    rows.append(
        f'| {profile} | {_peak(planned.peak_acceleration)} | {_peak(planned.peak_jerk)} |'
        f' {metrics["success"]} | {metrics["cycle_time"]:.2f} | {acceleration:.3f} |'
        f' {jerk:.1f} | {metrics["worst_tracking_error_mm"]:.2f} |'
        f' {metrics["final_distance"]:.4f} |')
  return rows + [''] + _profiles_text(measured, refusals)


def _profiles_text(measured, refusals):
  cycle = {name: m[0]['cycle_time'] for name, m in measured.items()}
  acceleration = {name: m[1] for name, m in measured.items()}
  jerk = {name: m[2] for name, m in measured.items()}
  tracking = max(m[0]['worst_tracking_error_mm'] for m in measured.values())
  lines = [
      f'What it shows: at the chapter\'s v_max the trapezoid and the S-curve cruise for'
      f' most of each segment and finish first ({cycle["trapezoid"]:.2f} and'
      f' {cycle["scurve"]:.2f} s); the S-curve spends {cycle["scurve"] - cycle["trapezoid"]:.2f}'
      f' s more to bound the jerk the trapezoid leaves unbounded, and the tool\'s measured'
      f' jerk while it carries the cube falls from {jerk["trapezoid"]:.1f} to'
      f' {jerk["scurve"]:.1f} m/s³. The quintic and the smoothstep peak at 1.875 and 1.5 times'
      f' their mean speed, so under the same speed limit every segment stretches: the cycle'
      f' takes {cycle["quintic"]:.2f} and {cycle["smoothstep"]:.2f} s, at'
      f' {acceleration["quintic"] / acceleration["trapezoid"]:.0%} and'
      f' {acceleration["smoothstep"] / acceleration["trapezoid"]:.0%} of the trapezoid\'s'
      f' peak acceleration ({acceleration["quintic"]:.3f} and'
      f' {acceleration["smoothstep"]:.3f} against {acceleration["trapezoid"]:.3f} m/s²). The'
      f' linear command\'s jumps in speed show as the highest acceleration and jerk'
      f' ({acceleration["linear"]:.3f} m/s², {jerk["linear"]:.1f} m/s³). Every profile'
      f' places the cube at the same final distance (its centre sits its 7.5 mm half-size'
      f' above the goal on the floor); tracking stays within {tracking:.2f} mm.']
  for name, reason in refusals.items():
    lines += ['', f'`{name}` is refused when the task is made: {reason}']
  return lines


def _peak(value):
  return 'unbounded' if math.isinf(value) else f'{value:.3g}'


def section_success(seeds):
  rows = ['| grasp | task | seeds | success rate | failures (reason) |', '|---|---|---|---|---|']
  with local_executor() as pool:
    for grasp, task, grid in (('weld', 'pick_place', {}),
                              ('friction', 'pick_place_friction', {}),
                              ('weld', 'stack', {}),
                              ('friction', 'stack', {'grasp': ['friction']}),
                              ('weld', 'stack', {'cubes': [3]}),
                              ('friction', 'stack', {'cubes': [3], 'grasp': ['friction']}),
                              ('weld', 'sort', {}),
                              ('friction', 'sort', {'grasp': ['friction']})):
      records = sweep(task, {'randomize': [True], **grid}, episodes=seeds, executor=pool)
      failed = [r for r in records if not r['metrics'].get('success')]
      reasons = collections.Counter(r['error'] or r['metrics'].get('failure_reason')
                                    or 'not within 0.03 m' for r in failed)
      reason_text = '; '.join(f'{n} x {reason}' for reason, n in reasons.items()) or 'none'
      rate = (len(records) - len(failed)) / len(records)
      settings = ''.join(f' {key}={values[0]!r}' for key, values in grid.items()
                         if key != 'grasp')
      rows.append(f'| {grasp} | `{task}`{settings} randomize=True | {len(records)} | {rate:.0%} |'
                  f' {reason_text} |')
  return rows


AGENT_TASKS = (('pick_place', {}), ('pick_place_friction', {}), ('stack', {}))
EXPERT_TASKS = AGENT_TASKS + (('stack', {'grasp': 'friction'}), ('stack', {'cubes': 3}),
                              ('stack', {'cubes': 3, 'grasp': 'friction'}), ('sort', {}),
                              ('sort', {'grasp': 'friction'}), ('reach', {}))
RANDOM_SEEDS = 20
STAGES = {'reach': ('approach', 'descend'), 'grasp': ('close',), 'lift': ('lift',),
          'carry': ('carry',), 'place': ('lower', 'open', 'retreat')}


def section_experts(seeds):
  """The packaged expert on randomised agent tasks, in both action modes, with its longest
  episode against the task's default time limit."""
  rows = ['| task | action | seeds | expert success | mean dense return | mean steps |'
          ' longest (s) | time limit (s) | failures |', '|---|---|---|---|---|---|---|---|---|']
  for task, kwargs in EXPERT_TASKS:
    for action in ('joint', 'ee_delta'):
      task_kwargs = {'action': action, **kwargs}
      if task != 'reach':
        task_kwargs.update(controller='agent', randomize=True)
      results = evaluation.evaluate(task, task_kwargs, episodes=seeds, policy='expert')
      wins = sum(1 for r in results if r.success)
      failures = collections.Counter(r.error or r.metrics.get('failure_reason')
                                     for r in results if not r.success)
      steps = [r.steps for r in results]
      longest = max(steps) * common.CONTROL_TIMESTEP  # s
      horizon = suite.load('cx4', task, task_kwargs=task_kwargs).task.horizon
      name = f'`{task}`' + ''.join(f' {key}={value!r}' for key, value in kwargs.items())
      rows.append(f'| {name} | {action} | {len(results)} | {wins / len(results):.0%} |'
                  f' {np.mean([r.episode_return for r in results]):.1f} |'
                  f' {np.mean(steps):.0f} | {longest:.2f} | {horizon:g} |'
                  f' {"; ".join(f"{n} x {why}" for why, n in failures.items()) or "none"} |')
  return rows


def section_random(seeds):
  """A uniform random policy against the expert on the same randomised scenes."""
  rows = ['| task | seeds | random successes | random mean dense return |'
          ' expert mean dense return | random mean shaping a step | expert mean shaping a step |',
          '|---|---|---|---|---|---|---|']
  for task, kwargs in AGENT_TASKS:
    task_kwargs = {'controller': 'agent', 'randomize': True, **kwargs}
    random_returns, expert_returns, random_shaping, expert_shaping, wins = [], [], [], [], 0
    for seed in range(seeds):
      random = np.random.RandomState(seed)
      env = suite.load('cx4', task, task_kwargs={**task_kwargs, 'random': seed})
      spec = env.action_spec()
      result = evaluation.run_episode(
          env, lambda time_step: random.uniform(spec.minimum, spec.maximum))
      expert = evaluation.run_episode(
          suite.load('cx4', task, task_kwargs={**task_kwargs, 'random': seed}), 'expert')
      wins += result.success
      for run, returns, shaping in ((result, random_returns, random_shaping),
                                    (expert, expert_returns, expert_shaping)):
        returns.append(run.episode_return)
        # Ending on success, every step is paid its shaping less 1 (success: 1 less 1).
        shaping.append(run.episode_return / run.steps + 1.0)
    rows.append(f'| `{task}` | {seeds} | {wins} | {np.mean(random_returns):.1f} |'
                f' {np.mean(expert_returns):.1f} | {np.mean(random_shaping):.3f} |'
                f' {np.mean(expert_shaping):.3f} |')
  return rows


def section_stages():
  """The expert's dense reward at the start and the end of each stage of its episode."""
  rows = ['| task | ' + ' | '.join(f'{stage} (start → end)' for stage in STAGES)
          + ' | the success step |', '|---|' + '---|' * (len(STAGES) + 1)]
  for task, kwargs in AGENT_TASKS:
    env = suite.load('cx4', task, task_kwargs={'controller': 'agent', **kwargs})
    expert = episodes.expert_policy(env)
    trace = []
    for time_step in episodes.steps(env, expert):
      if not time_step.first():
        trace.append((expert.phase, time_step.reward))
    cells = []
    for phases in STAGES.values():
      values = [reward for phase, reward in trace[:-1] if phase in phases]
      cells.append(f'{values[0]:.3f} → {values[-1]:.3f}')
    rows.append(f'| `{task}` | ' + ' | '.join(cells) + f' | {trace[-1][1]:g} |')
  return rows


DIFFERENCES = '''\
## Our model and controller against the author's

- **The model is ours**, designed from the chapter's facts (names, joint order, start
  pose, 0.040 m closed gap, kp 800 / kv 80 servos) with a pedestal-mounted arm, explicit
  inertias, joint damping and armature, and gravity compensated through the actuators
  (`gravcomp` with `actuatorgravcomp`), as a real arm's controller does.
- **Dwells keep the last commanded joint targets.** The chapter holds with
  `ctrl = qpos`, which creeps under gravity on an uncompensated arm; with gravity
  compensation both hold, and the last targets make the hold exact.
- **IK starts from the previous solution**, not from the measured joints, so it follows
  its own smooth path rather than the servo's lag: after the 21.1 step command the arm
  settles {previous:.2f} mm off the target this way, {measured:.2f} mm the chapter's way.
  In the pick-and-place the IK also constrains the tool axis to point straight down
  (the chapter solves position only).
- **IK is solved at knots 1 cm apart** along each motion, and the joint targets of the
  control steps between two knots are interpolated in the segment's fraction: they put
  the tool point within 0.25 mm of the commanded line (benchmarks/run_benchmarks.py
  measures it), where solving every step leaves up to the IK's 0.1 mm tolerance.
- **The fingers start open** (at the finger travel), so GRASP closes them smoothly;
  the chapter starts them closed and jumps them open at the start of GRASP.
- **The place height** is the goal plus the object's half-size plus the tool-to-object
  offset measured when the weld closed, so the object just touches down (the chapter's
  comment and formula disagree in sign; its minus signs were lost in copying).
- **Segments are sampled in real time** (t = k * 0.02 s up to the profile's duration);
  the chapter stretches each profile over ceil(T / 0.02) steps and never commands the
  end point itself.
'''

CLAIMS = '''\
## Which of the chapter's claims hold on our model

- 21.1: the step command is by far the most violent (peak speed, acceleration and joint
  speed all highest), and the trapezoid bounds the acceleration: its measured peak stays
  near its 0.9 m/s² limit, the lowest of the three. **The chapter's claim that the
  trapezoid also has the lowest peak joint speed does not hold here**: at equal
  duration a trapezoid must cruise faster than the linear command (0.18 against
  0.16 m/s), and our overdamped servos (kv 80) filter out the linear command's jump in
  speed instead of overshooting on it. The chapter's own numbers (peak speeds near
  1 m/s for a 0.18 m/s command, 35-44 m/s² for a 0.9 m/s² profile) show its arm
  thrashing under every command, and its 6% joint-speed difference lies within that.
- 21.2: the durations and the fraction table are the closed form and match exactly.
- 21.5: the complete pick-and-place succeeds through all fourteen states, on our
  controller and with the chapter's own algorithm on our model.
- 21.6: kp 800 lags clearly more than kp 3200 at the same speed, the lag grows with
  speed, and at 0.07 m/s with kp 3200 the worst tracking error is about a millimetre
  (the chapter's ~1.5 mm) with a final error under 1 mm.
'''




def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--out', default='REPRODUCTION.md')
  parser.add_argument('--seeds', type=int, default=SUCCESS_SEEDS)
  args = parser.parse_args()
  lines = [
      '# Chapter 21 on our model',
      '',
      f'Generated by `make reproduction` (`benchmarks/reproduction.py`) on'
      f' {datetime.date.today().isoformat()} with MuJoCo {mujoco.__version__}. Chapter'
      ' values are in parentheses or in their own column; they were measured on the'
      ' author\'s model, which is not available.',
      '', DIFFERENCES.format(measured=measured_start_final_error(),
                             previous=1000 * metrics_of('move_step')[0]['final_error']),
      '## 21.1 Step, linear and trapezoid commands (0.2915 m, v_max 0.18, a_max 0.9)', '',
      *section_21_1(), '',
      '## 21.2 Trapezoidal profile and its triangular degeneration', '', *section_21_2(), '',
      '## 21.5 The complete pick-and-place (weld grasp)', '', *section_21_5(), '',
      '## 21.6 Tracking error against kp and speed (0.3 m along +X)', '', *section_21_6(), '',
      CLAIMS,
      '## Beyond the chapter: randomised scenes, weld and friction grasps', '',
      *section_success(args.seeds), '',
      '## Profiles: pick_place with each, at the chapter\'s limits', '',
      'v_max 0.07 m/s, a_max 0.9 m/s², j_max 5 m/s³ (the S-curve\'s); the planned peaks'
      ' are those of a 0.3 m segment; the measured ones are finite differences of the tool'
      ' point, sampled every control step, while it carries the object (LIFT, MOVE, PLACE).',
      '', *section_profiles(), '',
      '## Agents: the packaged expert, a random policy, and the staged reward', '',
      f'Randomised scenes (`randomize=True`), seeds 0-{args.seeds - 1}, `controller=\'agent\'`,'
      ' dense reward, ending on success: every step before success costs 1 less its'
      ' shaping and success costs nothing (`rewards.paid`), so a return is the less'
      ' negative the sooner success came. The expert decides from the observation alone'
      ' (`tasks/experts.py`); the default time limit is about twice its longest episode.',
      '', *section_experts(args.seeds), '',
      f'A uniform random policy in joint mode on the same scenes, seeds 0-{RANDOM_SEEDS - 1}:',
      '', *section_random(RANDOM_SEEDS), '',
      'The expert\'s dense reward where each stage of its episode begins and ends, by its'
      ' phases, and what the step that succeeds pays (the default scene, joint mode, ending'
      ' on success: the shaping less 1):', '',
      *section_stages(), '']
  pathlib.Path(args.out).write_text('\n'.join(lines))
  print('\n'.join(lines))


if __name__ == '__main__':
  main()
