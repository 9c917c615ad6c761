"""The exceptions cx4_suite raises for bad input and failed episodes.

Every error derives from `Cx4Error`, and also from the built-in type a caller
would catch without knowing this package (`ValueError`, `TypeError`,
`RuntimeError`), so `except ValueError` keeps working.
"""


class Cx4Error(Exception):
  """Base class of every error raised by cx4_suite."""


class UnknownNameError(Cx4Error, ValueError):
  """A domain, task, camera or other name that does not exist."""


class UnknownParameterError(Cx4Error, TypeError):
  """A keyword argument that a task does not take."""


class InvalidParameterError(Cx4Error, ValueError):
  """A parameter value outside its allowed range, of the wrong type, or not finite.

  Attributes:
    parameter: the parameter's name as the user typed it, where one is known.
    requirement: what the value must be ('must be a finite number in (0, 1]'), or None.
    value: the value refused.
  """

  def __init__(self, message, parameter=None, requirement=None, value=None):
    super().__init__(message)
    self.parameter = parameter
    self.requirement = requirement
    self.value = value

  def __reduce__(self):
    return (type(self), (str(self), self.parameter, self.requirement, self.value))


class InfeasibleGraspError(Cx4Error, ValueError):
  """An object that the gripper cannot hold with the requested grasp."""


class UnreachableTargetError(Cx4Error, ValueError):
  """A target the arm cannot reach with the requested tool orientation."""


class InvalidActionError(Cx4Error, ValueError):
  """An agent's action of the wrong shape, not finite, or outside the action spec."""


class SimulationDivergedError(Cx4Error, RuntimeError):
  """The physics became unstable (NaN or inf state, or MuJoCo's own warnings)."""


class MissingExtraError(Cx4Error, ImportError):
  """An optional dependency (an extra such as cx4_suite[plot]) is not installed."""


class GLUnavailableError(Cx4Error, RuntimeError):
  """No OpenGL backend can render here; the message names the packages to install."""


class OutputFileError(Cx4Error, OSError):
  """A file that failed to be written: a full disk, an I/O error. The message names the
  file; `errno` is the failed call's error number, or None."""


class ResultsFileError(OutputFileError):
  """A results file that failed to read or write: a full disk, an I/O error.

  Attributes:
    errno: the failed call's error number, or None.
  """


class SweepInterruptedError(Cx4Error, RuntimeError):
  """A worker died or the executor stopped before every run finished."""


class EnvironmentClosedError(Cx4Error, RuntimeError):
  """An environment stepped or reset after `close()`, or whose physics was freed."""


class PolicyError(Cx4Error, RuntimeError):
  """A policy that raised when called, or a `--policy` whose module failed to import; the
  original error is the cause (`__cause__`) where it is in this process."""


class TaskFactoryError(Cx4Error, RuntimeError):
  """A task's factory that raised an error of its own (the cause) or returned something
  other than a `dm_control.rl.control.Environment`."""


class DisplayUnavailableError(Cx4Error, RuntimeError):
  """The interactive viewer cannot open a window here."""


class TaskRegistrationError(Cx4Error, ValueError):
  """A task of one's own that cannot be registered or loaded: a name taken or not an
  identifier, a factory that is not a task factory, bad tags, or a 'module:factory' or
  `cx4_suite.tasks` entry point whose import fails."""


class TaskEntryPointWarning(RuntimeWarning):
  """An installed package's `cx4_suite.tasks` entry point failed to load; the other tasks
  are there, and looking the broken one up raises `TaskRegistrationError` with the reason."""
