"""The failure kinds: one list, every reason made through it, the README's table of it."""

import ast
import pathlib
import re

import pytest

from cx4_suite import failures

ROOT = pathlib.Path(__file__).resolve().parent.parent
SOURCES = sorted([*(ROOT / 'cx4_suite').glob('*.py'), *(ROOT / 'tasks').glob('*.py')])
# A text that starts as a reason does: a snake_case word and a colon.
LOOKS_LIKE_A_REASON = re.compile(r'^([a-z]+(?:_[a-z]+)*): ')
# Texts of that form that are no reason: the command line's help ("default: the preset's").
NOT_REASONS = {'default'}
README_TABLE = '| kind | what happened |'
README_ROW = re.compile(r'^\| `([a-z_]+)` \| (.+) \|$')


def _texts(tree):
  """Yields (line, the text a string literal or an f-string starts with) of `tree`."""
  for node in ast.walk(tree):
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
      yield node.lineno, node.value
    elif isinstance(node, ast.JoinedStr) and node.values and isinstance(node.values[0],
                                                                        ast.Constant):
      yield node.lineno, node.values[0].value


def _reason_calls(tree):
  """Yields the calls `failures.reason(...)` of `tree`."""
  for node in ast.walk(tree):
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
        and node.func.attr == 'reason' and isinstance(node.func.value, ast.Name)
        and node.func.value.id == 'failures'):
      yield node


def _kinds(node):
  """Returns the names of failures' constants a kind argument takes: `failures.X`, or a
  choice `failures.X if ... else failures.Y` (None for anything else)."""
  if isinstance(node, ast.IfExp):
    body, orelse = _kinds(node.body), _kinds(node.orelse)
    return body + orelse if body and orelse else None
  if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
      and node.value.id == 'failures'):
    return [node.attr]
  return None


def test_a_reason_is_its_kind_a_colon_and_the_detail():
  assert failures.reason(failures.DROPPED, 'the object left the grasp') == (
      'dropped: the object left the grasp')


def test_a_kind_that_is_not_listed_is_refused():
  with pytest.raises(ValueError, match="'slipped' is not one of grasp_missed, not_lifted"):
    failures.reason('slipped', 'the object slid out')


@pytest.mark.parametrize('path', SOURCES, ids=lambda path: f'{path.parent.name}/{path.name}')
def test_no_module_spells_a_reason_by_hand(path):
  if path.name == 'failures.py':
    return
  typed = [(line, text) for line, text in _texts(ast.parse(path.read_text()))
           if (match := LOOKS_LIKE_A_REASON.match(text)) and match.group(1) not in NOT_REASONS]
  assert not typed, f'{path.name}: reasons not made by failures.reason: {typed}'


@pytest.mark.parametrize('path', SOURCES, ids=lambda path: f'{path.parent.name}/{path.name}')
def test_every_reason_a_module_makes_names_a_listed_kind(path):
  constants = {name for name, value in vars(failures).items()
               if isinstance(value, str) and value in failures.KINDS}
  for call in _reason_calls(ast.parse(path.read_text())):
    kinds = _kinds(call.args[0])
    assert kinds and set(kinds) <= constants, (
        f'{path.name}:{call.lineno}: failures.reason takes a kind of failures, got'
        f' {ast.unparse(call.args[0])}')


def test_the_modules_that_report_failures_make_them_through_the_list():
  reporting = {path.name for path in SOURCES if any(_reason_calls(ast.parse(path.read_text())))}
  assert reporting == {'fsm.py', 'grasp.py', 'manipulation.py', 'collisions.py',
                       'scripted_place.py', 'agent_place.py', 'hold.py', 'move.py', 'track.py',
                       'reach.py'}


def test_the_readme_lists_every_kind_as_the_module_describes_it():
  lines = (ROOT / 'README.md').read_text().splitlines()
  rows = lines[lines.index(README_TABLE) + 2:]
  rows = rows[:rows.index('')]
  assert [README_ROW.match(row).groups() for row in rows] == list(failures.KINDS.items())
