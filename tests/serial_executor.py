"""An executor for sweeps in the test's own process: each call runs as it is submitted."""

import concurrent.futures


class SerialExecutor:
  """An executor that runs everything in this process, in order."""

  def map(self, function, *iterables):
    return map(function, *iterables)

  def submit(self, function, *args):
    future = concurrent.futures.Future()
    future.set_result(function(*args))
    return future

  def __enter__(self):
    return self

  def __exit__(self, *exc):
    return False
