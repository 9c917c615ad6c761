"""Plans and their primitives at their edges: values equal but in one field, a wait on a named
object on a stand-in physics that answers by name, a plan's dict refused by its unknown
key as well as its unknown name, and a plan checked against a scene's names, each refusal
by its whole message, beside what is accepted."""

import dataclasses

import numpy as np
import pytest

from cx4_suite import errors
from cx4_suite import fsm
from cx4_suite import plans
from cx4_suite.plans import geometry
from cx4_suite.plans import scene_checks
from cx4_suite.plans import timing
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


# A plan checked against a scene (check_in_scene), each refusal by its whole message

OBJECTS = ('red', 'blue')
GOALS = ('bin', 'tray')


def _refusal(plan, kind=errors.InvalidParameterError, starts=None):
  with pytest.raises(kind) as refused:
    scene_checks.check_in_scene(plan, OBJECTS, GOALS, starts or {}, DT)
  return str(refused.value)


def _accepted(plan, starts=None):
  scene_checks.check_in_scene(plan, OBJECTS, GOALS, starts or {}, DT)


def test_a_plan_naming_an_object_or_goal_the_scene_lacks_is_refused_listing_what_it_has():
  assert _refusal(plans.pick('red') + plans.place('red', 'bin') + plans.pick('ghost')
                  + plans.place('ghost', 'tray'), errors.UnknownNameError) == (
      "plan step 2 (pick(object='ghost')) names object 'ghost', which the scene lacks; its"
      ' objects: red, blue (add one with add_object)')
  assert _refusal(plans.pick('red') + plans.place('red', 'nowhere'), errors.UnknownNameError) == (
      "plan step 1 (place(object='red', goal='nowhere')) names goal 'nowhere', which the scene"
      ' lacks; its goals: bin, tray (add one with add_goal)')
  assert _refusal(plans.pick('red') + plans.place('red', on='ghost'),
                  errors.UnknownNameError).startswith(
                      "plan step 1 (place(object='red', on='ghost')) names object 'ghost'")
  assert _refusal(plans.Plan((plans.wait(1.0, until='at_rest', object='ghost'),)),
                  errors.UnknownNameError).startswith("plan step 0 (wait(seconds=1.0, until="
                                                      "'at_rest', object='ghost')) names object")
  # The default object and goal are names like any other: this scene has neither.
  assert "names object 'target_object'" in _refusal(plans.pick_and_place(),
                                                     errors.UnknownNameError)
  assert "names goal 'goal_position'" in _refusal(plans.pick('red') + plans.place('red'),
                                                   errors.UnknownNameError)


def test_a_plan_naming_only_what_the_scene_has_is_accepted():
  """A place on an object names no goal, a place on a goal no object under it, and a wait
  without `until` no object: the scene's lack of the defaults does not matter."""
  _accepted(plans.pick('red') + plans.place('red', 'bin') + plans.wait(0.5) + plans.pick('blue')
            + plans.place('blue', on='red'))


@pytest.mark.parametrize('wait', [plans.wait(0.0), plans.wait(0.04), plans.wait(60.0),
                                  plans.wait(DT, until='at_rest', object='red')])
def test_a_wait_of_whole_control_steps_is_accepted(wait):
  _accepted(plans.Plan((wait,)))


def test_a_wait_between_control_steps_is_refused_naming_its_step_and_the_nearest():
  with pytest.raises(errors.InvalidParameterError) as refused:
    scene_checks.check_in_scene(plans.pick('red') + plans.place('red', 'bin') + plans.wait(0.03),
                         OBJECTS, GOALS, {}, DT)
  assert str(refused.value) == ('plan step 2 (wait(seconds=0.03)): wait seconds must be a whole'
                                ' number of 0.02 s control steps (for example 0.02 or 0.04),'
                                ' got 0.03')
  assert refused.value.parameter == 'wait seconds' and refused.value.value == 0.03
  # A conditional wait needs one step at least.
  assert _refusal(plans.Plan((plans.wait(0.01, until='at_rest', object='red'),))) == (
      "plan step 0 (wait(seconds=0.01, until='at_rest', object='red')): wait seconds must be a"
      ' finite number in [0.02, 60], got 0.01')


def test_an_object_placed_twice_or_a_goal_filled_twice_is_refused_naming_both_steps():
  assert _refusal(plans.pick('red') + plans.place('red', 'bin') + plans.pick('red')
                  + plans.place('red', 'tray')) == (
      "plan step 3 (place(object='red', goal='tray')) places 'red' again, after plan step 1:"
      ' success needs every placement to hold at the end, and one object rests in one place')
  assert _refusal(plans.pick('red') + plans.place('red', 'bin') + plans.pick('blue')
                  + plans.place('blue', 'bin')) == (
      "plan step 3 (place(object='blue', goal='bin')) places on goal 'bin', which plan step 1"
      ' fills already: give each placement a goal of its own (add_goal)')
  _accepted(plans.pick('red') + plans.place('red', 'bin') + plans.pick('blue')
            + plans.place('blue', 'tray'))


def test_an_object_picked_from_under_another_is_refused_saying_how_it_got_there():
  assert _refusal(plans.pick('red') + plans.place('red', 'bin'), starts={'blue': 'red'}) == (
      "plan step 0 (pick(object='red')) picks 'red' from under 'blue' (where it starts): move"
      " 'blue' off first, or set it on 'red' once 'red' is where it stays")
  assert _refusal(plans.pick('blue') + plans.place('blue', on='red') + plans.pick('red')
                  + plans.place('red', 'bin')) == (
      "plan step 2 (pick(object='red')) picks 'red' from under 'blue' (set on it in plan step"
      " 1): move 'blue' off first, or set it on 'red' once 'red' is where it stays")
  # Once the upper one is picked off, the lower one is free.
  _accepted(plans.pick('blue') + plans.place('blue', 'tray') + plans.pick('red')
            + plans.place('red', 'bin'), starts={'blue': 'red'})
  _accepted(plans.pick('red') + plans.place('red', 'bin') + plans.pick('blue')
            + plans.place('blue', on='red'), starts={'red': 'blue'})


class _Scene:
  """Answers where each object and goal is, by name."""

  def object_position(self, name):
    return {'red': np.array([0.1, 0.2, 0.01]), 'blue': np.array([0.2, 0.1, 0.02])}[name]

  def object_half_size(self, name):
    return {'red': 0.01, 'blue': 0.02}[name]

  def goal_position(self, name):
    return {'bin': np.array([0.3, 0.0, 0.0]), 'tray': np.array([0.3, 0.1, 0.0])}[name]


def test_a_layout_holds_the_objects_a_plan_picks_or_sets_things_on_and_its_goals():
  layout = geometry.layout(_Scene(), plans.pick('red') + plans.place('red', on='blue'))
  assert sorted(layout.objects) == ['blue', 'red'] and layout.goals == {}
  np.testing.assert_array_equal(layout.objects['blue'][0], [0.2, 0.1, 0.02])
  assert layout.objects['blue'][1] == 0.02 and layout.objects['red'][1] == 0.01
  layout = geometry.layout(_Scene(), plans.pick('red') + plans.place('red', 'tray'))
  assert list(layout.objects) == ['red'] and list(layout.goals) == ['tray']
  np.testing.assert_array_equal(layout.goals['tray'], [0.3, 0.1, 0.0])


# Values and their refusals, each by its whole message and the value it keeps

def _refused(build):
  with pytest.raises(errors.InvalidParameterError) as refused:
    build()
  return refused.value


def test_a_plan_of_anything_but_primitives_is_refused_naming_what_it_got():
  error = _refused(lambda: plans.Plan('pick'))
  assert str(error) == ("plan must be made of a list or tuple of primitives (or joined with +:"
                        " pick() + place()), got 'pick'")
  assert error.parameter == 'plan' and error.value == 'pick'
  assert str(_refused(lambda: plans.Plan([plans.pick(), 'place']))) == (
      "a plan is made of primitives (move_to, pick, place, retreat, wait), got 'place'")
  assert str(_refused(lambda: plans.pick('red') + plans.pick('blue'))) == (
      "plan step 1 (pick(object='blue')) picks while 'red' is still held: place it first")


def test_a_plan_of_a_list_holds_a_tuple_and_hashes():
  plan = plans.Plan([plans.pick(), plans.place()])
  assert plan.primitives == (plans.pick(), plans.place())
  assert isinstance(plan.primitives, tuple)
  assert hash(plan) == hash(plans.pick_and_place())


def test_plans_and_primitives_join_in_order():
  first = plans.pick('red') + plans.place('red', 'bin')
  second = plans.retreat(0.08) + plans.wait(0.5)
  assert (first + second).primitives == first.primitives + second.primitives
  assert (plans.retreat(0.08) + first).primitives == (plans.retreat(0.08),) + first.primitives
  assert (first + plans.wait(0.5)).primitives == first.primitives + (plans.wait(0.5),)
  with pytest.raises(TypeError):
    first + 3  # pylint: disable=pointless-statement
  with pytest.raises(TypeError):
    plans.pick() + 3  # pylint: disable=pointless-statement


def test_the_chapters_plan_of_named_things():
  assert plans.pick_and_place('red', 'bin') == plans.pick('red') + plans.place('red', 'bin')
  assert plans.pick_and_place() == plans.pick() + plans.place()


def test_a_dict_that_is_no_plan_is_refused_keeping_it():
  error = _refused(lambda: plans.from_dict('pick'))
  assert str(error) == ("plan must be a Plan (pick() + place()) or its to_dict() list of"
                        " primitive dicts, got 'pick'")
  assert error.parameter == 'plan' and error.value == 'pick'
  listed = [plans.pick(), plans.place()]
  assert _refused(lambda: plans.from_dict(listed)).value == listed


def test_each_primitive_refuses_by_name_keeping_the_value():
  error = _refused(lambda: plans.pick('two words'))
  assert str(error) == "pick object must be None or a name in the scene, got 'two words'"
  assert error.parameter == 'pick object' and error.value == 'two words'
  error = _refused(lambda: plans.wait(0.0, until='at_rest'))
  assert str(error) == ("wait seconds must be above 0 with until='at_rest': it is how long the"
                        ' condition may take, got 0.0')
  assert error.parameter == 'wait seconds' and error.value == 0.0


def test_a_retreat_rises_at_most_half_a_metre_and_holds_a_float():
  assert plans.retreat(0.5).height == 0.5
  error = _refused(lambda: plans.retreat(0.5 + 1e-9))
  assert str(error).startswith('retreat height must be a finite number in (0, 0.5], got 0.5')
  assert type(plans.retreat(np.float32(0.25)).height) is float  # pylint: disable=unidiomatic-typecheck
  assert type(plans.wait(1).seconds) is float  # pylint: disable=unidiomatic-typecheck
  assert repr(plans.wait(1)) == 'wait(seconds=1.0)'


@pytest.mark.parametrize('position, ok', [
    ((-1.5, -1.5, 0.0), True), ((1.5, 1.5, 1.0), True),
    ((-1.5 - 1e-9, 0.0, 0.5), False), ((1.5 + 1e-9, 0.0, 0.5), False),
    ((0.0, -1.5 - 1e-9, 0.5), False), ((0.0, 1.5 + 1e-9, 0.5), False),
    ((0.0, 0.0, -1e-9), False), ((0.0, 0.0, 1.0 + 1e-9), False),
])
def test_a_move_to_stays_over_the_floor_and_under_a_metre(position, ok):
  """The floor reaches 1.5 m from the origin each way (model.FLOOR_HALF_EXTENT)."""
  if ok:
    assert plans.move_to(position).position == position
    moved = plans.move_to(np.array(position))
    assert type(moved.position[0]) is float  # pylint: disable=unidiomatic-typecheck
    return
  error = _refused(lambda: plans.move_to(position))
  assert str(error) == ('move_to position must lie within [-1.5, 1.5], [-1.5, 1.5], [0, 1] per'
                        f' entry, got {position!r}')
  assert error.parameter == 'move_to position'


# The plan's geometry, on a layout of hand-set numbers

PARAMS = fsm.PickPlaceParams()
WHERE = geometry.Layout({'target_object': ([0.2, 0.3, 0.0075], 0.0075),
                      'red': ([0.1, 0.2, 0.01], 0.01)},
                     {'goal_position': [0.2, 0.0, 0.0], 'bin': [0.3, 0.1, 0.05]})


def test_a_layout_answers_floats_from_any_numbers():
  where = geometry.Layout({'red': ([1, 2, 0], 0.01)}, {'bin': [3, 4, 0]})
  assert where.object_position('red').dtype == np.float64
  assert where.goal_position('bin').dtype == np.float64


@pytest.mark.parametrize('state, primitive, expected', [
    (plans.APPROACH, plans.pick(), [0.2, 0.3, 0.0075 + 0.055]),
    (plans.APPROACH, plans.pick('red'), [0.1, 0.2, 0.01 + 0.055]),
    (plans.DESCEND, plans.pick('red'), [0.1, 0.2, 0.01 + 0.015]),
    (plans.LIFT, plans.pick('red'), [0.5, 0.5, 0.1 + 0.12]),
    (plans.MOVE, plans.place('red', 'bin'), [0.3, 0.1, 0.05 + 0.12]),
    (plans.MOVE, plans.place('red', on='target_object'), [0.2, 0.3, 0.015 + 0.12]),
    (plans.PLACE, plans.place('red', 'bin'), [0.3 + 0.001, 0.1, 0.05 + 0.01 + 0.02]),
    (plans.PLACE, plans.place('target_object', on='red'),
     [0.1 + 0.001, 0.2, 0.02 + 0.0075 + 0.02]),
    (plans.MOVE_TO, plans.move_to((0.25, 0.1, 0.2)), [0.25, 0.1, 0.2]),
    (plans.RETREAT, plans.retreat(), [0.5, 0.5, 0.1 + 0.055]),
    (plans.RETREAT, plans.retreat(0.08), [0.5, 0.5, 0.1 + 0.08]),
])
def test_each_motion_ends_at_the_chapters_heights(state, primitive, expected):
  """From a tool point at (0.5, 0.5, 0.1), a grasp offset 1 mm off centre and 2 cm up."""
  target = geometry.motion_target(state, primitive, PARAMS, WHERE, np.array([0.5, 0.5, 0.1]),
                               np.array([0.001, 0.0, 0.02]))
  np.testing.assert_allclose(target, expected, atol=1e-15)


def test_the_waypoints_name_the_primitive_of_each_motion():
  plan = plans.pick('red') + plans.place('red', 'bin') + plans.retreat(0.08)
  points = geometry.waypoints(plan, PARAMS, WHERE)
  assert [p.primitive for p in points] == [plan.primitives[0]] * 3 + [plan.primitives[1]] * 2 + [
      plan.primitives[2]]


def test_planned_steps_add_the_settling_time():
  start = [0.2, 0.3, 0.2]
  points = geometry.waypoints(plans.pick_and_place(), PARAMS, WHERE)
  without = timing.planned_steps(plans.pick_and_place(), PARAMS, start, points, DT)
  assert timing.planned_steps(plans.pick_and_place(), PARAMS, start, points, DT,
                             settle_time=1.0) == without + 50
  assert timing.planned_steps(plans.Plan(()), PARAMS, start, [], DT, settle_time=3.0) == 150


def test_the_grip_takes_its_time_in_steps_and_at_least_one():
  assert timing.grip_steps(fsm.PickPlaceParams(grip_time=0.6), DT) == 30
  assert timing.grip_steps(fsm.PickPlaceParams(grip_time=0.001), DT) == 1
