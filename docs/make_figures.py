"""Writes the README's figures, docs/pick_place.png and docs/trapezoid_profile.png.

    .venv/bin/python docs/make_figures.py

The first is the same as

    cx4-suite render pick_place --camera free_perspective --set time_limit=10 --out docs/pick_place.png
"""

import pathlib

from cx4_suite import plots
from cx4_suite import render
from cx4_suite import suite

DOCS = pathlib.Path(__file__).resolve().parent
FRAME_TIME = 10.0  # s, mid-carry: the scripted MOVE runs from about 7.8 s to 12.2 s
FRAME_CAMERA = 'free_perspective'  # 640 x 360


def main():
  """Renders the pick-and-place frame and draws the 21.2 profile figure."""
  env = suite.load('cx4', 'pick_place', task_kwargs={'time_limit': FRAME_TIME})
  print(render.render_episode(env, camera=FRAME_CAMERA, out=DOCS / 'pick_place.png'))
  figure = DOCS / 'trapezoid_profile.png'
  plots.profile_figure(out=figure)
  print(figure)


if __name__ == '__main__':
  main()
