"""Damped-least-squares inverse kinematics for the arm's tool point.

The chapter's algorithm: the Jacobian from `mj_jacSite`, damping lambda, a step
size, and secondary objectives (a weak pull to the joint centres and a push away
from joint limits) projected into the Jacobian's null space so they never fight
the task error. It solves either for position alone (3 DOF) or for position and
tool axis (6 DOF, e.g. top-down with axis (0, 0, -1)).

Written for the per-step path: the scratch `MjData` and every work array are made
once; an iteration runs only the kinematics the Jacobian needs (`mj_kinematics`
and `mj_comPos`, not a full `mj_forward`) and allocates no arrays.
"""

import math
from typing import NamedTuple

import mujoco
import numpy as np

from cx4_suite import errors
from cx4_suite import validation

DAMPING = 0.02  # lambda of the damped pseudo-inverse
STEP_SIZE = 0.6  # fraction of the damped Newton step taken per iteration
MAX_ITERATIONS = 300
POSITION_TOLERANCE = 1e-4  # m
AXIS_TOLERANCE = 5e-3  # |tool axis x target axis|, about 0.3 degrees
CENTER_WEIGHT = 0.01  # pull towards the joint centres, per rad of offset
LIMIT_WEIGHT = 0.3  # push away from a joint limit, at the limit itself
LIMIT_MARGIN = 0.15  # fraction of a joint's range near each limit where the push acts


# What `DlsIkSolver._make_scratch` makes: left out of a copy, made anew in it.
_SCRATCH = ('_data', '_qpos', '_site_position', '_site_matrix', '_jacp', '_jacr', '_jacp_arm',
            '_jacr_arm')


class IkResult(NamedTuple):
  """Outcome of one IK solve."""
  joint_positions: np.ndarray  # rad, the solution (or the best iterate if not converged)
  converged: bool
  position_error: float  # m, remaining distance to the target
  axis_error: float  # largest |axis x target axis| (tool, finger); 0 for position-only
  iterations: int


class DlsIkSolver:
  """Solves IK for one site of a model on a scratch `MjData` that it owns.

  The simulation's own data is never touched: callers pass joint angles in and
  get joint angles out.
  """

  def __init__(self, mj_model, site_id, qpos_adr, dof_adr, joint_range,
               damping=DAMPING, step_size=STEP_SIZE, max_iterations=MAX_ITERATIONS,
               position_tolerance=POSITION_TOLERANCE, axis_tolerance=AXIS_TOLERANCE,
               stall_ratio=None):
    """Builds a solver for the joints at `qpos_adr`/`dof_adr`, limited to `joint_range`.

    Args:
      mj_model: a `mujoco.MjModel`.
      site_id: id of the site whose position (and -X axis) is controlled.
      qpos_adr: the controlled joints' qpos addresses, contiguous.
      dof_adr: the controlled joints' dof addresses, contiguous.
      joint_range: (n, 2) array of joint limits (rad).
      damping, step_size, max_iterations, position_tolerance, axis_tolerance: see
        the module constants.
      stall_ratio: None, or a number in (0, 1): a solve then also stops, not
        converged, once an iteration leaves every error still above its tolerance
        above `stall_ratio` times its value before: the target is out of reach and
        the iteration has come as near as it will. A reachable target's errors fall
        by far more per iteration.
    """
    self._damping = validation.positive('damping', damping)
    self._step_size = validation.number_in_range('step_size', step_size, 0.0, 1.0)
    self._max_iterations = int(validation.positive('max_iterations', max_iterations))
    self.position_tolerance = validation.positive('position_tolerance', position_tolerance)
    self.axis_tolerance = validation.positive('axis_tolerance', axis_tolerance)
    self._stall_ratio = (None if stall_ratio is None else
                         validation.number_in_range('stall_ratio', stall_ratio, 0.0, 1.0,
                                                    high_inclusive=False))
    qpos_adr, dof_adr = np.asarray(qpos_adr), np.asarray(dof_adr)
    n = len(qpos_adr)
    if np.any(np.diff(qpos_adr) != 1) or np.any(np.diff(dof_adr) != 1):
      raise ValueError(f'IK joints must be contiguous, got qpos {qpos_adr}, dofs {dof_adr}')
    self._model = mj_model
    self._site_id = site_id
    self._first_qpos = int(qpos_adr[0])
    self._first_dof = int(dof_adr[0])
    self.n_joints = n
    self.lower = np.array(joint_range[:, 0], dtype=float)
    self.upper = np.array(joint_range[:, 1], dtype=float)
    self._centers = (self.lower + self.upper) / 2
    self._lower_values = self.lower.tolist()
    self._span_values = (self.upper - self.lower).tolist()
    self._make_scratch()
    self._error = np.zeros(6)
    self._target_values = [0.0, 0.0, 0.0]
    self._error_values = (0.0,) * 6
    self._target_axis_values = (0.0, 0.0, -1.0)
    self._finger_axis_values = None
    self._recent_units = []
    self._work = {rows: _Workspace(rows, n, self._damping) for rows in (3, 6)}
    self._bias = np.zeros(n)
    self._scratch = np.zeros(n)
    self._step = np.zeros(n)

  def _make_scratch(self):
    """Makes the scratch `MjData`, the Jacobian buffers, and the views into both.

    Views made once: each attribute access on MjData builds a new array object,
    which the solve loop would otherwise pay for.
    """
    n, site = self.n_joints, self._site_id
    self._data = mujoco.MjData(self._model)
    self._qpos = self._data.qpos[self._first_qpos:self._first_qpos + n]
    self._site_position = self._data.site_xpos[site]
    self._site_matrix = self._data.site_xmat[site]
    self._jacp = np.zeros((3, self._model.nv))
    self._jacr = np.zeros((3, self._model.nv))
    dofs = slice(self._first_dof, self._first_dof + n)
    self._jacp_arm = self._jacp[:, dofs]
    self._jacr_arm = self._jacr[:, dofs]

  def __getstate__(self):
    """Returns the solver's state without the scratch data and the views into it.

    A copy (deepcopy or pickle) would otherwise hold detached arrays in place of
    views; the scratch data carries nothing from one solve to the next (each
    solve starts by writing the joints), so it is made anew.
    """
    state = self.__dict__.copy()
    for name in _SCRATCH:
      del state[name]
    return state

  def __setstate__(self, state):
    self.__dict__.update(state)
    self._make_scratch()

  def solve(self, initial_joints, target_position, target_axis=None, finger_axis=None):
    """Returns the joint angles that put the site at `target_position`.

    Args:
      initial_joints: the start of the iteration (rad), e.g. the previous solution.
      target_position: world position (m) for the site.
      target_axis: optional world direction for the tool axis (the site's -X);
        None solves for position only.
      finger_axis: optional world direction, perpendicular to `target_axis`, for
        the site's Z axis (along which the fingers separate); with it the
        orientation is fully given. Needs `target_axis`.

    Returns:
      An `IkResult`; `converged` is False when the target was not reached within
      the tolerances (unreachable, singular, or the iteration diverged), and the
      errors then say by how much.
    """
    self._target_values = _floats(target_position)
    with_axis = target_axis is not None
    if with_axis:
      self._target_axis_values = self._unit(target_axis)
    self._finger_axis_values = None if finger_axis is None else self._unit(finger_axis)
    work = self._work[6 if with_axis else 3]
    jacobian = work.jacobian
    error = self._error[:work.rows]
    np.maximum(initial_joints, self.lower, out=self._qpos)
    np.minimum(self._qpos, self.upper, out=self._qpos)

    model, data = self._model, self._data
    position_error = axis_error = math.inf
    iterations = 0
    while True:
      mujoco.mj_kinematics(model, data)
      last_position, last_axis = position_error, axis_error
      position_error, axis_error = self._compute_error(with_axis)
      converged = (position_error < self.position_tolerance
                   and axis_error < self.axis_tolerance)
      if converged or iterations == self._max_iterations:
        break
      if self._stall_ratio is not None and self._stalled(last_position, last_axis,
                                                         position_error, axis_error):
        break
      error[:] = self._error_values[:work.rows]
      mujoco.mj_comPos(model, data)  # the Jacobian's dof axes; the error needs none
      mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self._site_id)
      jacobian[:3] = self._jacp_arm
      if with_axis:
        jacobian[3:] = self._jacr_arm
      if not self._take_step(jacobian, error, work):
        break
      iterations += 1
    return IkResult(self._qpos.copy(), converged, position_error, axis_error, iterations)

  def _stalled(self, last_position, last_axis, position_error, axis_error):
    """Whether no error above its tolerance fell below `stall_ratio` times its last value."""
    ratio = self._stall_ratio
    return not ((position_error >= self.position_tolerance
                 and position_error <= ratio * last_position)
                or (axis_error >= self.axis_tolerance and axis_error <= ratio * last_axis))

  def forget(self):
    """Forgets the last Jacobian, so that `position_step` predicts nothing until the next."""
    for work in self._work.values():
      work.factored = False

  def position_step(self, displacement, out):
    """Writes into `out` the joint change (rad) that moves the site by `displacement` (m) to
    first order, by the damped pseudo-inverse of the last position-only solve's Jacobian.

    Only the task-space motion is extrapolated, none of the null-space pull, so a
    redundant solve started from it does not drift. Zero before any Jacobian.
    """
    work = self._work[3]
    if not work.factored:
      out[:] = 0.0
      return
    np.copyto(work.rhs, displacement)
    work.solve(work.rhs)
    np.matmul(work.jacobian.T, work.solution, out=out)

  def _unit(self, direction):
    """Returns `direction` normalised, as a tuple of floats.

    The last two directions are remembered: the callers pass the same tool and
    finger axes every control step, and normalising costs more than comparing.
    """
    direction = tuple(_floats(direction))
    for known, unit in self._recent_units:
      if known == direction:
        return unit
    x, y, z = direction
    norm = math.sqrt(x * x + y * y + z * z)
    unit = (x / norm, y / norm, z / norm)
    self._recent_units = [(direction, unit)] + self._recent_units[:1]
    return unit

  def _compute_error(self, with_axis):
    """Returns (position error, axis error) norms; keeps the error vector's entries.

    Plain-float arithmetic: numpy's per-call overhead costs more than the maths here.
    """
    tx, ty, tz = self._target_values
    sx, sy, sz = self._site_position.tolist()
    ex, ey, ez = tx - sx, ty - sy, tz - sz
    position_error = math.sqrt(ex * ex + ey * ey + ez * ez)
    if not with_axis:
      self._error_values = (ex, ey, ez)
      return position_error, 0.0
    # Tool axis a = -x_site; the rotation that turns a towards b is a x b = b x x_site.
    bx, by, bz = self._target_axis_values
    matrix = self._site_matrix.tolist()  # row-major: the site's axes are its columns
    xx, xy, xz = matrix[0], matrix[3], matrix[6]
    ax, ay, az = by * xz - bz * xy, bz * xx - bx * xz, bx * xy - by * xx
    axis_error = math.sqrt(ax * ax + ay * ay + az * az)
    if self._finger_axis_values is not None:
      # The finger axis c = z_site turns towards d by the rotation c x d.
      dx, dy, dz = self._finger_axis_values
      zx, zy, zz = matrix[2], matrix[5], matrix[8]
      fx, fy, fz = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
      axis_error = max(axis_error, math.sqrt(fx * fx + fy * fy + fz * fz))
      ax, ay, az = ax + fx, ay + fy, az + fz
    self._error_values = (ex, ey, ez, ax, ay, az)
    return position_error, axis_error

  def _take_step(self, jacobian, error, work):
    """Moves the scratch joints one damped step; returns False if it went non-finite."""
    step, bias, scratch = self._step, self._bias, self._scratch
    # dq = step_size * J^T (J J^T + lambda^2 I)^-1 e
    work.factor(jacobian)
    work.solve(error)
    np.matmul(jacobian.T, work.solution, out=step)
    step *= self._step_size

    # Secondary objectives, projected into the null space with the damped projector
    # P b = b - J^T (JJ^T + l^2)^-1 J b. P leaks l^2 / (s^2 + l^2) of b into the task
    # space along a singular direction s; near a singularity that leak stalls the
    # solve short of the tolerance, so P is applied twice, which squares the leak.
    # A Jacobian with as many rows as joints (position and tool axis) leaves no null
    # space: the objectives would only leak, so they are left out.
    q = self._qpos
    if work.rows >= self.n_joints:
      step += q
      return self._clamp(step)
    np.subtract(self._centers, q, out=bias)
    bias *= CENTER_WEIGHT
    self._add_limit_push(bias)
    for _ in range(2):
      np.matmul(jacobian, bias, out=work.rhs)
      work.solve(work.rhs)
      np.matmul(jacobian.T, work.solution, out=scratch)
      bias -= scratch
    step += bias
    step += q
    return self._clamp(step)

  def _clamp(self, joints):
    """Writes `joints` into the scratch joints within their limits; False if not finite."""
    if not math.isfinite(joints.sum()):
      return False
    # np.maximum/np.minimum: np.clip's Python wrapper costs more than both together.
    np.maximum(joints, self.lower, out=self._qpos)
    np.minimum(self._qpos, self.upper, out=self._qpos)
    return True

  def _add_limit_push(self, bias):
    """Adds a push away from whichever limit a joint is within LIMIT_MARGIN of."""
    for i, (q, low, span) in enumerate(zip(self._qpos.tolist(), self._lower_values,
                                           self._span_values)):
      normalised = (q - low) / span
      if normalised < LIMIT_MARGIN:
        bias[i] += LIMIT_WEIGHT * ((LIMIT_MARGIN - normalised) / LIMIT_MARGIN) ** 2
      elif normalised > 1.0 - LIMIT_MARGIN:
        bias[i] -= LIMIT_WEIGHT * ((normalised - 1.0 + LIMIT_MARGIN) / LIMIT_MARGIN) ** 2


class _Workspace:
  """Preallocated arrays for one task-space size (3 or 6 rows) of the damped solve, and the
  Jacobian of its last factorisation."""

  def __init__(self, rows, n_joints, damping):
    self.rows = rows
    self.jacobian = np.zeros((rows, n_joints))
    self.damped = np.zeros((rows, rows))
    self.damping_diagonal = damping ** 2 * np.eye(rows)
    self.solution = np.zeros(rows)
    self.rhs = np.zeros(rows)
    self.factored = False

  def factor(self, jacobian):
    """Cholesky-factors J J^T + lambda^2 I in place."""
    np.matmul(jacobian, jacobian.T, out=self.damped)
    self.damped += self.damping_diagonal
    mujoco.mju_cholFactor(self.damped, 0.0)
    self.factored = True

  def solve(self, vector):
    """Sets `solution` to (J J^T + lambda^2 I)^-1 vector, using the last factorisation."""
    mujoco.mju_cholSolve(self.solution, self.damped, vector)


def _floats(vector):
  """Returns a numpy array's or a sequence's entries as a list of floats."""
  if isinstance(vector, np.ndarray):
    return vector.tolist()
  return [float(value) for value in vector]


class TrackingSolver:
  """Follows a target that moves a little every control step.

  Each solve starts from the previous solution, and with `predict` from the
  previous solution plus its change, a first-order prediction: along a smooth
  Cartesian path it leaves the iteration a fraction of the step's motion to
  correct, so most solves take no iteration or one (benchmarks/run_benchmarks.py
  counts them). Predict only fully constrained solves (position and tool axis):
  in a redundant one the change also carries the null-space pull, which the
  prediction would repeat and grow into a drift.
  """

  def __init__(self, solver, predict=True):
    self.solver = solver
    self.predict = predict
    self.joints = np.zeros(solver.n_joints)
    self._change = np.zeros(solver.n_joints)
    self._guess = np.zeros(solver.n_joints)

  def reset(self, joints):
    """Starts over from `joints` (rad) with no predicted motion."""
    np.copyto(self.joints, joints)
    self._change[:] = 0.0

  def settle(self):
    """Forgets the predicted motion, e.g. at the start of a new segment."""
    self._change[:] = 0.0

  def solve(self, target_position, target_axis=None, finger_axis=None):
    """Returns the `IkResult` for this step's target and keeps its solution."""
    np.add(self.joints, self._change, out=self._guess)
    result = self.solver.solve(self._guess, target_position, target_axis, finger_axis)
    if self.predict:
      np.subtract(result.joint_positions, self.joints, out=self._change)
    np.copyto(self.joints, result.joint_positions)
    return result


def check_reachable(solver, initial_joints, targets, target_axis=None):
  """Raises `UnreachableTargetError` unless every named target can be reached.

  Args:
    solver: a `DlsIkSolver`.
    initial_joints: where the first solve starts (rad); each later one starts
      from the previous solution, as a trajectory through the targets would.
    targets: sequence of (name, position) pairs.
    target_axis: the tool axis required at every target, or None.
  """
  joints = np.asarray(initial_joints, dtype=float)
  for name, position in targets:
    result = solver.solve(joints, position, target_axis)
    if not result.converged:
      raise errors.UnreachableTargetError(
          f'{name} target {np.round(position, 4).tolist()} m is unreachable'
          f' with tool axis {target_axis}: remaining position error'
          f' {result.position_error:.4f} m (allowed {solver.position_tolerance:g}),'
          f' axis error {result.axis_error:.4f} (allowed {solver.axis_tolerance:g})')
    joints = result.joint_positions


def arm_solver(physics, **options):
  """Returns a `DlsIkSolver` for the arm's six joints and tool point of a cx4 `Physics`."""
  return DlsIkSolver(physics.model.ptr, physics.end_effector_id, physics.arm_qpos_adr,
                     physics.arm_dof_adr, physics.arm_joint_range, **options)
