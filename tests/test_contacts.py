"""The contact scans: which pads touch a geom and how deep, which obstacles are touched, on
stand-in contact lists whose every pair and distance is chosen."""

import types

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
