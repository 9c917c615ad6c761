"""Tests of cx4_suite.tables: the command line's tables."""

from cx4_suite import tables


def test_episode_rows_align_their_columns_and_show_each_kind_of_value(capsys):
  records = [
      {'seed': 0, 'success': True, 'steps': 12, 'sim_time': 0.24, 'wall_time': 0.123456,
       'metrics': {'success': True, 'final_distance': 0.0074123, 'state': 'done'},
       'error': None},
      {'seed': 1, 'success': False, 'steps': 3, 'sim_time': 0.06, 'wall_time': float('nan'),
       'metrics': {'final_distance': 12.5, 'peak_speed': 0.1}, 'error': 'Boom'},
  ]
  tables.print_episodes(records)
  assert capsys.readouterr().out.splitlines() == [
      'seed  success  steps  sim_time_s  wall_time_s  final_distance  peak_speed  error',
      '0     yes      12     0.24        0.1235       0.007412        -           -',
      '1     no       3      0.06        nan          12.5            0.1         Boom',
  ]


def test_the_task_list_wraps_the_parameters_under_the_description(capsys, monkeypatch):
  monkeypatch.setattr(tables, 'LIST_WIDTH', 34)
  parameters = {'hold': {}, 'pick_place': {'v_max': 0.07, 'profile': 'trapezoid'}}
  tables.print_tasks(['hold', 'pick_place'], lambda name: name.upper(), parameters.get)
  assert capsys.readouterr().out.splitlines() == [
      'hold        HOLD',
      '',
      'pick_place  PICK_PLACE',
      '            v_max=0.07',
      "            profile='trapezoid'",
  ]
