"""The README's worked examples run as written and print what the README says they print."""

import contextlib
import io
import pathlib
import re

import pytest

from cx4_suite import suite

README = pathlib.Path(__file__).resolve().parent.parent / 'README.md'
BLOCK = re.compile(r'```(\w*)\n(.*?)```', re.DOTALL)


def _section(title):
  """Returns the text of the README section headed `## title` or `### title`, up to the next
  heading of either level."""
  text = README.read_text()
  start = re.search(f'^#{{2,3}} {re.escape(title)}\n', text, re.MULTILINE).start()
  end = re.compile('^#{2,3} ', re.MULTILINE).search(text, start + 1)
  return text[start:None if end is None else end.start()]


def _blocks(section):
  """Returns the (language, code) of each fenced block of `section`, in order."""
  return [(language, code) for language, code in BLOCK.findall(section)]


@pytest.mark.slow
@pytest.mark.golden
def test_compose_your_own_task_runs_and_prints_what_it_says(tmp_path, monkeypatch):
  blocks = _blocks(_section('Compose your own task'))
  python = [code for language, code in blocks if language == 'python']
  printed = [code for language, code in blocks if language == 'text']
  assert len(python) == 2 and len(printed) == 1
  monkeypatch.chdir(tmp_path)
  namespace = {}
  output = io.StringIO()
  with contextlib.redirect_stdout(output):
    exec(python[0], namespace)  # pylint: disable=exec-used
  assert output.getvalue() == printed[0]
  exec(python[1], namespace)  # pylint: disable=exec-used
  records = namespace['records']
  assert len(records) == 4 and all(record['error'] is None for record in records)
  assert (tmp_path / 'scenes.jsonl').read_text().count('\n') == 4


@pytest.mark.slow
@pytest.mark.parametrize('line', [
    line for title in ('Compose your own task', 'Vary a task per episode')
    for line in _section(title).splitlines() if line.startswith('cx4-suite ')])
def test_the_command_lines_of_compose_your_own_task_run(line, tmp_path, monkeypatch, capsys):
  from cx4_suite import cli  # pylint: disable=import-outside-toplevel
  import shlex  # pylint: disable=import-outside-toplevel
  monkeypatch.chdir(tmp_path)
  argv = shlex.split(line)[1:]
  if argv[0] == 'sweep':
    argv += ['--workers', '1']
  assert cli.main(argv) == 0, capsys.readouterr().err


def test_register_your_own_task_runs_as_written(monkeypatch):
  python = [code for language, code in _blocks(_section('Register your own task'))
            if language == 'python']
  assert len(python) == 1
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
  namespace = {}
  exec(python[0], namespace)  # pylint: disable=exec-used
  assert [result.success for result in namespace['results']] == [True, True]
  assert suite.tunable_parameters('heavy_pick_place') == {'mass': 0.05, 'profile': 'quintic'}
  assert ('cx4', 'heavy_pick_place') == suite.ALL_TASKS[-1]


@pytest.mark.slow
@pytest.mark.parametrize('title', ['In Python', 'Agents', 'Gymnasium'])
def test_the_python_of_each_section_runs_as_written(title, tmp_path, monkeypatch):
  python = [code for language, code in _blocks(_section(title)) if language == 'python']
  assert python
  monkeypatch.chdir(tmp_path)
  namespace = {}
  for code in python:
    exec(code, namespace)  # pylint: disable=exec-used
  if title == 'In Python':
    assert namespace['result'].success and len(namespace['results']) == 50
    assert all(record['error'] is None for record in namespace['records'])
  if title == 'Agents':
    assert namespace['result'].success and all(r.success for r in namespace['results'])
  if title == 'Gymnasium':
    assert namespace['policy'](namespace['env'].reset(seed=0)[0]).shape == (5,)  # ee_delta


@pytest.mark.slow
@pytest.mark.golden
def test_write_your_own_task_runs_in_a_module_of_its_own_and_prints_what_it_says(
    tmp_path, monkeypatch):
  section = _section('Write your own task')
  python = [code for language, code in _blocks(section) if language == 'python']
  printed = [code for language, code in _blocks(section) if language == 'text']
  assert len(python) == 2 and len(printed) == 1
  assert len(section.splitlines()) < 80
  (tmp_path / 'my_tasks.py').write_text(python[0])
  monkeypatch.syspath_prepend(str(tmp_path))
  monkeypatch.setenv('PYTHONPATH', str(tmp_path))  # the sweep's spawned workers import it
  monkeypatch.chdir(tmp_path)
  monkeypatch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
  output = io.StringIO()
  with contextlib.redirect_stdout(output):
    exec(python[1], {})  # pylint: disable=exec-used
  assert output.getvalue() == printed[0]
  assert ('cx4', 'two_bins') == suite.ALL_TASKS[-1]
  assert (tmp_path / 'bins.png').stat().st_size > 0


@pytest.mark.golden
def test_vary_a_task_per_episode_runs_and_prints_what_it_says():
  blocks = _blocks(_section('Vary a task per episode'))
  python = [code for language, code in blocks if language == 'python']
  printed = [code for language, code in blocks if language == 'text']
  assert len(python) == 1 and len(printed) == 1
  output = io.StringIO()
  with contextlib.redirect_stdout(output):
    exec(python[0], {})  # pylint: disable=exec-used
  assert output.getvalue() == printed[0]
