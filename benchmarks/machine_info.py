"""The CPU a benchmark ran on, for the line that says where its figures came from (no
dependencies: the field's suites run it in their own environment)."""

import platform


def cpu_model():
  """Returns the CPU's model name (/proc/cpuinfo), or what `platform` knows."""
  try:
    with open('/proc/cpuinfo', encoding='utf-8') as info:
      for line in info:
        if line.startswith('model name'):
          return line.split(':', 1)[1].strip()
  except OSError:
    pass
  return platform.processor() or platform.machine()
