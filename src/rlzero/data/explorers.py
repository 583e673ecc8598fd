"""Explorers that generate the offline data: uniform random actions, RND as in ExoRL, and task-reward agents.

RND (Burda et al.) rewards the agent with the error of a predictor network regressing a fixed random
network's features of the next state; a DDPG actor-critic maximises that intrinsic reward online, so it
keeps moving towards states it has not yet learned to predict. ExoRL's version uses 1024-wide nets and one
update per step; here nets are 128 wide with batch 128, an update happens every 4 steps and the actor runs in
numpy between updates (~250 steps/s on one core). How often it learns is what matters: with one update per
50 steps (256 wide, lr 1e-4) walker data was no better than random actions (2% of steps with a stand reward
above 0.5); one per 4 steps at lr 3e-4 gave 7-13% within the first 60k steps.

A task explorer (``task:<task>``) is the same actor-critic trained on the extrinsic reward of one of the
domain's tasks instead. RLZero topped up stickman's RND data with the replay of such agents (``stand``,
``run``) because RND alone rarely gets a humanoid up; its dataset is stored like any other and trained on
together with the RND data.
"""

from __future__ import annotations

import copy
from dataclasses import asdict
from pathlib import Path
from typing import Protocol

import numpy as np
import torch
from torch import nn

from ..files import atomic_path
from .explorer_config import TASK_PREFIX, ActorCriticConfig, RNDConfig, TaskConfig, config_class, explorer_task


class Explorer(Protocol):
    name: str

    def act(self, state: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...

    def observe(
        self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray, reward: float | None = None
    ) -> None: ...

    def save(self, path: Path, episodes: int) -> None: ...

    def load(self, path: Path) -> int: ...


class RandomExplorer:
    """Uniform actions in [-1, 1]: the baseline every coverage number is compared against."""

    name = "random"

    def __init__(self, action_dim: int) -> None:
        self.action_dim = action_dim

    def act(self, state: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(-1.0, 1.0, self.action_dim).astype(np.float32)

    def observe(
        self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray, reward: float | None = None
    ) -> None:
        pass

    def save(self, path: Path, episodes: int) -> None:
        pass

    def load(self, path: Path) -> int:
        return 0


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


class ActorCriticExplorer(nn.Module):
    """DDPG (TD3's twin critics and target smoothing) trained online from a ring buffer of recent transitions.

    Subclasses say where the reward comes from: :meth:`_init_reward` builds what computing it needs and
    :meth:`_reward` turns a sampled batch into rewards. The replay buffer is not checkpointed: the collector
    refills it from the dataset on resume (:meth:`add`), with rewards relabelled from the stored physics
    when :attr:`buffer_keys` holds ``reward``.
    """

    name: str
    buffer_keys: tuple[str, ...] = ("state", "action", "next_state")

    def __init__(self, state_dim: int, action_dim: int, config: ActorCriticConfig, seed: int = 0) -> None:
        super().__init__()
        torch.manual_seed(seed)
        self.config = config
        self.state_dim, self.action_dim = state_dim, action_dim
        h = config.hidden
        self.obs_stats = _RunningStats(state_dim)
        self._init_reward()
        self.actor = nn.Sequential(_mlp(state_dim, h, action_dim), nn.Tanh())
        self.critic = nn.ModuleList([_mlp(state_dim + action_dim, h, 1) for _ in range(2)])
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.opt_actor = torch.optim.Adam(self.actor.parameters(), lr=config.lr)
        self.opt_critic = torch.optim.Adam(self.critic.parameters(), lr=config.lr)
        self.generator = torch.Generator().manual_seed(seed)
        size = config.buffer_size
        dims = {"state": state_dim, "action": action_dim, "next_state": state_dim, "reward": 1}
        self._buf = {k: np.zeros((size, dims[k]), np.float32) for k in self.buffer_keys}
        self._size = 0
        self._pos = 0
        self.steps = 0
        self._sync_policy()

    def _init_reward(self) -> None:
        """Build the reward's own modules (called before the actor-critic, so its seeded init comes first)."""

    def _reward(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
        """Rewards (B, 1) of a sampled batch, and numbers worth logging."""
        raise NotImplementedError

    def _optimisers(self) -> dict[str, torch.optim.Optimizer]:
        """Every optimiser by its checkpoint key."""
        return {"opt_actor": self.opt_actor, "opt_critic": self.opt_critic}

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

    def observe(
        self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray, reward: float | None = None
    ) -> None:
        self.add(state[None], action[None], next_state[None], None if reward is None else np.array([reward], np.float32))
        self.steps += 1
        if self.steps >= self.config.seed_steps and self.steps % self.config.update_every == 0:
            self.update()

    def add(
        self, state: np.ndarray, action: np.ndarray, next_state: np.ndarray, reward: np.ndarray | None = None
    ) -> None:
        """Put transitions into the ring buffer (also used to refill it from the dataset on resume).

        ``reward`` (one per transition) is required when the buffer stores rewards and ignored otherwise.
        """
        if "reward" in self.buffer_keys and reward is None:
            raise ValueError(f"the {self.name} explorer learns from rewards; none were given")
        columns = {"state": state, "action": action, "next_state": next_state, "reward": reward}
        size = self.config.buffer_size
        for i in range(len(state)):
            for k in self.buffer_keys:
                self._buf[k][self._pos] = columns[k][i]
            self._pos = (self._pos + 1) % size
            self._size = min(self._size + 1, size)

    def update(self) -> dict[str, float]:
        cfg = self.config
        idx = torch.randint(0, self._size, (cfg.batch_size,), generator=self.generator).numpy()
        batch = {k: torch.as_tensor(self._buf[k][idx]) for k in self.buffer_keys}
        s, a, ns = batch["state"], batch["action"], batch["next_state"]
        self.obs_stats.update(ns)
        reward, info = self._reward(batch)
        with torch.no_grad():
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
        return {**info, "critic": float(critic_loss.detach()), "actor": float(actor_loss.detach())}

    def save(self, path: Path, episodes: int) -> None:
        """Nets, optimisers and counters (not the buffer: it is refilled from the dataset on resume)."""
        payload = {
            "episodes": episodes,
            "steps": self.steps,
            "config": asdict(self.config),
            "model": self.state_dict(),
            **{key: opt.state_dict() for key, opt in self._optimisers().items()},
            "generator": self.generator.get_state(),
        }
        with atomic_path(path) as tmp:
            torch.save(payload, tmp)

    def load(self, path: Path) -> int:
        payload = torch.load(path, weights_only=True)
        if payload["config"] != asdict(self.config):
            raise ValueError(f"{path}: explorer config {payload['config']} differs from {asdict(self.config)}")
        self.load_state_dict(payload["model"])
        for key, opt in self._optimisers().items():
            opt.load_state_dict(payload[key])
        self.generator.set_state(payload["generator"])
        self.steps = int(payload["steps"])
        self._sync_policy()
        return int(payload["episodes"])


class RNDExplorer(ActorCriticExplorer):
    """DDPG on the RND intrinsic reward of ``next_state``, normalised by its running std."""

    name = "rnd"

    def __init__(self, state_dim: int, action_dim: int, config: RNDConfig = RNDConfig(), seed: int = 0) -> None:
        super().__init__(state_dim, action_dim, config, seed)

    def _init_reward(self) -> None:
        h, dim = self.config.hidden, self.config.rnd_dim
        self.reward_stats = _RunningStats(1)
        self.rnd_target = _mlp(self.state_dim, h, dim).requires_grad_(False)
        self.rnd_predictor = _mlp(self.state_dim, h, dim)
        self.opt_rnd = torch.optim.Adam(self.rnd_predictor.parameters(), lr=self.config.lr)

    def _optimisers(self) -> dict[str, torch.optim.Optimizer]:
        return {"opt_rnd": self.opt_rnd, **super()._optimisers()}

    def intrinsic_reward(self, next_state: torch.Tensor) -> torch.Tensor:
        x = self._norm(next_state)
        return (self.rnd_predictor(x) - self.rnd_target(x)).pow(2).mean(-1, keepdim=True)

    def _reward(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
        """Train the predictor on the batch; its error before the step is the reward."""
        rnd_err = self.intrinsic_reward(batch["next_state"])
        self.opt_rnd.zero_grad()
        rnd_err.mean().backward()
        self.opt_rnd.step()
        with torch.no_grad():
            self.reward_stats.update(rnd_err)
            reward = rnd_err / self.reward_stats.std
        return reward, {"rnd": float(rnd_err.mean().detach())}


class TaskExplorer(ActorCriticExplorer):
    """DDPG on one task's extrinsic reward, which the collector passes with every step (and relabels from
    the stored physics on resume)."""

    buffer_keys = ("state", "action", "next_state", "reward")

    def __init__(self, task: str, state_dim: int, action_dim: int, config: TaskConfig = TaskConfig(),
                 seed: int = 0) -> None:
        super().__init__(state_dim, action_dim, config, seed)
        self.task = task
        self.name = f"{TASK_PREFIX}{task}"

    def _reward(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, dict[str, float]]:
        return batch["reward"], {"reward": float(batch["reward"].mean())}


def make_explorer(
    name: str,
    state_dim: int,
    action_dim: int,
    seed: int = 0,
    config: ActorCriticConfig | None = None,
    *,
    domain: str | None = None,
) -> Explorer:
    """``rnd``, ``random`` or ``task:<task>``, where <task> must be a task of ``domain``.

    ``config`` is the explorer's settings (its :func:`config_class`; default values when None).
    """
    task = explorer_task(name, domain)
    wanted = config_class(name)
    if config is not None and type(config) is not wanted:
        raise ValueError(f"explorer {name!r} takes {'no settings' if wanted is None else wanted.__name__}, "
                         f"got {type(config).__name__}")
    if name == "rnd":
        return RNDExplorer(state_dim, action_dim, config or RNDConfig(), seed=seed)
    if name == "random":
        return RandomExplorer(action_dim)
    return TaskExplorer(task, state_dim, action_dim, config or TaskConfig(), seed=seed)
