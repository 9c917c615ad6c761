"""Plots of episodes, of sweeps, and the chapter's 21.1 and 21.2 figures.

    from cx4_suite import plots, suite
    trace = plots.record_episode(suite.load('cx4', 'pick_place'))
    plots.episode_figure(trace, out='episode.png')
    plots.sweep_figure('runs.jsonl', x='v_max', y='final_distance', out='sweep.png')
    plots.profile_figure(out='trapezoid_profile.png')

Figures are matplotlib `Figure` objects made without pyplot (so no global
backend is switched and nothing is kept open), written with the Agg renderer.
matplotlib comes with the `plot` extra: `pip install cx4_suite[plot]`.
"""

import dataclasses
import math
import numbers
import os
import pathlib
from typing import Optional

import numpy as np

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import episodes
from cx4_suite import motion
from cx4_suite import outputs
from cx4_suite import trajectory
from cx4_suite import validation
from cx4_suite.results import read_records

FIGURE_WIDTH = 8.0  # inches
PANEL_HEIGHT = 2.0  # inches per stacked panel
TIMELINE_ROW_HEIGHT = 0.22  # inches per state row
DPI = 120  # dots per inch of written files
FIGURE_SUFFIXES = ('.png', '.pdf', '.svg')
WELD_ROW = 'weld on'
SECTION_NAMES = {'params': 'parameter', 'metrics': 'metric'}
RUN_KEYS = ('seed', 'policy')  # what a record holds beside its params that a plot can use
SCENE_KEY = 'scene'  # the parameter whose lists are scenes, labelled by their composers
DEFAULT_SCENE = 'default'  # the label of the empty scene: the task's own
MOVE_PROFILES = ('step', 'linear', 'trapezoid')
# The 21.2 figure's limits are those of the 21.1 move (motion.MOVE_V_MAX, A_MAX); the
# triangle's distance is below v_max^2 / a_max (0.036 m), so it never reaches v_max.
TRAPEZOID_DISTANCE = 0.30  # m, the chapter's 21.2 trapezoid (1.867 s)
TRIANGLE_DISTANCE = 0.03  # m, the chapter's 21.2 triangle (0.365 s)
PROFILE_SAMPLES = 600  # samples per profile curve
PROFILE_MARGIN = 0.1  # fraction of the duration shown at rest before and after



@dataclasses.dataclass(frozen=True)
class Trace:
  """What happened in one episode, sampled after the reset and after every control step.

  Attributes:
    time: (n,) s.
    position: (n, 3) end-effector position, m.
    commanded: (n, 3) the task's commanded position, m (NaN rows where it had
      none), or None for a task that never commands one.
    states: n state names, or None for a task without a state.
    state_order: every state the task can be in, in the order its figures colour them.
    weld: (n,) whether the grasp weld was on.
    label: a name for legends.
  """
  time: np.ndarray
  position: np.ndarray
  commanded: Optional[np.ndarray]
  states: Optional[tuple]
  weld: np.ndarray
  label: str = ''
  state_order: tuple = ()


def record_episode(env, policy=None, label=''):
  """Runs one episode of `env` and returns its `Trace`.

  `policy` is as for `episodes.steps`: None for a scripted task, a callable
  `policy(time_step) -> action`, or 'expert'.

  Raises:
    InvalidParameterError: for an `env` that is not a cx4 environment, or a policy
      that does not fit it.
  """
  episodes.check_environment(env)
  return _trace([_sample(env) for _ in episodes.steps(env, policy)], label, env.task.states)


def _sample(env):
  task, physics = env.task, env.physics
  commanded, state = task.commanded_position, task.state
  return (physics.data.time, physics.end_effector_position(),
          None if commanded is None else np.array(commanded, dtype=float),
          None if state is None else str(state), physics.weld_active())


def _trace(samples, label, state_order=()):
  times, positions, commanded, states, weld = zip(*samples)
  has_command = any(c is not None for c in commanded)
  return Trace(
      time=np.array(times),
      position=np.array(positions),
      commanded=np.array([np.full(3, np.nan) if c is None else c for c in commanded])
      if has_command else None,
      states=tuple(states) if any(s is not None for s in states) else None,
      weld=np.array(weld, dtype=bool),
      label=label, state_order=tuple(state_order))


def speed(trace):
  """Returns (t, v): the end effector's speed (m/s) from one sample to the next, at the
  later sample's time (s)."""
  steps = np.diff(trace.time)
  return trace.time[1:], np.linalg.norm(np.diff(trace.position, axis=0), axis=1) / steps


def acceleration(trace):
  """Returns (t, a): the rate of change of `speed` (m/s^2), at the later time (s)."""
  t, v = speed(trace)
  return t[1:], np.diff(v) / np.diff(t)


def tracking_error(trace):
  """Returns (t, e): the distance (m) from the end effector to the commanded position, or
  None for a trace without one."""
  if trace.commanded is None:
    return None
  return trace.time, np.linalg.norm(trace.position - trace.commanded, axis=1)


def intervals(times, flags):
  """Returns [(start, end)] (s) of the runs where `flags` is true; a sample lasts until the next."""
  flags = np.asarray(flags, dtype=bool)
  edges = np.flatnonzero(np.diff(np.concatenate([[False], flags, [False]]).astype(int)))
  ends = np.append(times[1:], times[-1])
  return [(float(times[start]), float(ends[stop - 1]))
          for start, stop in zip(edges[::2], edges[1::2])]


def state_intervals(trace):
  """Returns {state: [(start, end)]} (s) in order of first visit; {} for a task without states."""
  if trace.states is None:
    return {}
  names = np.array(trace.states)
  return {state: intervals(trace.time, names == state) for state in dict.fromkeys(trace.states)}


def episode_figure(trace, out=None):
  """Returns a figure of one episode: speed, acceleration, tracking error (where the task
  commands a position) and a timeline of the states and the weld; written to `out` if given."""
  if not isinstance(trace, Trace):
    raise validation.invalid('trace', 'must be a plots.Trace (record_episode(env))', trace)
  _check_suffix(out)
  figure_class = _figure_class()
  error = tracking_error(trace)
  rows = list(state_intervals(trace)) + [WELD_ROW]
  panels = 3 if error is None else 4
  timeline_height = max(TIMELINE_ROW_HEIGHT * (len(rows) + 1), 1.0)
  figure = figure_class(figsize=(FIGURE_WIDTH, PANEL_HEIGHT * (panels - 1) + timeline_height),
                        layout='constrained')
  axes = figure.subplots(panels, 1, sharex=True, gridspec_kw={
      'height_ratios': [PANEL_HEIGHT] * (panels - 1) + [timeline_height]})
  _line(axes[0], *speed(trace), 'speed (m/s)')
  _line(axes[1], *acceleration(trace), 'acceleration (m/s²)')
  if error is not None:
    _line(axes[2], *error, 'tracking error (m)')
  _timeline(axes[-1], trace, rows)
  axes[-1].set_xlabel('time (s)')
  figure.suptitle(trace.label or 'episode')
  return _save(figure, out)


def _line(axis, x, y, ylabel, label=None):
  axis.plot(x, y, label=label)
  axis.set_ylabel(ylabel)
  axis.grid(True, alpha=0.3)


def _timeline(axis, trace, rows):
  """Draws one bar row per state, in order of first visit, and one for the weld."""
  spans = state_intervals(trace)
  spans[WELD_ROW] = intervals(trace.time, trace.weld)
  colours = _state_colours(rows, trace.state_order)
  for row, name in enumerate(rows):
    bars = [(start, end - start) for start, end in spans[name]]
    axis.broken_barh(bars, (row - 0.4, 0.8), color=colours[name])
  axis.set_yticks(range(len(rows)), rows)
  axis.set_ylim(len(rows) - 0.5, -0.5)
  axis.grid(True, axis='x', alpha=0.3)


def _state_colours(rows, order):
  """Returns a colour per row: a state keeps its place in the task's `order` (so its colour)
  across figures; rows beyond it follow."""
  from matplotlib import colormaps  # pylint: disable=import-outside-toplevel
  palette = colormaps['tab20'].colors
  colours = {}
  for i, name in enumerate(rows):
    index = order.index(name) if name in order else len(order) + i
    colours[name] = 'black' if name == WELD_ROW else palette[index % len(palette)]
  return colours


def sweep_figure(records, x, y, hue=None, out=None):
  """Returns a figure of metric `y` against parameter `x`, one line per value of parameter `hue`.

  Each point is the mean over the runs (seeds) with those values, with bars
  from the smallest to the largest; a boolean metric's mean is a rate. A run
  that ended with an error counts as a failure in a rate (False), as the
  command line's success column counts it, and is left out of a numeric
  metric's mean (it has none); the title counts them either way. Values that
  are not all numbers are categories, in the order of their labels: a scene is
  labelled by its composers' calls (`set_joint_damping(damping=2.0)`, the
  arguments left at their defaults not shown; the empty scene 'default'), a
  list as a tuple, anything else as its text.

  Args:
    records: a sweep's records, or the path of its JSON Lines file.
    x: a key of the records' params, 'seed', or 'policy'.
    y: a key of the records' metrics.
    hue: None, or a key as `x`.
    out: None, or the file to write (.png, .pdf or .svg), checked first.

  Raises:
    UnknownNameError: for a key no record has; the message lists those there are.
    InvalidParameterError: for no records, an `out` of another suffix or that the
      output-file policy refuses (`outputs`), or keys that are not strings.
    errors.OutputFileError: when writing the file fails (a full disk), naming it.
  """
  records = _checked_sweep(records, x, y, hue, out)
  usable = [r for r in records if r.get('error') is None]
  rate = all(isinstance(r['metrics'].get(y), bool) for r in usable if y in r['metrics'])
  errored = [r for r in records if r.get('error') is not None]
  groups = _group(usable + (_as_failures(errored, y) if rate else []), x, y, hue)
  numeric_x = all(_is_number(key[1]) for key in groups)
  categories = sorted({key[1] for key in groups}, key=_order)
  positions = {value: value if numeric_x else categories.index(value) for value in categories}
  figure = _figure_class()(figsize=(FIGURE_WIDTH, 2.5 * PANEL_HEIGHT), layout='constrained')
  axis = figure.subplots()
  for hue_value in sorted({key[0] for key in groups}, key=_order):
    keys = sorted((k for k in groups if k[0] == hue_value), key=lambda k: _order(k[1]))
    values = [np.asarray(groups[k], dtype=float) for k in keys]
    means = np.array([v.mean() for v in values])
    spread = None if rate else np.array([means - [v.min() for v in values],
                                         [v.max() for v in values] - means])
    label = None if hue is None else f'{hue}={hue_value}'
    axis.errorbar(np.array([positions[k[1]] for k in keys], dtype=float), means, yerr=spread,
                  marker='o', capsize=3, label=label)
  if not numeric_x:
    axis.set_xticks(range(len(categories)), [str(c) for c in categories])
  _label_sweep_axis(axis, records, x, y, hue, rate, len(errored))
  return _save(figure, out)


def _checked_sweep(records, x, y, hue, out):
  """Returns `records` (read from their file if a path) as a list, after checking the
  arguments of `sweep_figure`."""
  _check_suffix(out)
  if out is not None:
    outputs.check(out, 'out')
  for role, key in (('x', x), ('y', y), ('hue', hue)):
    if not (isinstance(key, str) or (role == 'hue' and key is None)):
      raise validation.invalid(role, 'must be the name of a key of the records (a str)', key)
  source = records
  if isinstance(records, (str, bytes, os.PathLike)):
    records = read_records(records)
  records = list(records)
  if not records:
    raise validation.invalid('records', 'must hold at least one run', source,
                             f'{os.fsdecode(source)!r}, which holds none'
                             if isinstance(source, (str, bytes, os.PathLike)) else None)
  run_keys = [key for key in RUN_KEYS if any(key in r for r in records)]
  _check_key('x', x, records, 'params', extra=run_keys)
  _check_key('y', y, records, 'metrics')
  if hue is not None:
    _check_key('hue', hue, records, 'params', extra=run_keys)
  return records


def _label_sweep_axis(axis, records, x, y, hue, rate, errors_count):
  """Labels a sweep figure's axis: its axes, a rate's range, the grid, the legend, the title
  with the runs that ended with an error."""
  axis.set_xlabel(x)
  axis.set_ylabel(f'{y} (rate)' if rate else f'{y} (mean, min to max)')
  if rate:
    axis.set_ylim(-0.05, 1.05)
  axis.grid(True, alpha=0.3)
  if hue is not None:
    axis.legend()
  task = ', '.join(sorted({str(r['task']) for r in records}))
  axis.set_title(f'{task}: {y} against {x}' + _errors_note(errors_count, rate))


def _as_failures(records, y):
  """Returns errored run records with metric `y` False: a run that failed is no success."""
  return [{**record, 'metrics': {**record['metrics'], y: False}} for record in records]


def _errors_note(count, rate):
  """Returns the title's note of the `count` runs that ended with an error ('' for none)."""
  if not count:
    return ''
  return (f' ({count} run(s) with an error, counted as failures)' if rate
          else f' ({count} run(s) with an error left out: no value)')


def _record_value(record, key, section):
  if key in RUN_KEYS and section == 'params':
    return record.get(key)
  return record[section].get(key)


def _check_key(role, key, records, section, extra=()):
  known = sorted({name for r in records for name in r[section]} | set(extra))
  if key not in known:
    raise errors.UnknownNameError(
        f'{role} {key!r} is not a {SECTION_NAMES[section]} of these runs;'
        f' available: {", ".join(known) or "none"}')


def _group(records, x, y, hue):
  """Returns {(hue value, x value): [y values]} of the records that have all three."""
  groups = {}
  for record in records:
    x_value = _record_value(record, x, 'params')
    y_value = record['metrics'].get(y)
    hue_value = None if hue is None else _record_value(record, hue, 'params')
    if x_value is None or not _is_number(y_value, allow_bool=True):
      continue
    key = (_category(hue_value, hue), _category(x_value, x))
    groups.setdefault(key, []).append(float(y_value))
  return groups


def _category(value, key):
  """Returns a plotted value: a number as it is, anything else as its label."""
  return value if _is_number(value) else _label(value, key)


def _label(value, key=None):
  """Returns the text that stands for a parameter's value of `key` on an axis or legend."""
  if isinstance(value, list):
    labels = [_label(item) for item in value]
    if key == SCENE_KEY:
      return ', '.join(labels) or DEFAULT_SCENE
    return f'({", ".join(labels)})'
  if isinstance(value, dict) and isinstance(value.get('composer'), str):
    return _composer_label(value)
  return str(value)


def _composer_label(data):
  """Returns the call that makes the composer `data` describes, without the arguments left
  at their defaults: 'set_joint_damping(damping=2.0)'; a dict that describes none, as it is."""
  try:
    composer = composers.from_dict(data)
  except errors.Cx4Error:
    arguments = {name: value for name, value in data.items() if name != 'composer'}
  else:
    arguments = {field.name: getattr(composer, field.name)
                 for field in dataclasses.fields(composer)
                 if getattr(composer, field.name) != field.default}
  listed = ', '.join(f'{name}={value!r}' for name, value in arguments.items())
  return f'{data["composer"]}({listed})'


def _is_number(value, allow_bool=False):
  if isinstance(value, bool):
    return allow_bool
  return isinstance(value, numbers.Real) and math.isfinite(value)


def _order(value):
  """Sort key of a `_category`: numbers by value, before labels in their order."""
  return (0, value, '') if _is_number(value) else (1, 0, value)


def record_move_comparison(profiles=MOVE_PROFILES, task_kwargs=None):
  """Returns one `Trace` of the 21.1 `move` task per profile, labelled with the profile."""
  from cx4_suite import suite  # pylint: disable=import-outside-toplevel
  return [record_episode(suite.load('cx4', 'move',
                                    task_kwargs=dict(task_kwargs or {}, profile=profile)),
                         label=profile)
          for profile in profiles]


def comparison_figure(traces, out=None):
  """Returns the 21.1 comparison: the end effector's speed over time, one curve per trace."""
  figure = _figure_class()(figsize=(FIGURE_WIDTH, 2 * PANEL_HEIGHT), layout='constrained')
  axis = figure.subplots()
  for trace in traces:
    _line(axis, *speed(trace), 'speed (m/s)', label=trace.label)
  axis.set_xlabel('time (s)')
  axis.legend()
  axis.set_title('End-effector speed by command profile')
  return _save(figure, out)


def profile_figure(out=None, v_max=motion.MOVE_V_MAX, a_max=motion.A_MAX,
                   trapezoid_distance=TRAPEZOID_DISTANCE, triangle_distance=TRIANGLE_DISTANCE):
  """Returns the 21.2 figure: position, velocity and acceleration of a trapezoidal profile
  and of a triangular one (a distance too short to reach `v_max`), side by side."""
  columns = [trajectory.trapezoid_profile(trapezoid_distance, v_max, a_max),
             trajectory.trapezoid_profile(triangle_distance, v_max, a_max)]
  figure = _figure_class()(figsize=(FIGURE_WIDTH, 3 * PANEL_HEIGHT), layout='constrained')
  axes = figure.subplots(3, 2, sharex='col')
  for column, profile in enumerate(columns):
    margin = PROFILE_MARGIN * profile.duration
    t = np.linspace(-margin, profile.duration + margin, PROFILE_SAMPLES)
    fraction, velocity, accel = profile.sample(t)
    kind = 'triangle' if profile.is_triangle else 'trapezoid'
    axes[0, column].set_title(f'{kind}, {profile.distance:g} m, {profile.duration:.3f} s')
    for row, (values, ylabel) in enumerate([(fraction * profile.distance, 'position (m)'),
                                            (velocity, 'velocity (m/s)'),
                                            (accel, 'acceleration (m/s²)')]):
      _line(axes[row, column], t, values, ylabel)
      for boundary in (profile.t_acc, profile.t_acc + profile.t_cruise):
        axes[row, column].axvline(boundary, color='grey', linestyle=':', linewidth=0.8)
    axes[1, column].axhline(v_max, color='red', linestyle='--', linewidth=0.8)
    axes[2, column].set_xlabel('time (s)')
  figure.suptitle(
      f'Trapezoidal velocity profile: v_max {v_max:g} m/s (dashed), a_max {a_max:g} m/s²')
  return _save(figure, out)


def _figure_class():
  """Returns matplotlib's `Figure`, or raises `errors.MissingExtraError`."""
  try:
    from matplotlib import figure  # pylint: disable=import-outside-toplevel
  except ImportError:
    raise errors.MissingExtraError('plots need the plot extra: pip install cx4_suite[plot]') from None
  return figure.Figure


def _save(figure, out):
  """Writes `figure` to `out` if given (by its suffix, by the output-file policy) and
  returns the figure."""
  _check_suffix(out)
  if out is not None:
    with outputs.new_file(out, 'out') as path:
      figure.savefig(path, dpi=DPI, format=pathlib.Path(path).suffix[1:].lower())
  return figure


def _check_suffix(out):
  """Raises `InvalidParameterError` for an `out` that is not None or a figure file's name."""
  if out is not None and pathlib.Path(
      os.fsdecode(validation.path('out', out))).suffix.lower() not in FIGURE_SUFFIXES:
    raise errors.InvalidParameterError(
        f'a figure file must end in one of {", ".join(FIGURE_SUFFIXES)}, got {str(out)!r}')
