"""The pick-and-place environment's checks at load: what `pick_place_env.build` refuses."""

import pytest

from cx4_suite import errors
from cx4_suite import suite


def _load(**kwargs):
  return suite.load('cx4', 'pick_place', task_kwargs=kwargs)


def test_a_fixed_goal_under_the_objects_start_is_refused():
  with pytest.raises(errors.InvalidParameterError,
                     match=r"goal .* lies 0\.0000 m from the object's start .* tolerance 0\.03"):
    _load(controller='agent', goal=(0.18, 0.30, 0.0))
  _load(controller='agent', goal=(0.18, 0.14, 0.0))  # 16 cm away


def test_agent_only_parameters_are_refused_on_a_scripted_task():
  for name, value in (('action', 'ee_delta'), ('reward', 'sparse'),
                      ('terminate_on_success', False)):
    with pytest.raises(errors.InvalidParameterError,
                       match=f"{name}={value!r} applies to an agent only"):
      _load(**{name: value})


def test_the_controller_and_the_placements_choose_the_task():
  assert type(_load().task).__name__ == 'ScriptedPickPlace'
  assert type(_load(controller='agent').task).__name__ == 'AgentPickPlace'
  sequence = suite.load('cx4', 'sort', task_kwargs={'controller': 'agent'})
  assert type(sequence.task).__name__ == 'AgentPlaceSequence'
