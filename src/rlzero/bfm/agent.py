"""FB training: the measure loss, the orthonormality loss, z sampling, the actor, target networks.

One gradient step is one backward pass. The actor's Q is built through F with F's parameters frozen
(``requires_grad`` off while that part of the graph is recorded), so the summed loss sends FB gradients
only to F and B and actor gradients only to the actor; a single Adam with two parameter groups then
steps everything. The (s, z) embedding of F is computed once and shared by the FB loss and the actor's Q.
"""

from __future__ import annotations

import contextlib
import copy
from collections.abc import Iterator

import torch
from torch import nn

from rlzero.bfm.config import FBConfig
from rlzero.bfm.model import FBModel
from rlzero.bfm.networks import project_z


def offdiag_mask(n: int, device: torch.device | str = "cpu") -> torch.Tensor:
    """1 off the diagonal, 0 on it: multiplying by it is cheaper than boolean indexing (no gather/copy)."""
    return 1.0 - torch.eye(n, device=device)


def pessimistic(x: torch.Tensor, k: float) -> torch.Tensor:
    """Combine ensemble heads (dim 0) as ``mean - k * mean pairwise |x_i - x_j|``; two heads, k=0.5: min."""
    n = x.shape[0]
    if n == 1:
        return x[0]
    if n == 2:
        return 0.5 * (x[0] + x[1]) - k * (x[0] - x[1]).abs()
    gaps = (x.unsqueeze(0) - x.unsqueeze(1)).abs().sum((0, 1)) / (n * (n - 1))
    return x.mean(0) - k * gaps


def fb_loss(
    m: torch.Tensor, target_m: torch.Tensor, discount: float, mask: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Temporal-difference loss of the successor measure M = F B^T on a batch (Touati & Ollivier).

    ``m`` is ``[..., b, b]`` with ``m[i, j] = F(s_i, a_i, z_i) . B(s'_j)``; ``target_m`` the same with the
    target networks at ``(s'_i, pi(s'_i, z_i))``. Off-diagonal pairs (independent goals) give
    ``0.5 * (M - gamma * M_target)^2``; the diagonal (goal = own next state) gives ``-M``. Returns
    ``(loss, offdiag part, diag part)``, each averaged over any leading (head) dimensions.
    """
    n_off = mask.sum()
    offdiag = 0.5 * ((m - discount * target_m) * mask).square().sum((-2, -1)) / n_off
    diag = -m.diagonal(dim1=-2, dim2=-1).mean(-1)
    return (offdiag + diag).mean(), offdiag.mean(), diag.mean()


def ortho_loss(b: torch.Tensor, mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Push E[B(s) B(s)^T] towards the identity: ``0.5 * mean_offdiag((B B^T)^2) - mean_diag(B B^T)``."""
    cov = b @ b.T
    offdiag = 0.5 * (cov * mask).square().sum() / mask.sum()
    diag = -cov.diagonal().mean()
    return offdiag + diag, offdiag, diag


def soft_update(target: nn.Module, online: nn.Module, momentum: float) -> None:
    """target <- momentum * target + (1 - momentum) * online, as one fused foreach op."""
    with torch.no_grad():
        torch._foreach_lerp_(list(target.parameters()), list(online.parameters()), 1.0 - momentum)


@contextlib.contextmanager
def frozen(module: nn.Module) -> Iterator[None]:
    """Record ops on ``module`` without its parameters in the graph (gradients still flow to inputs)."""
    params = [p for p in module.parameters() if p.requires_grad]
    for p in params:
        p.requires_grad_(False)
    try:
        yield
    finally:
        for p in params:
            p.requires_grad_(True)


class FBAgent:
    """Online FB model, target F and B, one optimiser and the RNG that draws z, permutations and noise."""

    METRICS = (
        "fb_loss",
        "fb_offdiag",
        "fb_diag",
        "ortho_loss",
        "ortho_offdiag",
        "ortho_diag",
        "actor_loss",
        "q",
        "target_m",
    )

    def __init__(self, cfg: FBConfig, *, domain: str = "", seed: int = 0) -> None:
        self.cfg = cfg
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)
            self.model = FBModel(cfg, domain)
        self.model.train()
        self.target_forward = copy.deepcopy(self.model.forward_map).requires_grad_(False)
        self.target_backward = copy.deepcopy(self.model.backward_map).requires_grad_(False)
        self.optimizer = torch.optim.Adam(
            [
                {
                    "params": [*self.model.forward_map.parameters(), *self.model.backward_map.parameters()],
                    "lr": cfg.lr_f_b,
                },
                {"params": list(self.model.actor.parameters()), "lr": cfg.lr_actor},
            ],
            fused=True,
        )
        self.generator = torch.Generator().manual_seed(seed + 1)
        self._mask = offdiag_mask(cfg.batch_size)

    def load_model(self, model: FBModel) -> None:
        """Take a trained model's networks and normaliser; the targets restart as copies of them."""
        self.model.load_state_dict(model.state_dict())
        self.target_forward.load_state_dict(self.model.forward_map.state_dict())
        self.target_backward.load_state_dict(self.model.backward_map.state_dict())

    def fit_normalizer(self, states: torch.Tensor) -> None:
        self.model.obs_normalizer.fit(states)

    def _mask_for(self, n: int) -> torch.Tensor:
        if self._mask.shape[0] != n:
            self._mask = offdiag_mask(n)
        return self._mask

    def sample_z(self, b_next: torch.Tensor) -> torch.Tensor:
        """Per row: with prob ``z_from_b_ratio`` B of a random batch next-state, else a uniform sphere z."""
        n = b_next.shape[0]
        gauss = project_z(torch.randn(n, self.cfg.z_dim, generator=self.generator))
        from_b = project_z(b_next[torch.randperm(n, generator=self.generator)].float())
        use_b = torch.rand(n, 1, generator=self.generator) < self.cfg.z_from_b_ratio
        return torch.where(use_b, from_b, gauss)

    @torch.no_grad()
    def window_z(self, windows: torch.Tensor) -> torch.Tensor:
        """B averaged over each window of next-states ``(n, length, obs)``, projected to the sphere."""
        return project_z(self.model.backward_map(self.model.obs_normalizer(windows)).float().mean(1))

    def update(self, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """One gradient step on a batch with keys ``state``, ``action``, ``next_state`` (and optionally
        ``window_next_state``, whose window z's take the batch's first rows)."""
        cfg, model = self.cfg, self.model
        obs = model.obs_normalizer(batch["state"])
        next_obs = model.obs_normalizer(batch["next_state"])
        action = batch["action"]
        mask = self._mask_for(obs.shape[0])
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=cfg.bf16):
            b_next = model.backward_map(next_obs)
            z = self.sample_z(b_next.detach())
            if "window_next_state" in batch:
                z = torch.cat([self.window_z(batch["window_next_state"]), z[batch["window_next_state"].shape[0]:]])
            with torch.no_grad():
                next_action = model.actor.sample(
                    next_obs, z, cfg.actor_noise_std, cfg.actor_noise_clip, self.generator
                )
                target_f = self.target_forward(next_obs, next_action, z)
                target_b = self.target_backward(next_obs)
                target_m = pessimistic(target_f @ target_b.T, cfg.fb_pessimism).float()
            sz = model.forward_map.embed_sz(obs, z)
            f = model.forward_map.from_sz(obs, action, sz)
            m = (f @ b_next.T).float()
            loss_fb, fb_off, fb_diag = fb_loss(m, target_m, cfg.discount, mask)
            loss_ortho, ortho_off, ortho_diag = ortho_loss(b_next.float(), mask)

            pi_action = model.actor.sample(obs, z, cfg.actor_noise_std, cfg.actor_noise_clip, self.generator)
            with frozen(model.forward_map):
                f_pi = model.forward_map.from_sz(obs, pi_action, sz.detach())
            q = pessimistic((f_pi.float() * z).sum(-1), cfg.actor_pessimism)
            loss_actor = -q.mean()

        loss = loss_fb + cfg.ortho_coef * loss_ortho + loss_actor
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        soft_update(self.target_forward, model.forward_map, cfg.target_momentum)
        soft_update(self.target_backward, model.backward_map, cfg.target_momentum)
        values = torch.stack(
            [loss_fb, fb_off, fb_diag, loss_ortho, ortho_off, ortho_diag, loss_actor, q.mean(), target_m.mean()]
        )
        return dict(zip(self.METRICS, values.detach().tolist()))

    def to_model(self) -> FBModel:
        """A detached copy of the online networks in eval mode, safe to use while training continues."""
        model = copy.deepcopy(self.model).eval()
        model.requires_grad_(False)
        return model

    def state_dict(self) -> dict:
        return {
            "model": self.model.state_dict(),
            "target_forward": self.target_forward.state_dict(),
            "target_backward": self.target_backward.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: dict) -> None:
        self.model.load_state_dict(state["model"])
        self.target_forward.load_state_dict(state["target_forward"])
        self.target_backward.load_state_dict(state["target_backward"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.generator.set_state(state["generator"])
