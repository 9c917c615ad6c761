"""Loads dm_control's OpenGL backend when something first renders, and chooses a headless one.

dm_control loads its rendering backend when `dm_control._render` is first
imported, and `dm_control.mujoco` imports it. With MUJOCO_GL=egl that
initialises an EGL display, and Mesa's driver brings libLLVM into the
process's global symbols (OSMesa does the same when loaded). A library loaded
afterwards that carries its own copy of LLVM then binds to Mesa's: Triton,
which `torch.optim` imports through `torch._dynamo` wherever a CUDA build of
torch is installed, segfaults in its static initialisers. So a training script
crashed when it built its optimiser, long after `import cx4_suite`.

Imported first by `cx4_suite/__init__.py`, this module therefore has
dm_control's backend deferred (`cx4_suite._dm_control.defer_render_backend`,
running `choose_backend` just before it loads): the first rendering context
(`physics.render`, `cx4_suite.render`, the viewer), or the first question
which backend renders (ours, or dm_control's viewer reading
`_render.BACKEND`), has dm_control load the backend then, by re-running its
own selection with MUJOCO_GL as it is at that moment. Importing the package,
loading tasks and stepping them load no GL driver. Where dm_control was
imported before cx4_suite, its backend is loaded already and is left so; and
with MUJOCO_GL=osmesa, `import mujoco` itself loads OSMesa, which no import
order of ours can defer.

At that first render, on a Linux machine without a display where MUJOCO_GL
is unset (dm_control's own default, GLFW, cannot render there), MUJOCO_GL is
set to

  * 'egl' if an EGL display can be initialised (Mesa's software EGL works
    without a GPU),
  * else 'osmesa' if libOSMesa is installed,
  * else 'disabled', so that rendering fails with the message of
    `unavailable_message`.

A value the user has set is left alone, and so is a machine with a display,
where GLFW renders offscreen and also serves the interactive viewer. The choice
is exported to child processes with the variable.
"""

import ctypes
import ctypes.util
import os
import sys

from cx4_suite import _dm_control

MUJOCO_GL = _dm_control.MUJOCO_GL
PYOPENGL_PLATFORM = 'PYOPENGL_PLATFORM'
EGL_DEVICE_ID = 'MUJOCO_EGL_DEVICE_ID'
DISPLAY_VARIABLES = ('DISPLAY', 'WAYLAND_DISPLAY')
HEADLESS_BACKENDS = ('egl', 'osmesa')
DISABLED = _dm_control.NO_BACKEND

EGL_PLATFORM_DEVICE_EXT = 0x313F  # from the EGL_EXT_platform_device extension
EGL_VENDOR = 0x3053
MAX_EGL_DEVICES = 16

# Debian/Ubuntu packages of Mesa's software EGL, and of OSMesa.
EGL_PACKAGES = ('libegl1', 'libopengl0', 'libegl-mesa0', 'libgl1-mesa-dri')
OSMESA_PACKAGE = 'libosmesa6'


def has_display(environ=None, platform=None):
  """Returns whether a window can be opened: always outside Linux, else if DISPLAY or
  WAYLAND_DISPLAY is set."""
  environ = os.environ if environ is None else environ
  platform = sys.platform if platform is None else platform
  if not platform.startswith('linux'):
    return True
  return any(environ.get(name) for name in DISPLAY_VARIABLES)


def egl_works(device_id=None):
  """Returns whether libEGL loads and initialises a headless display, on `device_id` or
  else on any device."""
  library = _load('EGL')
  functions = None if library is None else _device_functions(library)
  if functions is None:
    return False
  query_devices, platform_display = functions
  devices = _devices(query_devices)
  chosen = devices if device_id is None else devices[device_id:device_id + 1]
  library.eglQueryString.restype = ctypes.c_char_p
  library.eglQueryString.argtypes = [ctypes.c_void_p, ctypes.c_int]
  library.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
  library.eglTerminate.argtypes = [ctypes.c_void_p]
  try:
    return any(_display_works(library, platform_display(EGL_PLATFORM_DEVICE_EXT, device, None))
               for device in chosen)
  finally:
    library.eglGetError()  # clears the error a query of an uninitialised display leaves


def _device_functions(library):
  """Returns EGL's (eglQueryDevicesEXT, eglGetPlatformDisplayEXT), or None without them."""
  get_address = library.eglGetProcAddress
  get_address.restype = ctypes.c_void_p
  get_address.argtypes = [ctypes.c_char_p]
  query_address = get_address(b'eglQueryDevicesEXT')
  display_address = get_address(b'eglGetPlatformDisplayEXT')
  if not (query_address and display_address):
    return None
  query_devices = ctypes.CFUNCTYPE(
      ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
      ctypes.POINTER(ctypes.c_int))(query_address)
  platform_display = ctypes.CFUNCTYPE(
      ctypes.c_void_p, ctypes.c_uint, ctypes.c_void_p, ctypes.c_void_p)(display_address)
  return query_devices, platform_display


def _devices(query_devices):
  """Returns the EGL devices (at most MAX_EGL_DEVICES)."""
  devices = (ctypes.c_void_p * MAX_EGL_DEVICES)()
  count = ctypes.c_int(0)
  if not query_devices(MAX_EGL_DEVICES, devices, ctypes.byref(count)):
    return []
  return list(devices[:count.value])


def _display_works(library, display):
  """Returns whether the EGL `display` is initialised or can be.

  A display is shared by everything in the process that opens the same device,
  so one that is already initialised (dm_control's, say) is left so; one this
  probe initialised is terminated again.
  """
  if not display:
    return False
  if library.eglQueryString(display, EGL_VENDOR):
    return True
  if not library.eglInitialize(display, None, None):
    return False
  library.eglTerminate(display)
  return True


def osmesa_found():
  """Returns whether libOSMesa loads."""
  return _load('OSMesa') is not None


def _load(name):
  """Returns the shared library `name` (as in -l`name`), or None if it is missing."""
  path = ctypes.util.find_library(name)
  if path is None:
    return None
  try:
    return ctypes.CDLL(path)
  except OSError:
    return None


def _egl_device_id(environ):
  """Returns the EGL device the user picked with MUJOCO_EGL_DEVICE_ID, or None."""
  value = environ.get(EGL_DEVICE_ID)
  return int(value) if value and value.strip().isdigit() else None


def headless_backend(environ=None):
  """Returns the first of 'egl' and 'osmesa' that works here, or None; a PYOPENGL_PLATFORM
  the user set is the only candidate."""
  environ = os.environ if environ is None else environ
  forced = environ.get(PYOPENGL_PLATFORM)
  candidates = [b for b in HEADLESS_BACKENDS if not forced or b == forced]
  for backend in candidates:
    if backend == 'egl' and egl_works(_egl_device_id(environ)):
      return backend
    if backend == 'osmesa' and osmesa_found():
      return backend
  return None


def choose_backend(environ=None, platform=None):
  """Sets MUJOCO_GL in `environ` on a headless Linux machine where it is unset.

  Returns the value of MUJOCO_GL afterwards, or None where dm_control picks
  its own default.
  """
  environ = os.environ if environ is None else environ
  if MUJOCO_GL in environ or has_display(environ, platform):
    return environ.get(MUJOCO_GL)
  environ[MUJOCO_GL] = headless_backend(environ) or DISABLED
  return environ[MUJOCO_GL]


def unavailable_message(backend, reason, environ=None):
  """Returns the one-paragraph error for a machine where dm_control's `backend` cannot render."""
  environ = os.environ if environ is None else environ
  setting = (f'MUJOCO_GL={environ[MUJOCO_GL]!r}' if MUJOCO_GL in environ
             else f'MUJOCO_GL unset, dm_control chose {backend!r}')
  return (
      f'cannot render: no working OpenGL ({setting}; {reason}). '
      f'Without a display, install Mesa\'s software EGL '
      f'(Debian/Ubuntu: apt-get install {" ".join(EGL_PACKAGES)}) and use MUJOCO_GL=egl, '
      f'or OSMesa ({OSMESA_PACKAGE}) with MUJOCO_GL=osmesa; with a display, MUJOCO_GL=glfw. '
      f'MUJOCO_GL must be set before dm_control is first imported.')


_dm_control.defer_render_backend(before_load=choose_backend)
