"""Plans and their primitives at their edges: values equal but in one field, a wait on a named
object on a stand-in physics that answers by name, and a plan's dict refused by its unknown
key as well as its unknown name."""

import dataclasses

import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import plans
from kinematic import DT, OPEN  # pylint: disable=wrong-import-order
from kinematic import KinematicPhysics  # pylint: disable=wrong-import-order

# Each primitive with every field set, and for each field another value.
PRIMITIVES = [
    (plans.pick('red'), {'object': 'blue'}),
    (plans.place('red', 'bin'), {'object': 'blue', 'goal': 'tray'}),
    (plans.place('red', on='blue'), {'on': 'green'}),
    (plans.move_to((0.2, 0.1, 0.15)), {'position': (0.2, 0.1, 0.16)}),
    (plans.retreat(0.08), {'height': 0.09}),
    (plans.wait(1.0, until='at_rest', object='red'), {'seconds': 1.02, 'object': 'blue'}),
]


class NamedSpeeds(KinematicPhysics):
  """The kinematic stand-in, each object moving at a speed of its own (m/s), by name."""

  def __init__(self, speeds):
    super().__init__()
    self.speeds = speeds

  def object_speed(self, name=None):
    return self.speeds[name]


def _fields(primitive):
  """Returns {field: value} of a primitive."""
  return {field.name: getattr(primitive, field.name) for field in dataclasses.fields(primitive)}


def _plan_of(primitive):
  """Returns a plan that runs `primitive`: a place after the pick of its object."""
  if isinstance(primitive, plans.Place):
    return plans.pick(primitive.object) + primitive
  return plans.Plan((primitive,))


def _run(machine, physics, limit=5000):
  """Steps until DONE or FAILED; returns the states stepped through, one a step."""
  states = []
  while not (machine.done or machine.failed) and len(states) < limit:
    states.append(machine.state)
    physics.apply(machine.step(physics))
  return states


# Values that differ in one field

@pytest.mark.parametrize('primitive, others', PRIMITIVES, ids=lambda p: repr(p)[:30])
def test_a_primitive_differing_in_one_field_is_another(primitive, others):
  same = type(primitive)(**_fields(primitive))
  assert same == primitive and hash(same) == hash(primitive)
  for field, value in others.items():
    changed = type(primitive)(**{**_fields(primitive), field: value})
    assert changed != primitive, field
    assert _plan_of(changed) != _plan_of(primitive), field


def test_a_plan_differing_in_one_primitive_is_another():
  plan = plans.pick('red') + plans.place('red', 'bin') + plans.retreat(0.08)
  assert plan == plans.pick('red') + plans.place('red', 'bin') + plans.retreat(0.08)
  assert plan != plans.pick('red') + plans.place('red', 'tray') + plans.retreat(0.08)
  assert plan != plans.pick('red') + plans.place('red', 'bin') + plans.retreat(0.09)
  assert plan != plans.pick('red') + plans.place('red', 'bin')
  assert plans.pick() != plans.Plan((plans.pick(),))  # a primitive is not a plan of it


def test_a_repr_shows_the_fields_off_their_defaults():
  assert repr(plans.pick()) == 'pick()'
  assert repr(plans.place('red', on='blue')) == "place(object='red', on='blue')"
  assert repr(plans.wait(0.5)) == 'wait(seconds=0.5)'
  assert repr(plans.pick('red') + plans.place('red')) == "pick(object='red') + place(object='red')"
  assert repr(plans.Plan(())) == 'Plan(())'


@pytest.mark.parametrize('primitive, _', PRIMITIVES, ids=lambda p: repr(p)[:30])
def test_every_primitive_round_trips_through_its_dict(primitive, _):
  data = primitive.to_dict()
  assert data['primitive'] == primitive.name
  plan = _plan_of(primitive)
  assert plans.from_dict(plan.to_dict()) == plan
  assert plans.from_dict(data if len(plan) == 1 else [plan.primitives[0].to_dict(), data]) == plan


def test_a_move_to_dict_holds_its_position_as_a_list():
  assert plans.move_to((0.2, 0.1, 0.15)).to_dict() == {'primitive': 'move_to',
                                                        'position': [0.2, 0.1, 0.15]}


# A plan's dict refused by what is wrong with it

def test_a_primitive_dict_with_an_unknown_key_is_refused_naming_the_keys_it_takes():
  with pytest.raises(errors.InvalidParameterError) as refused:
    plans.from_dict([{'primitive': 'pick'}, {'primitive': 'place', 'target': 'bin'}])
  assert str(refused.value) == ("plan[1] must give place no arguments but object, goal, on,"
                                " got {'primitive': 'place', 'target': 'bin'}")
  assert refused.value.parameter == 'plan[1]'


@pytest.mark.parametrize('entry', [{'primitive': 'grab'}, {'object': 'red'}, 'pick',
                                   {'primitive': 3}])
def test_a_primitive_dict_without_a_known_name_is_refused_listing_the_names(entry):
  with pytest.raises(errors.InvalidParameterError) as refused:
    plans.from_dict([entry])
  assert str(refused.value) == (
      'plan[0] must be a primitive dict {"primitive": NAME, ...} with NAME one of move_to,'
      f' pick, place, retreat, wait, got {entry!r}')


def test_a_list_of_primitives_is_told_to_join_them():
  with pytest.raises(errors.InvalidParameterError) as refused:
    plans.from_dict([plans.pick(), plans.place()])
  assert str(refused.value).startswith('plan must be a Plan: join primitives with +'
                                       ' (pick() + place()) or pass Plan((...)), not a list')
  with pytest.raises(errors.InvalidParameterError, match='^plan must be a Plan .pick'):
    plans.from_dict('pick')
  assert plans.from_dict([]) == plans.Plan(())


# A wait on a named object, on a stand-in that answers by name

def _waiting_machine(speeds, until_object):
  plan = plans.pick_and_place() + plans.wait(1.0, until='at_rest', object=until_object)
  machine = fsm.Machine(fsm.PickPlaceParams(), DT, plan)
  physics = NamedSpeeds(speeds)
  machine.reset(physics, OPEN)
  return machine, physics


def test_a_wait_on_a_named_object_waits_for_it_while_the_default_rests():
  machine, physics = _waiting_machine({None: 0.0, 'red': 0.05}, 'red')
  states = _run(machine, physics)
  assert states.count(plans.WAIT) == round(1.0 / DT)
  assert machine.failed
  assert machine.failure_reason == ("wait_timeout: wait(seconds=1.0, until='at_rest',"
                                    " object='red') did not end within 1 s (the object moves at"
                                    ' 0.050 m/s)')


def test_a_wait_on_a_named_object_ends_when_it_rests_while_the_default_moves():
  machine, physics = _waiting_machine({None: 0.05, 'red': 0.0}, 'red')
  states = _run(machine, physics)
  assert states.count(plans.WAIT) == 1 and machine.done


@pytest.mark.parametrize('speed, ends', [(0.0099, True), (0.01, False)])
def test_at_rest_is_slower_than_a_centimetre_a_second(speed, ends):
  assert plans.AT_REST_SPEED == 0.01  # m/s
  machine, physics = _waiting_machine({None: speed}, None)
  _run(machine, physics)
  assert machine.done is ends and machine.failed is not ends


def test_the_longest_wait():
  assert plans.MAX_WAIT == 60.0  # s
  assert plans.wait(60.0).seconds == 60.0
  with pytest.raises(errors.InvalidParameterError, match=r'^wait seconds must be a finite'
                     r' number in \[0, 60\], got 60.02'):
    plans.wait(60.02)
