"""What every offline baseline shares: the transition batch, small MLPs, actors, twin critics, the policy.

Each method (``td3``, ``iql``, ``smodice``) reads top to bottom as its own training loop and takes its
building blocks from here, so a difference between methods is a difference in their losses, never in
how states are normalised or batches drawn.

Determinism: network initialisation runs under ``torch.manual_seed(seed)`` inside a forked RNG (the
caller's global RNG is untouched), and every random draw of training goes through one explicit
``torch.Generator``; with one thread the same seed gives the same weights bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn


@dataclass
class OfflineData:
    """Transitions (s, a, s') and, for reward-based methods, a reward per transition.

    DMC episodes never terminate (they are cut at 1000 steps), so there is no done flag: every
    next state is bootstrapped from.
    """

    states: np.ndarray
    actions: np.ndarray
    next_states: np.ndarray
    rewards: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.states = np.asarray(self.states, np.float32)
        self.actions = np.asarray(self.actions, np.float32)
        self.next_states = np.asarray(self.next_states, np.float32)
        n = len(self.states)
        if self.states.ndim != 2 or self.actions.ndim != 2 or self.next_states.shape != self.states.shape:
            raise ValueError(f"states {self.states.shape}, actions {self.actions.shape} and next_states "
                             f"{self.next_states.shape} must be (N, state_dim), (N, action_dim), (N, state_dim)")
        if len(self.actions) != n or n < 2:
            raise ValueError(f"need at least two transitions with one action each, got {n} states and "
                             f"{len(self.actions)} actions")
        if self.rewards is not None:
            self.rewards = np.asarray(self.rewards, np.float32)
            if self.rewards.shape != (n,):
                raise ValueError(f"rewards must have shape ({n},), got {self.rewards.shape}")
        for name in ("states", "actions", "next_states", "rewards"):
            value = getattr(self, name)
            if value is not None and not np.isfinite(value).all():
                raise ValueError(f"{name} contain NaN or inf")
        if np.abs(self.actions).max() > 1 + 1e-4:
            raise ValueError(f"actions must lie in [-1, 1] (the DMC action box), max |a| is "
                             f"{np.abs(self.actions).max():.3f}")

    def __len__(self) -> int:
        return len(self.states)

    @property
    def state_dim(self) -> int:
        return self.states.shape[1]

    @property
    def action_dim(self) -> int:
        return self.actions.shape[1]

    def require_rewards(self, method: str) -> np.ndarray:
        if self.rewards is None:
            raise ValueError(f"{method} learns from rewards, and this OfflineData has none; build them with "
                             "rlzero.evaluate.baselines.rewards")
        return self.rewards


class Normalizer(nn.Module):
    """Standardise states by the dataset's mean and std (TD3+BC's normalisation; helps every method)."""

    def __init__(self, states: np.ndarray) -> None:
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(states.mean(0), dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(states.std(0), dtype=torch.float32).clamp_min(1e-3))

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        return (states - self.mean) / self.std


class Batches:
    """The dataset as tensors (states already normalised), sampled uniformly with one generator."""

    def __init__(self, data: OfflineData, normalizer: Normalizer, generator: torch.Generator) -> None:
        with torch.no_grad():
            self.states = normalizer(torch.from_numpy(data.states))
            self.next_states = normalizer(torch.from_numpy(data.next_states))
        self.actions = torch.from_numpy(data.actions)
        self.rewards = None if data.rewards is None else torch.from_numpy(data.rewards)
        self.generator = generator

    def sample(self, batch_size: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None]:
        idx = torch.randint(len(self.states), (batch_size,), generator=self.generator)
        reward = None if self.rewards is None else self.rewards[idx]
        return self.states[idx], self.actions[idx], self.next_states[idx], reward


def mlp(in_dim: int, hidden: int, layers: int, out_dim: int) -> nn.Sequential:
    """``layers`` hidden Linear-ReLU layers of width ``hidden``, then a linear output."""
    if layers < 1 or hidden < 1:
        raise ValueError(f"an MLP needs at least one hidden layer of positive width, got {layers} x {hidden}")
    parts: list[nn.Module] = []
    for i in range(layers):
        parts += [nn.Linear(in_dim if i == 0 else hidden, hidden), nn.ReLU()]
    return nn.Sequential(*parts, nn.Linear(hidden, out_dim))


class DeterministicActor(nn.Module):
    """a = tanh(mlp(s)), inside the [-1, 1] action box."""

    def __init__(self, state_dim: int, action_dim: int, hidden: int, layers: int) -> None:
        super().__init__()
        self.net = mlp(state_dim, hidden, layers, action_dim)

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.net(states))


class GaussianActor(nn.Module):
    """N(tanh(mlp(s)), diag(exp(log_std))) with a state-independent std; acts with the mean.

    The weighted-likelihood methods (IQL's AWR, SMODICE's weighted BC) only need log pi(a|s) of dataset
    actions, and the mean is what is rolled out.
    """

    def __init__(self, state_dim: int, action_dim: int, hidden: int, layers: int) -> None:
        super().__init__()
        self.net = mlp(state_dim, hidden, layers, action_dim)
        self.log_std = nn.Parameter(torch.zeros(action_dim))

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.net(states))

    def log_prob(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        log_std = self.log_std.clamp(-5.0, 2.0)
        z = (actions - self(states)) / log_std.exp()
        return (-0.5 * z.square() - log_std - 0.5 * np.log(2 * np.pi)).sum(-1)


class TwinQ(nn.Module):
    """Two independent critics Q1, Q2 of (s, a): the clipped double-Q of TD3 and IQL."""

    def __init__(self, state_dim: int, action_dim: int, hidden: int, layers: int) -> None:
        super().__init__()
        self.q1 = mlp(state_dim + action_dim, hidden, layers, 1)
        self.q2 = mlp(state_dim + action_dim, hidden, layers, 1)

    def forward(self, states: torch.Tensor, actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        sa = torch.cat([states, actions], -1)
        return self.q1(sa).squeeze(-1), self.q2(sa).squeeze(-1)


def adam(module: nn.Module, lr: float) -> torch.optim.Adam:
    """Adam with the fused CPU kernel: ~20% faster steps for these small nets (same maths)."""
    return torch.optim.Adam(module.parameters(), lr=lr, fused=True)


@torch.no_grad()
def soft_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """Polyak averaging: target <- (1 - tau) target + tau source."""
    for t, s in zip(target.parameters(), source.parameters()):
        t.lerp_(s, tau)


@contextmanager
def seeded_init(seed: int):
    """Run network construction under ``seed`` without touching the caller's global RNG."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        yield


class MLPPolicy:
    """``states (n, state_dim) -> actions (n, action_dim)`` (or one state -> one action), numpy in and out.

    Usable as is with :func:`rlzero.evaluate.rollout.rollout`.
    """

    def __init__(self, actor: nn.Module, normalizer: Normalizer) -> None:
        self.actor = actor.eval().requires_grad_(False)
        self.normalizer = normalizer
        self.state_dim = int(normalizer.mean.shape[0])

    @torch.no_grad()
    def __call__(self, states: np.ndarray) -> np.ndarray:
        s = torch.as_tensor(np.asarray(states, np.float32))
        if s.shape[-1] != self.state_dim or s.ndim not in (1, 2):
            raise ValueError(f"states must be ({self.state_dim},) or (n, {self.state_dim}), got {tuple(s.shape)}")
        return self.actor(self.normalizer(s)).numpy()


Policy = Callable[[np.ndarray], np.ndarray]
