"""The Physics' named accessors: the scene's parts by name, several objects and goals each with
their own weld and site."""

import numpy as np
import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import physics as physics_lib


def test_each_added_object_has_a_weld_of_its_own_found_by_name():
  physics = physics_lib.build_physics([composers.add_object('red', 0.01, (0.2, 0.35)),
                                       composers.add_goal('bin_a', (0.2, 0.0, 0.0))])
  assert physics.object_names() == ('target_object', 'red')
  assert physics.goal_names() == ('goal_position', 'bin_a')
  np.testing.assert_allclose(physics.object_position('red'), [0.2, 0.35, 0.01])
  np.testing.assert_allclose(physics.goal_position('bin_a'), [0.2, 0.0, 0.0])
  assert physics.object_half_size('red') == 0.01
  physics.activate_weld('red')
  assert physics.weld_active('red') and not physics.weld_active()
  physics.release_welds()
  assert not physics.weld_active('red')
  with pytest.raises(errors.UnknownNameError,
                     match="no object 'green'; its objects: target_object, red"):
    physics.object_position('green')
  with pytest.raises(errors.UnknownNameError, match="no goal 'bin_b'"):
    physics.goal_position('bin_b')


def test_an_added_goal_is_a_visible_site_shaped_as_the_scenes_goal():
  physics = physics_lib.build_physics([composers.add_goal('bin_a', (0.2, 0.0, 0.0))])
  model = physics.model
  added, scene = model.name2id('bin_a', 'site'), model.name2id('goal_position', 'site')
  assert model.site_type[added] == model.site_type[scene]
  np.testing.assert_array_equal(model.site_size[added], model.site_size[scene])
  assert model.site_rgba[added][3] > 0 and model.site_group[added] == model.site_group[scene]


@pytest.mark.parametrize('accessor', ['joint_positions', 'arm_joint_positions',
                                      'end_effector_position', 'object_position',
                                      'object_quaternion', 'goal_position', 'finger_axis',
                                      'object_rotation'])
def test_every_accessor_returns_a_copy_never_a_view(accessor):
  physics = physics_lib.build_physics()
  physics.forward()
  value = getattr(physics, accessor)()
  before = value.copy()
  value += 1.0
  np.testing.assert_array_equal(getattr(physics, accessor)(), before)
