"""Hostile task kwargs: every draw loads and runs a short episode, or is refused by name.

Each draw takes a task, some of its parameters and `environment_kwargs`, with
values of every kind: plausible numbers near the defaults, numbers far out of
range, numpy scalars and arrays, strings, bools, complex numbers, None, NaN,
nested lists, composers and composer dicts. A draw must either load, reset and
run a few steps (ending, if the episode is judged, with a failure reason of a
documented kind), or raise one of `cx4_suite.errors` whose message names a
parameter of the task as a user types it; never a raw exception.
"""

import inspect
import math
import re

import hypothesis
from hypothesis import strategies as st
import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import failures
from cx4_suite import suite
from cx4_suite.tasks import common

MAX_EXAMPLES = 200  # draws per run: about 10 s
STEPS = 3  # control steps run in each environment that loads
FUZZ = hypothesis.settings(max_examples=MAX_EXAMPLES, deadline=None, derandomize=True,
                           database=None, suppress_health_check=list(hypothesis.HealthCheck))

TASKS = tuple(suite.SUITE.keys())
# Where each kind of value lies for a plausible draw: (low, high) of a float.
NUMBERS = {
    'object_half': (0.003, 0.06), 'finger_travel': (0.0, 0.04), 'kp': (1.0, 60000.0),
    'finger_kp': (1.0, 6000.0), 'friction': (0.0, 6.0), 'v_max': (0.005, 2.5),
    'a_max': (0.01, 60.0), 'j_max': (0.1, 6000.0), 'approach_height': (-0.05, 0.6),
    'grasp_height': (-0.12, 0.25), 'lift_height': (-0.05, 0.6), 'carry_height': (-0.05, 0.6),
}
DURATIONS = ('dwell', 'grip_time', 'settle_time', 'time_limit')  # s, best in 0.02 s steps
DEFAULT_DURATION = 30.0  # s, a plausible draw's scale for a duration whose default is None
COUNTS = {'objects': (0, 5), 'cubes': (0, 6)}  # how many things: (low, high) of an integer
CHOICES = {
    'profile': ('trapezoid', 'step', 'linear', 'quintic', 'smoothstep', 'scurve'),
    'grasp': ('weld', 'friction'), 'controller': ('scripted', 'agent'),
    'action': ('joint', 'ee_delta'), 'reward': ('dense', 'sparse'),
}
FLAGS = ('terminate_on_success', 'randomize')
VECTORS = {'object_xy': 2, 'goal': 3}  # parameter -> length
ENVIRONMENT_KEYS = ('flat_observation', 'legacy_step', 'time_limit', 'control_timestep',
                    'n_sub_steps', 'foo')
PARAMETER_ERRORS = (errors.InvalidParameterError, errors.UnknownParameterError,
                    errors.UnknownNameError, errors.InfeasibleGraspError,
                    errors.UnreachableTargetError)

junk = st.one_of(
    st.none(), st.booleans(), st.text(max_size=6), st.just(float('nan')),
    st.sampled_from([float('inf'), -float('inf'), 1e300, -1.0, 0, 1j, 2 + 0j, b'1', '0.1',
                     np.nan, np.bool_(True), np.int64(-3), object()]),
    st.lists(st.integers(-3, 3), max_size=3), st.dictionaries(st.text(max_size=3),
                                                             st.integers(), max_size=2))


def _mostly(usual, rare, odds=9):
  """Returns a strategy that draws from `usual` `odds` times as often as from `rare`."""
  return st.sampled_from([True] * odds + [False]).flatmap(lambda usual_one: usual if usual_one
                                                          else rare)


def _number(low, high):
  floats = st.floats(low, high)
  return st.one_of(floats, floats.map(np.float32), floats.map(np.float64),
                   st.integers(int(math.floor(low)), int(math.ceil(high))),
                   st.integers(int(math.floor(low)), int(math.ceil(high))).map(np.int64))


def _duration():
  steps = st.integers(0, 2000)
  return st.one_of(steps.map(lambda n: n * common.CONTROL_TIMESTEP),
                   steps.map(lambda n: np.float64(round(n * common.CONTROL_TIMESTEP, 9))),
                   st.integers(0, 40), st.floats(0.0, 100.0), st.floats(1e-12, 0.02))


def _vector(size):
  entry = st.floats(-0.6, 0.6)
  exact = st.lists(entry, min_size=size, max_size=size)
  return st.one_of(
      exact, exact.map(tuple), exact.map(np.array),
      st.lists(entry, min_size=size - 1, max_size=size - 1).map(lambda v: v + [0.0]),
      st.lists(entry, max_size=size + 2),
      exact.map(lambda v: np.array(v).astype(str)), exact.map(lambda v: np.array(v) + 1j),
      exact.map(lambda v: np.array(v, dtype=object)), exact.map(lambda v: [str(x) for x in v]),
      st.lists(st.booleans(), min_size=size, max_size=size),
      exact.map(lambda v: [v]), exact.map(lambda v: np.array(v).astype(np.float32)))


def _scene():
  dicts = st.sampled_from([
      {'composer': 'set_object_mass', 'mass': 0.05}, {'composer': 'set_object_mass', 'mass': -1},
      {'composer': 'set_joint_damping', 'damping': 2.0}, {'composer': 'nope'},
      {'composer': 'resize_object', 'half_size': 0.01}, {'composer': 'place_object'},
      {'composer': 'place_goal', 'xyz': [0.18, 0.0, 0.0]}, {'composer': 'set_arm_kp', 'kp': 'x'},
      {'composer': 'limit_finger_travel', 'max_opening': 0.02, 'extra': 1}, {'mass': 1}])
  made = st.sampled_from([
      composers.set_object_mass(0.02), composers.set_arm_kp(1600.0),
      composers.place_object((0.25, 0.3)), composers.shrink_object(0.006),
      composers.add_obstacle('wall', (0.01, 0.01, 0.01), (0.0, 0.6, 0.01))])
  scenes = st.one_of(st.lists(st.one_of(made, dicts), max_size=3),
                     st.lists(st.one_of(made, dicts), max_size=2).map(tuple))
  return _mostly(scenes, junk)


def _random():
  return st.one_of(st.none(), st.integers(-5, 2 ** 33), st.integers(0, 100).map(np.int64),
                   st.integers(0, 100).map(np.uint32),
                   st.integers(0, 10).map(np.random.RandomState),
                   st.floats(0, 10), junk)


def _value(name, default):
  """Returns a strategy of values for parameter `name`: mostly plausible, sometimes hostile."""
  if name in NUMBERS:
    plausible = st.one_of(st.floats(0.5, 2.0).map(lambda scale: default * scale),
                          _number(*NUMBERS[name]))
  elif name in DURATIONS:
    default = DEFAULT_DURATION if default is None else default
    plausible = st.one_of(
        st.integers(0, 4 * round(default / common.CONTROL_TIMESTEP)).map(
            lambda steps: steps * common.CONTROL_TIMESTEP), _duration())
  elif name in CHOICES:
    plausible = st.sampled_from(CHOICES[name] + ('Weld',))
  elif name in FLAGS:
    plausible = st.sampled_from([True, False, np.bool_(False), 1, 1.0, 'yes'])
  elif name in VECTORS:
    plausible = _vector(VECTORS[name])
  elif name in COUNTS:
    plausible = st.integers(*COUNTS[name])
  elif name == 'scene':
    return _scene()
  elif name == 'random':
    return _random()
  else:
    return junk
  return _mostly(plausible, junk)


def _environment_kwargs():
  values = st.one_of(st.booleans(), st.sampled_from([np.bool_(True), 0.003, 0.02, 3, 1]), junk)
  settings = st.dictionaries(st.sampled_from(ENVIRONMENT_KEYS), values, max_size=2)
  return _mostly(settings, junk, odds=4)


@st.composite
def draws(draw):
  """Returns (task name, task kwargs, environment kwargs)."""
  task = draw(st.sampled_from(TASKS))
  defaults = {name: parameter.default
              for name, parameter in inspect.signature(suite.SUITE[task]).parameters.items()
              if name != 'environment_kwargs'}
  names = draw(st.lists(st.sampled_from(list(defaults)), unique=True, max_size=4))
  kwargs = {name: draw(_value(name, defaults[name])) for name in names}
  if 'controller' in defaults and 'controller' not in kwargs and draw(st.booleans()):
    kwargs['controller'] = 'agent'
  if draw(st.sampled_from([False] * 9 + [True])):
    kwargs['bogus'] = draw(junk)
  environment_kwargs = draw(_mostly(st.none(), _environment_kwargs(), odds=3))
  return task, kwargs, environment_kwargs


def check_draw(task, kwargs, environment_kwargs):
  """Loads and runs the draw, or checks that its refusal is one of ours and names a parameter."""
  parameters = list(inspect.signature(suite.SUITE[task]).parameters)
  try:
    env = suite.load('cx4', task, task_kwargs=kwargs, environment_kwargs=environment_kwargs)
  except PARAMETER_ERRORS as error:
    message = str(error)
    assert any(re.search(rf'(?<![\w]){name}(?![\w])', message) for name in parameters), message
    named = getattr(error, 'parameter', None)
    if named is not None:
      assert re.match(r'\w+', named).group() in parameters, (named, message)
    if 'scene' not in kwargs:  # a composer's own argument names are no user's words
      assert not any(name in message for name in composers.available()), message
    return
  _run_a_few_steps(env)


def _run_a_few_steps(env):
  spec = env.action_spec()
  time_step = env.reset()
  for _ in range(STEPS):
    if time_step.last():
      break
    time_step = env.step(np.zeros(spec.shape))
  metrics = env.task.episode_metrics(env.physics)
  assert isinstance(metrics['success'], bool)
  reason = env.task.failure_reason(env.physics)
  if metrics['success']:
    assert reason == ''
  else:
    assert reason.partition(':')[0] in failures.KINDS, reason


@pytest.mark.slow
@FUZZ
@hypothesis.given(draws())
def test_every_draw_loads_and_runs_or_is_refused_naming_a_parameter(draw):
  check_draw(*draw)
