"""The command line's tables on stdout: the tasks, an evaluation's episodes and summary, and a
sweep's summary by setting.

Columns are left-aligned and as wide as their widest cell; a float is shown
with four significant digits, a bool as yes or no, a missing value as -.
"""

import math
import textwrap

from cx4_suite import evaluation

COLUMN_GAP = '  '  # between the columns of every table
LIST_WIDTH = 100  # characters per line of the task list
STATS = ('mean', 'worst')  # the summary's statistics of each metric


def print_tasks(names, description, parameters):
  """Prints a line per task name with its `description(name)`, and below it, wrapped, its
  `parameters(name)` ({name: default}), each as soon as it is known."""
  width = max(len(name) for name in names)
  indent = ' ' * (width + len(COLUMN_GAP))
  for name in names:
    print(f'{name.ljust(width)}{COLUMN_GAP}{description(name)}')
    defaults = ' '.join(f'{key}={value!r}' for key, value in parameters(name).items())
    print(textwrap.fill(defaults, LIST_WIDTH, initial_indent=indent, subsequent_indent=indent,
                        break_on_hyphens=False))


def print_episodes(records):
  """Prints a row per episode record: its seed, outcome, times, numeric metrics and error."""
  names = _metric_names(record['metrics'] for record in records)
  headers = ['seed', 'success', 'steps', 'sim_time_s', 'wall_time_s'] + names + ['error']
  rows = [[r['seed'], r['success'], r['steps'], r['sim_time'], r['wall_time']]
          + [r['metrics'].get(name) for name in names] + [r['error']] for r in records]
  _print_table(headers, rows)


def print_summary(summary):
  """Prints the success rate of `evaluation.summarize`'s summary and a row per metric."""
  print(f'success rate {summary["success_rate"]:.0%}'
        f' ({summary["successes"]} of {summary["runs"]}), {summary["errors"]} with an error')
  _print_table(['metric', 'mean', 'worst'],
               [[name, stats['mean'], stats['worst']]
                for name, stats in summary['metrics'].items()])


def print_groups(keys, summaries):
  """Prints a row per summary of `evaluation.summarize(records, keys)`: the values of `keys`,
  the runs, errors and success rate, and each metric's statistics."""
  names = list(dict.fromkeys(name for summary in summaries for name in summary['metrics']))
  headers = list(keys) + ['runs', 'errors', 'success'] + [
      f'{name} {stat}' for name in names for stat in STATS]
  rows = []
  for summary in summaries:
    stats = [summary['metrics'].get(name, {}).get(stat) for name in names for stat in STATS]
    rows.append([summary['params'][key] for key in keys]
                + [summary['runs'], summary['errors'], f'{summary["success_rate"]:.0%}']
                + stats)
  _print_table(headers, rows)


def _metric_names(metric_dicts):
  """Returns the numeric metric names (not 'success') in order of first appearance."""
  return list(dict.fromkeys(
      name for metrics in metric_dicts for name, value in metrics.items()
      if name != 'success' and evaluation.is_numeric(value)))


def _print_table(headers, rows):
  cells = [headers] + [[_cell(value) for value in row] for row in rows]
  widths = [max(len(row[i]) for row in cells) for i in range(len(headers))]
  for row in cells:
    print(COLUMN_GAP.join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())


def _cell(value):
  if value is None:
    return '-'
  if isinstance(value, bool):
    return 'yes' if value else 'no'
  if isinstance(value, float):
    return 'nan' if math.isnan(value) else f'{value:.4g}'
  return str(value)
