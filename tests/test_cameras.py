"""Camera presets: the shipped files, the format's checks, and the views they give."""

import json

import numpy as np
import pytest

from cx4_suite import cameras
from cx4_suite import errors
from cx4_suite import physics as physics_lib

MODEL_CAMERAS = ('front', 'side', 'top', 'perspective', 'gripper')
SIZE = {'width': 160, 'height': 120, 'fps': 25}
SAME_VIEW_TOLERANCE = 3.0  # mean absolute difference per channel, of 255


@pytest.fixture(scope='module')
def physics():
  physics = physics_lib.build_physics()
  physics.forward()
  return physics


def _write(folder, name, data):
  path = folder / f'{name}.json'
  path.write_text(json.dumps(data))
  return path


def test_every_model_camera_has_a_preset_of_its_name(physics):
  model_cameras = {physics.model.id2name(i, 'camera') for i in range(physics.model.ncam)}
  assert model_cameras == set(MODEL_CAMERAS)
  for name in MODEL_CAMERAS:
    preset = cameras.get(name)
    assert preset.camera == name and preset.free is None
    assert physics.model.id2name(cameras.camera_id(physics, preset), 'camera') == name


def test_every_shipped_preset_loads_and_fits_the_offscreen_buffer(physics):
  names = cameras.available()
  assert set(MODEL_CAMERAS) < set(names)
  for name in names:
    preset = cameras.get(name)
    assert preset.name == name
    assert preset.description
    assert (preset.camera is None) != (preset.free is None)
    assert preset.width <= physics.model.vis.global_.offwidth
    assert preset.height <= physics.model.vis.global_.offheight
    assert preset.fps <= 50


def test_unknown_preset_lists_the_available_ones():
  with pytest.raises(errors.UnknownNameError, match='nowhere') as raised:
    cameras.get('nowhere')
  for name in cameras.available():
    assert name in str(raised.value)


def test_preset_from_a_file_and_from_a_folder(tmp_path):
  free = {'lookat': [0.1, 0.2, 0.3], 'distance': 1.5, 'azimuth': 30, 'elevation': -45}
  path = _write(tmp_path, 'mine', dict(SIZE, free=free, description='a test view'))
  preset = cameras.get(str(path))
  assert preset == cameras.get('mine', directory=tmp_path)
  assert preset.name == 'mine'
  assert preset.free == cameras.FreeCamera((0.1, 0.2, 0.3), 1.5, 30.0, -45.0)
  assert (preset.width, preset.height, preset.fps) == (160, 120, 25.0)
  assert cameras.available(tmp_path) == ('mine',)


@pytest.mark.parametrize('data, message', [
    (dict(SIZE), 'exactly one of'),
    (dict(SIZE, camera='front', free={}), 'exactly one of'),
    (dict(SIZE, camera='front', zoom=2), "unknown key.*'zoom'"),
    ({'camera': 'front', 'width': 160, 'height': 120}, "lacks 'fps'"),
    (dict(SIZE, camera=''), 'camera name'),
    (dict(SIZE, camera=3), 'camera name'),
    (dict(SIZE, width=0, camera='front'), 'width must be a whole number'),
    (dict(SIZE, width=160.5, camera='front'), 'width must be a whole number'),
    (dict(SIZE, height=True, camera='front'), 'height must be a whole number'),
    (dict(SIZE, fps=0, camera='front'), 'fps'),
    (dict(SIZE, free={'lookat': [0, 0], 'distance': 1, 'azimuth': 0, 'elevation': 0}),
     'lookat must be 3 finite real numbers'),
    (dict(SIZE, free={'lookat': [0, 0, 0], 'distance': -1, 'azimuth': 0, 'elevation': 0}),
     'distance'),
    (dict(SIZE, free={'lookat': [0, 0, 0], 'distance': 1, 'azimuth': 0, 'elevation': 95}),
     'elevation'),
    (dict(SIZE, free={'lookat': [0, 0, 0], 'distance': 1, 'azimuth': 0}), "lacks 'elevation'"),
    ([1, 2], 'must be a JSON object'),
])
def test_format_breaches_name_the_file_and_the_problem(tmp_path, data, message):
  path = _write(tmp_path, 'bad', data)
  with pytest.raises(errors.InvalidParameterError, match=message) as raised:
    cameras.get(str(path))
  assert 'bad.json' in str(raised.value)


def test_invalid_json_names_the_file(tmp_path):
  path = tmp_path / 'broken.json'
  path.write_text('{"camera": "front",')
  with pytest.raises(errors.InvalidParameterError, match='broken.json.*not valid JSON'):
    cameras.get(str(path))


def test_preset_naming_a_camera_the_model_lacks_lists_the_model_cameras(physics):
  preset = cameras.parse('ghost', dict(SIZE, camera='ghost_camera'))
  with pytest.raises(errors.UnknownNameError, match='ghost_camera.*front, side, top'):
    cameras.camera_id(physics, preset)


def test_make_camera_poses_a_free_camera_as_the_preset_says(physics):
  preset = cameras.get('free_perspective')
  pose = cameras.make_camera(physics, preset, 64, 48).get_pose()
  np.testing.assert_allclose(pose.lookat, preset.free.lookat)
  assert (pose.distance, pose.azimuth, pose.elevation) == (
      preset.free.distance, preset.free.azimuth, preset.free.elevation)


@pytest.mark.parametrize('name', ['front', 'side', 'top', 'perspective'])
def test_free_camera_of_a_world_camera_shows_the_same_view(physics, name):
  preset = cameras.get(name)
  free = cameras.free_camera(physics, preset)
  fixed_image = cameras.make_camera(physics, preset, 160, 120).render().astype(float)
  as_free = cameras.parse(name, dict(SIZE, free=dataclass_dict(free)))
  free_image = cameras.make_camera(physics, as_free, 160, 120).render().astype(float)
  assert np.abs(fixed_image - free_image).mean() < SAME_VIEW_TOLERANCE
  # A different view is far from it, so the tolerance means something.
  other = cameras.parse(name, dict(SIZE, free=dict(dataclass_dict(free),
                                                   azimuth=free.azimuth + 40)))
  other_image = cameras.make_camera(physics, other, 160, 120).render().astype(float)
  assert np.abs(fixed_image - other_image).mean() > 3 * SAME_VIEW_TOLERANCE


def dataclass_dict(free):
  return {'lookat': list(free.lookat), 'distance': free.distance, 'azimuth': free.azimuth,
          'elevation': free.elevation}
