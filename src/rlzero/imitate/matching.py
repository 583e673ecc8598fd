"""Imitation as distribution matching through F: the z whose predicted occupancy is nearest the clip's.

The closed form z = normalise(mean B(s_clip)) is the zero-shot z for the reward "be at the clip's states",
and nothing checks what pi_z then does: for a still clip, the goal z's of its states earn anything from 5 to
975 on the quadruped's stand (docs/results.md). FB itself predicts what pi_z does. Its successor measure
from s is M(s, ds) = F(s, pi_z(s), z)^T B(s') rho(ds'), so the discounted occupancy's density with respect
to rho is m_z(s') = (1 - gamma) F(s, pi_z(s), z)^T B(s'). Its squared L2(rho) distance from the clip's
distribution (density e = d clip / d rho) is, up to a constant,

    L(z) = (1 - gamma)^2 F^T C F - 2 (1 - gamma) F^T E_clip[B],    C = E_rho[B B^T],

averaged over starts s at the clip's own states (from where the clip is, pi_z should keep to it), or at the
environment's resets (where pi_z's episodes begin; ``MatchingConfig.starts``). z starts at
the closed form and follows L's gradient on the sqrt(d) sphere for a fixed number of steps; this is FB-IL's
distribution-matching imitation (Pirotta et al., 2024), with the FB model's own F and B and no training.

It needs C, one pass of B over the training sample, and for starts at resets 64 reset states
(:class:`MatchingSample`, kept by the pipeline); a request then costs ``steps`` passes of the actor and F, and
their gradients, over the starts: 0.3 s on cheetah and 0.5 s on quadruped, on one idle core.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.networks import project_z
from ..envs import make

STARTS = ("clip", "resets", "both")
ADAM_BETAS, ADAM_EPS = (0.9, 0.999), 1e-8  # torch.optim.Adam's defaults
#: domains whose measured best start is not the clip (see rlzero.imitate); the rest start at the clip
MEASURED_STARTS = {"quadruped": "both"}


@dataclass(frozen=True)
class MatchingConfig:
    steps: int = 100
    lr: float = 0.05  # Adam's step on z, whose norm is sqrt(z_dim)
    starts: str = "clip"  # where the occupancy starts: the clip's states, the environment's resets, or both
    resets: int = 64
    reset_seed: int = 900_000  # apart from every evaluation's seeds

    def __post_init__(self) -> None:
        if self.starts not in STARTS:
            raise ValueError(f"starts must be one of {', '.join(STARTS)}, got {self.starts!r}")

    @classmethod
    def measured(cls, domain: str) -> MatchingConfig:
        """The settings measured best for ``domain``: where its occupancy starts."""
        return cls(starts=MEASURED_STARTS.get(domain, "clip"))


def reset_states(domain: str, n: int, seed: int) -> np.ndarray:
    """(n, state_dim) states the environment starts episodes in: one seeded env, reset n times."""
    env = make(domain, seed=seed)
    return np.stack([env.reset() for _ in range(n)]).astype(np.float32)


@dataclass
class MatchingSample:
    """C = E_rho[B B^T] over the training sample, and the reset states where starts need them: both fixed for
    one model and config, so a pipeline keeps one."""

    cov: torch.Tensor  # (z_dim, z_dim)
    resets: np.ndarray | None = None  # (n, obs_dim) raw states

    @classmethod
    def of(cls, model: FBModel, dataset_states: np.ndarray, cfg: MatchingConfig = MatchingConfig()) -> MatchingSample:
        b = torch.from_numpy(model.backward(np.asarray(dataset_states, np.float32)))
        if len(b) == 0:
            raise ValueError("distribution matching needs samples of rho, got none")
        resets = None if cfg.starts == "clip" else reset_states(model.domain, cfg.resets, cfg.reset_seed)
        return cls(b.T @ b / len(b), resets)

    def loss(self, model: FBModel, obs: torch.Tensor, z: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """L(z) averaged over the normalised start states ``obs``; ``target`` is E_clip[B]."""
        zs = project_z(z).expand(len(obs), -1)
        f = model.forward_map(obs, model.actor(obs, zs), zs).mean(0) * (1 - model.cfg.discount)
        return ((f @ self.cov) * f).sum(-1).mean() - 2 * (f @ target).mean()

    def z(self, model: FBModel, states: np.ndarray, cfg: MatchingConfig = MatchingConfig()) -> np.ndarray:
        """The z that imitates ``states``, from the closed form down L's gradient."""
        s = torch.as_tensor(np.asarray(states, np.float32)).reshape(-1, model.cfg.obs_dim)
        if len(s) == 0:
            raise ValueError("distribution matching needs at least one clip state")
        if cfg.starts != "clip" and self.resets is None:
            raise ValueError(f"starts {cfg.starts!r} need reset states: build the sample with the same config")
        starts = {"clip": [s.numpy()], "resets": [self.resets], "both": [self.resets, s.numpy()]}[cfg.starts]
        with torch.no_grad():
            target = model.backward_raw(s).mean(0)
            obs = model.obs_normalizer(torch.from_numpy(np.concatenate(starts)))
        z = project_z(target).clone().requires_grad_(True)
        # Adam's update, written out: torch.optim imports torch._dynamo on first use, 1.3 s of a request
        m, v = torch.zeros_like(z), torch.zeros_like(z)
        for t in range(1, cfg.steps + 1):
            (grad,) = torch.autograd.grad(self.loss(model, obs, z, target), z)
            with torch.no_grad():
                m.lerp_(grad, 1 - ADAM_BETAS[0])
                v.mul_(ADAM_BETAS[1]).addcmul_(grad, grad, value=1 - ADAM_BETAS[1])
                denom = (v.sqrt() / math.sqrt(1 - ADAM_BETAS[1] ** t)).add_(ADAM_EPS)
                z.addcdiv_(m, denom, value=-cfg.lr / (1 - ADAM_BETAS[0] ** t))
                z.copy_(project_z(z))
        return z.detach().numpy()
