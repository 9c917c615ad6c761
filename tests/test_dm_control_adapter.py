"""What cx4_suite relies on in dm_control beyond its public API holds for the installed release.

Each failure names the dm_control symbol and version that changed. The uses
live in `cx4_suite._dm_control`, but for one checked here too: `cx4_suite.physics`
overrides `Physics._reload_from_data`. `cx4_suite.suite.Tasks` extends
`TaggedTasks` through its public methods only, checked here too.
"""

import copy
import gc
import importlib.metadata
import json
import logging
import os
import pickle
import subprocess
import sys
import weakref

import numpy as np
import pytest
from dm_control import mujoco as dm_mujoco
from dm_control.rl import control

from cx4_suite import _dm_control
from cx4_suite import errors
from cx4_suite import physics as physics_lib
from cx4_suite import suite
from cx4_suite.tasks import base

DM_CONTROL = f'dm_control {importlib.metadata.version("dm-control")}'
# A servoed pendulum and a box that falls onto the floor: joints, actuation and contacts.
XML = '''
<mujoco>
  <option integrator="{integrator}" timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="arm" pos="0 0 0.5">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
    </body>
    <body name="box" pos="0.3 0 0.1">
      <freejoint/>
      <geom type="box" size="0.02 0.02 0.02"/>
    </body>
  </worldbody>
  <actuator><position joint="hinge" kp="20"/></actuator>
  <sensor><framepos objtype="body" objname="box"/></sensor>
</mujoco>
'''
RGBA_RESOLUTION = float(np.finfo(np.float32).eps)
COMPARED = ('time', 'qpos', 'qvel', 'act', 'qacc', 'qacc_warmstart', 'xpos', 'xquat',
            'sensordata', 'actuator_force', 'qfrc_constraint')


def _physics(integrator='Euler', legacy_step=True):
  physics = dm_mujoco.Physics.from_xml_string(XML.format(integrator=integrator))
  physics.legacy_step = legacy_step
  physics.data.ctrl[:] = 0.8
  physics.data.qvel[0] = 1.0
  physics.forward()
  return physics


@pytest.mark.parametrize('legacy_step', [True, False])
@pytest.mark.parametrize('integrator', ['Euler', 'RK4', 'implicitfast'])
def test_checked_stepper_steps_as_dm_controls_physics_step(legacy_step, integrator):
  theirs, ours = _physics(integrator, legacy_step), _physics(integrator, legacy_step)
  step = _dm_control.checked_stepper(ours)
  for nstep in (1, 3, 10, 1):
    theirs.step(nstep)
    step(nstep, legacy_step)
    for name in COMPARED:
      assert np.array_equal(getattr(theirs.data, name), getattr(ours.data, name)), (
          f'{DM_CONTROL}: dm_control.mujoco.Physics.step (legacy_step={legacy_step},'
          f' {integrator}) no longer makes the MuJoCo calls that'
          f' cx4_suite._dm_control.checked_stepper copies: data.{name} differs after'
          f' step({nstep})')


def _diverging(physics):
  physics.data.qpos[0] = np.nan
  return physics


@pytest.mark.parametrize('legacy_step', [True, False])
def test_a_new_warning_raises_dm_controls_physics_error(legacy_step):
  theirs, ours = _diverging(_physics(legacy_step=legacy_step)), _diverging(
      _physics(legacy_step=legacy_step))
  with pytest.raises(control.PhysicsError) as expected:
    theirs.step(2)
  with pytest.raises(control.PhysicsError) as raised:
    _dm_control.checked_stepper(ours)(2, legacy_step)
  assert str(raised.value) == str(expected.value), (
      f'{DM_CONTROL}: Physics.step reports a new MuJoCo warning otherwise than'
      f' Physics.check_invalid_state, which cx4_suite._dm_control.checked_stepper reports through')
  assert 'BADQPOS' in str(raised.value)
  np.testing.assert_array_equal(ours.data.warning.number, theirs.data.warning.number)


def test_a_warning_under_suppress_physics_errors_is_logged_as_dm_control_logs_it(caplog):
  theirs, ours = _diverging(_physics()), _diverging(_physics())
  step = _dm_control.checked_stepper(ours)
  with caplog.at_level(logging.WARNING):
    with theirs.suppress_physics_errors():
      theirs.step()
    expected = [record.getMessage() for record in caplog.records]
    caplog.clear()
    with ours.suppress_physics_errors():
      step(1, ours.legacy_step)
    logged = [record.getMessage() for record in caplog.records]
  assert expected and logged == expected, (
      f'{DM_CONTROL}: Physics.suppress_physics_errors no longer has check_invalid_state log'
      f' what Physics.step logs: {logged} against {expected}')


def test_a_step_without_a_new_warning_raises_nothing():
  physics = _physics()
  physics.data.warning.number[:] = 3  # warnings from before the step are not new
  step = _dm_control.checked_stepper(physics)
  step(5, physics.legacy_step)
  assert physics.data.warning.number.tolist() == [3] * len(physics.data.warning.number)


class _KeepsItsStepper(dm_mujoco.Physics):

  def _reload_from_data(self, data):
    super()._reload_from_data(data)
    self.checked_step = _dm_control.checked_stepper(self)


def test_a_physics_that_keeps_its_stepper_is_freed_when_no_longer_used():
  physics = _KeepsItsStepper.from_xml_string(XML.format(integrator='Euler'))
  physics.checked_step(1, physics.legacy_step)
  alive = weakref.ref(physics)
  gc.disable()
  try:
    del physics
    assert alive() is None
  finally:
    gc.enable()


RENDER_FACTS = '''
import json, sys
import cx4_suite
from cx4_suite import _dm_control
from cx4_suite import errors
render = sys.modules[_dm_control.RENDER_MODULE]
facts = {'deferred': sorted(set(vars(render)) & set(_dm_control.BACKEND_NAMES))}
from dm_control.mujoco import engine
facts['engine_module'] = engine._render is render
facts['backend'] = _dm_control.render_backend()
facts['loaded'] = sorted(set(vars(render)) & set(_dm_control.BACKEND_NAMES))
facts['renderer'] = type(render.Renderer(max_width=8, max_height=8)).__name__
print(json.dumps(facts))
'''


def test_dm_controls_render_module_loads_the_backend_when_asked():
  environ = dict(os.environ, MUJOCO_GL='egl')
  result = subprocess.run([sys.executable, '-c', RENDER_FACTS], env=environ,
                          capture_output=True, text=True, timeout=300, check=False)
  assert result.returncode == 0, (
      f'{DM_CONTROL}: dm_control._render no longer defers as cx4_suite._dm_control'
      f' expects:\n{result.stderr}')
  facts = json.loads(result.stdout.splitlines()[-1])
  assert facts['deferred'] == [], f'{DM_CONTROL}: dm_control._render kept {facts["deferred"]}'
  assert facts['engine_module'], (
      f'{DM_CONTROL}: dm_control.mujoco.engine no longer reaches its backend through the'
      f' module dm_control._render, so a deferred backend never loads')
  assert facts['backend'] == 'egl', (
      f'{DM_CONTROL}: dm_control._render.BACKEND is {facts["backend"]!r} after a reload'
      f' with MUJOCO_GL=egl')
  assert facts['loaded'] == sorted(_dm_control.BACKEND_NAMES), (
      f'{DM_CONTROL}: dm_control._render defines {facts["loaded"]} once loaded, not'
      f' {sorted(_dm_control.BACKEND_NAMES)}')
  assert facts['renderer'] == 'EGLContext', (
      f'{DM_CONTROL}: dm_control._render.Renderer made a {facts["renderer"]}')


class _Reward:
  """A task whose reward is what it is told."""

  value = 0.0

  def get_observation(self, physics):
    del physics
    return {}

  def get_reward(self, physics):
    del physics
    return self.value


def _suite_base():
  from dm_control.suite import base as suite_base  # pylint: disable=import-outside-toplevel
  return suite_base


def _tasks(seed):
  theirs = type('Theirs', (_Reward, _suite_base().Task), {})(random=seed)
  ours = type('Ours', (_Reward, base.Task), {})(random=seed)
  return theirs, ours


def test_the_task_base_keeps_dm_control_suite_base_tasks_contract():
  theirs, ours = _tasks(7)
  assert theirs.random.uniform(size=3).tolist() == ours.random.uniform(size=3).tolist(), (
      f'{DM_CONTROL}: dm_control.suite.base.Task seeds its random state otherwise')
  assert theirs.visualize_reward is ours.visualize_reward is False
  physics = [physics_lib.build_physics(), physics_lib.build_physics()]
  assert theirs.action_spec(physics[0]) == ours.action_spec(physics[1]), (
      f'{DM_CONTROL}: dm_control.suite.base.Task.action_spec changed')
  action = np.linspace(-0.5, 0.5, physics[0].model.nu)
  theirs.before_step(action, physics[0])
  ours.before_step(action, physics[1])
  np.testing.assert_array_equal(physics[0].data.ctrl, physics[1].data.ctrl,
                                err_msg=f'{DM_CONTROL}: dm_control.suite.base.Task.before_step')
  for task in (theirs, ours):
    task.visualize_reward = True
  for reward in (0.0, 0.37, 0.9, 1.0, 1.5):
    theirs.value = ours.value = reward
    theirs.after_step(physics[0])
    ours.after_step(physics[1])
    # To float32's resolution: dm_control blends with a numpy float64, we with a float.
    np.testing.assert_allclose(
        physics[0].model.mat_rgba, physics[1].model.mat_rgba, rtol=RGBA_RESOLUTION,
        err_msg=f'{DM_CONTROL}: dm_control.suite.base.Task.after_step colours a reward of'
                f' {reward} otherwise')
  theirs.value = ours.value = 0.5
  theirs.initialize_episode(physics[0])
  ours.initialize_episode(physics[1])
  np.testing.assert_allclose(
      physics[0].model.mat_rgba, physics[1].model.mat_rgba, rtol=RGBA_RESOLUTION,
      err_msg=f'{DM_CONTROL}: dm_control.suite.base.Task.initialize_episode')


class _Reloads(dm_mujoco.Physics):
  """Counts the calls of dm_control's reload hook."""

  reloads = 0

  def _reload_from_data(self, data):
    super()._reload_from_data(data)
    self.reloads += 1


def test_physics_reload_from_data_is_the_hook_of_every_reload():
  physics = _Reloads.from_xml_string(XML.format(integrator='Euler'))
  counts = {'from_xml_string': physics.reloads}
  physics.reload_from_xml_string(XML.format(integrator='RK4'))
  counts['reload_from_xml_string'] = physics.reloads - counts['from_xml_string']
  counts['pickle'] = pickle.loads(pickle.dumps(physics)).reloads
  counts['deepcopy'] = copy.deepcopy(physics).reloads
  counts['copy'] = physics.copy().reloads
  assert counts == dict.fromkeys(counts, 1), (
      f'{DM_CONTROL}: dm_control.mujoco.Physics no longer calls _reload_from_data once on'
      f' each of these (cx4_suite.physics.Physics names its parts there): {counts}')


def test_dm_control_suite_load_finds_a_domain_in_its_domain_table(monkeypatch):
  dm_suite = importlib.import_module('dm_control.suite')
  assert isinstance(getattr(dm_suite, '_DOMAINS', None), dict), (
      f'{DM_CONTROL}: dm_control.suite._DOMAINS, where cx4_suite.suite.register adds the'
      f' domain, is gone')
  assert _dm_control.suite_domain('cx4_check') is None
  monkeypatch.setitem(dm_suite._DOMAINS, 'cx4_check', None)  # removed again after the test
  _dm_control.add_suite_domain('cx4_check', suite)
  assert _dm_control.suite_domain('cx4_check') is suite
  env = dm_suite.load('cx4_check', 'hold')
  assert env.task.__class__.__module__ == 'cx4_suite.tasks.hold', (
      f'{DM_CONTROL}: dm_control.suite.load no longer reads dm_control.suite._DOMAINS')



def test_physics_free_deletes_the_data_that_tells_a_freed_physics():
  physics = _physics()
  assert not _dm_control.is_freed(physics)
  step = _dm_control.checked_stepper(physics)
  step(1, physics.legacy_step)
  physics.free()
  assert _dm_control.is_freed(physics), (
      f'{DM_CONTROL}: dm_control.mujoco.Physics.free() no longer deletes'
      f' Physics.{_dm_control.PHYSICS_DATA}, which tells cx4_suite a freed physics')
  with pytest.raises(errors.EnvironmentClosedError, match='freed'):
    step(1, physics.legacy_step)
  with pytest.raises(errors.EnvironmentClosedError, match='freed'):
    _dm_control.check_not_freed(physics)


def test_the_task_table_uses_tagged_tasks_public_api_only():
  """suite.Tasks stores through TaggedTasks.add (which stores a factory under its __name__
  and asks `name in self` first) and reads through its Mapping methods and `tagged`."""
  tasks = suite.Tasks()

  def made(random=None, environment_kwargs=None):
    del random, environment_kwargs
  made.__name__ = 'made_here'
  tasks.put('made_here', made, ('scripted', 'benchmarking'))
  assert tasks.holds('made_here') and not tasks.holds('other') and not tasks.holds([])
  assert dict(tasks.tagged('scripted')) == {'made_here': made} == dict(
      tasks.tagged('benchmarking', 'scripted')), (
          f'{DM_CONTROL}: TaggedTasks.add no longer stores a factory under its __name__'
          ' with each tag')
  assert sorted(tasks.tags()) == ['benchmarking', 'scripted']
  with pytest.raises(ValueError):  # add refuses a name it holds: suite.Tasks checks first
    tasks.put('made_here', made, ())
