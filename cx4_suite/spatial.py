"""MuJoCo's spatial velocities on plain floats, the same operations as its own functions."""


def point_velocity(cvel, point, com):
  """Returns the world linear velocity (m/s, three floats) of `point` (m, world) fixed to a
  body of velocity `cvel` (MuJoCo's `cvel` row: angular, then linear at `com`, the centre
  of mass of the body's tree): the linear part of `mj_objectVelocity` in world
  coordinates, worked out in its order of operations, bit for bit its result."""
  wx, wy, wz, vx, vy, vz = cvel
  dx, dy, dz = point[0] - com[0], point[1] - com[1], point[2] - com[2]
  return [vx - (dy * wz - dz * wy), vy - (dz * wx - dx * wz), vz - (dx * wy - dy * wx)]
