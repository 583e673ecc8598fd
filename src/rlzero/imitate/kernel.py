"""Imitation through a reward the clip defines: how near each training state lies to the clip's states.

The closed form z = normalise(mean B(s_clip)) evaluates B only on the clip's states, so a still clip asks
for the goal z of one pose; where that goal is a lottery (the stickman's stand earned 0.6 of reward
inference from its own true states), a few states decide everything. Here the clip instead scores every
state of the model's training sample rho,

    r(s) = mean over clip states c of exp(-|e(s) - e(c)|^2 / 2D),

the clip's kernel density in the projector's comparison space e (D dimensions; the kernel is the
projection's own similarity, so there is no bandwidth to tune), and z is reward inference on it,
z = normalise(E_rho[r B]): the zero-shot z for the reward "be where the clip is", which weighs all the
training states near the clip, as reward inference weighs all the states a task rewards.

It needs the training sample, embedded and passed through B once (:class:`KernelSample`); a request then
costs one kernel over it (~20k states).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.model import z_from_weighted_b


def kernel_reward(clip: np.ndarray, data: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """(N,) mean Gaussian similarity of each ``data`` row to the ``clip`` rows, both already embedded."""
    clip_t = torch.as_tensor(np.asarray(clip, np.float32))
    if clip_t.ndim != 2 or len(clip_t) == 0:
        raise ValueError(f"kernel imitation needs a clip of at least one embedded state, got shape "
                         f"{tuple(clip_t.shape)}")
    data_t = torch.as_tensor(np.asarray(data, np.float32))
    if data_t.ndim != 2 or data_t.shape[1] != clip_t.shape[1]:
        raise ValueError(f"clip and data embeddings differ in width: {tuple(clip_t.shape)} vs {tuple(data_t.shape)}")
    width = clip_t.shape[1]
    parts = [torch.exp(-0.5 * torch.cdist(block, clip_t).square() / width).mean(1) for block in data_t.split(chunk)]
    return torch.cat(parts).numpy()


@dataclass
class KernelSample:
    """rho as the kernel reads it: the training sample's states in the projector's comparison space, and their
    B. Both are fixed for one model and projector, so a pipeline keeps one and a request computes neither
    (the two passes over ~20k states were about two thirds of a request's cost)."""

    embedded: np.ndarray  # (N, D)
    b: torch.Tensor  # (N, z_dim)

    @classmethod
    def of(cls, model: FBModel, dataset_states: np.ndarray, embed: Callable[[np.ndarray], np.ndarray]) -> KernelSample:
        states = np.asarray(dataset_states, np.float32)
        return cls(embed(states), torch.from_numpy(model.backward(states)))

    def z(self, clip_embedded: np.ndarray) -> np.ndarray:
        """Reward inference on the kernel density of the clip (already embedded) over the sample."""
        reward = torch.from_numpy(kernel_reward(clip_embedded, self.embedded))
        return z_from_weighted_b(self.b, reward).numpy()


def kernel_z(model: FBModel, states: np.ndarray, dataset_states: np.ndarray,
             embed: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Reward inference on the clip's kernel density over ``dataset_states`` (samples of rho)."""
    return KernelSample.of(model, dataset_states, embed).z(embed(np.asarray(states, np.float32)))
