"""The GL backend is loaded when something first renders, not when cx4_suite is imported.

dm_control loads its backend when imported; with Mesa that maps the driver and
libLLVM into the process's global symbols, and a CUDA build of torch then
segfaults building an optimiser (`torch.optim` imports Triton, which carries its
own LLVM; see `cx4_suite._gl`). Each test runs in a fresh process, since this
one has rendered already.
"""

import importlib.util
import os
import subprocess
import sys

import pytest

BLANK_STD = 10.0  # pixel standard deviation (of 255) below which a frame counts as blank
# Mapped by Mesa's drivers: the DRI driver (swrast_dri.so, or libgallium in newer Mesa),
# OSMesa, and the LLVM they link.
GL_DRIVER_NAMES = ('_dri.so', 'libgallium', 'libOSMesa', 'libLLVM')
UNSET = None

LIBRARIES = '''
def libraries():
  with open('/proc/self/maps') as maps:
    return {line.split()[-1] for line in maps if '.so' in line}
'''
# What a training script does before its first render: import, load, step.
LOAD_AND_STEP = '''
import numpy as np
import cx4_suite
from cx4_suite import suite
env = suite.load('cx4', 'hold')
env.reset()
env.step(np.zeros(env.action_spec().shape))
'''


def _run(script, mujoco_gl, extra_environ=()):
  environ = {key: value for key, value in os.environ.items()
             if key not in ('MUJOCO_GL', 'PYOPENGL_PLATFORM', 'DISPLAY', 'WAYLAND_DISPLAY',
                            'MUJOCO_EGL_DEVICE_ID')}
  if mujoco_gl is not UNSET:
    environ['MUJOCO_GL'] = mujoco_gl
  environ.update(extra_environ)
  return subprocess.run([sys.executable, '-c', script], env=environ, capture_output=True,
                        text=True, timeout=300)


@pytest.mark.slow
@pytest.mark.parametrize('mujoco_gl', ['egl', UNSET])
def test_importing_loading_and_stepping_load_no_gl_driver(mujoco_gl):
  script = LIBRARIES + LOAD_AND_STEP + '''
import os
from dm_control import _render
before = libraries()
print([name for name in before if any(part in name for part in %r)])
print(os.environ.get('MUJOCO_GL'), sorted(vars(_render).keys() & {'BACKEND', 'Renderer'}))
frame = env.physics.render(120, 160)
print(os.environ.get('MUJOCO_GL'), _render.BACKEND, frame.std(), len(libraries() - before))
''' % (GL_DRIVER_NAMES,)
  result = _run(script, mujoco_gl)
  assert result.returncode == 0, result.stderr
  drivers, before_render, after_render = result.stdout.splitlines()
  assert drivers == '[]'
  assert before_render == f'{mujoco_gl} []'  # nothing chosen, nothing loaded
  chosen, backend, std, loaded = after_render.split()
  assert chosen == backend == 'egl'  # chosen here where unset: Mesa's EGL works
  assert float(std) > BLANK_STD
  assert int(loaded) > 0  # the render loaded the driver the first check looked for
  assert 'GLFW' not in result.stderr  # dm_control's own search tries GLFW first, noisily


def test_asking_which_backend_renders_loads_it():
  # dm_control's viewer reads _render.BACKEND before it makes a rendering context.
  script = LIBRARIES + LOAD_AND_STEP + '''
from dm_control import _render
before = libraries()
print(_render.BACKEND, _render.USING_GPU, len(libraries() - before) > 0)
'''
  result = _run(script, UNSET)
  assert result.returncode == 0, result.stderr
  assert result.stdout.split() == ['egl', 'True', 'True']


def test_a_backend_that_does_not_load_fails_each_render_not_the_import():
  script = LOAD_AND_STEP + '''
from cx4_suite import errors, render
for attempt in range(2):
  try:
    render.render_frame(env)
  except errors.GLUnavailableError as error:
    print('ERROR', error)
'''
  result = _run(script, 'egl', {'MUJOCO_EGL_DEVICE_ID': '99'})
  assert result.returncode == 0, result.stderr
  errors = result.stdout.splitlines()
  assert len(errors) == 2 and errors[0] == errors[1]
  assert errors[0].startswith("ERROR cannot render: no working OpenGL (MUJOCO_GL='egl'; ")
  assert 'MUJOCO_EGL_DEVICE_ID must be an integer between 0 and' in errors[0]


@pytest.mark.skipif(importlib.util.find_spec('torch') is None, reason='torch is not installed')
@pytest.mark.parametrize('mujoco_gl', ['egl', UNSET])
def test_a_training_script_builds_its_optimiser_after_loading_a_task(mujoco_gl):
  script = LOAD_AND_STEP + '''
import torch
torch.optim.Adam(torch.nn.Linear(2, 2).parameters())
print('built')
'''
  result = _run(script, mujoco_gl)
  assert result.returncode == 0, f'exit {result.returncode}: {result.stderr[-2000:]}'
  assert result.stdout.split() == ['built']
