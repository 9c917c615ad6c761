"""The whole scene and the whole plan checked at load: each refusal names both parts, and the
scene just clear of each is accepted."""

import pytest

from cx4_suite import composers
from cx4_suite import errors
from cx4_suite import plans
from cx4_suite import suite
from cx4_suite.tasks import pick_place

CUBE = 0.0075  # m, the chapter's cube's half-size
BIN = composers.add_goal('bin', (0.2466, -0.0903, 0.0))


def _plan_task(plan, scene):
  return pick_place.plan_task(plan, scene)


def _sort(scene, plan=None):
  """The scene's cube onto its goal, then cube 'red' into 'bin'."""
  plan = plan or (plans.pick_and_place() + plans.retreat(0.08) + plans.pick('red')
                  + plans.place('red', 'bin'))
  return _plan_task(plan, list(scene) + [BIN])


@pytest.mark.parametrize('xy, refused', [
    ((0.18, 0.30), True),  # exactly on the scene's cube
    ((0.18 + CUBE, 0.30), True),  # half into it
    ((0.18 + 2 * CUBE + 0.001, 0.30), False),  # beside it
])
def test_an_object_that_overlaps_another_is_refused_naming_both(xy, refused):
  scene = [composers.add_object('red', CUBE, xy)]
  if not refused:
    _sort(scene)
    return
  with pytest.raises(errors.InvalidParameterError,
                     match=r"object 'target_object' \(object_xy\) and object 'red' \(the start of"
                           r" object 'red' \(add_object xy\)\) overlap by"):
    _sort(scene)


def test_an_object_in_the_pedestal_is_refused():
  with pytest.raises(errors.InvalidParameterError,
                     match=r"object 'target_object' \(scene\[0\] \(PlaceObject\(xy=\(0.48, 0.15\)\)\)\)"
                           r" overlaps the robot's pedestal"):
    suite.load('cx4', 'pick_place', task_kwargs={'scene': [composers.place_object((0.48, 0.15))]})


def test_an_object_that_starts_on_a_goal_is_refused_and_one_beside_it_accepted():
  with pytest.raises(errors.InvalidParameterError,
                     match=r"goal 'bin' is where 'red' will rest, and object 'target_object'"):
    _sort([composers.place_object((0.2466, -0.0903)), composers.place_goal((0.18, 0.1, 0.0)),
           composers.add_object('red', CUBE, (0.2466, 0.3903))])
  _sort([composers.add_object('red', CUBE, (0.2466, 0.3903))])


def test_a_goal_or_a_move_to_inside_the_robots_base_is_refused():
  with pytest.raises(errors.InvalidParameterError, match="goal 'bin' .* inside the robot's base"):
    _plan_task(plans.pick() + plans.place(goal='bin'), [composers.add_goal('bin', (0.46, 0.2, 0.0))])
  with pytest.raises(errors.InvalidParameterError,
                     match=r"plan step 2 \(move_to\(position=\(0.48, 0.15, 0.2\)\)\) puts the"
                           " gripper inside the robot's base"):
    _plan_task(plans.pick() + plans.place() + plans.move_to((0.48, 0.15, 0.2)), [])


@pytest.mark.parametrize('plan, error, message', [
    (plans.pick() + plans.place() + plans.wait(1.0, until='at_rest', object='ghost'),
     errors.UnknownNameError, r"plan step 2 .* names object 'ghost', which the scene lacks"),
    (plans.pick() + plans.place(goal='nowhere'), errors.UnknownNameError,
     "names goal 'nowhere', which the scene lacks"),
    (plans.pick() + plans.place() + plans.wait(0.03), errors.InvalidParameterError,
     r'plan step 2 \(wait\(seconds=0.03\)\): wait seconds must be a whole number of 0.02 s'
     r' control steps \(for example 0.02 or 0.04\)'),
    (plans.pick() + plans.place() + plans.wait(1e-9, until='at_rest'),
     errors.InvalidParameterError, 'wait seconds must be a finite number in'),
    (plans.pick() + plans.place() + plans.pick('red') + plans.place('red'),
     errors.InvalidParameterError,
     "plan step 3 .* places on goal 'goal_position', which plan step 1 fills already"),
    (plans.pick() + plans.place() + plans.pick() + plans.place(goal='bin'),
     errors.InvalidParameterError, "plan step 3 .* places 'target_object' again, after plan step 1"),
    (plans.pick('red') + plans.place('red', on='target_object') + plans.pick() + plans.place(),
     errors.InvalidParameterError,
     r"plan step 2 \(pick\(\)\) picks 'target_object' from under 'red' \(set on it in plan step"
     ' 1\\)'),
])
def test_a_plan_that_cannot_run_in_its_scene_is_refused_at_load(plan, error, message):
  scene = [composers.add_object('red', CUBE, (0.2466, 0.3903)), BIN]
  with pytest.raises(error, match=message):
    _plan_task(plan, scene)


def test_the_plans_just_clear_of_those_refusals_load():
  scene = [composers.add_object('red', CUBE, (0.2466, 0.3903)), BIN]
  for plan in (plans.pick() + plans.place() + plans.wait(0.04) + plans.wait(1.0, until='at_rest'),
               plans.pick() + plans.place() + plans.pick('red') + plans.place('red', on='target_object')):
    _plan_task(plan, scene)


def test_a_pick_from_under_a_cube_that_starts_on_it_is_refused():
  scene = [composers.add_object('red', CUBE, on='target_object'), BIN]
  with pytest.raises(errors.InvalidParameterError,
                     match=r"plan step 0 \(pick\(\)\) picks 'target_object' from under 'red'"
                           r' \(where it starts\)'):
    _plan_task(plans.pick() + plans.place(), scene)
