"""Writes the README's figures into docs/.

    .venv/bin/python docs/make_figures.py      (or: make figures)

pick_place.png, a frame mid-carry; pick_place_episode.png, the scripted
episode's speed, acceleration, tracking error and state timeline;
move_comparison.png, the 21.1 step / linear / trapezoid speeds; and
trapezoid_profile.png, the 21.2 profiles.

The first is the scripted episode's view at 10 s, mid-carry.
"""

import pathlib

import imageio.v2 as imageio

from cx4_suite import episodes
from cx4_suite import plots
from cx4_suite import render
from cx4_suite import suite

DOCS = pathlib.Path(__file__).resolve().parent
FRAME_TIME = 10.0  # s, mid-carry: the scripted MOVE runs from about 7.8 s to 12.2 s
FRAME_CAMERA = 'free_perspective'  # 640 x 360


def main():
  """Renders the pick-and-place frame and draws the figures."""
  env = suite.load('cx4', 'pick_place')
  for time_step in episodes.steps(env):
    if env.physics.data.time >= FRAME_TIME - 1e-9 or time_step.last():
      break
  imageio.imwrite(DOCS / 'pick_place.png', render.render_frame(env, FRAME_CAMERA))
  print(DOCS / 'pick_place.png')
  trace = plots.record_episode(suite.load('cx4', 'pick_place'), label='pick_place')
  for name, draw in [('pick_place_episode.png', lambda out: plots.episode_figure(trace, out)),
                     ('move_comparison.png', lambda out: plots.comparison_figure(
                         plots.record_move_comparison(), out)),
                     ('trapezoid_profile.png', lambda out: plots.profile_figure(out=out))]:
    draw(DOCS / name)
    print(DOCS / name)


if __name__ == '__main__':
  main()
