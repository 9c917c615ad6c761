"""Reinforcement learning from demonstrations: stable-baselines3's SAC fed with expert demos.

The recipe, from the published ones it combines:
- the actor initialised by behaviour cloning: its mean action fitted to the expert's own
  actions (the demos' `expert_action` infos) by mean squared error, its spread to
  CLONE_STD (maximum likelihood instead shrank the spread to nothing and fitted the mean
  in tanh's saturated range, where the expert's actions sit: its deterministic actor
  succeeded on none of 20 pick_place seeds);
- the demos kept in a replay buffer of their own, every batch half demos and half the
  agent's own steps (RLPD's symmetric sampling, Ball et al. 2023);
- a behaviour-cloning term in the actor's loss on the demo half, the Q term scaled by its
  mean magnitude (TD3+BC, Fujimoto and Gu 2021), so fine-tuning cannot wander far from
  what the demos show before the critic knows better;
- the critic warmed up on the demos alone, the actor held, before the agent acts (warming
  both up together let an untrained critic's gradient pull the cloned actor from 95% success
  on pick_place to none in 5000 steps).

`DemoSAC` is SAC with that `train`, fed `demo_data.Transitions`.
"""

import gymnasium
import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional

CLONE_STD = 0.1  # the cloned actor's spread before tanh: exploration near the demos


class DemoSAC(SAC):
  """SAC whose batches are half demos, whose actor is held near the demos by a cloning term,
  and which starts from a cloned actor and a critic warmed up on the demos.

  Args:
    demos: the `demo_data.Transitions`, in the (standardised) observations the policy sees.
    bc_weight: the cloning term's weight against the Q term (scaled to magnitude 1).
    *args, **kwargs: as SAC's.
  """

  def __init__(self, *args, demos, bc_weight=1.0, **kwargs):
    super().__init__(*args, **kwargs)
    self.demos = demos
    self.bc_weight = bc_weight
    self._demo_random = np.random.default_rng(self.seed)
    self._demo_tensors = type(demos)(*(torch.as_tensor(array, dtype=torch.float32,
                                                       device=self.device) for array in demos))

  def clone_actor(self, steps, batch_size=256):
    """Fits the actor's mean action to the demos' expert actions by mean squared error and
    its spread to CLONE_STD, `steps` batches; returns the losses."""
    labels = self._demo_tensors.labels
    log_std_wanted = float(np.log(CLONE_STD))
    losses = []
    for _ in range(steps):
      index = self._demo_index(batch_size)
      mean, log_std, _ = self.actor.get_action_dist_params(self._demo_tensors.observations[index])
      loss = (functional.mse_loss(torch.tanh(mean), labels[index])
              + functional.mse_loss(log_std, torch.full_like(log_std, log_std_wanted)))
      self.actor.optimizer.zero_grad()
      loss.backward()
      self.actor.optimizer.step()
      losses.append(loss.item())
    return losses

  def warm_up(self, gradient_steps, batch_size=256):
    """Trains the critic on the demos alone, the actor held (no step of the agent's yet):
    it learns the values of the cloned actor's actions before they steer the actor."""
    self.policy.set_training_mode(True)
    for _ in range(gradient_steps):
      batch, _ = self._batch(batch_size)
      ent_coef = (self.ent_coef_tensor if self.ent_coef_optimizer is None
                  else torch.exp(self.log_ent_coef.detach()))
      self._critic_step(batch, ent_coef)
      polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)

  def _demo_index(self, count):
    return torch.as_tensor(self._demo_random.integers(0, len(self.demos.rewards), count))

  def _batch(self, batch_size):
    """Returns (mixed batch, number of demo rows at its end): half the agent's own steps and
    half demos, all demos while the agent has stored none."""
    own = batch_size // 2 if self.replay_buffer.size() else 0
    index = self._demo_index(batch_size - own)
    demo = self._demo_tensors
    parts = [demo.observations[index], demo.actions[index], demo.next_observations[index],
             demo.dones[index, None], demo.rewards[index, None]]
    if own:
      online = self.replay_buffer.sample(own, env=self._vec_normalize_env)
      parts = [torch.cat([mine, theirs]) for mine, theirs in zip(
          (online.observations, online.actions, online.next_observations, online.dones,
           online.rewards), parts)]
    return ReplayBufferSamples(*parts, discounts=None), index

  def train(self, gradient_steps, batch_size=64):
    """SAC's update on mixed batches, with the cloning term on their demo rows."""
    self.policy.set_training_mode(True)
    optimizers = [self.actor.optimizer, self.critic.optimizer]
    if self.ent_coef_optimizer is not None:
      optimizers.append(self.ent_coef_optimizer)
    self._update_learning_rate(optimizers)
    self._updates(gradient_steps, batch_size)

  def _updates(self, gradient_steps, batch_size):
    labels = self._demo_tensors.labels
    for step in range(gradient_steps):
      batch, demo_index = self._batch(batch_size)
      actions, log_prob = self.actor.action_log_prob(batch.observations)
      log_prob = log_prob.reshape(-1, 1)
      ent_coef = self._entropy_coefficient(log_prob)
      self._critic_step(batch, ent_coef)
      q_values = torch.min(torch.cat(self.critic(batch.observations, actions), dim=1), dim=1,
                           keepdim=True)[0]
      rl_loss = (ent_coef * log_prob - q_values).mean() / q_values.abs().mean().detach()
      demo_rows = batch.observations[-len(demo_index):]
      cloned = self.actor(demo_rows, deterministic=True)
      actor_loss = rl_loss + self.bc_weight * functional.mse_loss(cloned, labels[demo_index])
      self.actor.optimizer.zero_grad()
      actor_loss.backward()
      self.actor.optimizer.step()
      if step % self.target_update_interval == 0:
        polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
        polyak_update(self.batch_norm_stats, self.batch_norm_stats_target, 1.0)
    self._n_updates += gradient_steps

  def _entropy_coefficient(self, log_prob):
    """Returns the entropy coefficient, after its own update where it is learned."""
    if self.ent_coef_optimizer is None:
      return self.ent_coef_tensor
    loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
    self.ent_coef_optimizer.zero_grad()
    loss.backward()
    self.ent_coef_optimizer.step()
    return torch.exp(self.log_ent_coef.detach())

  def _critic_step(self, batch, ent_coef):
    with torch.no_grad():
      next_actions, next_log_prob = self.actor.action_log_prob(batch.next_observations)
      next_q = torch.min(torch.cat(self.critic_target(batch.next_observations, next_actions),
                                   dim=1), dim=1, keepdim=True)[0]
      next_q = next_q - ent_coef * next_log_prob.reshape(-1, 1)
      target = batch.rewards + (1 - batch.dones) * self.gamma * next_q
    loss = 0.5 * sum(functional.mse_loss(q, target)
                     for q in self.critic(batch.observations, batch.actions))
    self.critic.optimizer.zero_grad()
    loss.backward()
    self.critic.optimizer.step()


class Standardized(gymnasium.ObservationWrapper):
  """Flat observations centred and scaled by fixed statistics (the demos')."""

  def __init__(self, env, mean, std):
    super().__init__(env)
    self._mean, self._std = mean.astype(np.float32), std.astype(np.float32)
    self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, shape=mean.shape,
                                                  dtype=np.float32)

  def observation(self, observation):
    return ((observation - self._mean) / self._std).astype(np.float32)
