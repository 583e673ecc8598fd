"""Imitation through the reward "be where the clip is, within the clip's own spread": reward inference on the
clip's state profile.

The closed form z = normalise(mean B(s_clip)) asks pi_z to visit the clip's states themselves, and the kernel
asks it to visit states near any of them. A walk clip passes through a gait cycle's poses once each but holds
its speed, height and uprightness all along. Reading the clip as a per-dimension profile keeps that
difference: in the sample's normalised units x (mean 0, spread 1 over rho), the clip has a mean mu_i and a
spread sd_i in each dimension, and

    r(s) = exp(-1/2 mean_i (x_i(s) - mu_i)^2 / (sd_i^2 + tau^2)),

so the dimensions the clip keeps steady weigh most, and those it sweeps through (the joints of a gait) weigh
little. z is reward inference on it, z = normalise(E_rho[r B]): the zero-shot z of a dense reward, as reward
inference's own tasks are, built from the clip alone. ``tau`` keeps a dimension the clip holds exactly still
from weighing without bound.

It needs the training sample normalised and passed through B once (:class:`ProfileSample`); a request then
costs one pass over it (~20k states).

Measured (session 34, docs/results.md): from a clip's *true* states it imitates a walk best of all the methods
(walker walk 0.89 of reward inference against the closed form's 0.72, cheetah walk 0.54 against 0.09). From the
state encoder's predictions it loses in every domain (walker walk 0.49 against matching's 0.83): the encoder reads
forward speed at about half its value, and the profile weighs exactly the dimensions a walk holds steady. So it is
no domain's default; it is here for states that come from elsewhere, and for a better encoder.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.model import z_from_weighted_b

TAU = 0.1  # in units of rho's spread per dimension (session 34, docs/results.md)


def profile_reward(clip: np.ndarray, data: np.ndarray, tau: float = TAU) -> np.ndarray:
    """(N,) how well each normalised ``data`` row fits the normalised ``clip``'s per-dimension profile."""
    clip = np.asarray(clip, np.float64)
    data = np.asarray(data, np.float32)
    if clip.ndim != 2 or len(clip) < 2:
        raise ValueError(f"profile imitation needs a clip of at least 2 states, got shape {clip.shape}")
    if data.ndim != 2 or data.shape[1] != clip.shape[1]:
        raise ValueError(f"clip and data states differ in width: {clip.shape} vs {data.shape}")
    if tau <= 0:
        raise ValueError(f"tau must be positive, got {tau}")
    mu, var = clip.mean(0), clip.var(0) + tau**2
    d = (np.square(data - mu.astype(np.float32)) / var.astype(np.float32)).mean(1)
    return np.exp(-0.5 * d).astype(np.float32)


@dataclass
class ProfileSample:
    """rho as the profile reads it: the training sample's states in its own normalised units, and their B.
    Both are fixed for one model, so a pipeline keeps one."""

    mean: np.ndarray  # (state_dim,)
    std: np.ndarray
    normalised: np.ndarray  # (N, state_dim)
    b: torch.Tensor  # (N, z_dim)

    @classmethod
    def of(cls, model: FBModel, dataset_states: np.ndarray) -> ProfileSample:
        states = np.asarray(dataset_states, np.float32)
        if states.ndim != 2 or len(states) < 2:
            raise ValueError(f"the profile needs a sample of at least 2 states, got shape {states.shape}")
        mean, std = states.mean(0), states.std(0) + 1e-6
        return cls(mean, std, (states - mean) / std, torch.from_numpy(model.backward(states)))

    def z(self, states: np.ndarray, tau: float = TAU) -> np.ndarray:
        """Reward inference on the profile of ``states`` (a clip, in the domain's state units)."""
        clip = (np.asarray(states, np.float32) - self.mean) / self.std
        return z_from_weighted_b(self.b, torch.from_numpy(profile_reward(clip, self.normalised, tau))).numpy()
