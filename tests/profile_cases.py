"""What the tests of the motion profiles (test_trajectory, test_profiles, test_chapter) draw
from: their Hypothesis settings and strategies, reference limits and time grids."""

from hypothesis import settings
from hypothesis import strategies as st
import numpy as np

PROPERTY_SETTINGS = settings(max_examples=150, deadline=None, derandomize=True)

# Reference limits, m/s and m/s^2.
REFERENCE_V_MAX = 0.18
REFERENCE_A_MAX = 0.9

distances = st.floats(0.0, 2.0)
positive_distances = st.floats(1e-6, 2.0)
speed_limits = st.floats(0.01, 2.0)
acceleration_limits = st.floats(0.05, 20.0)
durations = st.floats(1e-3, 100.0)
normalised_times = st.lists(st.floats(-0.5, 1.5), min_size=1, max_size=50)


def grid(duration, n_points=2001, margin=0.1):
  """Evenly spaced times covering the segment plus a margin either side, s."""
  return np.linspace(-margin * duration, (1.0 + margin) * duration, n_points)
