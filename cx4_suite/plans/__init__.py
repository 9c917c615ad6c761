"""Plans: what the scripted machine does, as values made of primitives.

A plan is a sequence of primitives joined with `+`:

    plan = pick('red') + place('red', 'bin_a') + retreat() + pick('blue') + place('blue', 'bin_b')

`pick` then `place` of one object expand into the chapter's fourteen states
(DONE ends every plan). This package's names are the vocabulary plans are written
in (`primitives`, `states`); its modules hold what is computed from a plan, once:
`geometry` (where the tool goes at the end of each motion), `timing` (how long
each motion and state lasts) and `scene_checks` (what a scene must have for the
plan to run). The machine (`fsm.Machine`) runs the geometry and timing on the
physics, the load-time checks on a layout of the scene.
"""

from cx4_suite.plans.primitives import (AT_REST_SPEED, CONDITIONS, MAX_WAIT, MoveTo, Pick,
                                        Place, Plan, Primitive, Retreat, Wait, from_dict,
                                        goal_name, move_to, object_name, pick, pick_and_place,
                                        place, retreat, wait)
from cx4_suite.plans.states import (APPROACH, DESCEND, DONE, DWELL_A, DWELL_B, DWELL_C,
                                    DWELL_D, DWELL_E, DWELL_F, DWELLS, GRASP, LIFT, MOTIONS,
                                    MOVE, MOVE_TO, PLACE, RELEASE, RETREAT, WAIT)

__all__ = (
    'pick', 'place', 'move_to', 'retreat', 'wait', 'Pick', 'Place', 'MoveTo', 'Retreat', 'Wait',
    'Primitive', 'Plan', 'from_dict', 'pick_and_place', 'object_name', 'goal_name', 'MAX_WAIT',
    'AT_REST_SPEED', 'CONDITIONS', 'APPROACH', 'DWELL_A', 'DESCEND', 'DWELL_B', 'GRASP',
    'DWELL_C', 'LIFT', 'DWELL_D', 'MOVE', 'DWELL_E', 'PLACE', 'DWELL_F', 'RELEASE', 'DONE',
    'MOVE_TO', 'RETREAT', 'WAIT', 'MOTIONS', 'DWELLS')
