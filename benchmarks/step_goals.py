"""The per-step goals alone: the scripted tasks against dm_control's floor, and the agent
`pick_place` in joint mode against its physics and dm_control's floor, with its step in
parts.

    nice -n 5 .venv/bin/python benchmarks/step_goals.py [--repeats 7] [--tasks pick_place sort]

The same measurements as `run_benchmarks.py`'s first two sections (`task_timings`, and
`agents.timings` and `agents.parts` of the joint rows), without the rest of `make
benchmark`: for measuring a change before and after, alternating, on a shared machine.
"""

import argparse
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
# pylint: disable=wrong-import-position
import agents
import run_benchmarks
from timing import machine
# pylint: enable=wrong-import-position

JOINT_ONLY = tuple(row for row in agents.MODES if row[0] == 'joint')


def report_agent(repeats):
  """Prints joint mode's rows against their goal, and its step in parts."""
  print(f'agent {agents.TASK} in joint mode: CPU time of env.step alone against its physics,'
        f' medians of {repeats} interleaved repetitions')
  print(f'  {"policy":<7} {"steps":>5} {"episode":>9} {"physics":>9} {"floor":>9}'
        f' {"episode/physics":>16} {"range":>13} {"floor/physics":>14} {"gap":>8}')
  for row in agents.timings(repeats, JOINT_ONLY):
    met = 'met' if row.ratio <= agents.JOINT_GOAL else 'NOT met'
    low, high = row.ratio_range
    print(f'  {row.policy:<7} {row.steps:>5} {row.episode * 1000:>7.1f}ms'
          f' {row.physics * 1000:>7.1f}ms {row.floor * 1000:>7.1f}ms {row.ratio:>15.3f}x'
          f' {low:>6.3f}-{high:.3f} {row.floor_ratio:>13.3f}x {row.gap:>8.1g}'
          f'   goal <= {agents.JOINT_GOAL:g}x: {met}')
  print(f'  in parts, us per control step (wall time), the least of {repeats} episodes')
  print(f'  {"policy":<8}' + ''.join(f' {part:>16}' for part in agents.PARTS))
  for policy in agents.POLICIES:
    costs = agents.parts(policy, repeats)
    print(f'  {policy:<8}' + ''.join(f' {costs[part]:>16.1f}' for part in agents.PARTS))


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--repeats', type=int, default=7)
  parser.add_argument('--tasks', nargs='*', default=None,
                      help='scripted tasks to time (default: all of run_benchmarks.TASKS)')
  parser.add_argument('--no-agent', action='store_true', help='skip the agent rows')
  args = parser.parse_args()
  print(machine())
  if args.tasks is None or args.tasks:
    if args.tasks:
      run_benchmarks.TASKS = [row for row in run_benchmarks.TASKS if row[0] in args.tasks]
    run_benchmarks.report_scripted(run_benchmarks.task_timings(args.repeats), args.repeats)
  if not args.no_agent:
    report_agent(args.repeats)


if __name__ == '__main__':
  main()
