"""The `cx4-suite` command: list, evaluate, sweep, render, plot and view the tasks.

    cx4-suite list
    cx4-suite eval pick_place --episodes 3 --set v_max=0.1
    cx4-suite sweep pick_place --grid v_max=0.05,0.1 --out runs.jsonl
    cx4-suite render pick_place --camera perspective --out pick_place.mp4
    cx4-suite plot runs.jsonl --x v_max --y final_distance --out v_max.png
    cx4-suite view pick_place

TASK is a name that `list` prints (installed packages' `cx4_suite.tasks` entry
points among them), or MODULE:FACTORY for a task factory that is not packaged
(importable, by a sweep's workers too, e.g. through PYTHONPATH).

Values after `=` parse as Python literals, or strings where they are not one
(see `cli_values`); a scene is a list of composer calls with literal arguments,
or of composer dicts:

    cx4-suite eval pick_place --set "scene=[set_object_mass(0.05), set_joint_damping(2.0)]"
    cx4-suite sweep pick_place --grid "scene=[set_object_mass(0.02)],[set_object_mass(0.2)]" ...

A user's mistake prints one line on stderr and exits with a non-zero status.
Every --out is checked by the output-file policy (`outputs`) before any work
starts: no file that holds anything is overwritten, and no device, pipe or
special file is written to. This module parses and prints; the files, the
policies and the sweeps are the other modules' (`outputs`, `episodes`,
`sweeps`).
"""

import argparse
import contextlib
import functools
import itertools
import os
import sys
import warnings

import tqdm

from cx4_suite import cli_values
from cx4_suite import episodes
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import outputs
from cx4_suite import results as results_lib
from cx4_suite import suite
from cx4_suite import sweeps
from cx4_suite import tables
from cx4_suite import validation
from cx4_suite.sweeps import dask_executor
from cx4_suite.sweeps import local_executor

PROG = 'cx4-suite'
EXIT_ERROR = 1  # the command could not do its job
EXIT_USAGE = 2  # the command line itself is wrong
EXIT_INTERRUPTED = 130  # Ctrl-C, as a shell reports SIGINT
PROGRESS_DELAY = 2.0  # s a sweep runs before its progress bar appears
USER_ERRORS = (errors.Cx4Error, OSError, ImportError)


class _Parser(argparse.ArgumentParser):
  """An ArgumentParser whose usage errors are one line."""

  def error(self, message):
    self.exit(EXIT_USAGE, f'{self.prog}: error: {message} (see {self.prog} --help)\n')


def main(argv=None):
  """Runs the command line `argv` (default: sys.argv[1:]) and returns the exit status.

  No failure prints a traceback: each is one line on stderr and a non-zero
  status; a --policy that raises is named as the policy's (`errors.PolicyError`).
  """
  try:
    args = build_parser().parse_args(argv)
  except SystemExit as exit_request:
    return exit_request.code
  try:
    with _one_line_warnings():
      return args.run(args)
  except BrokenPipeError:  # stdout closed early, as by `| head`: stop quietly
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return EXIT_ERROR
  except KeyboardInterrupt:
    print(f'{PROG}: interrupted', file=sys.stderr)
    return EXIT_INTERRUPTED
  except Exception as error:  # pylint: disable=broad-except
    message = _one_line(error)
    if not isinstance(error, USER_ERRORS):
      message = f'{type(error).__name__}: {message}'
    print(f'{PROG}: error: {message}', file=sys.stderr)
    return EXIT_ERROR


@contextlib.contextmanager
def _one_line_warnings():
  """Shows an installed package's task that failed to load (`TaskEntryPointWarning`) in
  one line, as errors are, and other warnings as before."""
  with warnings.catch_warnings():
    show = warnings.showwarning

    def one_line(message, category, *args, **kwargs):
      if issubclass(category, errors.TaskEntryPointWarning):
        print(f'{PROG}: warning: {_one_line(message)}', file=sys.stderr)
      else:
        show(message, category, *args, **kwargs)

    warnings.showwarning = one_line
    yield


def build_parser():
  """Returns the parser of every subcommand."""
  parser = _Parser(prog=PROG, description='Viewer-free evaluation of the cx4 tasks.')
  commands = parser.add_subparsers(title='commands', metavar='COMMAND', required=True)
  listing = commands.add_parser('list', help='the tasks and their tunable parameters')
  listing.set_defaults(run=_list)
  for add in (_add_eval, _add_sweep, _add_render, _add_plot, _add_view, _add_demos):
    add(commands)
  return parser


def _add_eval(commands):
  evaluating = commands.add_parser('eval', help='run episodes of one task')
  evaluating.add_argument('task', metavar='TASK')
  _add_episodes(evaluating)
  _add_seed(evaluating)
  _add_policy(evaluating)
  _add_settings(evaluating)
  evaluating.add_argument('--out', metavar='FILE', help='also write the results as JSON')
  evaluating.set_defaults(run=_eval)


def _add_sweep(commands):
  sweeping = commands.add_parser('sweep', help='run a grid of task parameters')
  sweeping.add_argument('task', metavar='TASK')
  sweeping.add_argument('--grid', action='append', default=[], metavar='KEY=V1,V2,...',
                        help='values of one task parameter (repeatable)')
  _add_episodes(sweeping)
  _add_seed(sweeping)
  _add_policy(sweeping)
  where = sweeping.add_mutually_exclusive_group()
  where.add_argument('--workers', type=_integer_at_least(1), metavar='N',
                     help='local worker processes (default: one per core)')
  where.add_argument('--scheduler', metavar='ADDRESS',
                     help='run on the Dask scheduler at ADDRESS (cx4_suite[dask])')
  sweeping.add_argument('--out', required=True, metavar='FILE.jsonl',
                        help='results, one JSON line per finished run')
  sweeping.add_argument('--resume', action='store_true',
                        help='run only the runs missing from --out')
  sweeping.set_defaults(run=_sweep)


def _add_render(commands):
  rendering = commands.add_parser('render', help='record an episode: .mp4, .gif, or .png'
                                                 ' (its last frame)')
  rendering.add_argument('task', metavar='TASK')
  rendering.add_argument('--camera', default='front', metavar='NAME',
                         help='camera preset, or a preset .json file (default: front)')
  _add_settings(rendering)
  rendering.add_argument('--width', type=_integer_at_least(1), metavar='PIXELS',
                         help="default: the preset's")
  rendering.add_argument('--height', type=_integer_at_least(1), metavar='PIXELS',
                         help="default: the preset's")
  rendering.add_argument('--fps', type=float, metavar='N', help="default: the preset's")
  _add_seed(rendering)
  _add_policy(rendering)
  rendering.add_argument('--no-overlay', dest='overlay', action='store_false',
                         help='leave out the state, distance and time captions')
  rendering.add_argument('--out', required=True, metavar='FILE',
                         help='.mp4 or .gif (cx4_suite[video]), or .png for the last frame')
  rendering.set_defaults(run=_render)


def _add_plot(commands):
  plotting = commands.add_parser('plot', help="plot a sweep's metric against a parameter")
  plotting.add_argument('file', metavar='FILE.jsonl')
  plotting.add_argument('--x', required=True, metavar='KEY', help='a task parameter, or seed')
  plotting.add_argument('--y', required=True, metavar='METRIC')
  plotting.add_argument('--hue', metavar='KEY', help='one curve per value of this parameter')
  plotting.add_argument('--out', required=True, metavar='FILE.png')
  plotting.set_defaults(run=_plot)


def _add_view(commands):
  viewing = commands.add_parser('view', help="dm_control's interactive viewer (needs a display)")
  viewing.add_argument('task', metavar='TASK')
  viewing.add_argument('--camera', metavar='NAME', help='camera preset to start from')
  _add_settings(viewing)
  viewing.set_defaults(run=_view)


def _add_demos(commands):
  recording = commands.add_parser('demos', help="record the task's expert as a Minari dataset"
                                                ' (cx4_suite[demos])')
  recording.add_argument('task', metavar='TASK')
  _add_episodes(recording)
  _add_seed(recording)
  _add_settings(recording)
  recording.add_argument('--out', required=True, metavar='DATASET_ID',
                         help='a new Minari dataset id, such as cx4/pick_place/expert-v0')
  recording.set_defaults(run=_demos)


def _add_episodes(parser):
  parser.add_argument('--episodes', type=_integer_at_least(1), default=1, metavar='N',
                      help='episodes (seeds) per setting (default: 1)')


def _add_seed(parser):
  parser.add_argument('--seed', type=_integer_at_least(0), default=0, metavar='S',
                      help='seed of the first episode (default: 0)')


def _add_policy(parser):
  parser.add_argument('--policy', metavar='MODULE:NAME|expert',
                      help='policy(time_step) -> action for agent tasks, importable'
                           " (by a sweep's workers too, e.g. through PYTHONPATH), or expert"
                           " for the task's packaged expert")


def _add_settings(parser):
  parser.add_argument('--set', dest='settings', action='append', default=[],
                      metavar='KEY=VALUE', help='a task parameter (repeatable)')


def _list(args):
  del args  # `list` takes no options
  tables.print_tasks(list(suite.SUITE.keys()), suite.task_description, suite.tunable_parameters)
  return 0


def _eval(args):
  task_kwargs = cli_values.assignments(args.settings, '--set')
  policy = episodes.from_spec(args.policy, '--policy')
  with outputs.new_file(args.out, '--out') as out:
    results = evaluation.evaluate(args.task, task_kwargs, episodes=args.episodes,
                                  seed=args.seed, policy=policy)
    tally = _Tally()
    records = list(tally.counted(
        dict(result.to_dict(), seed=seed)
        for seed, result in zip(evaluation.seeds(args.seed, args.episodes), results)))
    _check_some_action_valid(args.policy, tally)
    summary = evaluation.summarize(records)[0]
    tables.print_episodes(records)
    print()
    tables.print_summary(summary)
    if out is not None:
      outputs.write_json(out, {'task': args.task,
                               'task_kwargs': results_lib.json_form(task_kwargs),
                               'episodes': records, 'summary': summary}, '--out')
  if args.out is not None:
    print(f'\nresults written to {args.out}')
  return 0


def _sweep(args):
  grid = cli_values.grid(args.grid)
  policy = episodes.from_spec(args.policy, '--policy')
  outputs.check(args.out, '--out', append=True)
  if args.scheduler:
    executor = dask_executor(args.scheduler)
  else:
    executor = local_executor(args.workers)
  progress = functools.partial(tqdm.tqdm, desc=args.task, unit='run', delay=PROGRESS_DELAY,
                               disable=None)
  tally = _Tally()
  grid_order = [results_lib.json_form(dict(zip(grid, values)))
                for values in itertools.product(*grid.values())]
  with executor as pool:
    records = sweeps.stream(args.task, grid, episodes=args.episodes, seed=args.seed,
                            executor=pool, out=args.out, resume=args.resume, policy=policy,
                            progress=progress)
    with contextlib.closing(records):
      summaries = evaluation.summarize(tally.counted(records), list(grid), grid_order)
  _check_some_action_valid(args.policy, tally)
  print(f'{tally.runs} runs ({tally.errors} with an error) in {args.out}\n')
  tables.print_groups(list(grid), summaries)
  return 0


def _render(args):
  from cx4_suite import render  # pylint: disable=import-outside-toplevel
  task_kwargs = dict(cli_values.assignments(args.settings, '--set'), random=args.seed)
  policy = episodes.from_spec(args.policy, '--policy')
  outputs.check(args.out, '--out')
  env = suite.load('cx4', args.task, task_kwargs=task_kwargs)
  path = render.render_episode(env, camera=args.camera, out=args.out, width=args.width,
                               height=args.height, fps=args.fps, policy=policy,
                               overlay=args.overlay, progress=True)
  print(f'written to {path}')
  return 0


def _plot(args):
  from cx4_suite import plots  # pylint: disable=import-outside-toplevel
  outputs.check(args.out, '--out')
  plots.sweep_figure(args.file, x=args.x, y=args.y, hue=args.hue, out=args.out)
  print(f'written to {args.out}')
  return 0


def _view(args):
  from cx4_suite import viewer  # pylint: disable=import-outside-toplevel
  viewer.view(args.task, cli_values.assignments(args.settings, '--set'), camera=args.camera)
  return 0


def _demos(args):
  from cx4_suite import demos  # pylint: disable=import-outside-toplevel
  recording = demos.record(args.task, args.out, episodes=args.episodes, seed=args.seed,
                           task_kwargs=cli_values.assignments(args.settings, '--set'))
  print(f'{recording.episodes} episodes, {recording.steps} steps, {recording.successes}'
        f' successes recorded in Minari dataset {recording.dataset_id} at {recording.path}'
        f' (action {recording.action!r})')
  return 0


class _Tally:
  """Counts the records that pass through `counted`: runs, errors, invalid actions."""

  def __init__(self):
    self.runs = self.errors = self.invalid_actions = 0
    self.first_error = None

  def counted(self, records):
    """Yields `records`, counting each."""
    invalid = f'{errors.InvalidActionError.__name__}: '
    for record in records:
      self.runs += 1
      if record['error'] is not None:
        self.errors += 1
        self.first_error = self.first_error or record['error']
        self.invalid_actions += record['error'].startswith(invalid)
      yield record


def _check_some_action_valid(spec, tally):
  """Raises `InvalidParameterError` if every episode of `--policy spec` ended on an invalid
  action: the policy never drives the task (a wrong shape, print as a policy). `tally` is
  the `_Tally` of the episodes' records."""
  if spec is not None and tally.runs and tally.invalid_actions == tally.runs:
    raise errors.InvalidParameterError(
        f'--policy {spec} gave an invalid action in every episode ({tally.runs} of'
        f' {tally.runs}), the first: {tally.first_error}')


def _integer_at_least(low):
  """Returns the argparse type of an option whose value is an integer >= `low`."""

  def integer(text):
    try:
      value = int(text)
    except ValueError:
      raise argparse.ArgumentTypeError(f'must be an integer, got {text!r}') from None
    try:
      return validation.integer('value', value, low)
    except errors.InvalidParameterError as refused:
      raise argparse.ArgumentTypeError(f'{refused.requirement}, got {text!r}') from None

  return integer


def _one_line(error):
  return ' '.join(str(error).split()) or type(error).__name__


if __name__ == '__main__':
  sys.exit(main())
