"""A wheel built from the repo installs into a fresh venv and loads from outside the repo."""

import pathlib
import subprocess
import sys
import venv

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCRIPT = """
import os
os.chdir(os.path.expanduser('~'))
from cx4_suite import suite, model
env = suite.load('cx4', 'track', task_kwargs={'kp': 1600})
env.reset()
print(model.xml_path().startswith(os.environ['VENV_DIR']), env.physics.model.actuator_gainprm[0, 0])
"""


@pytest.mark.slow
def test_wheel_installs_and_loads_outside_the_repo(tmp_path):
  wheel_dir = tmp_path / 'wheels'
  subprocess.run([sys.executable, '-m', 'pip', 'wheel', '--no-deps', '-q', '-w', str(wheel_dir),
                  str(ROOT)], check=True)
  wheel = next(wheel_dir.glob('cx4_suite-*.whl'))
  env_dir = tmp_path / 'fresh'
  venv.create(env_dir, with_pip=True)
  python = env_dir / 'bin' / 'python'
  subprocess.run([str(python), '-m', 'pip', 'install', '-q', str(wheel)], check=True)
  result = subprocess.run([str(python), '-c', SCRIPT], check=True, capture_output=True,
                          text=True, cwd=tmp_path, env={'VENV_DIR': str(env_dir),
                                                         'HOME': str(tmp_path),
                                                         'MUJOCO_GL': 'egl',
                                                         'PATH': '/usr/bin:/bin'})
  assert result.stdout.split() == ['True', '1600.0']
