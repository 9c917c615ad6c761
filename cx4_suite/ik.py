"""Damped-least-squares inverse kinematics for the arm's tool point.

The chapter's algorithm: the Jacobian from `mj_jacSite`, damping lambda, a step
size, and secondary objectives (a weak pull to the joint centres and a push away
from joint limits) projected into the Jacobian's null space so they never fight
the task error. It solves either for position alone (3 DOF) or for position and
tool axis (6 DOF, e.g. top-down with axis (0, 0, -1)).

`DlsIkSolver` iterates to the tolerances (the scripted tasks' knots, the load-time
checks, the joint-mode expert); `DifferentialSolver` takes one damped step a control
step towards a moving target (the ee_delta action mode); `TrackingSolver` starts each
of a `DlsIkSolver`'s solves from a prediction. Both solvers work on a scratch copy of
the arm's data that they own.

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
  # the larger of the tool's and the fingers' axis errors, |axis x target axis| (the tool's
  # 2 - |axis x target axis| more than a quarter turn from its target, so that an opposite
  # tool axis reads 2, not 0); 0 for position-only
  axis_error: float
  iterations: int


class _ScratchArm:
  """One site's joints on a scratch `MjData` the solver owns: what both solvers share.

  The simulation's own data is never touched: callers pass joint angles in and
  get joint angles out. It holds the joints' limits, the tolerances a solve is
  judged by, the scratch data with views into it, and the last directions it
  normalised.
  """

  def __init__(self, mj_model, site_id, qpos_adr, dof_adr, joint_range, damping,
               position_tolerance, axis_tolerance):
    """Builds the scratch arm for the joints at `qpos_adr`/`dof_adr` (contiguous), limited
    to `joint_range` ((n, 2) rad), whose site `site_id` is controlled; see `DlsIkSolver`."""
    self._damping = validation.positive('damping', damping)
    self.position_tolerance = validation.positive('position_tolerance', position_tolerance)
    self.axis_tolerance = validation.positive('axis_tolerance', axis_tolerance)
    qpos_adr, dof_adr = np.asarray(qpos_adr), np.asarray(dof_adr)
    if np.any(np.diff(qpos_adr) != 1) or np.any(np.diff(dof_adr) != 1):
      raise ValueError(f'IK joints must be contiguous, got qpos {qpos_adr}, dofs {dof_adr}')
    self._model = mj_model
    self._site_id = site_id
    self._first_qpos = int(qpos_adr[0])
    self._first_dof = int(dof_adr[0])
    self.n_joints = len(qpos_adr)
    self.lower = np.array(joint_range[:, 0], dtype=float)
    self.upper = np.array(joint_range[:, 1], dtype=float)
    self._lower_values = self.lower.tolist()
    self._make_scratch()
    self._error = np.zeros(6)
    self._recent_units = []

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


class DlsIkSolver(_ScratchArm):
  """Solves IK for one site of a model by damped least squares, iterated to convergence."""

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
    super().__init__(mj_model, site_id, qpos_adr, dof_adr, joint_range, damping,
                     position_tolerance, axis_tolerance)
    self._step_size = validation.number_in_range('step_size', step_size, 0.0, 1.0)
    self._max_iterations = int(validation.positive('max_iterations', max_iterations))
    self._stall_ratio = (None if stall_ratio is None else
                         validation.number_in_range('stall_ratio', stall_ratio, 0.0, 1.0,
                                                    high_inclusive=False))
    n = self.n_joints
    self._centers = (self.lower + self.upper) / 2
    self._span_values = (self.upper - self.lower).tolist()
    self._target_values = [0.0, 0.0, 0.0]
    self._error_values = (0.0,) * 6
    self._target_axis_values = None  # of the last solve with a tool axis
    self._finger_axis_values = None
    self._work = {rows: _Workspace(rows, n, self._damping) for rows in (3, 6)}
    self._bias = np.zeros(n)
    self._scratch = np.zeros(n)
    self._step = np.zeros(n)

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
    axis_error = _tool_axis_error(math.sqrt(ax * ax + ay * ay + az * az),
                                  bx * xx + by * xy + bz * xz)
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
  correct, so a solve takes few iterations: benchmarks/agents.py counts 0.84-0.85
  a control step for ee_delta's 'converged' IK under the expert, against 3.03 under
  a random policy (BENCHMARKS.md). Predict only fully constrained solves (position
  and tool axis): in a redundant one the change also carries the null-space pull,
  which the prediction would repeat and grow into a drift.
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


def arm_solver(physics, **options):
  """Returns a `DlsIkSolver` for the arm's six joints and tool point of a cx4 `Physics`."""
  return DlsIkSolver(physics.model.ptr, physics.end_effector_id, physics.arm_qpos_adr,
                     physics.arm_dof_adr, physics.arm_joint_range, **options)


# The differential solver's least and largest damping. Its steps are small, so it needs
# less damping than a solve from afar: DAMPING left 0.5 mm of a 3 mm step undone where the
# arm starts the agents' episodes, this 0.12 mm; below 0.005 a random policy's references
# out of reach swung the joints.
DIFFERENTIAL_DAMPING = 0.01
DIFFERENTIAL_MAX_DAMPING = 0.15


class DifferentialSolver(_ScratchArm):
  """Differential IK: one damped-least-squares step a control step towards a moving target.

  For a reference that moves a few millimetres a control step (the `ee_delta` action
  mode), as an operational-space controller does: each `step` takes one damped Newton step
  (the full step) from the last step's joints towards the new target, with the tool axis
  and the finger axis constrained (six rows, no null space). What one step leaves (the
  damping's share along the Jacobian's weaker directions, and the second order of a step's
  motion) the next steps correct, so the joints converge over steps instead of within
  each; a target within the tolerances of the last joints takes no step. The solver keeps
  its joints (`joints`) from step to step; `reset` sets them.

  The damping adapts, as Levenberg-Marquardt's does, to a target out of reach: a full
  step towards a target beyond the stretched arm overshoots the singularity, and the next
  one overshoots back, so each step checks how far the last one brought the joints towards
  the last target. Where it cut the error to less than `shrink_ratio` of what it was, the
  damping falls back towards `damping`; where it left more than `grow_ratio` of it (no
  progress: an overshoot, or the nearest point within reach already reached), the damping
  grows, by `factor` a step, up to `max_damping`, so the joints settle where the target is
  nearest instead of swinging across the singularity. A target within reach is always
  approached far faster than `shrink_ratio`: its steps keep `damping`.
  """

  def __init__(self, mj_model, site_id, qpos_adr, dof_adr, joint_range,
               damping=DIFFERENTIAL_DAMPING, position_tolerance=POSITION_TOLERANCE,
               axis_tolerance=AXIS_TOLERANCE, max_damping=DIFFERENTIAL_MAX_DAMPING,
               factor=4.0, shrink_ratio=0.5, grow_ratio=0.9):
    """Builds a solver for the joints at `qpos_adr`/`dof_adr` (see `DlsIkSolver`), which
    must be all the joints that move the site.

    Args:
      damping: the least damping, lambda of the damped pseudo-inverse.
      max_damping: the largest damping, towards a target out of reach.
      factor: what the damping's square is multiplied or divided by a step.
      shrink_ratio, grow_ratio: the share of the last step's error that it left, below
        which the damping falls, and above which it grows.
    """
    super().__init__(mj_model, site_id, qpos_adr, dof_adr, joint_range, damping,
                     position_tolerance, axis_tolerance)
    self._min_lambda2 = self._damping ** 2
    self._max_lambda2 = validation.positive('max_damping', max_damping) ** 2
    if self._max_lambda2 < self._min_lambda2:
      raise errors.InvalidParameterError(
          f'max_damping must be at least damping ({damping}), got {max_damping}')
    self._factor = validation.number_in_range('factor', factor, 1.0, None)
    self._shrink2 = validation.number_in_range('shrink_ratio', shrink_ratio, 0.0, 1.0) ** 2
    self._grow2 = validation.number_in_range('grow_ratio', grow_ratio, shrink_ratio, 1.0) ** 2
    moving = _ancestor_dofs(mj_model, int(mj_model.site_bodyid[site_id]))
    if not moving <= set(range(self._first_dof, self._first_dof + self.n_joints)):
      raise ValueError(f'dofs {sorted(moving)} move the site; the solver controls dofs'
                       f' {self._first_dof} to {self._first_dof + self.n_joints - 1}')
    nv = mj_model.nv
    self._jacobian = np.zeros((6, nv))  # every dof's column: those that do not move the site
    self._damped = np.zeros((6, 6))  # stay zero; J J^T + lambda^2 I, then its factor
    self._solution = np.zeros(6)
    self._full_step = np.zeros(nv)
    self._make_views()
    self._upper_values = self.upper.tolist()
    self._set_lambda2(self._min_lambda2)
    self._tool_axis_given = self._tool_axis = None  # the last tool axis given, and its unit
    self._last_targets = None  # the last step's targets, while its outcome is unjudged
    self._last_error2 = 0.0  # the squared error its step started from
    self.position_error = 0.0  # m, the last step's target from the joints it started at
    self.axis_error = 0.0  # the same for the axes, the larger of |axis x target axis|
    self.stepped = False  # whether the last `step` moved the joints

  def _make_views(self):
    """Makes the views into the step's arrays: the Jacobian's position and rotation rows
    (mj_jacSite's outputs), J J^T flat, and the arm's part of a step over every dof."""
    self._jacobian_position, self._jacobian_rotation = self._jacobian[:3], self._jacobian[3:]
    self._damped_flat = self._damped.reshape(-1)
    self._arm_step = self._full_step[self._first_dof:self._first_dof + self.n_joints]

  def __getstate__(self):
    """Returns the solver's state: as `DlsIkSolver`'s, but the joints kept, which live in
    the scratch data and carry from one step to the next."""
    state = super().__getstate__()
    state['joints'] = self._qpos.copy()
    return state

  def __setstate__(self, state):
    state = dict(state)
    joints = state.pop('joints')
    super().__setstate__(state)
    self._make_views()  # a copy's views would be detached copies of their arrays
    self._qpos[:] = joints

  def _set_lambda2(self, lambda2):
    """Sets the damping's square and the diagonal added to J J^T."""
    self.lambda2 = lambda2
    self._diagonal = (lambda2 * np.eye(6)).reshape(-1)

  @property
  def joints(self):
    """The joints (rad) the last step left: a view, valid until the next `step` or `reset`."""
    return self._qpos

  def reset(self, joints):
    """Starts from `joints` (rad), kept within the joint limits, with the least damping."""
    np.maximum(joints, self.lower, out=self._qpos)
    np.minimum(self._qpos, self.upper, out=self._qpos)
    self._set_lambda2(self._min_lambda2)
    self._last_targets = None
    self.position_error = self.axis_error = 0.0
    self.stepped = False

  def step(self, target_position, target_axis, finger_axis):
    """Moves the joints one damped step towards `target_position` (m) with the tool axis
    along `target_axis` and the finger axis along `finger_axis` (world directions, as in
    `DlsIkSolver.solve`); returns the joints (`joints`). Sets `position_error` and
    `axis_error` to the target's errors from the joints before the step."""
    if target_axis is not self._tool_axis_given or type(target_axis) is not tuple:  # pylint: disable=unidiomatic-typecheck
      self._tool_axis_given, self._tool_axis = target_axis, self._unit(target_axis)
    # Plain floats, inline: at a step's cost, numpy's and Python's per-call overheads are
    # what there is to save. The tool axis a is the site's -X, the finger axis c its Z;
    # a turns towards b by b x x_site, c towards d by c x d (as DlsIkSolver's errors).
    tx, ty, tz = target_position
    bx, by, bz = self._tool_axis
    dx, dy, dz = finger_axis
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    mujoco.mj_kinematics(self._model, self._data)
    site = sx, sy, sz = self._site_position.tolist()
    matrix = xx, _, zx, xy, _, zy, xz, _, zz = self._site_matrix.tolist()
    if self._last_targets is not None:
      self._adapt_damping(site, matrix)
    ex, ey, ez = tx - sx, ty - sy, tz - sz
    ax, ay, az = by * xz - bz * xy, bz * xx - bx * xz, bx * xy - by * xx
    fx, fy, fz = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
    error2 = ex * ex + ey * ey + ez * ez
    self.position_error = position_error = math.sqrt(error2)
    self.axis_error = axis_error = max(
        _tool_axis_error(math.sqrt(ax * ax + ay * ay + az * az), bx * xx + by * xy + bz * xz),
        math.sqrt(fx * fx + fy * fy + fz * fz))
    self._last_targets = None
    self.stepped = False
    if ((position_error < self.position_tolerance and axis_error < self.axis_tolerance)
        or not math.isfinite(position_error + axis_error)):
      return self._qpos
    rx, ry, rz = ax + fx, ay + fy, az + fz
    self._error[:] = (ex, ey, ez, rx, ry, rz)
    self._last_targets = ((tx, ty, tz), (bx, by, bz), (dx, dy, dz))
    self._last_error2 = error2 + rx * rx + ry * ry + rz * rz
    return self._take_step()

  def _adapt_damping(self, site, matrix):
    """Judges the last step by its own targets, from the site's position and rotation
    matrix (row-major) it reached: grows the damping where it left more than `grow_ratio`
    of its error, lets it fall where it left less than `shrink_ratio`."""
    sx, sy, sz = site
    xx, _, zx, xy, _, zy, xz, _, zz = matrix
    (px, py, pz), (qx, qy, qz), (fx, fy, fz) = self._last_targets
    ex, ey, ez = px - sx, py - sy, pz - sz
    rx = qy * xz - qz * xy + zy * fz - zz * fy
    ry = qz * xx - qx * xz + zz * fx - zx * fz
    rz = qx * xy - qy * xx + zx * fy - zy * fx
    ratio2 = (ex * ex + ey * ey + ez * ez + rx * rx + ry * ry + rz * rz) / self._last_error2
    if ratio2 > self._grow2 and self.lambda2 < self._max_lambda2:
      self._set_lambda2(min(self._max_lambda2, self.lambda2 * self._factor))
    elif ratio2 < self._shrink2 and self.lambda2 > self._min_lambda2:
      self._set_lambda2(max(self._min_lambda2, self.lambda2 / self._factor))

  def _take_step(self):
    """Moves the joints by dq = J^T (J J^T + lambda^2 I)^-1 e for the error `_error` (a
    square J leaves no null space), within their limits; returns them."""
    # MuJoCo's own matrix functions: for 6x6 they cost less than numpy's calls.
    model, data = self._model, self._data
    jacobian, damped, solution = self._jacobian, self._damped, self._solution
    mujoco.mj_comPos(model, data)
    mujoco.mj_jacSite(model, data, self._jacobian_position, self._jacobian_rotation,
                      self._site_id)
    mujoco.mju_mulMatMatT(damped, jacobian, jacobian)
    mujoco.mju_addTo(self._damped_flat, self._diagonal)
    mujoco.mju_cholFactor(damped, 0.0)
    mujoco.mju_cholSolve(solution, damped, self._error)
    mujoco.mju_mulMatTVec(self._full_step, jacobian, solution)
    qpos = self._qpos
    mujoco.mju_addTo(qpos, self._arm_step)
    # Within the limits, compared as floats: cheaper than two numpy calls, and rare to act.
    i = 0
    for value, low, high in zip(qpos.tolist(), self._lower_values, self._upper_values):
      if value < low:
        qpos[i] = low
      elif value > high:
        qpos[i] = high
      i += 1
    self.stepped = True
    return qpos


def _tool_axis_error(turn, along_x):
  """Returns the tool axis's error from the norm `turn` of the rotation b x x_site that turns
  it (-x_site) towards its target b, and b . x_site (`along_x`): `turn`, sin of the angle
  between them, within a quarter turn, and 2 - `turn` beyond, so that the error grows with
  the angle all the way to an opposite axis (2), where the rotation vanishes.

  The finger axis needs no such care: the fingers grip alike either way round.
  """
  return 2.0 - turn if along_x > 0.0 else turn


def _ancestor_dofs(mj_model, body):
  """Returns the set of dofs of `body` and its ancestors: the dofs that move it."""
  dofs = set()
  while body > 0:
    start = int(mj_model.body_dofadr[body])
    dofs.update(range(start, start + int(mj_model.body_dofnum[body])))
    body = int(mj_model.body_parentid[body])
  return dofs


def differential_arm_solver(physics, **options):
  """Returns a `DifferentialSolver` for the arm's six joints and tool point of a cx4 `Physics`."""
  return DifferentialSolver(physics.model.ptr, physics.end_effector_id, physics.arm_qpos_adr,
                            physics.arm_dof_adr, physics.arm_joint_range, **options)
