"""Rendering, videos and the viewer: frames show the scene, files hold what was asked.

These tests render (Mesa's software EGL is enough) and must not be skipped.
"""

import os
import subprocess
import sys

import imageio.v2 as imageio
import numpy as np
import pytest

from cx4_suite import _gl
from cx4_suite import errors
from cx4_suite import render
from cx4_suite import suite
from cx4_suite import viewer
import conftest  # pylint: disable=wrong-import-order

WIDTH, HEIGHT = 160, 120  # pixels, small to keep the tests fast
BLANK_STD = 10.0  # pixel standard deviation (of 255) below which a frame counts as blank
PRESET_DIFFERENCE = 10.0  # per-channel mean or std difference between two views
SHORT = 0.4  # s: 20 control steps of the hold task
SHORT_FRAMES_AT_25_FPS = 11  # frames at t = 0, 0.04, ..., 0.4 s
# A 4 cm cube for pixel tests: at 160 x 120 the default 1.5 cm cube covers a few pixels.
BIG_OBJECT = {'object_half': 0.02, 'finger_travel': 0.03}
MIN_OBJECT_PIXELS = 10
MIN_OBJECT_SHIFT = 10.0  # pixels between the object's first and last centroid


def _pick_place(**kwargs):
  return suite.load('cx4', 'pick_place', task_kwargs=kwargs)


def _short(time_limit=SHORT):
  """A short episode: the hold task, driven by `_hold`."""
  return suite.load('cx4', 'hold', task_kwargs={'time_limit': time_limit})


def _hold(time_step):
  del time_step
  return conftest.HOME_ACTION


def _object_mask(frame):
  """Pixels of the object's blue (rgba 0.15 0.45 0.85) under the scene's lights."""
  r, g, b = (frame[..., i].astype(int) for i in range(3))
  return (b - r > 70) & (g - r > 30) & (b > 110)


def _centroid(mask):
  rows, columns = np.nonzero(mask)
  return np.array([rows.mean(), columns.mean()])


def _stats(frame):
  pixels = frame.reshape(-1, 3).astype(float)
  return np.concatenate([pixels.mean(axis=0), pixels.std(axis=0)])


def test_the_renderer_is_available():
  env = suite.load('cx4', 'hold')
  env.reset()
  render.require_gl(env.physics)


def test_a_frame_shows_the_scene():
  env = _pick_place()
  env.reset()
  frame = render.render_frame(env, 'front', WIDTH, HEIGHT, overlay=False)
  assert frame.shape == (HEIGHT, WIDTH, 3) and frame.dtype == np.uint8
  assert frame.std() > BLANK_STD


def test_two_presets_give_different_pictures():
  env = _pick_place()
  env.reset()
  side = render.render_frame(env, 'side', WIDTH, HEIGHT, overlay=False)
  top = render.render_frame(env, 'top', WIDTH, HEIGHT, overlay=False)
  assert np.abs(_stats(side) - _stats(top)).max() > PRESET_DIFFERENCE


def test_the_object_moves_between_the_first_and_the_last_frame():
  env = _pick_place(**BIG_OBJECT)
  frames = render.render_episode(env, 'side', width=WIDTH, height=HEIGHT, fps=0.5,
                                 overlay=False)
  assert env.task.success(env.physics)
  first, last = _object_mask(frames[0]), _object_mask(frames[-1])
  assert first.sum() >= MIN_OBJECT_PIXELS and last.sum() >= MIN_OBJECT_PIXELS
  assert np.linalg.norm(_centroid(first) - _centroid(last)) > MIN_OBJECT_SHIFT


@pytest.mark.slow
def test_frames_follow_the_frame_rate():
  env = _short()
  frames = render.render_episode(env, 'front', width=WIDTH, height=HEIGHT, fps=25, policy=_hold)
  assert frames.shape == (SHORT_FRAMES_AT_25_FPS, HEIGHT, WIDTH, 3)
  every_step = render.render_episode(env, 'front', width=WIDTH, height=HEIGHT, fps=50,
                                     policy=_hold)
  assert len(every_step) == 21
  assert len(render.render_episode(env, 'front', width=WIDTH, height=HEIGHT, fps=3,
                                   policy=_hold)) == 2


def test_frame_size_and_rate_default_to_the_preset():
  env = _short(0.2)
  frames = render.render_episode(env, 'gripper', overlay=False, policy=_hold)
  assert frames.shape == (6, 360, 640, 3)  # 25 frames/s over 0.2 s


def test_mp4_has_the_expected_frame_count_and_size(tmp_path):
  env = _short()
  path = render.render_episode(env, 'front', out=tmp_path / 'episode.mp4', width=WIDTH,
                               height=HEIGHT, fps=25, policy=_hold)
  reader = imageio.get_reader(path)
  try:
    assert reader.count_frames() == SHORT_FRAMES_AT_25_FPS
    assert reader.get_meta_data()['size'] == (WIDTH, HEIGHT)
    assert reader.get_meta_data()['fps'] == 25
    assert reader.get_data(0).std() > BLANK_STD
  finally:
    reader.close()


@pytest.mark.slow
def test_gif_and_png_are_written(tmp_path):
  env = _short()
  gif = render.render_episode(env, 'side', out=tmp_path / 'episode.gif', width=WIDTH,
                              height=HEIGHT, fps=25, policy=_hold)
  frames = imageio.mimread(gif)
  assert len(frames) == SHORT_FRAMES_AT_25_FPS
  assert frames[0].shape[:2] == (HEIGHT, WIDTH)
  png = render.render_episode(env, 'side', out=tmp_path / 'last.png', width=WIDTH, height=HEIGHT,
                              policy=_hold)
  image = imageio.imread(png)
  assert image.shape == (HEIGHT, WIDTH, 3) and image.std() > BLANK_STD
  # The .png is the episode's last frame.
  np.testing.assert_array_equal(image, render.render_frame(env, 'side', WIDTH, HEIGHT))


def test_overlay_names_the_state_and_the_distance():
  env = _pick_place()
  env.reset()
  env.step(np.zeros(0))
  state, distance, clock = render.overlay_text(env)
  assert state == env.task.state == 'APPROACH'
  assert distance == f'to goal {env.physics.object_goal_distance():.3f} m'
  assert clock == 't 0.02 s'
  plain = render.render_frame(env, 'front', 320, 240, overlay=False).astype(int)
  marked = render.render_frame(env, 'front', 320, 240, overlay=True).astype(int)
  changed = np.any(plain != marked, axis=2)
  assert changed[:40, :100].mean() > 0.1  # the state, top left
  assert not changed[60:180].any()  # the middle of the picture is untouched


def test_a_task_without_a_state_renders_without_one():
  env = _short(0.1)
  assert render.overlay_text(env)[0] == ''
  frames = render.render_episode(env, 'side', width=WIDTH, height=HEIGHT, fps=25, policy=_hold)
  assert len(frames) == 3


def test_an_agent_policy_drives_the_episode():
  env = suite.load('cx4', 'hold', task_kwargs={'time_limit': 0.1})
  calls = []

  def policy(time_step):
    calls.append(time_step)
    return np.zeros(env.action_spec().shape)
  render.render_episode(env, 'side', width=WIDTH, height=HEIGHT, policy=policy)
  assert len(calls) == 5


@pytest.mark.parametrize('kwargs, error, message', [
    ({'camera': 'nowhere'}, errors.UnknownNameError, 'nowhere.*available: .*front'),
    ({'out': 'episode.avi'}, errors.InvalidParameterError, r'\.mp4, \.gif, \.png.*episode\.avi'),
    ({'out': 'episode.mp4', 'width': 161}, errors.InvalidParameterError, 'even width.*161x120'),
    ({'fps': 60}, errors.InvalidParameterError, 'fps.*60'),
    ({'width': 0}, errors.InvalidParameterError, 'width.*0'),
    ({'width': 2000}, errors.InvalidParameterError, '2000x120 exceeds.*1280x720'),
])
def test_bad_arguments_are_named(kwargs, error, message):
  env = _short()
  arguments = dict({'width': WIDTH, 'height': HEIGHT, 'policy': _hold}, **kwargs)
  with pytest.raises(error, match=message):
    render.render_episode(env, **arguments)


@pytest.mark.parametrize('missing, out', [
    (('imageio', 'imageio.v2'), 'episode.gif'),
    (('imageio_ffmpeg',), 'episode.mp4'),
])
def test_writing_without_the_video_extra_names_it_before_the_episode(monkeypatch, tmp_path,
                                                                     missing, out):
  for module in missing:
    monkeypatch.setitem(sys.modules, module, None)
  env = _short()
  steps = []
  with pytest.raises(errors.MissingExtraError, match=rf'{missing[0]}.*pip install cx4_suite\[video\]'):
    render.render_episode(env, out=tmp_path / out, width=WIDTH, height=HEIGHT,
                          policy=lambda time_step: steps.append(1) or conftest.HOME_ACTION)
  assert not steps and not (tmp_path / out).exists()


def test_without_a_working_gl_one_error_names_the_packages():
  script = ('from cx4_suite import errors, render, suite\n'
            'env = suite.load("cx4", "hold")\n'
            'env.reset()\n'
            'try:\n'
            '  render.render_frame(env)\n'
            'except errors.GLUnavailableError as error:\n'
            '  print("ERROR", error)\n')
  environ = dict(os.environ, MUJOCO_GL='disabled')
  result = subprocess.run([sys.executable, '-c', script], env=environ, capture_output=True,
                          text=True, timeout=120, check=True)
  assert result.stdout.startswith('ERROR cannot render')
  for package in _gl.EGL_PACKAGES + ("MUJOCO_GL='disabled'",):
    assert package in result.stdout


def test_backend_choice_on_a_headless_linux_machine(monkeypatch):
  env = suite.load('cx4', 'hold')
  env.reset()
  before = render.render_frame(env, 'side', WIDTH, HEIGHT)
  assert _gl.choose_backend({}, 'linux') == 'egl'  # Mesa's EGL works here
  # Probing EGL again leaves the display dm_control renders with working.
  np.testing.assert_array_equal(render.render_frame(env, 'side', WIDTH, HEIGHT), before)
  monkeypatch.setattr(_gl, 'egl_works', lambda device_id=None: False)
  monkeypatch.setattr(_gl, 'osmesa_found', lambda: True)
  assert _gl.choose_backend({}, 'linux') == 'osmesa'
  monkeypatch.setattr(_gl, 'osmesa_found', lambda: False)
  environ = {}
  assert _gl.choose_backend(environ, 'linux') == 'disabled'
  assert environ == {'MUJOCO_GL': 'disabled'}


def test_backend_choice_leaves_users_and_displays_alone():
  user = {'MUJOCO_GL': 'osmesa'}
  assert _gl.choose_backend(user, 'linux') == 'osmesa' and user == {'MUJOCO_GL': 'osmesa'}
  desktop = {'DISPLAY': ':0'}
  assert _gl.choose_backend(desktop, 'linux') is None and 'MUJOCO_GL' not in desktop
  assert _gl.choose_backend({}, 'darwin') is None
  assert _gl.headless_backend({'PYOPENGL_PLATFORM': 'osmesa'}) in ('osmesa', None)


def test_viewer_without_a_display_says_it_needs_one(monkeypatch):
  monkeypatch.delenv('DISPLAY', raising=False)
  monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
  with pytest.raises(errors.DisplayUnavailableError, match='needs a display'):
    viewer.view('pick_place')


def test_viewer_with_egl_rendering_says_it_needs_glfw(monkeypatch):
  monkeypatch.setenv('DISPLAY', ':99')
  with pytest.raises(errors.DisplayUnavailableError, match='MUJOCO_GL=glfw'):
    viewer.check_display()


def test_viewer_starts_from_a_preset_view():
  env = viewer.load_environment('pick_place', preset=render.cameras.get('free_perspective'))
  free = render.cameras.get('free_perspective').free
  np.testing.assert_allclose(env.physics.model.stat.center, free.lookat)
  assert env.physics.model.stat.extent * viewer.VIEWER_ZOOM == pytest.approx(free.distance)
  assert env.physics.model.vis.global_.azimuth == pytest.approx(free.azimuth)
  assert env.physics.model.vis.global_.elevation == pytest.approx(free.elevation)
  with pytest.raises(errors.InvalidParameterError, match="'gripper' rides on body 'gripper_mount'"):
    viewer.load_environment('pick_place', preset=render.cameras.get('gripper'))

