"""Property tests (hypothesis) of the boundaries issue 28 names: plans and `plans.from_dict`,
`register_task`, the output-file policy, the arguments of `run_episode`, `render_episode` and
`demos.record`, and Gymnasium `make` kwargs. Each draw is taken, or refused by an error of
`cx4_suite.errors` that names what was refused; nothing else escapes, nothing hangs.
"""

import os
import stat
import tempfile

import hypothesis
import numpy as np
import pytest
from hypothesis import strategies as st

from cx4_suite import errors
from cx4_suite import evaluation
from cx4_suite import outputs
from cx4_suite import plans
from cx4_suite import suite

PROPERTY = hypothesis.settings(max_examples=40, deadline=None, derandomize=True,
                               suppress_health_check=list(hypothesis.HealthCheck))
SLOW_PROPERTY = hypothesis.settings(PROPERTY, max_examples=15)

# JSON-like values, and a few that are not JSON at all.
scalars = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(width=32),
                    st.text(max_size=6), st.sampled_from([1j, b'pick', object()]))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.one_of(st.text(max_size=6), st.integers()),
                                                 inner, max_size=3)), max_leaves=8)
NAMES = ['pick', 'place', 'move_to', 'retreat', 'wait']
FIELDS = ['object', 'goal', 'on', 'position', 'height', 'seconds', 'until', 'colour']
primitive_dicts = st.fixed_dictionaries(
    {'primitive': st.one_of(st.sampled_from(NAMES), values)},
    optional={field: st.one_of(st.sampled_from([None, 'red', 'bin_a', 0.05, 0.02, 1.0,
                                                'at_rest', [0.3, 0.1, 0.2]]), values)
              for field in FIELDS})
plan_data = st.one_of(primitive_dicts, st.lists(primitive_dicts, max_size=4), values)


@PROPERTY
@hypothesis.given(data=plan_data)
def test_property_a_plan_dict_becomes_a_plan_that_round_trips_or_is_refused_by_name(data):
  try:
    plan = plans.from_dict(data)
  except errors.InvalidParameterError as error:
    assert str(error).startswith(('plan', 'pick ', 'place ', 'move_to ', 'retreat ', 'wait ')), (
        str(error))
    return
  assert plans.from_dict(plan.to_dict()) == plan and hash(plan) == hash(plans.from_dict(
      plan.to_dict()))


@PROPERTY
@hypothesis.given(primitives=st.one_of(values, st.lists(st.one_of(
    st.sampled_from([plans.pick(), plans.place(), plans.retreat(), plans.wait(0.1)]), values),
    max_size=4)))
def test_property_a_plan_is_made_of_primitives_or_refused(primitives):
  try:
    plan = plans.Plan(primitives)
  except errors.InvalidParameterError as error:
    assert str(error).startswith(('plan', 'a plan is made of primitives')), str(error)
    return
  assert len(plan) == len(primitives)


def _factory(random=None, environment_kwargs=None):
  """A task factory of the right signature."""
  return suite.SUITE['track'](random=random, environment_kwargs=environment_kwargs)


def _no_defaults(random, environment_kwargs):
  del random, environment_kwargs


def _star_kwargs(**kwargs):
  del kwargs


def _no_random(environment_kwargs=None):
  del environment_kwargs


FACTORIES = [_factory, _no_defaults, _star_kwargs, _no_random, print, 42, None, 'track',
             lambda random=None, environment_kwargs=None: None]


@PROPERTY
@hypothesis.given(name=st.one_of(st.sampled_from(['mine', 'track', 'my_task_2', '2bad', '',
                                                  'a-b', 'mod:fn']), values),
                  factory=st.sampled_from(FACTORIES),
                  tags=st.one_of(st.sampled_from([(), ('scripted',), ['agent', 'scripted'],
                                                  ('bad tag',), ('scripted', 3)]), values))
def test_property_register_task_registers_or_refuses_by_name(name, factory, tags):
  with pytest.MonkeyPatch.context() as patch:
    patch.setattr(suite, 'SUITE', suite._built_in_tasks())  # pylint: disable=protected-access
    try:
      suite.register_task(name, factory, tags)
    except errors.TaskRegistrationError as error:
      assert 'task' in str(error), str(error)
      return
    assert name in suite.SUITE.keys() and set(suite.SUITE.tagged(*tags) if tags else {name}) >= {
        name}


PATH_KINDS = ['missing', 'empty', 'full', 'folder', 'fifo', 'socket', 'link_missing',
              'link_dev_null', 'link_dev_full', 'link_proc', 'missing_folder', 'link_fifo',
              'not_a_path']


def _make(kind, folder):
  """Returns an output path of `kind` in `folder` (or a value that is no path)."""
  path = os.path.join(folder, 'out.json')
  if kind == 'not_a_path':
    return 3.5
  if kind in ('empty', 'full'):
    with open(path, 'wb') as made:
      made.write(b'' if kind == 'empty' else b'{"kept": true}\n')
  elif kind == 'folder':
    os.mkdir(path)
  elif kind in ('fifo', 'link_fifo'):
    os.mkfifo(os.path.join(folder, 'pipe'))
    os.symlink(os.path.join(folder, 'pipe'), path) if kind == 'link_fifo' else os.rename(
        os.path.join(folder, 'pipe'), path)
  elif kind == 'socket':
    import socket  # pylint: disable=import-outside-toplevel
    server = socket.socket(socket.AF_UNIX)
    server.bind(path)
    server.close()
  elif kind.startswith('link_'):
    target = {'link_missing': os.path.join(folder, 'target.json'), 'link_dev_null': os.devnull,
              'link_dev_full': '/dev/full', 'link_proc': '/proc/self/status'}[kind]
    os.symlink(target, path)
  elif kind == 'missing_folder':
    return os.path.join(folder, 'missing', 'out.json')
  return path


def _state(path):
  """Returns what is at `path`: its type and bytes (None for nothing)."""
  if not isinstance(path, str) or not os.path.lexists(path):
    return None
  status = os.lstat(path)
  if stat.S_ISREG(status.st_mode):
    with open(path, 'rb') as made:
      return 'file', made.read()
  return stat.S_IFMT(status.st_mode), None


@PROPERTY
@hypothesis.given(kind=st.sampled_from(PATH_KINDS), append=st.booleans(),
                  fails=st.booleans())
def test_property_the_output_policy_writes_a_new_file_or_refuses_it_by_name_untouched(
    kind, append, fails):
  with tempfile.TemporaryDirectory() as folder:
    path = _make(kind, folder)
    before = _state(path)
    try:
      outputs.check(path, 'out', append=append)
      with outputs.new_file(path, 'out') as name:
        if fails:
          raise OSError(28, 'No space left on device')
        with open(name, 'w', encoding='utf-8') as out:
          out.write('{}')
    except errors.OutputFileError as error:
      assert fails and str(error).startswith(f'out {path}: writing failed'), str(error)
      assert _state(path) == before  # the file made for it removed, an empty one left empty
      return
    except errors.InvalidParameterError as error:
      assert str(error).startswith(f'out {path}' if isinstance(path, str) else 'out must be'), (
          str(error))
      assert _state(path) == before  # a refused path is left as it was
      assert kind not in ('missing', 'empty', 'link_missing'), kind
      return
    assert kind in ('missing', 'empty', 'link_missing'), kind
    with open(os.path.realpath(path), encoding='utf-8') as written:
      assert written.read() == '{}'


def _hold(time_step):
  del time_step
  return np.zeros(7)


ENVIRONMENTS = ['track', 'reach', None, 42, 'freed']
POLICIES = [None, 'expert', 'bogus', 42, _hold, print]


def _environment(kind):
  if kind in ('track', 'reach'):
    return suite.load('cx4', kind, task_kwargs={'time_limit': 0.1} if kind == 'reach' else {})
  if kind == 'freed':
    env = suite.load('cx4', 'reach', task_kwargs={'time_limit': 0.1})
    env.physics.free()
    return env
  return kind


@pytest.mark.slow
@SLOW_PROPERTY
@hypothesis.given(env=st.sampled_from(ENVIRONMENTS), policy=st.sampled_from(POLICIES))
def test_property_run_episode_runs_or_refuses_its_arguments(env, policy):
  try:
    result = evaluation.run_episode(_environment(env), policy)
  except errors.Cx4Error as error:
    assert any(word in str(error) for word in ('env ', 'policy', 'freed', 'scripted')), str(error)
    return
  assert env in ('track', 'reach') and isinstance(result, evaluation.EpisodeResult)


@pytest.mark.slow
@SLOW_PROPERTY
@hypothesis.given(env=st.sampled_from(ENVIRONMENTS), policy=st.sampled_from(POLICIES),
                  width=st.sampled_from([None, 64, 0, -1, 1.5, 10**6, 'wide']),
                  fps=st.sampled_from([None, 1.0, 0, -5, 1e6, float('nan'), 'x']),
                  overlay=st.sampled_from([True, False, 1, None]),
                  out=st.sampled_from(['none', 'png', 'txt', 'missing_folder', 'dev_null', 3]))
def test_property_render_episode_refuses_bad_arguments_before_the_episode(env, policy, width, fps,
                                                                          overlay, out):
  from cx4_suite import render  # pylint: disable=import-outside-toplevel
  with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
    episodes_run = []
    patch.setattr(render, '_record', lambda *args: episodes_run.append(args))
    patch.setattr(render, '_run_episode', lambda *args: episodes_run.append(args))
    target = {'none': None, 'png': os.path.join(folder, 'frame.png'),
              'txt': os.path.join(folder, 'frame.txt'),
              'missing_folder': os.path.join(folder, 'missing', 'frame.png'),
              'dev_null': os.devnull, 3: 3}[out]
    try:
      render.render_episode(_environment(env), out=target, width=width, height=64, fps=fps,
                            policy=policy, overlay=overlay)
    except errors.Cx4Error as error:
      assert not episodes_run, str(error)
      return
    except (ValueError, RuntimeError):  # np.stack of no frames: the episode was stubbed
      pass
    assert env in ('track', 'reach') and overlay in (True, False)


@SLOW_PROPERTY
@hypothesis.given(dataset_id=st.sampled_from(['cx4/reach/expert-v0', 'no-version', '', 3,
                                              'cx4/reach/expert-v0']),
                  episodes=st.sampled_from([1, 0, -1, 1.5, True, '2']),
                  seed=st.sampled_from([0, -1, 'x', None]),
                  task_kwargs=st.sampled_from([None, {}, {'reward': 'sparse'}, {1: 2},
                                               [('reward', 'sparse')], {'speed': 1}]),
                  action_noise=st.sampled_from([0.0, 0.5, -0.1, 2.0, float('nan'), 'x']),
                  author=st.sampled_from([None, 'me', 3]))
def test_property_demos_record_refuses_bad_arguments_before_any_episode(
    dataset_id, episodes, seed, task_kwargs, action_noise, author):
  pytest.importorskip('minari')
  from cx4_suite import demos  # pylint: disable=import-outside-toplevel

  class Reached(Exception):
    """Every argument passed: the recording would start."""

  def collector(*args, **kwargs):
    raise Reached()
  with tempfile.TemporaryDirectory() as folder, pytest.MonkeyPatch.context() as patch:
    patch.setenv('MINARI_DATASETS_PATH', folder)
    patch.setattr('minari.DataCollector', collector)
    try:
      demos.record('reach', dataset_id, episodes=episodes, seed=seed, task_kwargs=task_kwargs,
                   action_noise=action_noise, author=author)
    except errors.Cx4Error as error:
      assert str(error), error
      return
    except Reached:
      pass
    assert episodes == 1 and seed == 0 and author != 3 and action_noise in (0.0, 0.5)
    assert task_kwargs in (None, {}, {'reward': 'sparse'}) and dataset_id == 'cx4/reach/expert-v0'


GYM_KWARGS = {
    'task_kwargs': st.sampled_from([None, {}, {'time_limit': 1.0}, {'speed': 1}, [1], {1: 2},
                                    {'time_limit': -1.0}]),
    'environment_kwargs': st.sampled_from([None, {}, {'flat_observation': True}, {'x': 1}, 3]),
    'flatten_observation': st.sampled_from([False, True, 1, 'yes']),
    'goal_conditioned': st.sampled_from([False, True, None]),
    'render_mode': st.sampled_from([None, 'rgb_array', 'human', 3]),
    'render_kwargs': st.sampled_from([None, {}, {'width': 64}, {'width': 0}, {'zoom': 2}, 'x']),
    'frobnicate': st.just(1),
    'seed': st.just(0),
}


@pytest.mark.slow
@SLOW_PROPERTY
@hypothesis.given(kwargs=st.fixed_dictionaries({}, optional=GYM_KWARGS))
def test_property_gymnasium_make_kwargs_make_an_env_or_are_refused_by_name(kwargs):
  gymnasium = pytest.importorskip('gymnasium')
  pytest.importorskip('cx4_suite.gym')
  try:
    env = gymnasium.make('cx4_suite.gym:cx4/reach-v0', **kwargs)
  except errors.Cx4Error as error:
    assert any(name in str(error) for name in list(GYM_KWARGS) + ['time_limit', 'speed',
                                                                  'render', 'x']), str(error)
    return
  env.reset(seed=0)
  env.close()
  assert 'frobnicate' not in kwargs and 'seed' not in kwargs
