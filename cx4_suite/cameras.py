"""Camera presets: named views of the scene, loaded from JSON files.

A preset is one file `<name>.json` in the package's `viewer_configs` folder
(format in viewer_configs/README.md). It names either one of the model's
cameras or a free camera (a point looked at, a distance and two angles), and
the image size and frame rate to record with. Offscreen rendering
(`cx4_suite.render`) and the interactive viewer (`cx4_suite.viewer`) both
read them:

    preset = cameras.get('front')
    camera = cameras.make_camera(physics, preset)   # a dm_control Camera
    image = camera.render()
"""

import dataclasses
import json
import math
import pathlib
from typing import Optional

import mujoco
import numpy as np
from dm_control import mujoco as dm_mujoco

from cx4_suite import errors
from cx4_suite import model
from cx4_suite import validation

PRESET_FOLDER = 'viewer_configs'
PRESET_SUFFIX = '.json'
REQUIRED_KEYS = ('width', 'height', 'fps')
OPTIONAL_KEYS = ('description', 'camera', 'free')
FREE_KEYS = ('lookat', 'distance', 'azimuth', 'elevation')
MAX_IMAGE_SIDE = 8192  # pixels
MAX_FPS = 1000.0  # frames/s
MAX_DISTANCE = 100.0  # m, free camera to the point it looks at
ELEVATION_LIMIT = 90.0  # degrees either side of the horizon


@dataclasses.dataclass(frozen=True)
class FreeCamera:
  """A camera orbiting `lookat` (m) at `distance` (m), `azimuth` and `elevation` in degrees."""
  lookat: tuple
  distance: float
  azimuth: float
  elevation: float


@dataclasses.dataclass(frozen=True)
class Preset:
  """A named view: a model camera (`camera`) or a free one (`free`), image size (pixels) and fps."""
  name: str
  width: int
  height: int
  fps: float
  camera: Optional[str] = None
  free: Optional[FreeCamera] = None
  description: str = ''


def preset_dir():
  """Returns the folder of the presets shipped with the package."""
  return model.data_dir(PRESET_FOLDER)


def available(directory=None):
  """Returns the names of the presets in `directory` (default: the shipped ones), sorted."""
  folder = pathlib.Path(directory) if directory is not None else preset_dir()
  return tuple(sorted(path.stem for path in folder.glob('*' + PRESET_SUFFIX)))


def get(camera, directory=None):
  """Returns the `Preset` for `camera`: a preset's name, a path to a preset file, or a `Preset`.

  Raises:
    UnknownNameError: for a name that is not a preset; the message lists them.
    InvalidParameterError: for a preset file that breaks the format.
  """
  if isinstance(camera, Preset):
    return camera
  if not isinstance(camera, (str, pathlib.Path)):
    raise errors.InvalidParameterError(
        f'camera must be a preset name, a {PRESET_SUFFIX} file or a Preset, got {camera!r}')
  if str(camera).endswith(PRESET_SUFFIX):
    return load_file(camera)
  folder = pathlib.Path(directory) if directory is not None else preset_dir()
  path = folder / (camera + PRESET_SUFFIX)
  if not path.is_file():
    raise errors.UnknownNameError(
        f'camera preset {camera!r} does not exist; available: {", ".join(available(folder))}')
  return load_file(path)


def load_file(path):
  """Returns the `Preset` stored in the JSON file `path`, named after the file.

  Raises:
    InvalidParameterError: for a missing file, invalid JSON or a breach of the format.
  """
  path = pathlib.Path(path)
  try:
    data = json.loads(path.read_text(encoding='utf-8'))
  except OSError as error:
    raise errors.InvalidParameterError(
        f'cannot read camera preset {str(path)!r}: {error}') from None
  except json.JSONDecodeError as error:
    raise errors.InvalidParameterError(
        f'camera preset {str(path)!r} is not valid JSON: {error}') from None
  return parse(path.stem, data, source=str(path))


def parse(name, data, source=None):
  """Returns the `Preset` called `name` described by the dict `data` (the JSON format).

  Raises:
    InvalidParameterError: for a missing or unknown key, both or neither of
      `camera` and `free`, or a value out of range; the message names `source`.
  """
  where = f'camera preset {source or name!r}'
  if not isinstance(data, dict):
    raise errors.InvalidParameterError(f'{where} must be a JSON object, got {data!r}')
  _check_keys(where, data, REQUIRED_KEYS, OPTIONAL_KEYS)
  if ('camera' in data) == ('free' in data):
    raise errors.InvalidParameterError(
        f'{where} must give exactly one of "camera" (a model camera name) and "free"'
        f' (a free camera), got {"both" if "camera" in data else "neither"}')
  camera = data.get('camera')
  if camera is not None and (not isinstance(camera, str) or not camera):
    raise errors.InvalidParameterError(f'{where}: "camera" must be a camera name, got {camera!r}')
  description = data.get('description', '')
  if not isinstance(description, str):
    raise errors.InvalidParameterError(
        f'{where}: "description" must be a string, got {description!r}')
  return Preset(
      name=name,
      width=image_side(f'{where}: width', data['width']),
      height=image_side(f'{where}: height', data['height']),
      fps=validation.positive(f'{where}: fps', data['fps'], MAX_FPS),
      camera=camera,
      free=_parse_free(where, data['free']) if 'free' in data else None,
      description=description)


def image_side(name, value):
  """Returns `value` if it is a whole number of pixels in [1, MAX_IMAGE_SIDE]."""
  if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not (
      1 <= value <= MAX_IMAGE_SIDE):
    raise errors.InvalidParameterError(
        f'{name} must be a whole number of pixels in [1, {MAX_IMAGE_SIDE}], got {value!r}')
  return int(value)


def _check_keys(where, data, required, optional):
  missing = [key for key in required if key not in data]
  unknown = sorted(set(data) - set(required) - set(optional))
  if missing or unknown:
    problem = (f'lacks {", ".join(map(repr, missing))}' if missing
               else f'has unknown key(s) {", ".join(map(repr, unknown))}')
    raise errors.InvalidParameterError(
        f'{where} {problem}; keys: {", ".join(required)} (required), {", ".join(optional)}')


def _parse_free(where, data):
  if not isinstance(data, dict):
    raise errors.InvalidParameterError(f'{where}: "free" must be a JSON object, got {data!r}')
  _check_keys(f'{where}: "free"', data, FREE_KEYS, ())
  return FreeCamera(
      lookat=tuple(validation.vector(f'{where}: free.lookat', data['lookat'], 3)),
      distance=validation.positive(f'{where}: free.distance', data['distance'], MAX_DISTANCE),
      azimuth=validation.number_in_range(f'{where}: free.azimuth', data['azimuth'], None, None),
      elevation=validation.number_in_range(
          f'{where}: free.elevation', data['elevation'], -ELEVATION_LIMIT, ELEVATION_LIMIT,
          low_inclusive=True))


def camera_id(physics, preset):
  """Returns the model camera id of `preset`, or -1 (the free camera) for a free preset.

  Raises:
    UnknownNameError: if the model has no camera of the preset's name; the message lists them.
  """
  if preset.camera is None:
    return -1
  index = mujoco.mj_name2id(physics.model.ptr, mujoco.mjtObj.mjOBJ_CAMERA, preset.camera)
  if index < 0:
    names = [physics.model.id2name(i, 'camera') for i in range(physics.model.ncam)]
    raise errors.UnknownNameError(
        f'camera preset {preset.name!r} names camera {preset.camera!r}, which the model lacks;'
        f' model cameras: {", ".join(names)}')
  return index


def make_camera(physics, preset, width=None, height=None):
  """Returns a dm_control `Camera` showing `preset`'s view, `width` x `height` pixels
  (default: the preset's size)."""
  width = preset.width if width is None else width
  height = preset.height if height is None else height
  if preset.free is None:
    return dm_mujoco.Camera(physics, height=height, width=width,
                            camera_id=camera_id(physics, preset))
  camera = dm_mujoco.MovableCamera(physics, height=height, width=width)
  free = preset.free
  camera.set_pose(np.array(free.lookat), free.distance, free.azimuth, free.elevation)
  return camera


def free_camera(physics, preset):
  """Returns the `FreeCamera` that shows the same view as `preset` in the physics' current state.

  A model camera becomes a free camera at its own position, looking along its
  axis at the point nearest to the scene's centre (`stat.center`). A free
  camera keeps its image x axis horizontal, so a model camera that is rolled
  about its axis, or has another field of view than the model's free camera
  (visual/global fovy), gives a somewhat different image.
  """
  if preset.free is not None:
    return preset.free
  index = camera_id(physics, preset)
  position = physics.data.cam_xpos[index]
  axes = physics.data.cam_xmat[index].reshape(3, 3)
  right, forward = axes[:, 0], -axes[:, 2]
  distance = max(float(np.dot(physics.model.stat.center - position, forward)),
                 physics.model.vis.map.znear * physics.model.stat.extent)
  # A free camera's image x axis is (sin azimuth, -cos azimuth, 0); unlike the
  # view direction, it fixes the azimuth of a camera looking straight down too.
  return FreeCamera(
      lookat=tuple(position + distance * forward),
      distance=distance,
      azimuth=math.degrees(math.atan2(right[0], -right[1])),
      elevation=math.degrees(math.asin(np.clip(forward[2], -1.0, 1.0))))
