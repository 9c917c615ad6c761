"""dm_control's interactive viewer on a cx4 task, driven by the task's scripted policy.

    from cx4_suite import viewer
    viewer.view('pick_place', {'v_max': 0.1}, camera='free_perspective')

The viewer needs a display and the GLFW backend (MUJOCO_GL unset or 'glfw'
where a display exists; `cx4_suite._gl` leaves it so). In the window, ']'
steps through the model's cameras and Escape returns to the free camera.
"""

import functools

from cx4_suite import _dm_control
from cx4_suite import _gl
from cx4_suite import cameras
from cx4_suite import errors
from cx4_suite import episodes
from cx4_suite import suite

VIEWER_BACKEND = 'glfw'
# dm_control's viewer starts its free camera at stat.center, 1.5 x stat.extent away.
VIEWER_ZOOM = 1.5
WORLD_BODY = 0



def view(task_name, task_kwargs=None, camera=None):
  """Opens dm_control's viewer on task `task_name` of the cx4 domain and blocks until it closes.

  Args:
    task_name: a task of the cx4 domain.
    task_kwargs: optional dict of the task's keyword arguments.
    camera: None for dm_control's own starting view, or a camera preset whose
      view the viewer starts from (a free camera, or a model camera fixed in
      the world).

  Raises:
    UnknownNameError, UnknownParameterError, InvalidParameterError: for a bad
      task, task argument or camera, checked first.
    errors.DisplayUnavailableError: without a display, or with a rendering backend
      other than GLFW.
  """
  suite.task_factory(task_name)
  preset = None if camera is None else cameras.get(camera)
  loader = functools.partial(load_environment, task_name, task_kwargs, preset)
  policy = episodes.zeros_policy(loader().action_spec())
  check_display()
  from dm_control import viewer  # pylint: disable=import-outside-toplevel
  viewer.launch(loader, policy=policy)


def check_display():
  """Raises `errors.DisplayUnavailableError` unless a window can be opened with GLFW."""
  if not _gl.has_display():
    raise errors.DisplayUnavailableError(
        'the interactive viewer needs a display, and DISPLAY and WAYLAND_DISPLAY are unset;'
        ' without one, record a video: cx4-suite render TASK --out episode.mp4')
  backend = _dm_control.render_backend()
  if backend != VIEWER_BACKEND:
    raise errors.DisplayUnavailableError(
        f'the interactive viewer needs MUJOCO_GL={VIEWER_BACKEND} (set before dm_control is'
        f' imported), got MUJOCO_GL={backend!r}')


def load_environment(task_name, task_kwargs=None, preset=None):
  """Returns the task's environment, its viewer starting camera set to `preset`'s view if given."""
  env = suite.load('cx4', task_name, task_kwargs=task_kwargs)
  if preset is not None:
    start_view(env.physics, preset)
  return env


def start_view(physics, preset):
  """Makes the viewer's starting free camera show `preset`'s view (writes stat and vis.global).

  Raises:
    InvalidParameterError: for a model camera that moves with a body.
  """
  if preset.camera is not None:
    index = cameras.camera_id(physics, preset)
    body = physics.model.cam_bodyid[index]
    if body != WORLD_BODY:
      raise errors.InvalidParameterError(
          f'camera preset {preset.name!r} rides on body {physics.model.id2name(body, "body")!r},'
          f' so the viewer cannot start from it; in the viewer, press ] to reach it')
    physics.forward()
  free = cameras.free_camera(physics, preset)
  physics.model.stat.center[:] = free.lookat
  physics.model.stat.extent = free.distance / VIEWER_ZOOM
  physics.model.vis.global_.azimuth = free.azimuth
  physics.model.vis.global_.elevation = free.elevation
