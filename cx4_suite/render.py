"""Pictures of episodes: frames, videos (.mp4, .gif) and single frames (.png).

    from cx4_suite import render, suite
    env = suite.load('cx4', 'pick_place')
    render.render_episode(env, camera='free_perspective', out='pick_place.mp4', progress=True)

Rendering is headless by default (see `cx4_suite._gl`). Writing files needs
the `video` extra (imageio, and imageio-ffmpeg for .mp4):
`pip install cx4_suite[video]`.
"""

import contextlib
import math
import os
import pathlib

import mujoco
import numpy as np
import tqdm
from dm_control import mujoco as dm_mujoco

from cx4_suite import _dm_control
from cx4_suite import _gl
from cx4_suite import cameras
from cx4_suite import errors
from cx4_suite import episodes
from cx4_suite import outputs
from cx4_suite import validation

VIDEO_SUFFIXES = ('.mp4', '.gif')
IMAGE_SUFFIXES = ('.png',)
MP4_CODEC = 'libx264'
MP4_BLOCK = 2  # pixels: yuv420p video needs even widths and heights
TIME_TOLERANCE = 1e-9  # s, slack when matching control steps to frame times
# Overlay corners. MuJoCo's overlay font is about 28 pixels high at any image
# size, so the texts fit from about 320 x 240 up.
STATE_POSITION = 'top left'
DISTANCE_POSITION = 'bottom left'
TIME_POSITION = 'bottom right'
# What a failing GL context creation raises, by backend: RuntimeError (no
# backend), mujoco.FatalError (GLFW without a display), AttributeError or
# ImportError (PyOpenGL without its platform library).
GL_FAILURES = (RuntimeError, ImportError, AttributeError, mujoco.FatalError)


def render_episode(env, camera='front', out=None, width=None, height=None, fps=None,
                   policy=None, overlay=True, progress=False):
  """Runs one episode of `env` and records it through a camera preset.

  Frame i shows the state at the first control step at or after i / fps
  seconds, so an episode of T seconds gives floor(T * fps) + 1 frames.

  Args:
    env: a cx4 `control.Environment`.
    camera: a preset name (see `cameras.available()`), a preset file or a `cameras.Preset`.
    out: None to return the frames; a path ending in .mp4 or .gif for a video
      of the episode; a path ending in .png for its last frame.
    width, height: image size in pixels (default: the preset's).
    fps: frames per second (default: the preset's), at most one per control step.
    policy: as for `episodes.steps`: None for a scripted task, a callable
      `policy(time_step) -> action`, or 'expert'.
    overlay: whether to write the state-machine state, the object-to-goal
      distance and the time into the frames (see `overlay_text`).
    progress: whether to show a progress bar of the episode's steps.

  Returns:
    The frames as a uint8 array (frames, height, width, 3) if `out` is None,
    else the path written.

  Every argument is checked, and `out` by the output-file policy (`outputs`:
  a new or empty regular file in a writable folder), before the episode runs.

  Raises:
    UnknownNameError: for an unknown preset or model camera.
    InvalidParameterError: for an `env` that is not a cx4 environment, a bad size,
      frame rate, file suffix, policy, `overlay` or `progress`, or an `out` that the
      output-file policy refuses.
    EnvironmentClosedError: for an environment whose physics was freed.
    errors.GLUnavailableError: when no OpenGL backend works.
    errors.MissingExtraError: when writing a file without the `video` extra.
    errors.OutputFileError: when writing the file fails (a full disk), naming it.
  """
  episodes.check_environment(env)
  preset = cameras.get(camera)
  width, height = _size(preset, width, height)
  fps = _frame_rate(env, preset.fps if fps is None else fps)
  overlay = validation.boolean('overlay', overlay)
  progress = validation.boolean('progress', progress)
  suffix = _output_suffix(out, width, height)
  if suffix is not None:
    outputs.check(out, 'out')
  _check_can_render(env.physics, width, height, suffix)
  if suffix is None:
    frames = []
    _record(env, policy, fps, progress, preset, width, height, overlay, frames.append)
    return np.stack(frames)
  with outputs.new_file(out, 'out') as path:
    if suffix in IMAGE_SUFFIXES:
      _run_episode(env, policy, progress)
      _imageio().imwrite(path, render_frame(env, preset, width, height, overlay))
    else:
      with _video_writer(path, fps) as append:
        _record(env, policy, fps, progress, preset, width, height, overlay, append)
  return pathlib.Path(out)


def render_frame(env, camera='front', width=None, height=None, overlay=True):
  """Returns the current view of `env` through a camera preset, a uint8 (height, width, 3)
  array.

  Raises:
    InvalidParameterError: for an `env` that is not a cx4 environment, or a bad size.
    EnvironmentClosedError: for an environment whose physics was freed.
  """
  episodes.check_environment(env)
  overlay = validation.boolean('overlay', overlay)
  preset = cameras.get(camera)
  width, height = _size(preset, width, height)
  return _Recorder(env, preset, width, height, overlay).frame()


def overlay_text(env):
  """Returns the overlay's (state, distance, time) texts: the task's state ('' for a task
  without one), the object-to-goal distance and the simulated time."""
  state = env.task.state
  return ('' if state is None else str(state),
          f'to goal {env.physics.object_goal_distance():.3f} m',
          f't {env.physics.data.time:.2f} s')


def require_gl(physics):
  """Creates `physics`' rendering context, turning a GL failure into `errors.GLUnavailableError`."""
  try:
    physics.contexts  # pylint: disable=pointless-statement
  except GL_FAILURES as error:
    raise errors.GLUnavailableError(_gl.unavailable_message(
        _dm_control.render_backend(), f'{type(error).__name__}: {error}')) from None


class _Recorder:
  """Renders frames of one environment through one preset, reusing its camera."""

  def __init__(self, env, preset, width, height, overlay):
    require_gl(env.physics)
    _check_buffer(env.physics, width, height)
    self._env = env
    self._camera = cameras.make_camera(env.physics, preset, width, height)
    self._overlay = overlay

  def frame(self):
    """Returns the current view (a new array)."""
    overlays = []
    if self._overlay:
      state, distance, clock = overlay_text(self._env)
      if state:
        overlays.append(dm_mujoco.TextOverlay(title=state, position=STATE_POSITION))
      overlays.append(dm_mujoco.TextOverlay(title=distance, position=DISTANCE_POSITION))
      overlays.append(dm_mujoco.TextOverlay(title=clock, position=TIME_POSITION))
    return self._camera.render(overlays=overlays).copy()


def _record(env, policy, fps, progress, preset, width, height, overlay, sink):
  """Runs one episode, passing each frame due (see `render_episode`) to `sink`."""
  dt = env.control_timestep()
  frames, recorder = 0, None
  with _progress_bar(env, progress) as bar:
    for steps, _ in enumerate(episodes.steps(env, policy)):
      recorder = recorder or _Recorder(env, preset, width, height, overlay)
      if frames <= math.floor(steps * dt * fps + TIME_TOLERANCE):
        sink(recorder.frame())
        frames += 1
      bar.update(1 if steps else 0)


def _run_episode(env, policy, progress):
  """Runs one episode without rendering."""
  with _progress_bar(env, progress) as bar:
    for steps, _ in enumerate(episodes.steps(env, policy)):
      bar.update(1 if steps else 0)


@contextlib.contextmanager
def _progress_bar(env, progress):
  """Yields a tqdm bar over the episode's steps, shown if `progress`; an episode that ends
  before its time limit completes the bar."""
  limit = env.task.horizon / env.control_timestep()  # inf for a task without a time limit
  total = int(round(limit)) if math.isfinite(limit) else None
  with tqdm.tqdm(total=total, unit='step', desc='render', disable=not progress) as bar:
    yield bar
    bar.total = bar.n
    bar.refresh()


def _size(preset, width, height):
  """Returns (width, height) in pixels, each the preset's where None."""
  return (cameras.image_side('width', preset.width if width is None else width),
          cameras.image_side('height', preset.height if height is None else height))


def _check_can_render(physics, width, height, suffix):
  """Checks, before an episode runs, that GL works, the size fits and `suffix` can be written."""
  require_gl(physics)
  _check_buffer(physics, width, height)
  if suffix is not None:
    _imageio(needs_ffmpeg=suffix == '.mp4')


def _frame_rate(env, fps):
  """Returns `fps` if it is at most one frame per control step."""
  return validation.positive('fps', fps, 1.0 / env.control_timestep())


def _output_suffix(out, width, height):
  """Returns the lower-case suffix of `out` (None for None) if it is one that can be written."""
  if out is None:
    return None
  suffix = pathlib.Path(os.fsdecode(validation.path('out', out))).suffix.lower()
  allowed = VIDEO_SUFFIXES + IMAGE_SUFFIXES
  if suffix not in allowed:
    raise errors.InvalidParameterError(
        f'out must end in one of {", ".join(allowed)}, got {str(out)!r}')
  if suffix == '.mp4' and (width % MP4_BLOCK or height % MP4_BLOCK):
    raise errors.InvalidParameterError(
        f'an .mp4 needs an even width and height, got {width}x{height}')
  return suffix


def _check_buffer(physics, width, height):
  """Checks the image fits MuJoCo's offscreen buffer (visual/global offwidth, offheight)."""
  limit = physics.model.vis.global_
  if width > limit.offwidth or height > limit.offheight:
    raise errors.InvalidParameterError(
        f'image size {width}x{height} exceeds the model\'s offscreen buffer'
        f' {limit.offwidth}x{limit.offheight} (visual/global offwidth, offheight)')


def _imageio(needs_ffmpeg=False):
  """Returns `imageio.v2` (checking for imageio-ffmpeg too if `needs_ffmpeg`), or raises
  `errors.MissingExtraError`."""
  try:
    import imageio.v2 as imageio  # pylint: disable=import-outside-toplevel
    if needs_ffmpeg:
      import imageio_ffmpeg  # pylint: disable=import-outside-toplevel,unused-import
  except ImportError as missing:
    raise errors.MissingExtraError(
        f'writing images and videos needs the video extra ({missing.name or missing} is'
        f' missing): pip install cx4_suite[video]') from None
  return imageio


@contextlib.contextmanager
def _video_writer(path, fps):
  """Yields append(frame), writing a video to `path` at `fps` frames per second."""
  if pathlib.Path(path).suffix.lower() == '.gif':
    writer = _imageio().get_writer(path, mode='I', duration=1000.0 / fps, loop=0)
  else:
    writer = _imageio(needs_ffmpeg=True).get_writer(
        path, fps=fps, codec=MP4_CODEC, macro_block_size=MP4_BLOCK, ffmpeg_log_level='error')
  try:
    yield writer.append_data
  finally:
    writer.close()
