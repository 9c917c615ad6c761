"""The obstacle checks' geometry at its edges, on plain numbers: the swept cylinder just
touching a box and just clear of it on every side, the sample points of a motion, the
randomised region's margin, and the gripper's bounding cylinder at the start pose."""

import math

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import model
from cx4_suite import physics as physics_lib
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.plans import geometry
from cx4_suite.tasks import obstacles

# A box about the origin and a cylinder about a point: binary fractions, so that "touching"
# is exact. The box reaches 0.125 m each way, the cylinder 0.25 m below its point, 0.125 m
# above it and 0.0625 m around it.
CENTRE = np.array([0.0, 0.0, 0.0])
EXTENT = np.array([0.125, 0.125, 0.125])
CYLINDER = (0.0625, -0.25, 0.125)
TINY = 1e-9  # m
near_box = obstacles._near  # pylint: disable=protected-access
samples = obstacles._samples  # pylint: disable=protected-access


def _near(point):
  return near_box(np.array(point, float), CYLINDER, CENTRE, EXTENT)


@pytest.mark.parametrize('point, near', [
    ((0.0, 0.0, 0.0), True),  # inside the box
    ((0.0, 0.0, 0.375), True),  # its bottom, 0.25 m below, touches the box's top
    ((0.0, 0.0, 0.375 + TINY), False),
    ((0.0, 0.0, -0.25), True),  # its top, 0.125 m above, touches the box's bottom
    ((0.0, 0.0, -0.25 - TINY), False),
])
def test_the_swept_cylinder_reaches_a_box_above_or_below_just_where_they_touch(point, near):
  assert _near(point) is near


@pytest.mark.parametrize('axis', [0, 1])
@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_the_swept_cylinder_reaches_a_box_beside_it_just_where_they_touch(axis, sign):
  touching = np.zeros(3)
  touching[axis] = sign * (0.125 + 0.0625)
  assert _near(touching)
  clear = touching.copy()
  clear[axis] += sign * TINY
  assert not _near(clear)
  # its side passing the box's edge at a height the box spans
  assert _near(touching + [0.0, 0.0, 0.1])


def test_the_swept_cylinder_is_round_by_a_boxs_corner():
  """Off a corner, what counts is the distance to the corner: 0.04 m along each axis is
  0.0566 m away (reached, radius 0.0625), 0.045 m each is 0.0636 m (clear) though each
  alone is inside the radius."""
  assert _near((0.125 + 0.04, 0.125 + 0.04, 0.0))
  assert _near((-0.125 - 0.04, 0.125 + 0.04, 0.0))
  assert not _near((0.125 + 0.045, 0.125 + 0.045, 0.0))
  assert not _near((0.125 + 0.045, -0.125 - 0.045, 0.0))
  assert _near((0.125 + 0.0625, 0.05, 0.0))  # beside a face, level with it: just touching


def test_a_box_of_unequal_sides_is_reached_by_each_sides_own_half():
  """A box 0.125 m each way in x, 0.25 m in y: the cylinder (radius 0.0625) touches it at
  0.1875 m in x and 0.3125 m in y."""
  extent = np.array([0.125, 0.25, 0.125])
  for axis, reach in ((0, 0.1875), (1, 0.3125)):
    point = np.zeros(3)
    point[axis] = reach
    assert near_box(point, CYLINDER, CENTRE, extent)
    point[axis] += TINY
    assert not near_box(point, CYLINDER, CENTRE, extent)


def test_a_box_off_the_origin_is_measured_from_its_own_centre():
  centre = np.array([1.0, -2.0, 0.5])
  assert near_box(centre + [0.1875, 0.0, 0.0], CYLINDER, centre, EXTENT)
  assert not near_box(centre + [0.1875 + TINY, 0.0, 0.0], CYLINDER, centre, EXTENT)
  assert near_box(centre + [0.0, 0.0, 0.375], CYLINDER, centre, EXTENT)
  assert not near_box(centre + [0.0, 0.0, 0.375 + TINY], CYLINDER, centre, EXTENT)


def test_a_motion_is_swept_at_points_at_most_five_millimetres_apart_ends_included():
  assert obstacles.SAMPLE_SPACING == 0.005  # m
  points = list(samples([0.0, 0.0, 0.1], [0.012, 0.0, 0.1]))
  np.testing.assert_allclose(points, [[0.0, 0.0, 0.1], [0.004, 0.0, 0.1], [0.008, 0.0, 0.1],
                                      [0.012, 0.0, 0.1]], atol=1e-15)
  points = list(samples([0.0, 0.0, 0.0], [0.0, 0.03, 0.04]))  # 5 cm, 10 steps
  assert len(points) == 11
  np.testing.assert_allclose(np.diff(points, axis=0), [[0.0, 0.003, 0.004]] * 10, atol=1e-15)
  same = list(samples([0.1, 0.2, 0.3], [0.1, 0.2, 0.3]))
  np.testing.assert_array_equal(same, [[0.1, 0.2, 0.3]] * 2)


class _Stand:
  """Answers the object's half-size, as a physics does."""

  def __init__(self, half):
    self._half = half

  def object_half_size(self):
    return self._half


@pytest.fixture(name='one_box')
def one_box_fixture(monkeypatch):
  """The region check sees one 2 x 4 cm box centred at (0.3, -0.1)."""
  box = ('stone', np.array([0.3, -0.1, 0.01]), np.array([0.01, 0.02, 0.01]))
  monkeypatch.setattr(obstacles, 'boxes', lambda physics: [box])


# The margin about the box: the object's half-diagonal (0.01 * sqrt(2)) and the clearance.
MARGIN = 0.01 * math.sqrt(2.0) + 0.005


@pytest.mark.parametrize('offset, refused', [
    ((0.01 + MARGIN - 1e-6, 0.0), True), ((0.01 + MARGIN + 1e-6, 0.0), False),
    ((-0.01 - MARGIN + 1e-6, 0.0), True), ((-0.01 - MARGIN - 1e-6, 0.0), False),
    ((0.0, 0.02 + MARGIN - 1e-6), True), ((0.0, 0.02 + MARGIN + 1e-6), False),
    ((0.0, -0.02 - MARGIN + 1e-6), True), ((0.0, -0.02 - MARGIN - 1e-6), False),
    ((0.01 + MARGIN - 1e-6, 0.02 + MARGIN - 1e-6), True),  # a square margin: corners too
    ((0.01 + MARGIN - 1e-6, 0.02 + MARGIN + 1e-6), False),
])
def test_the_region_keeps_an_objects_half_diagonal_and_five_mm_from_a_box(one_box, offset,
                                                                          refused):
  del one_box
  point = (0.3 + offset[0], -0.1 + offset[1])
  if not refused:
    obstacles.check_region(_Stand(0.01), [(0.0, 0.0), point])
    return
  with pytest.raises(errors.InvalidParameterError) as error:
    obstacles.check_region(_Stand(0.01), [(0.0, 0.0), point, (0.3, -0.1)])
  assert str(error.value) == (
      "obstacle 'stone' stands in the region randomised scenes draw the object and the goal"
      f' from ({model.workspace_text()}, near ({point[0]:.3f}, {point[1]:.3f}) m): move it out'
      ' of it, or give the scene fixed places (randomize=False)')
  assert error.value.parameter == 'scene' and error.value.value == 'stone'


@pytest.mark.parametrize('axis', [0, 1])
def test_the_region_refuses_a_point_exactly_at_the_margin(monkeypatch, axis):
  """A box at the origin: a point exactly its half-side, the half-diagonal and 5 mm off
  (the same sums the check makes) is refused."""
  box = ('stone', np.array([0.0, 0.0, 0.01]), np.array([0.01, 0.02, 0.01]))
  monkeypatch.setattr(obstacles, 'boxes', lambda physics: [box])
  point = [0.0, 0.0]
  point[axis] = box[2][axis] + 0.01 * math.sqrt(2.0) + 0.005
  with pytest.raises(errors.InvalidParameterError, match="^obstacle 'stone' stands in"):
    obstacles.check_region(_Stand(0.01), [tuple(point)])
  point[axis] = math.nextafter(point[axis], 1.0)
  obstacles.check_region(_Stand(0.01), [tuple(point)])


@pytest.fixture(name='start', scope='module')
def start_fixture():
  env = suite.load('cx4', 'pick_place')
  env.reset()
  return env.physics


def test_the_gripper_is_bounded_by_an_upright_cylinder_about_the_tool_point(start):
  """At the start pose every corner of every gripper geom's box lies inside the cylinder
  less the clearance, and some corner on each of its three bounds."""
  radius, low, high = obstacles.gripper_extent(start)
  raw_model, raw_data = start.model.ptr, start.data.ptr
  tool = start.end_effector_position()
  gripper = start.gripper_body_id
  corners, names = [], []
  for geom in range(raw_model.ngeom):
    body = raw_model.geom_bodyid[geom]
    while body > 0 and body != gripper:
      body = raw_model.body_parentid[body]
    if body != gripper:
      continue
    names.append(start.model.id2name(geom, 'geom'))
    centre, half = raw_model.geom_aabb[geom][:3], raw_model.geom_aabb[geom][3:]
    rotation = raw_data.geom_xmat[geom].reshape(3, 3)
    for sx in (-1, 1):
      for sy in (-1, 1):
        for sz in (-1, 1):
          corners.append(raw_data.geom_xpos[geom]
                         + rotation @ (centre + half * [sx, sy, sz]) - tool)
  corners = np.array(corners)
  assert names == ['palm_geom', 'left_finger_geom', 'right_finger_geom']
  around = np.hypot(corners[:, 0], corners[:, 1])
  assert around.max() == pytest.approx(radius - 0.005, abs=1e-12)
  assert corners[:, 2].min() == pytest.approx(low + 0.005, abs=1e-12)
  assert corners[:, 2].max() == pytest.approx(high - 0.005, abs=1e-12)
  # The gripper hangs from the flange above the tool point and its fingers reach below it.
  assert low < -0.005 < 0.005 < high and 0.05 < radius < 0.1


def test_an_obstacle_overlapping_the_start_is_refused_by_how_far():
  """MuJoCo's geom distance of an overlap is negative: the message gives it in mm."""
  block = composers.add_obstacle('blk', half_size=(0.02,) * 3, pos=(0.18, 0.30, 0.03))
  with pytest.raises(errors.InvalidParameterError) as error:
    suite.load('cx4', 'pick_place', task_kwargs={'scene': [block]})
  # The cube's 15 mm top at 0.30: a box from 10 mm to 50 mm up overlaps it by 5 mm.
  assert str(error.value) == ("obstacle 'blk' overlaps object_geom by 5.0 mm where the task"
                              ' starts: move it clear of the arm, the pedestal and the object')
  assert error.value.parameter == 'scene' and error.value.value == 'blk'


def test_under_a_stack_the_lower_cube_is_checked_as_well_as_the_arm_and_the_object():
  """A box 2.5 mm into the stack's lower cube, and one 5 mm into the top cube: each named."""
  x, y = model.GOAL_XY
  beside_base = composers.add_obstacle('blk', half_size=(0.01,) * 3, pos=(x + 0.02, y, 0.01))
  with pytest.raises(errors.InvalidParameterError) as error:
    suite.load('cx4', 'stack', task_kwargs={'scene': [beside_base]})
  assert str(error.value) == ("obstacle 'blk' overlaps base_cube_geom by 2.5 mm where the"
                              ' task starts: move it clear of the arm, the pedestal and the'
                              ' object')
  beside_top = composers.add_obstacle('blk', half_size=(0.01,) * 3, pos=(0.1925, 0.3, 0.0075))
  with pytest.raises(errors.InvalidParameterError) as error:
    suite.load('cx4', 'stack', task_kwargs={'scene': [beside_top]})
  assert str(error.value).startswith("obstacle 'blk' overlaps object_geom by 5.0 mm")


def test_a_stack_loads_with_an_obstacle_clear_of_it_resting_on_the_floor():
  """Touching the floor is no overlap, and an obstacle is never measured against itself."""
  block = composers.add_obstacle('blk', half_size=(0.01,) * 3, pos=(0.0, -0.3, 0.01))
  env = suite.load('cx4', 'stack', task_kwargs={'scene': [block]})
  assert [env.physics.model.id2name(g, 'geom') for g in env.physics.obstacle_geom_ids] == [
      'blk']


def test_an_obstacle_touching_at_the_start_is_no_overlap(monkeypatch):
  """An overlap is a negative distance: 0 is touching, accepted; the overlap's depth is told
  to the tenth of a millimetre."""
  block = composers.add_obstacle('blk', half_size=(0.02,) * 3, pos=(0.5, 0.5, 0.02))
  physics = physics_lib.build_physics([block])
  monkeypatch.setattr(obstacles.mujoco, 'mj_geomDistance', lambda *arguments: 0.0)
  obstacles.check_start(physics)
  monkeypatch.setattr(obstacles.mujoco, 'mj_geomDistance', lambda *arguments: -0.1)
  with pytest.raises(errors.InvalidParameterError, match=' by 100.0 mm where'):
    obstacles.check_start(physics)


# The plan's sweep, on a stand-in: the chapter's plan through a layout whose carry is level
# (the goal 22.5 mm up, so MOVE ends as high as LIFT: the tool at 0.1425 m, the carried
# cube's centre 15 mm below it, at 0.1275 m), the tool starting 0.2 m over the cube.

HALF = 0.0075  # m, the cube's half-size
SWEPT = HALF * math.sqrt(2.0) + 0.005  # m about the carried cube's centre, the clearance in
LAYOUT = geometry.Layout({'target_object': (np.array([0.2, 0.3, HALF]), HALF)},
                      {'goal_position': np.array([0.2, 0.0, 0.0225])})
# The gripper's stand-in cylinder floats 30 to 40 mm over the tool point, clear of every box
# below: the boxes meet the carried cube alone.
GRIPPER = (0.001, 0.03, 0.04)


class _Tool:
  """Answers where the tool point starts."""

  def end_effector_position(self):
    return np.array([0.2, 0.3, 0.2])


def _check(monkeypatch, centre, extent):
  box = ('box', np.array(centre, float), np.array(extent, float))
  monkeypatch.setattr(obstacles, 'boxes', lambda physics: [box])
  monkeypatch.setattr(obstacles, 'gripper_extent', lambda physics: GRIPPER)
  obstacles.check_plan(_Tool(), fsm.PickPlaceParams(), [LAYOUT])


def _in_the_way(monkeypatch, centre, extent, state):
  with pytest.raises(errors.InvalidParameterError) as error:
    _check(monkeypatch, centre, extent)
  message = str(error.value)
  primitive = 'place()' if state in (plans.MOVE, plans.PLACE) else 'pick()'
  prefix = (f"obstacle 'box' stands in the way of {state} ({primitive}):"
            ' the gripper or the object it carries would pass within 5 mm of it near the tool'
            ' point [')
  assert message.startswith(prefix), message
  tool = message[len(prefix):].partition(']')[0].split(', ')
  assert all(len(value.partition('.')[2]) <= 3 for value in tool), tool  # to the mm
  assert message.endswith('] m; move it off the path')
  assert error.value.parameter == 'scene' and error.value.value == 'box'
  return np.array([float(value) for value in tool])


def test_a_box_beside_the_carry_is_refused_within_the_cubes_half_diagonal_and_5_mm(
    monkeypatch):
  face = 0.2 + SWEPT  # the box's near face, 1 cm from its centre
  tool = _in_the_way(monkeypatch, (face + 0.01 - 1e-6, 0.15, 0.1275), (0.01, 0.01, 0.05),
                     'MOVE')
  assert tool[0] == 0.2 and 0.13 < tool[1] < 0.17 and tool[2] == pytest.approx(0.1425, abs=1e-3)
  _check(monkeypatch, (face + 0.01 + 1e-6, 0.15, 0.1275), (0.01, 0.01, 0.05))
  _in_the_way(monkeypatch, (0.4 - face - 0.01 + 1e-6, 0.15, 0.1275), (0.01, 0.01, 0.05), 'MOVE')
  _check(monkeypatch, (0.4 - face - 0.01 - 1e-6, 0.15, 0.1275), (0.01, 0.01, 0.05))


def test_a_box_under_or_over_the_carry_is_refused_within_the_cubes_half_size_and_5_mm(
    monkeypatch):
  bottom, top = 0.1275 - HALF - 0.005, 0.1275 + HALF + 0.005  # the swept cube's, m
  _in_the_way(monkeypatch, (0.2, 0.15, bottom - 0.005 + 1e-6), (0.01, 0.01, 0.005), 'MOVE')
  _check(monkeypatch, (0.2, 0.15, bottom - 0.005 - 1e-6), (0.01, 0.01, 0.005))
  _in_the_way(monkeypatch, (0.2, 0.15, top + 0.005 - 1e-6), (0.01, 0.01, 0.005), 'MOVE')
  _check(monkeypatch, (0.2, 0.15, top + 0.005 + 1e-6), (0.01, 0.01, 0.005))


def test_nothing_carried_is_swept_before_the_grasp(monkeypatch):
  """A box the carried cube would meet, beside the approach above the lift's top: the approach
  carries nothing, and the gripper passes clear."""
  _check(monkeypatch, (0.2 + 0.014 + 0.005, 0.3, 0.165), (0.005, 0.005, 0.005))
  _in_the_way(monkeypatch, (0.2 + 0.014 + 0.005, 0.3, 0.12), (0.005, 0.005, 0.005), 'LIFT')


def test_a_box_where_the_cube_rests_is_refused_by_the_cube_alone_without_clearance(
    monkeypatch):
  """The resting cube is its half-diagonal about the goal, from its bottom to its top; a box
  nearer is where it rests, a box only within the clearance (or over it, on its way down) is
  in the way of PLACE."""
  rest = HALF * math.sqrt(2.0)

  def covers(centre, extent):
    with pytest.raises(errors.InvalidParameterError) as error:
      _check(monkeypatch, centre, extent)
    assert str(error.value) == ("obstacle 'box' covers where 'target_object' must rest once"
                                ' placed at [0.2, 0.0, 0.03] m: move it or the goal')
    assert error.value.parameter == 'scene' and error.value.value == 'box'

  covers((0.2 + rest + 0.01 - 1e-6, 0.0, 0.03), (0.01, 0.01, 0.01))
  _in_the_way(monkeypatch, (0.2 + rest + 0.01 + 1e-6, 0.0, 0.03), (0.01, 0.01, 0.01), 'PLACE')
  covers((0.2, -rest - 0.01 + 1e-6, 0.03), (0.01, 0.01, 0.01))
  _in_the_way(monkeypatch, (0.2, -rest - 0.01 - 1e-6, 0.03), (0.01, 0.01, 0.01), 'PLACE')
  covers((0.2, 0.0, 0.0225 - 0.005 + 1e-6), (0.01, 0.01, 0.005))  # under its bottom
  _in_the_way(monkeypatch, (0.2, 0.0, 0.0225 - 0.005 - 1e-6), (0.01, 0.01, 0.005), 'PLACE')
  covers((0.2, 0.0, 0.0375 + 0.003 - 1e-6), (0.01, 0.01, 0.003))  # over its top
  _in_the_way(monkeypatch, (0.2, 0.0, 0.0375 + 0.003 + 1e-6), (0.01, 0.01, 0.003), 'PLACE')


def test_where_the_cube_rests_is_told_to_the_tenth_of_a_millimetre(monkeypatch):
  layout = geometry.Layout({'target_object': (np.array([0.2, 0.3, HALF]), HALF)},
                        {'goal_position': np.array([0.20004, 0.0, 0.0225])})
  box = ('box', np.array([0.20004, 0.0, 0.03]), np.array([0.001, 0.001, 0.001]))
  monkeypatch.setattr(obstacles, 'boxes', lambda physics: [box])
  monkeypatch.setattr(obstacles, 'gripper_extent', lambda physics: GRIPPER)
  with pytest.raises(errors.InvalidParameterError) as error:
    obstacles.check_plan(_Tool(), fsm.PickPlaceParams(), [layout])
  assert str(error.value) == ("obstacle 'box' covers where 'target_object' must rest once"
                              ' placed at [0.2, 0.0, 0.03] m: move it or the goal')


def test_no_box_no_check(monkeypatch):
  monkeypatch.setattr(obstacles, 'boxes', lambda physics: [])
  monkeypatch.setattr(obstacles, 'gripper_extent', lambda physics: 1 / 0)
  obstacles.check_plan(_Tool(), fsm.PickPlaceParams(), [LAYOUT])
