"""Behaviour cloning of the packaged expert: an MLP fitted to its demos by mean squared error.

A 3x256 ReLU MLP, inputs centred and scaled by their spread over the training demos (at
least MIN_STD), fitted with Adam at LEARNING_RATE decayed along a cosine to a hundredth of
it over a number of batches of BATCH (whole epochs: more demos, fewer epochs, the same
cost); a VALIDATION_FRACTION of the episodes held out, the weights of the epoch with the
lowest validation error kept.
"""

import math
import typing

import numpy as np

HIDDEN = (256, 256, 256)
LEARNING_RATE = 1e-3
BATCH = 256
VALIDATION_FRACTION = 0.1  # of the demo episodes, held out to pick the clone's best epoch
# Observation entries are scaled by their spread over the demos, but never by less than this
# (m, rad, m/s, rad/s): a joint the expert hardly moves (spread 2e-7 rad on reach) would
# otherwise turn the clone's own small deviations into huge inputs, and it failed every seed.
MIN_STD = 0.01


class Fit(typing.NamedTuple):
  """How the clone's fitting went."""
  train_losses: list  # mean squared error per epoch
  validation_losses: list
  best_epoch: int  # 1-based, the one whose weights are kept
  samples: int  # demo steps trained on (the validation episodes' left out)
  validation_samples: int


class Clone:
  """The fitted MLP as a policy of flat observations: standardised inputs, outputs clipped to
  the action bounds (the environment refuses actions beyond them)."""

  def __init__(self, forward, mean, std, action_space):
    self._forward = forward  # the network, numpy in and out
    self._mean = mean
    self._std = std
    self._space = action_space

  def __call__(self, observation):
    action = self._forward((observation - self._mean) / self._std)
    return np.clip(action, self._space.low, self._space.high).astype(self._space.dtype)


def standardisation(observations):
  """Returns (mean, spread) of `observations`, the spread at least MIN_STD."""
  return observations.mean(axis=0), np.maximum(observations.std(axis=0), MIN_STD)


def fit_clone(transitions, action_space, batches, seed):
  """Fits the MLP to the demo `transitions` (`demo_data.Transitions`: observations to expert
  labels) for about `batches` batches, in whole epochs, a VALIDATION_FRACTION of the episodes
  held out; returns the `Clone` of the epoch with the lowest validation error, and its
  `Fit`."""
  import torch  # pylint: disable=import-outside-toplevel
  torch.manual_seed(seed)
  rng = np.random.default_rng(seed)
  observations, labels, indices = transitions.observations, transitions.labels, transitions.episodes
  episodes = np.unique(indices)
  held_out = rng.choice(episodes, max(1, round(VALIDATION_FRACTION * len(episodes))),
                        replace=False)
  validation = np.isin(indices, held_out)
  mean, std = standardisation(observations[~validation])

  def tensor(array):
    return torch.as_tensor(array, dtype=torch.float32)

  train_x, train_y = tensor((observations[~validation] - mean) / std), tensor(labels[~validation])
  val_x, val_y = tensor((observations[validation] - mean) / std), tensor(labels[validation])
  network = _network(torch, observations.shape[1], labels.shape[1])
  epochs = max(1, round(batches / math.ceil(len(train_x) / BATCH)))
  optimiser = torch.optim.Adam(network.parameters(), lr=LEARNING_RATE)
  schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs, LEARNING_RATE / 100)
  loss = torch.nn.MSELoss()
  train_losses, validation_losses = [], []
  best_state, best_epoch = None, 0
  for epoch in range(1, epochs + 1):
    order = torch.as_tensor(rng.permutation(len(train_x)))
    total = 0.0
    for batch in order.split(BATCH):
      optimiser.zero_grad()
      error = loss(network(train_x[batch]), train_y[batch])
      error.backward()
      optimiser.step()
      total += error.item() * len(batch)
    schedule.step()
    train_losses.append(total / len(train_x))
    with torch.no_grad():
      validation_losses.append(loss(network(val_x), val_y).item())
    if validation_losses[-1] <= min(validation_losses):
      best_state = {key: value.clone() for key, value in network.state_dict().items()}
      best_epoch = epoch
  network.load_state_dict(best_state)

  def forward(inputs):
    with torch.no_grad():
      return network(torch.as_tensor(inputs, dtype=torch.float32)).numpy()

  return (Clone(forward, mean, std, action_space),
          Fit(train_losses, validation_losses, best_epoch, len(train_x), len(val_x)))


def _network(torch, inputs, outputs):
  layers, width = [], inputs
  for hidden in HIDDEN:
    layers += [torch.nn.Linear(width, hidden), torch.nn.ReLU()]
    width = hidden
  return torch.nn.Sequential(*layers, torch.nn.Linear(width, outputs))
