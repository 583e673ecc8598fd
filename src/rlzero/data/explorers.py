"""Reward-free explorers that generate the offline data: uniform random actions, and RND as in ExoRL.

RND (Burda et al.) rewards the agent with the error of a predictor network regressing a fixed random
network's features of the next state; a DDPG actor-critic maximises that intrinsic reward online, so it
keeps moving towards states it has not yet learned to predict. ExoRL's version uses 1024-wide nets and one
update per step; here nets are 128 wide with batch 128, an update happens every 4 steps and the actor runs in
numpy between updates (~250 steps/s on one core). How often it learns is what matters: with one update per
50 steps (256 wide, lr 1e-4) walker data was no better than random actions (2% of steps with a stand reward
above 0.5); one per 4 steps at lr 3e-4 gave 7-13% within the first 60k steps.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
import torch
from torch import nn

from ..files import atomic_path


class Explorer(Protocol):
    name: str

    def act(self, state: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...

    def observe(self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray) -> None: ...

    def save(self, path: Path, episodes: int) -> None: ...

    def load(self, path: Path) -> int: ...


class RandomExplorer:
    """Uniform actions in [-1, 1]: the baseline every coverage number is compared against."""

    name = "random"

    def __init__(self, action_dim: int) -> None:
        self.action_dim = action_dim

    def act(self, state: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, self.action_dim).astype(np.float32)

    def observe(self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray) -> None:
        pass

    def save(self, path: Path, episodes: int) -> None:
        pass

    def load(self, path: Path) -> int:
        return 0


@dataclass(frozen=True)
class RNDConfig:
    hidden: int = 128
    rnd_dim: int = 128
    batch_size: int = 128
    lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.01
    noise_std: float = 0.2
    noise_clip: float = 0.3
    update_every: int = 4
    seed_steps: int = 4000
    buffer_size: int = 200_000


def _mlp(inp: int, hidden: int, out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inp, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, out))


class _RunningStats(nn.Module):
    """Welford mean/variance kept as buffers so they travel in the state dict."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("m2", torch.ones(dim))
        self.register_buffer("count", torch.tensor(1e-4))

    def update(self, x: torch.Tensor) -> None:
        n = x.shape[0]
        delta = x.mean(0) - self.mean
        total = self.count + n
        self.mean += delta * n / total
        self.m2 += x.var(0, unbiased=False) * n + delta.pow(2) * self.count * n / total
        self.count.copy_(total)

    @property
    def std(self) -> torch.Tensor:
        return (self.m2 / self.count).sqrt().clamp_min(1e-4)


class RNDExplorer(nn.Module):
    """DDPG on the RND intrinsic reward, trained online from a ring buffer of recent transitions."""

    name = "rnd"

    def __init__(self, state_dim: int, action_dim: int, config: RNDConfig = RNDConfig(), seed: int = 0) -> None:
        super().__init__()
        torch.manual_seed(seed)
        self.config = config
        self.state_dim, self.action_dim = state_dim, action_dim
        h = config.hidden
        self.obs_stats = _RunningStats(state_dim)
        self.reward_stats = _RunningStats(1)
        self.rnd_target = _mlp(state_dim, h, config.rnd_dim).requires_grad_(False)
        self.rnd_predictor = _mlp(state_dim, h, config.rnd_dim)
        self.actor = nn.Sequential(_mlp(state_dim, h, action_dim), nn.Tanh())
        self.critic = nn.ModuleList([_mlp(state_dim + action_dim, h, 1) for _ in range(2)])
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.opt_rnd = torch.optim.Adam(self.rnd_predictor.parameters(), lr=config.lr)
        self.opt_actor = torch.optim.Adam(self.actor.parameters(), lr=config.lr)
        self.opt_critic = torch.optim.Adam(self.critic.parameters(), lr=config.lr)
        self.generator = torch.Generator().manual_seed(seed)
        size = config.buffer_size
        self._buf = {
            "state": np.zeros((size, state_dim), np.float32),
            "action": np.zeros((size, action_dim), np.float32),
            "next_state": np.zeros((size, state_dim), np.float32),
        }
        self._size = 0
        self._pos = 0
        self.steps = 0
        self._sync_policy()

    def _sync_policy(self) -> None:
        """Copy the actor and normaliser to numpy: a torch call per env step costs more than the physics."""
        self._np_layers = [(m.weight.detach().numpy().T.copy(), m.bias.detach().numpy().copy())
                           for m in self.actor[0] if isinstance(m, nn.Linear)]
        self._np_mean = self.obs_stats.mean.numpy().copy()
        self._np_std = self.obs_stats.std.numpy().copy()

    def _norm(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.obs_stats.mean) / self.obs_stats.std).clamp(-5, 5)

    def act(self, state: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        if self.steps < self.config.seed_steps:
            return rng.uniform(-1.0, 1.0, self.action_dim).astype(np.float32)
        x = np.clip((state - self._np_mean) / self._np_std, -5, 5)
        for i, (w, b) in enumerate(self._np_layers):
            x = x @ w + b
            x = np.maximum(x, 0) if i < len(self._np_layers) - 1 else np.tanh(x)
        mu = x
        return np.clip(mu + rng.normal(0.0, self.config.noise_std, self.action_dim), -1, 1).astype(np.float32)

    def observe(self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray) -> None:
        self.add(state[None], action[None], next_state[None])
        self.steps += 1
        if self.steps >= self.config.seed_steps and self.steps % self.config.update_every == 0:
            self.update()

    def add(self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray) -> None:
        """Put transitions into the ring buffer (also used to refill it from the dataset on resume)."""
        size = self.config.buffer_size
        for s, a, ns in zip(state, action, next_state):
            self._buf["state"][self._pos] = s
            self._buf["action"][self._pos] = a
            self._buf["next_state"][self._pos] = ns
            self._pos = (self._pos + 1) % size
            self._size = min(self._size + 1, size)

    def intrinsic_reward(self, next_state: torch.Tensor) -> torch.Tensor:
        x = self._norm(next_state)
        return (self.rnd_predictor(x) - self.rnd_target(x)).pow(2).mean(-1, keepdim=True)

    def update(self) -> dict[str, float]:
        cfg = self.config
        idx = torch.randint(0, self._size, (cfg.batch_size,), generator=self.generator).numpy()
        s, a, ns = (torch.as_tensor(self._buf[k][idx]) for k in ("state", "action", "next_state"))
        self.obs_stats.update(ns)

        rnd_err = self.intrinsic_reward(ns)
        self.opt_rnd.zero_grad()
        rnd_err.mean().backward()
        self.opt_rnd.step()
        with torch.no_grad():
            self.reward_stats.update(rnd_err)
            reward = rnd_err / self.reward_stats.std
            sn, nsn = self._norm(s), self._norm(ns)
            noise = (torch.randn(cfg.batch_size, self.action_dim, generator=self.generator) * cfg.noise_std).clamp(
                -cfg.noise_clip, cfg.noise_clip
            )
            na = (self.actor(nsn) + noise).clamp(-1, 1)
            target_in = torch.cat([nsn, na], -1)
            target_q = torch.min(*(q(target_in) for q in self.critic_target))
            target = reward + cfg.discount * target_q

        q_in = torch.cat([sn, a], -1)
        critic_loss = sum(nn.functional.mse_loss(q(q_in), target) for q in self.critic)
        self.opt_critic.zero_grad()
        critic_loss.backward()
        self.opt_critic.step()

        pi_in = torch.cat([sn, self.actor(sn)], -1)
        actor_loss = -torch.min(*(q(pi_in) for q in self.critic)).mean()
        self.opt_actor.zero_grad()
        actor_loss.backward()
        self.opt_actor.step()

        with torch.no_grad():
            for p, tp in zip(self.critic.parameters(), self.critic_target.parameters()):
                tp.lerp_(p, cfg.tau)
        self._sync_policy()
        return {"rnd": float(rnd_err.mean().detach()), "critic": float(critic_loss.detach()), "actor": float(actor_loss.detach())}

    def save(self, path: Path, episodes: int) -> None:
        """Nets, optimisers and counters (not the buffer: it is refilled from the dataset on resume)."""
        payload = {
            "episodes": episodes,
            "steps": self.steps,
            "config": asdict(self.config),
            "model": self.state_dict(),
            "opt_rnd": self.opt_rnd.state_dict(),
            "opt_actor": self.opt_actor.state_dict(),
            "opt_critic": self.opt_critic.state_dict(),
            "generator": self.generator.get_state(),
        }
        with atomic_path(path) as tmp:
            torch.save(payload, tmp)

    def load(self, path: Path) -> int:
        payload = torch.load(path, weights_only=True)
        if payload["config"] != asdict(self.config):
            raise ValueError(f"{path}: explorer config {payload['config']} differs from {asdict(self.config)}")
        self.load_state_dict(payload["model"])
        self.opt_rnd.load_state_dict(payload["opt_rnd"])
        self.opt_actor.load_state_dict(payload["opt_actor"])
        self.opt_critic.load_state_dict(payload["opt_critic"])
        self.generator.set_state(payload["generator"])
        self.steps = int(payload["steps"])
        self._sync_policy()
        return int(payload["episodes"])


EXPLORERS = ("rnd", "random")


def make_explorer(
    name: str, state_dim: int, action_dim: int, seed: int = 0, rnd_config: RNDConfig | None = None
) -> Explorer:
    if name == "rnd":
        return RNDExplorer(state_dim, action_dim, rnd_config or RNDConfig(), seed=seed)
    if name == "random":
        return RandomExplorer(action_dim)
    raise ValueError(f"unknown explorer {name!r}; choose one of: {', '.join(EXPLORERS)}")
