"""`make mutation`: mutmut 3 over the modules that hold rules, each against the tests that
cover it, on the committed tree; writes TESTING.md.

Each module is mutated in a copy of `git archive HEAD` laid out as the package installs
(tasks/ inside cx4_suite/, as cx4_suite.tasks), so the mutants are the modules the tests
import. mutmut records which of the module's tests call each function and runs, for each
mutant, only those (fastest first, stopping at the first failure). A surviving mutant is
either killed by a new test or listed in tests/mutation_equivalents.py with the reason it
cannot change behaviour; TESTING.md says which.

mutmut 3 mutates code inside functions only: the numbers at the top of a module (its
constants) are pinned by the module's tests, each as the number the README or a docstring
states.

Each row of TESTING.md names the commit it measured. With --merge, the rows of the modules
not run now are kept from the file's earlier runs, where the module's source, its test files
and the test helpers they import are unchanged since the row's commit (`git diff --quiet
<commit> HEAD -- <files>`) and mutmut is the same version; the survivors' verdicts are read
again from tests/mutation_equivalents.py. A row that fails the check is dropped and its
module listed as not measured.

  .venv-mutation/bin/python tests/mutation.py [--modules grasp,rewards] [--out TESTING.md]
                                              [--merge]
"""

import argparse
import configparser
import datetime
import json
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import tarfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
WORK = ROOT / 'out' / 'mutation'
MODULE_TIMEOUT = 1800  # s, one module's mutmut run at most
TEST_TIMEOUT = 60  # s a test may take under a mutant (the slowest it covers take about 10 s)

# module (its path in the installed package) -> the test files that cover it, and the marks
# of those that run (a mutant runs each covering test of the selection until one fails)
MODULES = {
    'cx4_suite/tasks/rewards.py': (['tests/test_rewards.py', 'tests/test_rewards_units.py'], ''),
    'cx4_suite/grasp.py': (['tests/test_grasp_units.py', 'tests/test_grasp.py'], ''),
    'cx4_suite/validation.py': (['tests/test_validation.py', 'tests/test_validation_units.py'],
                                ''),
    'cx4_suite/results.py': (['tests/test_results.py', 'tests/test_results_units.py'], ''),
    'cx4_suite/suite.py': (['tests/test_suite_units.py', 'tests/test_suite.py',
                            'tests/test_registry.py'], 'not slow'),
    'cx4_suite/plans/primitives.py': (['tests/test_plan_units.py', 'tests/test_plans.py'], ''),
    'cx4_suite/plans/geometry.py': (['tests/test_plan_units.py', 'tests/test_plans.py'], ''),
    'cx4_suite/plans/timing.py': (['tests/test_plan_units.py', 'tests/test_plans.py'], ''),
    'cx4_suite/plans/scene_checks.py': (['tests/test_plan_units.py', 'tests/test_plans.py'], ''),
    'cx4_suite/fsm.py': (['tests/test_fsm_units.py', 'tests/test_fsm.py',
                          'tests/test_plan_units.py'], ''),
    'cx4_suite/tasks/scenes.py': (['tests/test_scenes_units.py', 'tests/test_scenes.py'], ''),
    'cx4_suite/tasks/manipulation.py': (['tests/test_manipulation_units.py',
                                         'tests/test_manipulation.py'], ''),
    'cx4_suite/tasks/obstacles.py': (['tests/test_obstacles_units.py', 'tests/test_obstacles.py'],
                                     ''),
    'cx4_suite/tasks/experts.py': (['tests/test_experts_units.py', 'tests/test_expert_routes.py',
                                    'tests/test_experts.py'], 'not slow'),
    'cx4_suite/tasks/expert_routes.py': (['tests/test_expert_routes.py',
                                          'tests/test_experts_units.py', 'tests/test_experts.py'],
                                         'not slow'),
    'cx4_suite/sweeps.py': (['tests/test_sweeps_units.py', 'tests/test_sweep.py'], 'not slow'),
    'cx4_suite/data_buffer.py': (['tests/test_data_buffer.py', 'tests/test_grasp_reader.py'], ''),
    'cx4_suite/grasp_reader.py': (['tests/test_grasp_reader.py', 'tests/test_physics.py'], ''),
    'cx4_suite/contacts.py': (['tests/test_contacts.py', 'tests/test_physics.py'], ''),
    'cx4_suite/spatial.py': (['tests/test_spatial.py'], ''),
    'cx4_suite/tasks/observations.py': (['tests/test_observations.py'], ''),
    'cx4_suite/tasks/agent_place.py': (['tests/test_agent_place.py', 'tests/test_agents.py',
                                        'tests/test_success_pays_best.py',
                                        'tests/test_observations.py', 'tests/test_sort.py',
                                        'tests/test_stack.py', 'tests/test_pick_place_env.py',
                                        'tests/test_obstacles.py',
                                        'tests/test_gym.py'], 'not slow'),
    'cx4_suite/tasks/actions.py': (['tests/test_actions.py', 'tests/test_fuzz_actions.py',
                                    'tests/test_agents.py', 'tests/test_experts.py'], 'not slow'),
    'cx4_suite/follower.py': (['tests/test_follower.py', 'tests/test_move.py',
                               'tests/test_track.py'], 'not slow'),
    'cx4_suite/profiles.py': (['tests/test_profiles.py', 'tests/test_scurve.py',
                               'tests/test_trajectory.py'], 'not slow'),
    'cx4_suite/ik.py': (['tests/test_ik.py', 'tests/test_follower.py', 'tests/test_actions.py'],
                        'not slow'),
    'cx4_suite/motion.py': (['tests/test_motion.py', 'tests/test_follower.py', 'tests/test_fsm.py',
                             'tests/test_plans.py'],
                            'not slow'),
}
ROWS_MARK = 'make mutation rows'  # the HTML comment of TESTING.md that holds its rows as JSON
# Tests that cannot pass under mutmut's trampolines, left out of a module's run, each with why
DESELECTED = {
    'cx4_suite/suite.py': {
        'tests/test_suite_units.py::test_the_first_listing_loads_the_entry_points_once_and_'
        'warns_of_each_broken_one':
            "it asserts the warning's stacklevel names the test's own file: a mutated function"
            " is called through mutmut's trampoline, one frame deeper",
    },
}
# a mutant is detected (killed) when a test fails, times out or crashes its process
DETECTED = ('killed', 'timeout', 'segfault')
MUTMUT_STATUSES = ('killed', 'timeout', 'survived', 'no tests', 'suspicious', 'segfault',
                   'not checked')


def short_name(module):
  """Returns the module's name without folders and suffix: 'rewards' for its tasks path."""
  return pathlib.Path(module).stem


def committed_tree(destination):
  """Extracts HEAD into `destination`, laid out as installed; returns HEAD's commit."""
  commit = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout.strip()
  archive = subprocess.run(['git', 'archive', '--format=tar', 'HEAD'], cwd=ROOT, check=True,
                           capture_output=True).stdout
  tree = destination / 'tree'
  tree.mkdir(parents=True)
  (destination / 'head.tar').write_bytes(archive)
  with tarfile.open(destination / 'head.tar') as tar:
    tar.extractall(tree, filter='data')
  for folder in ('tasks', 'xml', 'viewer_configs'):
    shutil.move(str(tree / folder), str(tree / 'cx4_suite' / folder))
  return commit


def write_config(tree, module, tests, marks):
  """Writes the tree's setup.cfg: the project's pytest settings and mutmut's for `module`,
  whose mutants run `tests` (those of `marks`, a -m expression, where it is not empty)."""
  config = configparser.ConfigParser(interpolation=None)
  config.read(tree / 'setup.cfg')
  kept = {section: dict(config[section]) for section in ('tool:pytest',)}
  config = configparser.ConfigParser(interpolation=None)
  config.read_dict(kept)
  config['mutmut'] = {
      'source_paths': 'cx4_suite',
      'only_mutate': module,
      'pytest_add_cli_args_test_selection': '\n' + '\n'.join(tests),
      'pytest_add_cli_args': '\n'.join(['', '-p', 'no:cacheprovider', '-p', 'no:xdist',
                                        f'--timeout={TEST_TIMEOUT}']
                                       + (['-m', marks] if marks else [])
                                       + [f'--deselect={test}'
                                          for test in DESELECTED.get(module, {})]),
      'use_git_change_detection': 'false',
  }
  with open(tree / 'setup.cfg', 'w', encoding='utf-8') as out:
    config.write(out)
  for name in ('pyproject.toml',):
    (tree / name).unlink(missing_ok=True)


def run_module(base, module, tests, marks, workers):
  """Runs mutmut over `module` in a copy of the tree; returns its folder and the wall time."""
  folder = WORK / short_name(module)
  shutil.rmtree(folder, ignore_errors=True)
  shutil.copytree(base / 'tree', folder)
  write_config(folder, module, tests, marks)
  env = dict(os.environ, MUJOCO_GL=os.environ.get('MUJOCO_GL', 'egl'), PYTHONHASHSEED='0')
  mutmut = pathlib.Path(sys.executable).parent / 'mutmut'
  start = time.monotonic()
  with open(folder / 'mutmut.log', 'w', encoding='utf-8') as log:
    completed = subprocess.run([str(mutmut), 'run', '--max-children', str(workers)], cwd=folder,
                               env=env, stdout=log, stderr=subprocess.STDOUT,
                               timeout=MODULE_TIMEOUT, check=False)
  elapsed = time.monotonic() - start
  if completed.returncode != 0:
    raise RuntimeError(f'mutmut failed on {module} (status {completed.returncode}): see'
                       f' {folder / "mutmut.log"}')
  return folder, elapsed


def mutant_results(folder, module):
  """Returns {mutant name: status} of `module`'s run in `folder`."""
  sys.path.insert(0, str(folder))
  from mutmut.stats import status_by_exit_code  # pylint: disable=import-outside-toplevel
  meta = json.loads((folder / 'mutants' / (module + '.meta')).read_text(encoding='utf-8'))
  return {name: status_by_exit_code[code] for name, code in meta['exit_code_by_key'].items()}


def mutant_diff(folder, module, name):
  """Returns the diff `mutmut show` gives for mutant `name` of `module`, run in `folder`
  (read in this process: a `mutmut show` a survivor took a second or two)."""
  from mutmut.mutation.diff_apply import get_diff_for_mutant  # pylint: disable=import-outside-toplevel
  here = os.getcwd()
  os.chdir(folder)
  try:
    shown = get_diff_for_mutant(name, path=module)
  finally:
    os.chdir(here)
  return '\n'.join(line for line in shown.splitlines() if line.strip())


def changed_line(diff):
  """Returns the mutated line of a diff, stripped: what an equivalent is matched by."""
  added = [line[1:].strip() for line in diff.splitlines()
           if line.startswith('+') and not line.startswith('+++')]
  return added[0] if added else ''


def function_of(name):
  """Returns the function a mutant name belongs to: 'x_holding' of '...x_holding__mutmut_3'."""
  mangled = name.rpartition('.')[2].partition('__mutmut_')[0]
  if mangled.startswith('x_'):
    return mangled[2:]
  return mangled[1:].strip('\u01c1').replace('\u01c1', '.')  # xǁClassǁmethod


def load_equivalents():
  """Returns {(module, function, mutated line): reason} from tests/mutation_equivalents.py."""
  sys.path.insert(0, str(ROOT / 'tests'))
  import mutation_equivalents  # pylint: disable=import-outside-toplevel
  return {(module, function, line): reason
          for module, function, line, reason in mutation_equivalents.EQUIVALENTS}


def summarise(module, folder):
  """Returns the module's counts and its survivors, each with its diff."""
  statuses = mutant_results(folder, module)
  counts = {status: sum(1 for s in statuses.values() if s == status)
            for status in MUTMUT_STATUSES}
  survivors = [{'name': name, 'status': status, 'diff': mutant_diff(folder, module, name)}
               for name, status in sorted(statuses.items())
               if status not in DETECTED]
  return counts, survivors


def judged(module, survivors, equivalents):
  """Returns `survivors` each with its function and its reason for being equivalent (None
  where tests/mutation_equivalents.py gives none)."""
  return [dict(survivor, function=function_of(survivor['name']),
               equivalent=equivalents.get((module, function_of(survivor['name']),
                                           changed_line(survivor['diff']))))
          for survivor in survivors if survivor['status'] not in DETECTED]


def source_path(module):
  """Returns the module's path in the repository: tasks/ for cx4_suite/tasks/."""
  return module.replace('cx4_suite/tasks/', 'tasks/', 1)


def watched_files(tests):
  """Returns the test files and the helpers in tests/ they import at HEAD (conftest.py among
  them), whose change may change which mutants are killed."""
  helpers = {'tests/conftest.py'}
  for test in tests:
    text = subprocess.run(['git', 'show', f'HEAD:{test}'], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout
    for name in re.findall(r'^(?:from|import) (\w+)', text, flags=re.MULTILINE):
      if (ROOT / 'tests' / f'{name}.py').exists():
        helpers.add(f'tests/{name}.py')
  return list(tests) + sorted(helpers - set(tests))


def unchanged_since(commit, files):
  """Whether `files` are the same at HEAD as at `commit` (False where git cannot tell)."""
  return subprocess.run(['git', 'diff', '--quiet', commit, 'HEAD', '--', *files], cwd=ROOT,
                        capture_output=True, check=False).returncode == 0


def earlier_rows(path):
  """Returns the rows an earlier `make mutation` kept in the file at `path` ([] if none)."""
  if not path.exists():
    return []
  found = re.search(rf'<!-- {ROWS_MARK}\n(.*?)\n-->', path.read_text(encoding='utf-8'),
                    flags=re.DOTALL)
  return json.loads(found.group(1)) if found else []


def kept_rows(path, running):
  """Returns the rows of `path` of modules not in `running` that still hold: the module's
  source and its tests the same as at the row's commit, the same tests and mutmut."""
  kept = []
  for row in earlier_rows(path):
    module = row['module']
    if module in running or module not in MODULES:
      continue
    tests, marks = MODULES[module]
    if ([row['tests'], row['marks'], row.get('deselected', []), row['mutmut']]
        == [tests, marks, sorted(DESELECTED.get(module, {})), mutmut_version()]
        and unchanged_since(row['commit'], [source_path(module)] + watched_files(tests))):
      kept.append(row)
    else:
      print(f'{module}: the row of {row["commit"][:7]} no longer holds (its module, its tests'
            ' or mutmut changed since): dropped', flush=True)
  return kept


def score(counts, survivors):
  """Returns (made, killed, equivalent, survived, the killed share of the non-equivalent)."""
  made = sum(counts.values())
  killed = sum(counts[status] for status in DETECTED)
  equivalent = sum(1 for s in survivors if s['equivalent'])
  survived = len(survivors) - equivalent
  share = killed / (made - equivalent) if made > equivalent else 1.0
  return made, killed, equivalent, survived, share


def report(head, rows, out, equivalents):
  """Writes TESTING.md from the modules' rows (dicts, each of its own commit), in MODULES'
  order, the modules without a row named as not measured; the rows themselves, as JSON, go
  in a comment at its end for a later --merge."""
  rows = sorted(rows, key=lambda row: list(MODULES).index(row['module']))
  commits = sorted({row['commit'] for row in rows})
  lines = [
      '# Mutation testing', '',
      f'Written by `make mutation` (tests/mutation.py) on {datetime.date.today()} at commit'
      f' `{head}`, mutmut {mutmut_version()}, Python {platform.python_version()},'
      f' {os.cpu_count()} cores. Each row was measured on the `git archive` of the commit it'
      ' names (the committed tree), in the wall time it gives; the rows together took'
      f' {sum(row["elapsed"] for row in rows) / 60:.1f} min'
      + (' (one run).' if len(commits) == 1 else
         f' (runs at {len(commits)} commits, merged: a row of an earlier run is kept only'
         ' while `git diff --quiet <its commit> HEAD` holds for its module, its test files'
         ' and the test helpers they import).'), '',
      'Each module is mutated on its own and its mutants run against the tests that cover it'
      ' (the files in the table; of those, mutmut runs for a mutant only the tests that call'
      ' its function). A mutant is killed when a test fails, times out or crashes (a segfault:'
      ' MuJoCo handed None). Every survivor is'
      ' below: killed by a test since, or equivalent (no input can tell it from the'
      ' original), with the reason (tests/mutation_equivalents.py). The score is killed'
      ' over made less equivalent; the goal is 90% in every module.', '',
      'mutmut 3 mutates code inside functions only: the numbers at the top of a module'
      ' (its constants) are pinned by the module\'s tests, each as the number the README'
      ' or a docstring states, with the rule tested just inside and just outside it.', '',
      '| module | commit | tests | mutants | killed | equivalent | survived | score |'
      ' wall time |',
      '|---|---|---|---|---|---|---|---|---|',
  ]
  judgements = {row['module']: judged(row['module'], row['survivors'], equivalents)
                for row in rows}
  for row in rows:
    made, killed, equivalent, survived, share = score(row['counts'],
                                                      judgements[row['module']])
    names = (', '.join(pathlib.Path(t).name for t in row['tests'])
             + (f' (-m {row["marks"]!r})' if row['marks'] else ''))
    lines.append(f'| {row["module"]} | `{row["commit"][:7]}` | {names} | {made} | {killed} |'
                 f' {equivalent} | {survived} | {100 * share:.1f}% | {row["elapsed"]:.0f} s |')
  left_out = [(row['module'], test, DESELECTED.get(row['module'], {}).get(test, ''))
              for row in rows for test in row.get('deselected', [])]
  if left_out:
    lines += ['', 'Left out of a module\'s run (they run in `make test`):', '']
    lines += [f'- {module}: `{test}`: {reason}' for module, test, reason in left_out]
  unmeasured = [short_name(m) for m in MODULES if m not in judgements]
  if unmeasured:
    lines += ['', f'Not measured (or measured on a tree since changed): {", ".join(unmeasured)}.']
  for row in rows:
    if not judgements[row['module']]:
      continue
    lines += ['', f'## {row["module"]}: survivors', '']
    for survivor in judgements[row['module']]:
      verdict = (f'equivalent: {survivor["equivalent"]}' if survivor['equivalent']
                 else f'{survivor["status"]}')
      lines += [f'`{survivor["name"]}` ({survivor["function"]}), {verdict}', '', '```diff',
                survivor['diff'], '```', '']
  kept = json.dumps(rows, indent=1).replace('>', '\\u003e')  # no '-->' inside the comment
  lines += ['', f'<!-- {ROWS_MARK}', kept, '-->']
  out.write_text('\n'.join(lines) + '\n', encoding='utf-8')


def mutmut_version():
  """Returns the installed mutmut's version."""
  from importlib import metadata  # pylint: disable=import-outside-toplevel
  return metadata.version('mutmut')


def main(argv=None):
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument('--modules', help='comma-separated module names, run in that order'
                                         ' (default: all)')
  parser.add_argument('--workers', type=int, default=os.cpu_count() or 1)
  parser.add_argument('--out', default=str(ROOT / 'TESTING.md'))
  parser.add_argument('--merge', action='store_true',
                      help="keep --out's rows of the modules not run now where they still"
                           ' hold (their module and tests unchanged since the row\'s commit)')
  args = parser.parse_args(argv)
  names = args.modules.split(',') if args.modules else [short_name(m) for m in MODULES]
  chosen = {module: MODULES[module] for name in names for module in MODULES
            if short_name(module) == name}  # in the order given
  unknown = [name for name in names if name not in {short_name(m) for m in MODULES}]
  if unknown:
    parser.error(f'--modules: {", ".join(unknown)} is not one of'
                 f' {sorted(short_name(m) for m in MODULES)}')
  out = pathlib.Path(args.out)
  rows = kept_rows(out, chosen) if args.merge else []
  shutil.rmtree(WORK, ignore_errors=True)
  commit = committed_tree(WORK)
  equivalents = load_equivalents()
  for module, (tests, marks) in chosen.items():
    folder, elapsed = run_module(WORK, module, tests, marks, args.workers)
    counts, survivors = summarise(module, folder)
    rows.append({'module': module, 'commit': commit, 'tests': tests, 'marks': marks,
                 'deselected': sorted(DESELECTED.get(module, {})), 'mutmut': mutmut_version(),
                 'elapsed': round(elapsed, 1), 'counts': counts, 'survivors': survivors})
    print(f'{module}: {score(counts, judged(module, survivors, equivalents))} in'
          f' {elapsed:.0f} s', flush=True)
    report(commit, rows, out, equivalents)  # after each module: a run cut off keeps its rows


if __name__ == '__main__':
  main()
