"""Offline TD3 with a behaviour-cloning term (TD3+BC, Fujimoto & Gu 2021): the standard way TD3 runs offline.

Plain TD3 on a fixed dataset overestimates Q on actions the data never tried and its actor chases them;
TD3+BC keeps TD3 (twin critics, target policy smoothing, delayed actor updates, Polyak targets) and adds
``(pi(s) - a)^2`` to the actor's loss, with Q rescaled by ``alpha / mean|Q|`` so the balance between the
two terms does not depend on the reward's scale. States are standardised by the dataset's statistics.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch.nn import functional as nnf

from ...configs import from_preset
from .common import (
    Batches,
    DeterministicActor,
    MLPPolicy,
    Normalizer,
    OfflineData,
    TwinQ,
    adam,
    seeded_init,
    soft_update,
)


@dataclass
class TD3Config:
    hidden: int = 256
    layers: int = 2
    batch_size: int = 256
    steps: int = 1_000_000
    lr_actor: float = 3e-4
    lr_critic: float = 3e-4
    discount: float = 0.99
    tau: float = 0.005
    policy_noise: float = 0.2
    noise_clip: float = 0.5
    policy_delay: int = 2
    alpha: float = 2.5

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1 or self.policy_delay < 1:
            raise ValueError(f"steps, batch_size and policy_delay must be positive, got {self}")


PRESETS: dict[str, dict] = {
    # TD3+BC paper (Fujimoto & Gu 2021): 256x2 networks, batch 256, 1M gradient steps.
    "paper": {},
    # About 30 s on one free core (~6 ms a step at 128 wide), 1-1.5 min on this machine's shared cores.
    "cpu": dict(hidden=128, layers=2, batch_size=256, steps=4_000),
}


def td3_config(preset: str = "cpu", **overrides) -> TD3Config:
    return from_preset(TD3Config, PRESETS, preset, "TD3", **overrides)


def train_td3(data: OfflineData, config: TD3Config | None = None, *, seed: int = 0) -> MLPPolicy:
    """TD3+BC on ``data`` (its rewards are required); returns the deterministic actor as a policy."""
    cfg = config or td3_config()
    data.require_rewards("TD3")
    gen = torch.Generator().manual_seed(seed)
    normalizer = Normalizer(data.states)
    batches = Batches(data, normalizer, gen)
    with seeded_init(seed):
        actor = DeterministicActor(data.state_dim, data.action_dim, cfg.hidden, cfg.layers)
        critic = TwinQ(data.state_dim, data.action_dim, cfg.hidden, cfg.layers)
    actor_target, critic_target = copy.deepcopy(actor), copy.deepcopy(critic)
    actor_target.requires_grad_(False)
    critic_target.requires_grad_(False)
    actor_opt = adam(actor, cfg.lr_actor)
    critic_opt = adam(critic, cfg.lr_critic)

    for step in range(cfg.steps):
        s, a, s2, r = batches.sample(cfg.batch_size)
        # critic: clipped double-Q target with target-policy smoothing
        with torch.no_grad():
            noise = (torch.randn(a.shape, generator=gen) * cfg.policy_noise).clamp(-cfg.noise_clip, cfg.noise_clip)
            a2 = (actor_target(s2) + noise).clamp(-1.0, 1.0)
            target = r + cfg.discount * torch.minimum(*critic_target(s2, a2))
        q1, q2 = critic(s, a)
        critic_loss = nnf.mse_loss(q1, target) + nnf.mse_loss(q2, target)
        critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        critic_opt.step()

        # actor (delayed): maximise lambda * Q1 while staying near the dataset's actions
        if step % cfg.policy_delay == 0:
            pi = actor(s)
            q = critic.q1(torch.cat([s, pi], -1)).squeeze(-1)
            lam = cfg.alpha / q.abs().mean().detach().clamp_min(1e-6)
            actor_loss = -lam * q.mean() + nnf.mse_loss(pi, a)
            actor_opt.zero_grad(set_to_none=True)
            actor_loss.backward()
            actor_opt.step()
            soft_update(actor_target, actor, cfg.tau)
            soft_update(critic_target, critic, cfg.tau)
    return MLPPolicy(actor, normalizer)
