"""Implicit Q-Learning (Kostrikov, Nair & Levine 2021): offline RL that never queries Q off the data.

Three losses per step, all on dataset (s, a, r, s') only:

* V(s) is an upper **expectile** (tau) of min(Q1, Q2)_target(s, a) over the dataset's actions: a soft
  maximum over in-distribution actions, so no out-of-data action is ever evaluated;
* Q_i(s, a) regresses onto r + gamma V(s');
* the policy is extracted by **advantage-weighted regression** (AWR): maximise
  exp(beta (Q - V)) log pi(a|s), weights clipped at ``max_weight``.

The actor's learning rate decays on a cosine schedule, as in the paper.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch import nn

from ...configs import from_preset
from .common import (
    Batches,
    GaussianActor,
    MLPPolicy,
    Normalizer,
    OfflineData,
    TwinQ,
    adam,
    mlp,
    seeded_init,
    soft_update,
)


@dataclass
class IQLConfig:
    hidden: int = 256
    layers: int = 2
    batch_size: int = 256
    steps: int = 1_000_000
    lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.005
    expectile: float = 0.7
    temperature: float = 3.0
    max_weight: float = 100.0

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1:
            raise ValueError(f"steps and batch_size must be positive, got {self}")
        if not 0.0 < self.expectile < 1.0:
            raise ValueError(f"expectile must lie in (0, 1), got {self.expectile}")


PRESETS: dict[str, dict] = {
    # IQL paper, MuJoCo locomotion: 256x2 networks, batch 256, expectile 0.7, beta 3, 1M gradient steps.
    "paper": {},
    # About 30 s on one free core (~6 ms a step at 128 wide), 1-1.5 min on this machine's shared cores.
    "cpu": dict(hidden=128, layers=2, batch_size=256, steps=4_000),
}


def iql_config(preset: str = "cpu", **overrides) -> IQLConfig:
    return from_preset(IQLConfig, PRESETS, preset, "IQL", **overrides)


def expectile_loss(diff: torch.Tensor, expectile: float) -> torch.Tensor:
    """|tau - 1(u < 0)| u^2: tau = 0.5 is the mean, tau -> 1 the maximum."""
    weight = torch.where(diff > 0, expectile, 1.0 - expectile)
    return (weight * diff.square()).mean()


def train_iql(data: OfflineData, config: IQLConfig | None = None, *, seed: int = 0) -> MLPPolicy:
    """IQL on ``data`` (its rewards are required); returns the actor's mean as a policy."""
    cfg = config or iql_config()
    data.require_rewards("IQL")
    gen = torch.Generator().manual_seed(seed)
    normalizer = Normalizer(data.states)
    batches = Batches(data, normalizer, gen)
    with seeded_init(seed):
        critic = TwinQ(data.state_dim, data.action_dim, cfg.hidden, cfg.layers)
        value: nn.Module = mlp(data.state_dim, cfg.hidden, cfg.layers, 1)
        actor = GaussianActor(data.state_dim, data.action_dim, cfg.hidden, cfg.layers)
    critic_target = copy.deepcopy(critic).requires_grad_(False)
    critic_opt = adam(critic, cfg.lr)
    value_opt = adam(value, cfg.lr)
    actor_opt = adam(actor, cfg.lr)
    actor_schedule = torch.optim.lr_scheduler.CosineAnnealingLR(actor_opt, cfg.steps)

    for _ in range(cfg.steps):
        s, a, s2, r = batches.sample(cfg.batch_size)
        with torch.no_grad():
            q_target = torch.minimum(*critic_target(s, a))

        # value: upper expectile of the target Q over the dataset's actions
        v = value(s).squeeze(-1)
        value_loss = expectile_loss(q_target - v, cfg.expectile)
        value_opt.zero_grad(set_to_none=True)
        value_loss.backward()
        value_opt.step()

        # policy: advantage-weighted regression onto the dataset's actions
        with torch.no_grad():
            weight = torch.exp(cfg.temperature * (q_target - v.detach())).clamp(max=cfg.max_weight)
        actor_loss = -(weight * actor.log_prob(s, a)).mean()
        actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        actor_opt.step()
        actor_schedule.step()

        # critics: one-step backup through V, never through a maximisation over actions
        with torch.no_grad():
            target = r + cfg.discount * value(s2).squeeze(-1)
        q1, q2 = critic(s, a)
        critic_loss = (q1 - target).square().mean() + (q2 - target).square().mean()
        critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        critic_opt.step()
        soft_update(critic_target, critic, cfg.tau)
    return MLPPolicy(actor, normalizer)
