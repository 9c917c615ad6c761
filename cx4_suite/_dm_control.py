"""What cx4_suite needs of dm_control beyond its public API, in one place.

* `checked_stepper`: dm_control's `Physics.step` at a fraction of its per-step
  cost. It uses public API only (MuJoCo's step functions and warning counters,
  dm_control's `Physics.check_invalid_state`), but copies the order of
  MuJoCo calls that dm_control's `step` makes, which a release may change.
* `defer_render_backend` and `render_backend`: `dm_control._render`, the
  private module that picks and loads dm_control's OpenGL backend when it is
  imported, and whose choice no public name tells.
* `add_suite_domain` and `suite_domain`: `dm_control.suite._DOMAINS`, the domain
  table `dm_control.suite.load` reads; dm_control has no public registry.
* `check_not_freed` (and `checked_stepper`'s step): `Physics._data`, which
  dm_control's `Physics.free()` deletes; no public name tells a freed physics.
* `Physics._reload_from_data`, the hook dm_control calls whenever a physics gets
  new model data (construction, copy, unpickling), which `cx4_suite.physics`
  overrides to look its names up once.

`tests/test_dm_control_adapter.py` checks each against the installed
dm_control, and names the symbol and the dm_control version when one changes.
Importing this module loads no rendering backend, so `cx4_suite._gl`, the
package's first import, can defer it.
"""

import importlib
import os
import sys
import threading
import weakref

import mujoco

from cx4_suite import errors

MUJOCO_GL = 'MUJOCO_GL'  # the variable dm_control's (and MuJoCo's) backend choice reads
NO_BACKEND = 'disabled'  # a value of MUJOCO_GL for which dm_control loads no backend
RENDER_MODULE = 'dm_control._render'
# What dm_control._render defines once it has loaded its backend.
BACKEND_NAMES = ('BACKEND', 'Renderer', 'USING_GPU')

PHYSICS_DATA = '_data'  # dm_control's Physics attribute that `free()` deletes
FREED_MESSAGE = ('the physics of this environment was freed (physics.free(), or the Gymnasium'
                 " env's close()): it cannot step or reset; make a new environment")

_LOAD_LOCK = threading.Lock()
_before_load = None  # called just before a deferred backend loads (see defer_render_backend)


def checked_stepper(physics):
  """Returns `step(nstep, legacy_step)`, which advances the dm_control `physics` as its
  `Physics.step(nstep)` does with `physics.legacy_step` set to `legacy_step`.

  The same MuJoCo calls in the same order (with `legacy_step`, the derived
  quantities brought up to date after the last step), and a MuJoCo warning
  new in the step raises dm_control's `PhysicsError` (or is logged, under
  `physics.suppress_physics_errors()`) with dm_control's own message. The
  per-step check compares the warning counters as plain ints. The function
  holds the physics' model and data, so make a new one when the physics is
  reloaded, and the physics itself weakly: a physics that keeps its stepper is
  still freed as soon as it is no longer used. A step after `physics.free()` raises
  `errors.EnvironmentClosedError` (one dict lookup a step).
  """
  model, data = physics.model.ptr, physics.data.ptr
  counts = data.warning.number
  rk4 = model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4.value
  owner = weakref.ref(physics)
  attributes = vars(physics)  # the physics' own, which `free()` empties of its data

  def step(nstep, legacy_step):
    if PHYSICS_DATA not in attributes:
      raise errors.EnvironmentClosedError(FREED_MESSAGE)
    before = counts.tolist()
    if not legacy_step or rk4:
      mujoco.mj_step(model, data, nstep)
      if legacy_step:
        mujoco.mj_step1(model, data)
    else:
      mujoco.mj_step2(model, data)
      if nstep > 1:
        mujoco.mj_step(model, data, nstep - 1)
      mujoco.mj_step1(model, data)
    if counts.tolist() != before:
      _report_warnings(owner(), counts, before)

  return step


def _report_warnings(physics, counts, before):
  """Has dm_control's `check_invalid_state` report the warnings new since `before`: the
  counters go back to `before` and forward again inside it."""
  after = counts.copy()
  counts[:] = before
  with physics.check_invalid_state():
    counts[:] = after


def defer_render_backend(before_load=None):
  """Has dm_control load its rendering backend when it is first asked for instead of now.

  Imports `dm_control._render` with MUJOCO_GL set to `NO_BACKEND`, then takes
  away the names its backend defines (`BACKEND_NAMES`) and gives the module a
  `__getattr__` that loads the backend when one of them is first read: by a
  rendering context (`Renderer`), or by code asking which backend renders.
  `before_load()`, if given, is called just before, where MUJOCO_GL can still
  be chosen. Returns whether it deferred: False when `dm_control._render` was
  imported already, with its backend.
  """
  global _before_load
  if RENDER_MODULE in sys.modules:
    return False
  user_value = os.environ.get(MUJOCO_GL)
  os.environ[MUJOCO_GL] = NO_BACKEND
  try:
    from dm_control import _render  # pylint: disable=import-outside-toplevel
  finally:
    if user_value is None:
      del os.environ[MUJOCO_GL]
    else:
      os.environ[MUJOCO_GL] = user_value
  for name in BACKEND_NAMES:
    delattr(_render, name)
  _before_load = before_load
  _render.__getattr__ = _load_on_access
  return True


def render_backend():
  """Returns the name of dm_control's rendering backend ('egl', 'glfw', 'osmesa',
  'disabled', or None where none would load), loading a deferred one first.

  Raises:
    What dm_control raises for a backend that does not load (ImportError,
    RuntimeError); once it has tried, the backend is named without a new try.
  """
  return importlib.import_module(RENDER_MODULE).BACKEND


def _load_backend():
  """Loads dm_control's rendering backend if it was deferred and is not loaded yet, by
  re-running dm_control's own selection with MUJOCO_GL as it is now; a backend that
  failed to load is tried again."""
  module = sys.modules[RENDER_MODULE]
  with _LOAD_LOCK:
    if 'Renderer' not in vars(module):
      if _before_load is not None:
        _before_load()
      importlib.reload(module)


def _load_on_access(name):
  """`dm_control._render.__getattr__` while its backend is deferred (Python calls it for
  names the module lacks): loads the backend for one of `BACKEND_NAMES`."""
  if name not in BACKEND_NAMES:
    raise AttributeError(f'module {RENDER_MODULE!r} has no attribute {name!r}')
  _load_backend()
  try:
    return vars(sys.modules[RENDER_MODULE])[name]
  except KeyError:
    raise AttributeError(f'module {RENDER_MODULE!r} has no attribute {name!r}') from None


def add_suite_domain(name, module):
  """Puts domain `module` into `dm_control.suite`'s domain table under `name`."""
  from dm_control import suite as dm_suite  # pylint: disable=import-outside-toplevel
  dm_suite._DOMAINS[name] = module  # pylint: disable=protected-access


def suite_domain(name):
  """Returns the module `dm_control.suite`'s domain table holds under `name`, or None (also
  when dm_control.suite has not been imported)."""
  dm_suite = sys.modules.get('dm_control.suite')
  return getattr(dm_suite, '_DOMAINS', {}).get(name)


def is_freed(physics):
  """Whether `physics.free()` has been called on the dm_control `physics`."""
  return PHYSICS_DATA not in vars(physics)


def check_not_freed(physics):
  """Raises `errors.EnvironmentClosedError` if the dm_control `physics` was freed."""
  if is_freed(physics):
    raise errors.EnvironmentClosedError(FREED_MESSAGE)
