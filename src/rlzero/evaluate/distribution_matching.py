"""The paper's quantitative metric: return under a distribution-matching reward r(s) = rho_E(s) / rho(s).

There is no ground-truth reward for a prompt, so the paper (like SMODICE) trains a discriminator between
a task's projected states (expert, rho_E) and the offline dataset's states (rho) and scores every method's
rollouts with r(s) = exp(nu(s)) = d / (1 - d), nu being the discriminator's logit. A higher return means
the policy spends more time where the projected imagination is. The same discriminator must score all
methods of a task, so it is fitted once (``DMReward.fit``) and then applied to each method's rollouts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from ..bfm.discriminator import train_discriminator
from ..bfm.model import ArrayLike, as_tensor


@dataclass(frozen=True)
class DMReward:
    """r(s) = exp(clip(nu(s), -max_log_ratio, max_log_ratio)).

    The clip bounds the ratio (e^5 ~ 148 by default): where the expert covers a sliver of the data, a few
    states would otherwise get ratios in the thousands and one lucky visit would decide the comparison.
    """

    discriminator: nn.Module  # raw states (..., dim) -> logit nu(s) (...)
    max_log_ratio: float = 5.0

    @classmethod
    def fit(
        cls,
        expert_states: ArrayLike,
        dataset_states: ArrayLike,
        *,
        steps: int = 1000,
        hidden: int = 128,
        grad_penalty: float = 0.1,
        max_log_ratio: float = 5.0,
        seed: int = 0,
    ) -> DMReward:
        """Train the discriminator (projected states label 1, dataset states label 0) on balanced batches.

        The gradient penalty is lighter than imitation's default (1.0): there a smooth nu helps inference,
        here a flat nu would make every policy score alike (on a toy cluster 1.0 gives ratios 1.2 vs 0.6
        for on- and off-cluster states, 0.1 gives 2.1 vs 0.2).
        """
        expert, data = as_tensor(expert_states), as_tensor(dataset_states)
        if expert.ndim < 2 or data.ndim < 2 or expert.shape[-1] != data.shape[-1]:
            raise ValueError(f"expert states {tuple(expert.shape)} and dataset states {tuple(data.shape)} must be "
                             "(..., dim) with the same dim")
        expert, data = expert.reshape(-1, expert.shape[-1]), data.reshape(-1, data.shape[-1])
        if expert.shape[0] == 0 or data.shape[0] < 2:
            raise ValueError("need at least one expert state and two dataset states")
        disc = train_discriminator(expert, data, hidden=hidden, steps=steps, grad_penalty=grad_penalty, seed=seed)
        return cls(disc, max_log_ratio)

    @torch.no_grad()
    def __call__(self, states: ArrayLike) -> np.ndarray:
        """Per-state reward, shape ``states.shape[:-1]``."""
        nu = self.discriminator(as_tensor(states))
        return nu.clamp(-self.max_log_ratio, self.max_log_ratio).exp().numpy().astype(np.float64)


def distribution_matching_return(reward: DMReward, rollout_states: ArrayLike) -> float:
    """Mean over episodes of the summed reward, for states shaped like ``Rollouts.states``.

    ``rollout_states`` is (episodes, steps + 1, dim) or one episode (steps + 1, dim); the initial state is
    skipped so that, as with the environment's return, each step is rewarded for the state it reaches.
    """
    states = as_tensor(rollout_states)
    if states.ndim == 2:
        states = states[None]
    if states.ndim != 3 or states.shape[1] < 2:
        raise ValueError(f"rollout states must be (episodes, steps + 1, dim), got {tuple(states.shape)}")
    return float(reward(states[:, 1:]).sum(1).mean())


__all__ = ["DMReward", "distribution_matching_return"]
