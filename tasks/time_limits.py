"""How long the pick-and-place tasks' episodes last, scripted and under an agent."""

from cx4_suite.tasks import common

TIME_LIMIT = 30.0  # s, a scripted episode's default
AGENT_TIME_LIMIT = 12.0  # s, an agent's: about twice the expert's longest episode (README)
# s a placement, scripted, in a plan of several: a slow profile's pick and place, the retreat
# and the fetch of the next object (a quintic sort of two needs 64 s)
SEQUENCE_TIME_LIMIT = 40.0
MAX_SETTLE_TIME = 60.0  # s after DONE before a scripted episode is judged


def episode_time_limit(time_limit, controller, placements=1):
  """Returns `time_limit` (s) checked, or for None the controller's default for a plan of
  `placements` objects placed."""
  if time_limit is None:
    if controller == 'agent':
      return placements * AGENT_TIME_LIMIT
    return TIME_LIMIT if placements == 1 else placements * SEQUENCE_TIME_LIMIT
  return common.time_limit(time_limit)


def settle_time(seconds):
  """Returns `seconds` (s), the settle time after DONE, checked: whole control steps, at
  most MAX_SETTLE_TIME."""
  return common.duration('settle_time', seconds, MAX_SETTLE_TIME, allow_zero=True)
