"""The obstacle watch on a stand-in that reports contacts by step: the count of steps in
contact, the first contact kept with its state and time, and a reset forgetting both."""

from cx4_suite.tasks import collisions


class _Model:
  NAMES = {3: 'post', 7: 'left_finger_geom', 9: 'object_geom'}

  def id2name(self, geom, kind):
    assert kind == 'geom'
    return self.NAMES[geom]


class _Physics:
  """Answers `obstacle_contacts` from a list, one entry a step."""

  model = _Model()

  def __init__(self, contacts):
    self.contacts = list(contacts)
    self.now = 0.0

  def obstacle_contacts(self):
    return self.contacts.pop(0)

  def time(self):
    return self.now


def _watch(contacts, states):
  watch, physics = collisions.ObstacleWatch(), _Physics(contacts)
  for step, state in enumerate(states):
    physics.now = 0.02 * (step + 1)
    watch.step(physics, state)
  return watch


def test_no_contact_is_no_collision():
  watch = _watch([[], []], ['APPROACH', 'MOVE'])
  assert not watch.collided and watch.steps == 0 and watch.first is None
  assert watch.reason() == ''


def test_the_first_contact_is_kept_and_every_step_in_contact_counted():
  watch = _watch([[], [(3, 9)], [(3, 7), (3, 9)], [], [(3, 7)]],
                 ['APPROACH', 'MOVE', 'PLACE', 'PLACE', 'RELEASE'])
  assert watch.collided and watch.steps == 3
  assert watch.first == ('post', 'object_geom', 'MOVE', 0.04)
  assert watch.reason() == ("collision: object_geom touched obstacle 'post' in MOVE at 0.04 s"
                            ' (3 control steps in contact)')


def test_a_task_without_states_is_not_named_and_a_reset_forgets():
  watch = _watch([[(3, 7)]], [None])
  assert watch.reason() == ("collision: left_finger_geom touched obstacle 'post' at 0.02 s"
                            ' (1 control steps in contact)')
  watch.reset()
  assert not watch.collided and watch.steps == 0 and watch.reason() == ''
