"""Why an episode did not succeed: the kinds of failure every task reports, and their form.

A task's `failure_reason` is '' once the episode has succeeded, else
'kind: detail': one of KINDS, a colon, and what happened in words and numbers
(`reason`). The kind is what a table of outcomes counts (README, Evaluation);
the detail is for the reader. A reason may end in another: an agent's episode
the time limit ended reads 'timeout: ...; off_goal: ...'.
"""

GRASP_MISSED = 'grasp_missed'
NOT_LIFTED = 'not_lifted'
DROPPED = 'dropped'
FINGERS_IN_OBJECT = 'fingers_in_object'
TRACKING = 'tracking'
TIMEOUT = 'timeout'
OFF_GOAL = 'off_goal'
NOT_RELEASED = 'not_released'
MOVING = 'moving'
COLLISION = 'collision'
WAIT_TIMEOUT = 'wait_timeout'

# Each kind and what it means, in the order the README lists them.
KINDS = {
    GRASP_MISSED: 'the closed fingers did not hold the object',
    NOT_LIFTED: 'the object did not rise with the gripper in LIFT',
    DROPPED: 'the object left the grasp while it was carried',
    FINGERS_IN_OBJECT: 'a finger pad sank into the object',
    TRACKING: 'the tool point fell farther behind its command than the task allows',
    TIMEOUT: 'the time limit ended the episode (in the state named, or with the outcome then)',
    OFF_GOAL: 'the object, the tool point or the arm ended off its goal (by the distance given)',
    NOT_RELEASED: 'the episode ended with the object still held',
    MOVING: 'the episode ended with the object still moving',
    COLLISION: 'the robot or an object touched an obstacle (named, with the part and state)',
    WAIT_TIMEOUT: "a plan's wait(until=...) did not see its condition within its seconds",
}


def reason(kind, detail):
  """Returns the failure reason 'kind: detail'.

  Raises:
    ValueError: for a kind that is not one of KINDS.
  """
  if kind not in KINDS:
    raise ValueError(f'failure kind {kind!r} is not one of {", ".join(KINDS)}')
  return f'{kind}: {detail}'

