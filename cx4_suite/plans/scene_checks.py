"""The checks of a plan against the scene it runs in, made when a task loads."""

from cx4_suite import errors
from cx4_suite import validation
from cx4_suite.plans.primitives import MAX_WAIT, Pick, Place, Wait, goal_name, object_name


def check_in_scene(plan, objects, goals, starts, control_timestep):
  """Refuses a plan that cannot run in a scene, naming the step (and the step it clashes
  with): an object or goal the scene lacks, a wait that is not a whole number of control
  steps, two placements on one goal, an object placed twice, a pick of an object from
  under another (so a placement `on` an object comes after that object is where it stays).

  Args:
    plan: the `Plan`.
    objects, goals: the names of the scene's objects and goals.
    starts: {object: the object it starts on} of the objects that start on others.
    control_timestep: s.

  Raises:
    UnknownNameError: for a name the scene lacks.
    InvalidParameterError: for the rest.
  """
  resting_on = dict(starts)
  set_on = {}  # object -> the step that set another object on it
  filled, placed = {}, {}  # goal -> step placing on it; object -> step placing it
  for index, primitive in enumerate(plan):
    step = f'plan step {index} ({primitive!r})'
    _check_names(step, primitive, objects, goals)
    if isinstance(primitive, Wait):
      _check_wait(step, primitive, control_timestep)
    elif isinstance(primitive, Pick):
      name = object_name(primitive.object)
      for upper, below in resting_on.items():
        if below == name:
          since = set_on.get(upper)
          how = 'where it starts' if since is None else f'set on it in plan step {since}'
          raise errors.InvalidParameterError(
              f'{step} picks {name!r} from under {upper!r} ({how}): move {upper!r} off first,'
              f' or set it on {name!r} once {name!r} is where it stays')
      resting_on.pop(name, None)
    elif isinstance(primitive, Place):
      name = object_name(primitive.object)
      if name in placed:
        raise errors.InvalidParameterError(
            f'{step} places {name!r} again, after plan step {placed[name]}: success needs'
            ' every placement to hold at the end, and one object rests in one place')
      placed[name] = index
      if primitive.on is None:
        goal = goal_name(primitive.goal)
        if goal in filled:
          raise errors.InvalidParameterError(
              f'{step} places on goal {goal!r}, which plan step {filled[goal]} fills already:'
              ' give each placement a goal of its own (add_goal)')
        filled[goal] = index
      else:
        resting_on[name] = object_name(primitive.on)
        set_on[name] = index


def _check_names(step, primitive, objects, goals):
  """Refuses a primitive naming an object or a goal the scene lacks (a wait without `until`
  names none)."""
  fields = [field for field in ('object', 'on') if hasattr(primitive, field)]
  if isinstance(primitive, Wait) and primitive.until is None:
    fields = []
  for field in fields:
    if field == 'on' and primitive.on is None:
      continue
    name = object_name(getattr(primitive, field))
    if name not in objects:
      raise errors.UnknownNameError(
          f'{step} names object {name!r}, which the scene lacks; its objects:'
          f' {", ".join(objects)} (add one with add_object)')
  if isinstance(primitive, Place) and primitive.on is None:
    goal = goal_name(primitive.goal)
    if goal not in goals:
      raise errors.UnknownNameError(
          f'{step} names goal {goal!r}, which the scene lacks; its goals: {", ".join(goals)}'
          ' (add one with add_goal)')


def _check_wait(step, primitive, control_timestep):
  """Refuses a wait that is not a whole number of control steps (one at least, with `until`)."""
  try:
    validation.duration('wait seconds', primitive.seconds, control_timestep, MAX_WAIT,
                        allow_zero=primitive.until is None)
  except errors.InvalidParameterError as error:
    raise errors.InvalidParameterError(f'{step}: {error}', parameter='wait seconds',
                                       value=primitive.seconds) from None
