"""The errors: each a `Cx4Error` and the built-in type a caller would catch without knowing
the package, and an `InvalidParameterError` that crosses processes with its fields."""

import pickle

import pytest

from cx4_suite import errors

BUILT_IN_BASES = {
    errors.UnknownNameError: ValueError,
    errors.UnknownParameterError: TypeError,
    errors.InvalidParameterError: ValueError,
    errors.InfeasibleGraspError: ValueError,
    errors.UnreachableTargetError: ValueError,
    errors.InvalidActionError: ValueError,
    errors.SimulationDivergedError: RuntimeError,
    errors.MissingExtraError: ImportError,
    errors.GLUnavailableError: RuntimeError,
    errors.OutputFileError: OSError,
    errors.ResultsFileError: OSError,
    errors.SweepInterruptedError: RuntimeError,
    errors.EnvironmentClosedError: RuntimeError,
    errors.PolicyError: RuntimeError,
    errors.TaskFactoryError: RuntimeError,
    errors.DisplayUnavailableError: RuntimeError,
    errors.TaskRegistrationError: ValueError,
}


@pytest.mark.parametrize('error, base', BUILT_IN_BASES.items(), ids=lambda e: e.__name__)
def test_every_error_is_a_cx4_error_and_its_built_in_type(error, base):
  assert issubclass(error, errors.Cx4Error) and issubclass(error, base)


def test_every_error_is_listed():
  listed = {value for value in vars(errors).values()
            if isinstance(value, type) and issubclass(value, errors.Cx4Error)}
  assert listed - {errors.Cx4Error} == set(BUILT_IN_BASES)
  assert issubclass(errors.TaskEntryPointWarning, RuntimeWarning)


def test_an_invalid_parameter_keeps_its_fields_through_pickle():
  error = errors.InvalidParameterError('kp must be positive, got -1', parameter='kp',
                                       requirement='must be positive', value=-1)
  copy = pickle.loads(pickle.dumps(error))
  assert type(copy) is errors.InvalidParameterError
  assert str(copy) == 'kp must be positive, got -1'
  assert (copy.parameter, copy.requirement, copy.value) == ('kp', 'must be positive', -1)
  bare = pickle.loads(pickle.dumps(errors.InvalidParameterError('no fields')))
  assert (str(bare), bare.parameter, bare.requirement, bare.value) == ('no fields', None, None,
                                                                       None)
