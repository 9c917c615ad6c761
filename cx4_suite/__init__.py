"""cx4_suite: a dm_control suite domain for a six-joint arm doing pick-and-place.

    import cx4_suite
    env = cx4_suite.suite.load('cx4', 'pick_place')
    result = cx4_suite.run_episode(env)
    results = cx4_suite.evaluate('pick_place', {'v_max': 0.1}, episodes=3)
    agent = cx4_suite.suite.load('cx4', 'pick_place', task_kwargs={'controller': 'agent'})
    result = cx4_suite.run_episode(agent, cx4_suite.expert_policy(agent))
    records = cx4_suite.sweep('pick_place', {'v_max': [0.05, 0.1]}, out='runs.jsonl')

Importing registers nothing with dm_control or Gymnasium (see `register` and
`cx4_suite.gym.register_gym_envs`) and loads no OpenGL driver: dm_control's
rendering backend is loaded when something first renders, and then, on a Linux
machine without a display, MUJOCO_GL is set to a headless backend if unset
(see `cx4_suite._gl`).

`cx4_suite.sweep` is the function `cx4_suite.sweeps.sweep`; the module
`cx4_suite.sweeps` also streams sweeps (`sweeps.stream`) and makes executors.
"""

from cx4_suite import _gl  # pylint: disable=unused-import  # first: defers dm_control's GL backend
from cx4_suite import suite
from cx4_suite.episodes import expert_policy
from cx4_suite.evaluation import EpisodeResult
from cx4_suite.evaluation import evaluate
from cx4_suite.evaluation import run_episode
from cx4_suite.suite import register
from cx4_suite.suite import register_task
from cx4_suite.sweeps import sweep

__all__ = ['EpisodeResult', 'evaluate', 'expert_policy', 'register', 'register_task',
           'run_episode', 'suite', 'sweep']
