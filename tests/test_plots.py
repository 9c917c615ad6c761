"""Episode traces and the figures made from them, from sweeps, and from the motion profiles."""

import dataclasses
import json
import sys

import numpy as np
import pytest

from cx4_suite import cli
from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import fsm
from cx4_suite import motion
from cx4_suite import plots
from cx4_suite import results
from cx4_suite import suite
from cx4_suite.tasks.common import CONTROL_TIMESTEP
import conftest  # pylint: disable=wrong-import-order

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
MIN_PNG_BYTES = 10_000  # a blank figure is smaller than this
SCRIPTED_STEPS = 913  # control steps of the scripted pick_place episode
APPROACH_CRUISE = (1.0, 2.0)  # s, inside APPROACH's cruise at v_max
V_MAX = 0.07  # m/s, pick_place's default cruise speed
SPEED_TOLERANCE = 0.1  # relative


@pytest.fixture(scope='module')
def pick_place_trace():
  env = suite.load('cx4', 'pick_place')
  return plots.record_episode(env, label='pick_place')


@pytest.fixture(scope='module')
def hold_trace():
  return plots.record_episode(suite.load('cx4', 'hold', task_kwargs={'time_limit': 0.5}),
                              policy=lambda time_step: conftest.HOME_ACTION)


def _assert_png(path):
  data = path.read_bytes()
  assert data.startswith(PNG_SIGNATURE)
  assert len(data) > MIN_PNG_BYTES


def _write_sweep(path, records):
  path.write_text(''.join(json.dumps(record) + '\n' for record in records))
  return path


def _record(params, seed, metrics, error=None):
  return {'task': 'pick_place', 'params': params, 'seed': seed, 'metrics': metrics,
          'wall_time': 1.0, 'error': error}


def test_trace_samples_the_reset_and_every_step(pick_place_trace):
  trace = pick_place_trace
  assert trace.time.shape == (SCRIPTED_STEPS + 1,) and trace.time[0] == 0.0
  np.testing.assert_allclose(np.diff(trace.time), CONTROL_TIMESTEP)
  assert trace.position.shape == trace.commanded.shape == (SCRIPTED_STEPS + 1, 3)
  assert trace.states[0] == 'APPROACH' and trace.states[-1] == 'DONE'
  assert not trace.weld[0] and trace.weld.any() and not trace.weld[-1]


def test_speed_cruises_at_v_max_while_approaching(pick_place_trace):
  t, v = plots.speed(pick_place_trace)
  cruising = (t > APPROACH_CRUISE[0]) & (t < APPROACH_CRUISE[1])
  assert np.median(v[cruising]) == pytest.approx(V_MAX, rel=SPEED_TOLERANCE)
  t_a, a = plots.acceleration(pick_place_trace)
  assert len(t_a) == len(a) == len(t) - 1
  assert np.abs(np.median(a[cruising[1:]])) < 0.1


def test_tracking_error_is_small_and_absent_without_a_command(pick_place_trace, hold_trace):
  t, error = plots.tracking_error(pick_place_trace)
  assert len(t) == len(error) and error.max() < 0.01
  assert hold_trace.commanded is None and plots.tracking_error(hold_trace) is None
  assert hold_trace.states is None


def test_state_intervals_follow_the_state_machine(pick_place_trace):
  spans = plots.state_intervals(pick_place_trace)
  assert list(spans) == list(fsm.STATES[:len(spans)])
  ends = [intervals[0] for intervals in spans.values()]
  for (_, end), (start, _) in zip(ends, ends[1:]):
    assert end == start
  weld = plots.intervals(pick_place_trace.time, pick_place_trace.weld)
  assert len(weld) == 1 and weld[0][0] == pytest.approx(spans['DWELL_C'][0][0])


def test_a_trace_keeps_the_tasks_own_order_of_states_for_its_colours(pick_place_trace,
                                                                     hold_trace):
  assert pick_place_trace.state_order[:len(fsm.STATES)] == fsm.STATES
  assert set(pick_place_trace.states) <= set(pick_place_trace.state_order)
  assert hold_trace.state_order == ()
  def colours(trace):
    return [bars.get_facecolor().tolist() for bars in
            plots.episode_figure(trace).axes[-1].collections]

  reordered = dataclasses.replace(pick_place_trace, state_order=tuple(reversed(fsm.STATES)))
  assert colours(pick_place_trace)[0] != colours(reordered)[0]  # APPROACH's colour moved
  assert colours(pick_place_trace)[-1] == colours(reordered)[-1]  # the weld stays black


def test_intervals_of_flags():
  times = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
  assert plots.intervals(times, [False, True, True, False, True]) == [(1.0, 3.0), (4.0, 4.0)]
  assert plots.intervals(times, [False] * 5) == []


def test_episode_figure_is_written(pick_place_trace, hold_trace, tmp_path):
  figure = plots.episode_figure(pick_place_trace, out=tmp_path / 'episode.png')
  _assert_png(tmp_path / 'episode.png')
  assert len(figure.axes) == 4
  timeline = [label.get_text() for label in figure.axes[-1].get_yticklabels()]
  assert timeline == list(fsm.STATES) + [plots.WELD_ROW]
  assert len(plots.episode_figure(hold_trace).axes) == 3


def test_sweep_figure_plots_the_mean_per_value(tmp_path):
  records = [_record({'v_max': v, 'kp': kp}, seed,
                     {'final_distance': v + seed, 'success': seed > 0})
             for v in (0.2, 0.05, 0.1) for kp in (800, 3200) for seed in (0, 1)]
  records.append(_record({'v_max': 0.3, 'kp': 800}, 0, {'success': False}, error='X: failed'))
  path = _write_sweep(tmp_path / 'runs.jsonl', records)
  figure = plots.sweep_figure(path, x='v_max', y='final_distance', hue='kp',
                              out=tmp_path / 'sweep.png')
  _assert_png(tmp_path / 'sweep.png')
  axis = figure.axes[0]
  assert [curve.get_label() for curve in axis.containers] == ['kp=800', 'kp=3200']
  for curve in axis.containers:
    line = curve.lines[0]
    np.testing.assert_allclose(line.get_xdata(), [0.05, 0.1, 0.2])
    np.testing.assert_allclose(line.get_ydata(), [0.55, 0.6, 0.7])  # mean over seeds 0 and 1
  assert '(1 run(s) with an error left out: no value)' in axis.get_title()
  rate = plots.sweep_figure(records, x='kp', y='success').axes[0]
  # kp=800: 3 successes of 6 runs, and the errored run is a seventh, failed, as the table
  # counts it; kp=3200: 3 of 6.
  np.testing.assert_allclose(rate.containers[0].lines[0].get_ydata(), [3 / 7, 0.5])
  assert rate.get_title().endswith('(1 run(s) with an error, counted as failures)')


def test_a_sweep_plot_rate_matches_the_tables_success_rate_with_errored_runs():
  records = [_record({'kp': 800}, seed, {'success': True}) for seed in range(3)]
  records.append(_record({'kp': 800}, 3, {'success': False}, error='PhysicsError: diverged'))
  axis = plots.sweep_figure(records, x='kp', y='success').axes[0]
  summary, = evaluation.summarize(records, ['kp'])
  assert summary['success_rate'] == 0.75
  np.testing.assert_allclose(axis.containers[0].lines[0].get_ydata(), [0.75])
  assert '1 run(s) with an error, counted as failures' in axis.get_title()
  clean = plots.sweep_figure(records[:3], x='kp', y='success').axes[0]
  np.testing.assert_allclose(clean.containers[0].lines[0].get_ydata(), [1.0])
  assert 'error' not in clean.get_title()


def test_sweep_figure_with_categorical_values(tmp_path):
  records = [_record({'object_xy': xy}, 0, {'final_distance': i})
             for i, xy in enumerate([[0.2, 0.3], [0.1, 0.3]])]
  axis = plots.sweep_figure(records, x='object_xy', y='final_distance').axes[0]
  assert [label.get_text() for label in axis.get_xticklabels()] == ['(0.1, 0.3)', '(0.2, 0.3)']
  np.testing.assert_allclose(axis.containers[0].lines[0].get_ydata(), [1, 0])


def test_sweep_keys_and_lines_are_checked(tmp_path):
  records = [_record({'v_max': 0.1}, 0, {'final_distance': 0.01})]
  with pytest.raises(errors.UnknownNameError, match="'speed'.*available: seed, v_max"):
    plots.sweep_figure(records, x='speed', y='final_distance')
  with pytest.raises(errors.UnknownNameError, match="'distance'.*available: final_distance"):
    plots.sweep_figure(records, x='v_max', y='distance')
  path = tmp_path / 'runs.jsonl'
  path.write_text('{"task": "pick_place"}\n')
  with pytest.raises(errors.InvalidParameterError, match='runs.jsonl, line 1: not a sweep run'):
    plots.sweep_figure(str(path), x='v_max', y='final_distance')


def test_sweep_figure_reads_a_killed_sweep_like_resume_does(tmp_path):
  """A torn last line (a writer killed mid-line) is left out, as `resume` drops it."""
  records = [_record({'v_max': 0.1}, 0, {'final_distance': 0.01})]
  path = tmp_path / 'torn.jsonl'
  path.write_text(json.dumps(records[0]) + '\n{"task": "pick')
  figure = plots.sweep_figure(str(path), x='v_max', y='final_distance')
  np.testing.assert_allclose(figure.axes[0].containers[0].lines[0].get_ydata(), [0.01])


def test_move_comparison_shows_three_speed_curves(tmp_path):
  traces = plots.record_move_comparison()
  assert [trace.label for trace in traces] == list(plots.MOVE_PROFILES)
  peaks = {trace.label: plots.speed(trace)[1].max() for trace in traces}
  assert peaks['step'] > 2 * peaks['trapezoid']
  figure = plots.comparison_figure(traces, out=tmp_path / 'comparison.png')
  _assert_png(tmp_path / 'comparison.png')
  axis = figure.axes[0]
  assert [line.get_label() for line in axis.get_lines()] == list(plots.MOVE_PROFILES)


def test_profile_figure_shows_a_trapezoid_and_a_triangle(tmp_path):
  figure = plots.profile_figure(out=tmp_path / 'profile.png')
  _assert_png(tmp_path / 'profile.png')
  axes = np.array(figure.axes).reshape(3, 2)
  trapezoid_speed = axes[1, 0].get_lines()[0].get_ydata()
  triangle_speed = axes[1, 1].get_lines()[0].get_ydata()
  assert trapezoid_speed.max() == pytest.approx(motion.MOVE_V_MAX)
  # The triangle peaks at sqrt(d * a_max), short of v_max (sampled, so within 1%).
  peak = np.sqrt(plots.TRIANGLE_DISTANCE * motion.A_MAX)
  assert triangle_speed.max() == pytest.approx(peak, rel=0.01)
  assert peak < motion.MOVE_V_MAX
  assert axes[0, 0].get_lines()[0].get_ydata()[-1] == pytest.approx(plots.TRAPEZOID_DISTANCE)
  assert axes[0, 1].get_lines()[0].get_ydata()[-1] == pytest.approx(plots.TRIANGLE_DISTANCE)
  assert axes[2, 1].get_lines()[0].get_ydata().max() == pytest.approx(motion.A_MAX)


def test_bad_figure_suffix_is_named(hold_trace):
  with pytest.raises(errors.InvalidParameterError, match=r'\.png, \.pdf, \.svg.*episode\.jpg'):
    plots.episode_figure(hold_trace, out='episode.jpg')


def test_plots_without_the_plot_extra_name_it(monkeypatch):
  monkeypatch.setitem(sys.modules, 'matplotlib', None)
  with pytest.raises(errors.MissingExtraError, match=r'pip install cx4_suite\[plot\]'):
    plots.profile_figure()


DAMPING = composers.set_joint_damping(2.0)
POST = composers.add_obstacle('post', (0.01, 0.01, 0.06), (0.05, 0.15, 0.06))


def _scene_records():
  """A scene sweep's records as a sweep stores them: each scene a list of composer dicts."""
  scenes = [[], [DAMPING], [composers.set_object_mass(0.05), POST]]
  return [_record({'scene': results.json_form(scene), 'profile': profile}, seed,
                  {'final_distance': index + seed, 'success': True})
          for index, scene in enumerate(scenes) for profile in ('trapezoid', 'scurve')
          for seed in (0, 1)]


def test_a_scene_sweep_plots_each_scene_as_a_category_labelled_by_its_composers(tmp_path):
  path = _write_sweep(tmp_path / 'scenes.jsonl', _scene_records())
  axis = plots.sweep_figure(path, x='scene', y='final_distance', hue='profile',
                            out=tmp_path / 'scenes.png').axes[0]
  _assert_png(tmp_path / 'scenes.png')
  labels = [label.get_text() for label in axis.get_xticklabels()]
  mass_and_post = ("set_object_mass(mass=0.05), add_obstacle(geom='post', half_size=(0.01,"
                   ' 0.01, 0.06), pos=(0.05, 0.15, 0.06))')
  assert labels == ['default', 'set_joint_damping(damping=2.0)', mass_and_post]
  assert [curve.get_label() for curve in axis.containers] == ['profile=scurve',
                                                              'profile=trapezoid']
  np.testing.assert_allclose(axis.containers[0].lines[0].get_ydata(), [0.5, 1.5, 2.5])
  legend = plots.sweep_figure(path, x='profile', y='final_distance', hue='scene').axes[0]
  assert [curve.get_label() for curve in legend.containers] == [
      'scene=default', 'scene=set_joint_damping(damping=2.0)', f'scene={mass_and_post}']


def test_a_composer_label_shows_arguments_off_their_defaults():
  short = {'composer': 'set_joint_damping', 'damping': 2, 'joints': ['joint_j5']}
  assert plots._label([short], 'scene') == "set_joint_damping(damping=2.0, joints=('joint_j5',))"
  unknown = {'composer': 'set_gravity', 'g': 0}  # from another version: shown as stored
  assert plots._label([unknown], 'scene') == 'set_gravity(g=0)'
  assert plots._label({'a': 1}, 'kp') == "{'a': 1}"


def test_bools_are_categories():
  records = [_record({'randomize': value}, 0, {'final_distance': i})
             for i, value in enumerate([True, False])]
  axis = plots.sweep_figure(records, x='randomize', y='final_distance').axes[0]
  assert [label.get_text() for label in axis.get_xticklabels()] == ['False', 'True']
  np.testing.assert_allclose(axis.containers[0].lines[0].get_ydata(), [1, 0])


def test_a_sweep_of_two_policies_plots_one_curve_per_policy():
  records = [dict(_record({'kp': kp}, 0, {'final_distance': kp / 1000 + bool(policy)}),
                  policy=policy) for kp in (800, 1600) for policy in (None, 'expert')]
  axis = plots.sweep_figure(records, x='kp', y='final_distance', hue='policy').axes[0]
  assert [curve.get_label() for curve in axis.containers] == ['policy=None', 'policy=expert']
  np.testing.assert_allclose(axis.containers[1].lines[0].get_ydata(), [1.8, 2.6])


def test_a_bad_figure_suffix_is_named_before_the_records_are_read(tmp_path, monkeypatch):
  monkeypatch.setattr(plots, 'read_records', _not_read)
  for records in (str(tmp_path / 'scenes.jsonl'), _scene_records()):
    with pytest.raises(errors.InvalidParameterError,
                       match=r'must end in one of \.png, \.pdf, \.svg, got .*scenes\.jpg'):
      plots.sweep_figure(records, x='scene', y='final_distance', out=tmp_path / 'scenes.jpg')


def test_the_cli_plots_a_scene_sweep_and_names_a_bad_suffix_first(capsys, tmp_path):
  path = _write_sweep(tmp_path / 'scenes.jsonl', _scene_records())
  out = tmp_path / 'scenes.png'
  assert cli.main(['plot', str(path), '--x', 'scene', '--y', 'final_distance',
                   '--out', str(out)]) == 0
  assert capsys.readouterr().out == f'written to {out}\n'
  _assert_png(out)
  assert cli.main(['plot', str(path), '--x', 'scene', '--y', 'final_distance',
                   '--out', str(tmp_path / 'scenes.bmp')]) == 1
  err = capsys.readouterr().err
  assert err.startswith('cx4-suite: error: a figure file must end in one of .png, .pdf, .svg')
  assert not (tmp_path / 'scenes.bmp').exists()


def _not_read(path):
  raise AssertionError(f'{path} was read')
