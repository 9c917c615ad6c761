"""Tests of cx4_suite.cli_values: the values of the command line's KEY=VALUE options."""

import pytest

from cx4_suite import cli_values
from cx4_suite import composers


@pytest.mark.parametrize('text, values', [
    ('0.05,0.1', [0.05, 0.1]),
    ('(0.1, 0.2),(0.3,0.4)', [(0.1, 0.2), (0.3, 0.4)]),
    ('(0.1,0.2)', [(0.1, 0.2)]),
    ("agent,'scripted'", ['agent', 'scripted']),
    ("'a,b',[1,(2,3)]", ['a,b', [1, (2, 3)]]),
    ('2,1e-3,True,None', [2, 0.001, True, None]),
])
def test_grid_values_split_at_top_level_commas_and_parse_as_literals(text, values):
  items = cli_values.split_top_level(text)
  assert [cli_values.parse_value(item, 'test') for item in items] == values


def test_a_grid_keeps_its_keys_in_order_and_splits_each_into_values():
  grid = cli_values.grid(['v_max=0.05,0.1', 'scene=[],[set_object_mass(0.05)]'])
  assert grid == {'v_max': [0.05, 0.1], 'scene': [[], [composers.set_object_mass(0.05)]]}
  assert list(grid) == ['v_max', 'scene']

