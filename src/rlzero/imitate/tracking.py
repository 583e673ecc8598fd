"""Imitation that follows a clip in order: a z per phase of the clip, picked by the body's own state.

One z for a whole clip matches where the body spends its time, so a walk and a stand that visit the same
poses get nearly the same z. Tracking keeps the order: projected state j gets the closed-form z of the
``window`` states that follow it, z_j = normalise(mean B(s_{j+1..j+window})), as Meta Motivo's tracking
inference builds its z's from B of future states.

A rollout here starts from a reset, not from the clip's first state, so the schedule is indexed by phase,
not by time: at every step the policy finds the clip state nearest the body's state (each dimension
standardised by the dataset's spread) and acts with that state's z. A cyclic clip (a walk) is thereby
repeated for as long as the episode lasts, a one-off motion (getting up) ends in its last window, and a
body that falls behind the clip is steered by the window ahead of where it is. The policy is a function
of the state only, so it batches over episodes like any pi_z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.model import z_from_weighted_b

WINDOW = 8  # projected states averaged into each z: the next 8 control steps (0.2 s on walker)


def tracking_schedule(model: FBModel, states: np.ndarray, window: int = WINDOW) -> np.ndarray:
    """(T, z_dim) z's: row j is the closed form of the ``window`` states after state j (the last state's
    row is the goal z of that state, so a clip that ends still is held)."""
    states = np.asarray(states, dtype=np.float32)
    if len(states) == 0:
        raise ValueError("tracking needs at least one projected state")
    if window < 1:
        raise ValueError(f"window must be at least 1, got {window}")
    b = torch.from_numpy(model.backward(states))
    zs = []
    for j in range(len(states)):
        ahead = b[j + 1 : j + 1 + window] if j + 1 < len(states) else b[j : j + 1]
        zs.append(z_from_weighted_b(ahead, torch.ones(len(ahead))))
    return torch.stack(zs).numpy()


@dataclass
class Phases:
    """Which clip state a body's state is nearest to, in the dataset's standardised units."""

    keys: np.ndarray  # (T, state_dim) standardised clip states
    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def fit(cls, clip_states: np.ndarray, dataset_states: np.ndarray) -> Phases:
        dataset_states = np.asarray(dataset_states, dtype=np.float64)
        mean = dataset_states.mean(0)
        scale = np.maximum(dataset_states.std(0), 1e-3)
        keys = (np.asarray(clip_states, dtype=np.float64) - mean) / scale
        return cls(keys.astype(np.float32), mean.astype(np.float32), scale.astype(np.float32))

    def __call__(self, states: np.ndarray) -> np.ndarray:
        x = (np.atleast_2d(np.asarray(states, dtype=np.float32)) - self.mean) / self.scale
        d2 = (x * x).sum(1)[:, None] - 2 * x @ self.keys.T + (self.keys * self.keys).sum(1)[None]
        return d2.argmin(1)
