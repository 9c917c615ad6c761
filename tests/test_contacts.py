"""The contact scans: which pads touch a geom and how deep, which obstacles are touched, on
stand-in contact lists whose every pair and distance is chosen."""

import math
import types

import mujoco
import numpy as np
import pytest

from cx4_suite import contacts

LEFT_PAD, RIGHT_PAD, CUBE, FLOOR, WALL, ARM = 3, 4, 7, 0, 9, 5


def _data(pairs, distances=None):
  """A stand-in mjData of the contacts `pairs` (geom id pairs) at `distances` (m)."""
  distances = [0.0] * len(pairs) if distances is None else distances
  contact = types.SimpleNamespace(geom=np.array(pairs, dtype=np.int32).reshape(-1, 2),
                                  dist=np.array(distances, dtype=float))
  return types.SimpleNamespace(contact=contact, ncon=len(pairs))


@pytest.mark.parametrize('pairs, expected', [
    ([], (False, False)),
    ([(CUBE, FLOOR)], (False, False)),
    ([(LEFT_PAD, CUBE)], (True, False)),
    ([(CUBE, RIGHT_PAD)], (False, True)),
    ([(RIGHT_PAD, CUBE), (CUBE, LEFT_PAD)], (True, True)),
    ([(LEFT_PAD, FLOOR), (RIGHT_PAD, WALL)], (False, False)),  # the pads touch other geoms
])
def test_pads_touching_names_each_pad_that_touches_the_target_in_either_order(pairs, expected):
  assert contacts.pads_touching(_data(pairs), CUBE, (LEFT_PAD, RIGHT_PAD)) == expected
  assert contacts.pad_contacts(_data(pairs), CUBE, (LEFT_PAD, RIGHT_PAD))[:2] == expected


def test_pad_contacts_report_the_deepest_penetration_of_a_pad_into_the_target_only():
  data = _data([(LEFT_PAD, CUBE), (CUBE, FLOOR), (RIGHT_PAD, CUBE), (LEFT_PAD, WALL)],
               [-0.001, -0.009, -0.003, -0.02])
  assert contacts.pad_contacts(data, CUBE, (LEFT_PAD, RIGHT_PAD)) == (True, True, 0.003)


def test_a_pad_near_but_not_into_the_target_sinks_zero():
  data = _data([(LEFT_PAD, CUBE)], [0.002])  # a contact within margin, 2 mm apart
  assert contacts.pad_contacts(data, CUBE, (LEFT_PAD, RIGHT_PAD)) == (True, False, 0.0)


def test_obstacle_contacts_list_each_obstacle_touching_a_mover_obstacle_first():
  data = _data([(ARM, WALL), (WALL, CUBE), (WALL, FLOOR), (CUBE, FLOOR)])
  assert contacts.obstacle_contacts(data, (WALL,), {ARM, CUBE}) == [(WALL, ARM), (WALL, CUBE)]


def test_obstacle_contacts_read_only_the_first_ncon_contacts_and_need_an_obstacle():
  data = _data([(WALL, CUBE), (WALL, ARM)])
  data.ncon = 1
  assert contacts.obstacle_contacts(data, (WALL,), {ARM, CUBE}) == [(WALL, CUBE)]
  data.ncon = 0
  assert contacts.obstacle_contacts(data, (WALL,), {ARM, CUBE}) == []
  data.ncon = 2
  assert contacts.obstacle_contacts(data, (), {ARM, CUBE}) == []


def _model(rbound=(0.02, 0.01, 0.0), margins=(0.0, 0.0, 0.0), pairs=(), override=None):
  """A stand-in mjModel of three geoms (the last a plane) for `contact_reach`."""
  flags = mujoco.mjtEnableBit.mjENBL_OVERRIDE if override is not None else 0
  return types.SimpleNamespace(
      geom_rbound=np.array(rbound), geom_margin=np.array(margins), pair_margin=np.array(pairs),
      opt=types.SimpleNamespace(enableflags=flags, o_margin=override or 0.0))


@pytest.mark.parametrize('model, expected', [
    (_model(), 0.03 * 1.01),  # the bounding radii alone
    (_model(margins=(0.004, 0.001, 0.0)), 0.034 * 1.01),  # the larger geom margin
    (_model(margins=(0.0, 0.0, 0.006)), 0.036 * 1.01),  # any geom's: the plane's too
    (_model(pairs=(0.002, 0.008)), 0.038 * 1.01),  # an explicit pair's
    (_model(override=0.005), 0.035 * 1.01),  # the override's margin, where it is on
])
def test_the_contact_reach_is_both_bounding_radii_and_the_largest_margin_widened_1_percent(
    model, expected):
  assert contacts.contact_reach(model, 0, 1) == pytest.approx(expected, rel=1e-12)
  assert contacts.contact_reach(model, 1, 0) == contacts.contact_reach(model, 0, 1)


def test_an_override_margin_counts_only_with_the_override_on():
  model = _model(override=0.005)
  model.opt.enableflags = 0
  assert contacts.largest_margin(model) == 0.0


def test_a_geom_without_a_bounding_radius_reaches_everywhere():
  assert contacts.contact_reach(_model(), 0, 2) == math.inf


def test_geoms_farther_apart_than_their_reach_never_touch_in_the_simulation():
  from cx4_suite import physics as physics_lib  # pylint: disable=import-outside-toplevel
  physics = physics_lib.build_physics()
  raw, cube = physics.model.ptr, physics.object_ids().geom
  random, seen = np.random.RandomState(3), set()
  for _ in range(400):
    pad = physics.finger_geom_ids[random.randint(2)]
    reach = contacts.contact_reach(raw, cube, pad)
    offset = random.normal(size=3)
    offset *= random.uniform(0.0, 1.5 * reach) / np.linalg.norm(offset)
    physics.set_object_pose(physics.data.geom_xpos[pad] + offset, random.uniform(0, 6.3))
    physics.forward()
    apart = np.linalg.norm(physics.data.geom_xpos[cube] - physics.data.geom_xpos[pad])
    touching = contacts.pads_touching(physics.data.ptr, cube, (pad, -1))[0]
    assert not (touching and apart > reach), (apart, reach)
    seen.add((touching, apart > reach))
  assert seen == {(True, False), (False, False), (False, True)}  # each side, both ways within
