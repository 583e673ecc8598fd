"""The three FB networks: forward map F(s, a, z) (an ensemble of heads), backward map B(s), actor pi(s, z).

F's heads are evaluated together: layers that read a shared input are one wide ``nn.Linear`` whose output
is split per head, later layers are one batched matmul over heads (``ParallelLinear``). On 2 CPU cores
this is what makes a two-head F cost little more than one: no Python loop over heads, few large GEMMs.
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as nnf

from rlzero.bfm.config import FBConfig


def project_z(z: torch.Tensor) -> torch.Tensor:
    """Scale each row onto the sphere of radius sqrt(d), the domain every FB z lives on."""
    return math.sqrt(z.shape[-1]) * nnf.normalize(z, dim=-1)


class ParallelLinear(nn.Module):
    """``n`` independent linear layers applied to ``[n, batch, in]`` with one batched matmul."""

    def __init__(self, n: int, in_features: int, out_features: int) -> None:
        super().__init__()
        bound = 1.0 / math.sqrt(in_features)
        self.weight = nn.Parameter(torch.empty(n, in_features, out_features).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.empty(n, 1, out_features).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.baddbmm(self.bias, x, self.weight)


class ParallelEmbedding(nn.Module):
    """Per-head ``Linear -> LayerNorm -> tanh -> Linear -> ReLU`` of an input shared by all heads.

    The first layer is a single ``Linear(in, n * hidden)``: one GEMM for all heads instead of ``n``.
    """

    def __init__(self, n: int, in_features: int, hidden: int, out_features: int) -> None:
        super().__init__()
        self.n, self.hidden = n, hidden
        self.first = nn.Linear(in_features, n * hidden)
        self.ln_weight = nn.Parameter(torch.ones(n, hidden))
        self.ln_bias = nn.Parameter(torch.zeros(n, hidden))
        self.second = ParallelLinear(n, hidden, out_features)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.first(x).view(x.shape[0], self.n, self.hidden)
        h = torch.tanh(nnf.layer_norm(h, (self.hidden,)) * self.ln_weight + self.ln_bias)
        return torch.relu(self.second(h.transpose(0, 1)))


class ForwardMap(nn.Module):
    """F(s, a, z) for ``num_f_heads`` heads at once, output ``[heads, batch, z_dim]``.

    ``embed_sz`` is exposed so the agent can compute the (s, z) embedding once and reuse it for the
    actor's Q, which shares (s, z) with the FB loss and only changes the action.
    """

    def __init__(self, cfg: FBConfig) -> None:
        super().__init__()
        n, h = cfg.num_f_heads, cfg.f_hidden
        self.embed_sa_net = ParallelEmbedding(n, cfg.obs_dim + cfg.action_dim, h, h // 2)
        self.embed_sz_net = ParallelEmbedding(n, cfg.obs_dim + cfg.z_dim, h, h // 2)
        self.hidden = nn.ModuleList(ParallelLinear(n, h, h) for _ in range(cfg.f_layers - 2))
        self.out = ParallelLinear(n, h, cfg.z_dim)

    def embed_sz(self, obs: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        return self.embed_sz_net(torch.cat([obs, z], dim=-1))

    def from_sz(self, obs: torch.Tensor, action: torch.Tensor, sz: torch.Tensor) -> torch.Tensor:
        """F given a precomputed (s, z) embedding ``sz`` of shape ``[heads, batch, f_hidden // 2]``."""
        h = torch.cat([self.embed_sa_net(torch.cat([obs, action], dim=-1)), sz], dim=-1)
        for layer in self.hidden:
            h = torch.relu(layer(h))
        return self.out(h)

    def forward(self, obs: torch.Tensor, action: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        return self.from_sz(obs, action, self.embed_sz(obs, z))


class BackwardMap(nn.Module):
    """B(s) on the sqrt(d) sphere, so z = B(goal) and the sampled Gaussian z share one scale."""

    def __init__(self, cfg: FBConfig) -> None:
        super().__init__()
        h = cfg.b_hidden
        layers: list[nn.Module] = [nn.Linear(cfg.obs_dim, h), nn.LayerNorm(h), nn.Tanh()]
        for _ in range(cfg.b_layers - 1):
            layers += [nn.Linear(h, h), nn.ReLU()]
        layers.append(nn.Linear(h, cfg.z_dim))
        self.net = nn.Sequential(*layers)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return project_z(self.net(obs))


def _embedding(in_features: int, hidden: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Linear(in_features, hidden), nn.LayerNorm(hidden), nn.Tanh(), nn.Linear(hidden, hidden // 2), nn.ReLU()
    )


class Actor(nn.Module):
    """Deterministic pi(s, z) in [-1, 1]; training adds clipped Gaussian noise (TD3 policy smoothing)."""

    def __init__(self, cfg: FBConfig) -> None:
        super().__init__()
        h = cfg.actor_hidden
        self.embed_sz = _embedding(cfg.obs_dim + cfg.z_dim, h)
        self.embed_s = _embedding(cfg.obs_dim, h)
        layers: list[nn.Module] = []
        for _ in range(cfg.actor_layers - 2):
            layers += [nn.Linear(h, h), nn.ReLU()]
        layers.append(nn.Linear(h, cfg.action_dim))
        self.trunk = nn.Sequential(*layers)

    def forward(self, obs: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        h = torch.cat([self.embed_sz(torch.cat([obs, z], dim=-1)), self.embed_s(obs)], dim=-1)
        return torch.tanh(self.trunk(h))

    def sample(
        self, obs: torch.Tensor, z: torch.Tensor, std: float, clip: float, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """Mean action plus noise clipped to ``[-clip, clip]``, kept in [-1, 1].

        The final clamp is straight-through so that saturated actions still pass a gradient to the actor.
        """
        mean = self.forward(obs, z)
        noise = torch.randn(mean.shape, generator=generator, dtype=mean.dtype, device=mean.device) * std
        action = mean + noise.clamp(-clip, clip)
        return action + (action.detach().clamp(-1.0, 1.0) - action.detach())


class ObsNormalizer(nn.Module):
    """Fixed per-dimension standardisation, fitted once on the training states and saved with the model."""

    def __init__(self, obs_dim: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(obs_dim))
        self.register_buffer("std", torch.ones(obs_dim))

    @torch.no_grad()
    def fit(self, states: torch.Tensor, eps: float = 1e-3, chunk: int = 1 << 18) -> None:
        """Accumulate in float64 chunks (millions of states fit without a float64 copy of all of them).

        Dimensions that (almost) never vary keep std 1 instead of dividing by ~0.
        """
        total = torch.zeros(states.shape[1], dtype=torch.float64)
        total_sq = torch.zeros_like(total)
        for start in range(0, states.shape[0], chunk):
            x = states[start : start + chunk].to(torch.float64)
            total += x.sum(0)
            total_sq += x.square().sum(0)
        n = states.shape[0]
        mean = total / n
        std = (total_sq / n - mean.square()).clamp_min(0.0).sqrt()
        self.mean.copy_(mean)
        self.std.copy_(torch.where(std < eps, torch.ones_like(std), std))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return (obs - self.mean) / self.std
