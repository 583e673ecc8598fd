"""SMODICE (Ma et al. 2022): state-only imitation by matching state occupancies through a DICE dual.

Three stages, with expert *states* only (here: the projected states of the reference clip):

1. a discriminator between expert states (label 1) and dataset states (label 0) whose logit estimates
   R(s) = log(d_E(s) / d_O(s)) (the same classifier, with gradient penalty, as RLZero's Theorem 1 variant);
2. a value function V(s) minimising the f-divergence dual
   ``(1 - gamma) E_{s0}[V(s0)] + E_{(s, s') ~ d_O}[f*(R(s) + gamma V(s') - V(s))]``, whose optimum gives
   the ratio of the best state occupancy to the data's as w(s, a) = f*'(R(s) + gamma V(s') - V(s));
3. weighted behaviour cloning: maximise E_{d_O}[w(s, a) log pi(a|s)].

f is chi^2 (f(x) = (x - 1)^2 / 2, so f*(y) = max(y + 1, 0)^2 / 2 - 1/2 and w = max(y + 1, 0)) or KL
(f*(y) = exp(y - 1), used in its log-mean-exp form, w = softmax over the batch). The initial-state term
averages V over dataset states, not only the episodes' first states: a few dozen episodes give too few
starts to pin V down, and DMC's tasks are stationary, so any dataset state is a plausible start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from ...bfm.discriminator import train_discriminator
from ...configs import from_preset
from .common import Batches, GaussianActor, MLPPolicy, Normalizer, OfflineData, adam, mlp, seeded_init

DIVERGENCES = ("chi2", "kl")


@dataclass
class SMODICEConfig:
    hidden: int = 256
    layers: int = 2
    batch_size: int = 256
    steps: int = 1_000_000
    lr_value: float = 3e-4
    lr_actor: float = 3e-4
    discount: float = 0.99
    divergence: str = "chi2"
    disc_steps: int = 10_000
    disc_hidden: int = 256
    disc_grad_penalty: float = 1.0

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1 or self.disc_steps < 1:
            raise ValueError(f"steps, batch_size and disc_steps must be positive, got {self}")
        if self.divergence not in DIVERGENCES:
            raise ValueError(f"unknown divergence {self.divergence!r}; choose one of: {', '.join(DIVERGENCES)}")


PRESETS: dict[str, dict] = {
    # Sizes as TD3+BC and IQL publish them (256x2, batch 256, 1M steps), chi^2 divergence, gamma 0.99. The
    # discriminator's gradient penalty is RLZero's (1.0): at 10, R(s) on walker spans ~1 nat between the
    # dataset's 1st and 99th percentile and the clip's states, too flat to weight anything.
    "paper": {},
    # About 30 s on one free core, 1 min on this machine's shared cores.
    "cpu": dict(hidden=128, layers=2, batch_size=256, steps=4_000, disc_steps=1_000, disc_hidden=128),
}


def smodice_config(preset: str = "cpu", **overrides) -> SMODICEConfig:
    return from_preset(SMODICEConfig, PRESETS, preset, "SMODICE", **overrides)


def dual_loss(y: torch.Tensor, divergence: str) -> torch.Tensor:
    """E[f*(y)] of the dual objective (without the initial-state term)."""
    if divergence == "chi2":
        return (0.5 * (y + 1).clamp_min(0).square() - 0.5).mean()
    return torch.logsumexp(y, 0) - math.log(len(y))


def occupancy_weights(y: torch.Tensor, divergence: str) -> torch.Tensor:
    """w = f*'(y): the estimated d*(s, a) / d_O(s, a) of each transition."""
    if divergence == "chi2":
        return (y + 1).clamp_min(0)
    return torch.softmax(y, 0) * len(y)


class SMODICEPolicy(MLPPolicy):
    """The weighted-BC actor, with the discriminator and value kept to inspect the weights."""

    def __init__(self, actor: nn.Module, normalizer: Normalizer, log_ratio: nn.Module, value: nn.Module,
                 config: SMODICEConfig) -> None:
        super().__init__(actor, normalizer)
        self.log_ratio = log_ratio
        self.value = value.eval().requires_grad_(False)
        self.config = config

    @torch.no_grad()
    def weights(self, states: np.ndarray, next_states: np.ndarray) -> np.ndarray:
        """w(s, s') of transitions (KL: softmax over the transitions passed together)."""
        s, s2 = torch.as_tensor(np.asarray(states, np.float32)), torch.as_tensor(np.asarray(next_states, np.float32))
        y = _residual(self.log_ratio(s), self.value, self.normalizer(s), self.normalizer(s2), self.config.discount)
        return occupancy_weights(y, self.config.divergence).numpy()


def _residual(reward: torch.Tensor, value: nn.Module, s: torch.Tensor, s2: torch.Tensor, discount: float
              ) -> torch.Tensor:
    """y = R(s) + gamma V(s') - V(s), on normalised states."""
    return reward + discount * value(s2).squeeze(-1) - value(s).squeeze(-1)


def train_smodice(data: OfflineData, expert_states: np.ndarray, config: SMODICEConfig | None = None, *,
                  seed: int = 0) -> SMODICEPolicy:
    """SMODICE on ``data`` (rewards unused) imitating ``expert_states`` (n, state_dim)."""
    cfg = config or smodice_config()
    expert = np.asarray(expert_states, np.float32)
    if expert.ndim != 2 or expert.shape[1] != data.state_dim or len(expert) == 0:
        raise ValueError(f"expert states must be (n >= 1, {data.state_dim}), got {expert.shape}")
    if not np.isfinite(expert).all():
        raise ValueError("expert states contain NaN or inf")

    # 1. R(s) = log d_E(s) / d_O(s) from a classifier (it standardises raw states itself)
    log_ratio = train_discriminator(torch.from_numpy(expert), torch.from_numpy(data.states), hidden=cfg.disc_hidden,
                                    steps=cfg.disc_steps, grad_penalty=cfg.disc_grad_penalty, seed=seed)
    with torch.no_grad():
        rewards = log_ratio(torch.from_numpy(data.states)).numpy()
    gen = torch.Generator().manual_seed(seed)
    normalizer = Normalizer(data.states)
    batches = Batches(OfflineData(data.states, data.actions, data.next_states, rewards), normalizer, gen)
    with seeded_init(seed):
        value = mlp(data.state_dim, cfg.hidden, cfg.layers, 1)
        actor = GaussianActor(data.state_dim, data.action_dim, cfg.hidden, cfg.layers)
    value_opt = adam(value, cfg.lr_value)
    actor_opt = adam(actor, cfg.lr_actor)

    for _ in range(cfg.steps):
        s, a, s2, r = batches.sample(cfg.batch_size)
        # 2. the value's dual objective; the batch's own states stand in for initial states
        y = _residual(r, value, s, s2, cfg.discount)
        value_loss = (1 - cfg.discount) * value(s).mean() + dual_loss(y, cfg.divergence)
        value_opt.zero_grad(set_to_none=True)
        value_loss.backward()
        value_opt.step()

        # 3. weighted behaviour cloning with the current occupancy ratios
        w = occupancy_weights(y.detach(), cfg.divergence)
        actor_loss = -(w * actor.log_prob(s, a)).mean()
        actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        actor_opt.step()
    return SMODICEPolicy(actor, normalizer, log_ratio, value, cfg)
