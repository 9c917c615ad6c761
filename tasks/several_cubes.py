"""What the scenes of several cubes (`sort`, `stack`) share."""

RETREAT_HEIGHT = 0.08  # m the tool rises after each release before it fetches the next cube
SEPARATION = 0.1  # m between every two cubes and goals a randomised scene draws
RING_CUBE_XY = (0.2466, 0.3903)  # m, a further cube's start on the ring about the base, 0.335 m out
