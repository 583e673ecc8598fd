"""Theorem 1 of the paper: imitation through a learned log density ratio instead of the closed form.

A classifier between demonstration states (label 1) and dataset states (label 0), trained on balanced
batches, has Bayes-optimal logit log(rho_E(s) / rho(s)) = nu(s). The reward r(s) = nu(s) is then inferred
like any reward, z = normalise(E_{s ~ dataset}[nu(s) B(s)]). A zero-centred gradient penalty keeps nu
smooth where the two sets barely overlap (the classifier would otherwise drive logits to +-infinity).

By default nu is centred under the dataset distribution first. A constant shift of the reward leaves
the optimal policy unchanged but adds ``c * E_rho[B]`` to z, and the uncentred mean of nu is -KL(rho ||
rho_E), large when the demonstration covers a small part of the data: z would then mostly encode the
constant reward (which FB represents poorly) rather than where the demonstration is.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn
from torch.nn import functional as nnf

from rlzero.bfm.model import ArrayLike, FBModel, as_tensor, z_from_weighted_b


def _classifier(obs_dim: int, hidden: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(obs_dim, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1))


def train_discriminator(
    expert_states: torch.Tensor,
    dataset_states: torch.Tensor,
    *,
    hidden: int = 128,
    steps: int = 300,
    batch_size: int = 256,
    lr: float = 1e-3,
    grad_penalty: float = 1.0,
    seed: int = 0,
) -> nn.Module:
    """A classifier whose logit estimates nu(s) = log(rho_E(s) / rho(s)) on standardised states.

    The returned module takes raw states (standardisation by the dataset statistics is built in).
    """
    gen = torch.Generator().manual_seed(seed)
    mean, std = dataset_states.mean(0), dataset_states.std(0).clamp_min(1e-3)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        net = _classifier(expert_states.shape[1], hidden)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    expert = (expert_states - mean) / std
    data = (dataset_states - mean) / std
    half = batch_size // 2
    labels = torch.cat([torch.ones(half, 1), torch.zeros(half, 1)])
    for _ in range(steps):
        e = expert[torch.randint(expert.shape[0], (half,), generator=gen)]
        d = data[torch.randint(data.shape[0], (half,), generator=gen)]
        alpha = torch.rand(half, 1, generator=gen)
        mix = (alpha * e + (1 - alpha) * d).requires_grad_(True)
        loss = nnf.binary_cross_entropy_with_logits(net(torch.cat([e, d])), labels)
        (grad,) = torch.autograd.grad(net(mix).sum(), mix, create_graph=True)
        loss = loss + grad_penalty * grad.square().sum(-1).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    net.requires_grad_(False)
    return _Standardised(net, mean, std)


class _Standardised(nn.Module):
    def __init__(self, net: nn.Module, mean: torch.Tensor, std: torch.Tensor) -> None:
        super().__init__()
        self.net = net
        self.register_buffer("mean", mean)
        self.register_buffer("std", std)

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        return self.net((states - self.mean) / self.std).squeeze(-1)


def discriminator_imitation_inference(
    model: FBModel,
    expert_states: ArrayLike,
    dataset_states: ArrayLike,
    *,
    steps: int = 300,
    hidden: int = 128,
    grad_penalty: float = 1.0,
    center: bool = True,
    seed: int = 0,
) -> np.ndarray:
    """z = normalise(E_dataset[nu(s) B(s)]) with nu from a freshly trained discriminator.

    ``center=False`` gives Theorem 1's formula literally (see the module docstring for why centring).
    """
    expert = as_tensor(expert_states).reshape(-1, model.cfg.obs_dim)
    data = as_tensor(dataset_states).reshape(-1, model.cfg.obs_dim)
    if expert.shape[0] == 0 or data.shape[0] < 2:
        raise ValueError("need at least one expert state and two dataset states")
    disc = train_discriminator(expert, data, hidden=hidden, steps=steps, grad_penalty=grad_penalty, seed=seed)
    with torch.no_grad():
        nu = disc(data)
    if center:
        nu = nu - nu.mean()
    return z_from_weighted_b(model.backward_torch(data), nu).numpy()
