"""What a still video shows: a body at rest.

A state encoder reads velocity from a stack of frames, but it learnt from rollouts that never hold still,
so on a motionless clip it reads the velocity a pose usually moves with (up to 5 rad/s per joint on the
walker demo's stance). Physics settles the question where the frames do not change: every velocity is
zero. This module says which state dimensions vanish at rest (from the domain's own physics, not by hand),
which frame stacks are still, and what a stored physics state observes at rest (the label the encoder's
trainer gives a still stack). The test is strict on purpose: a swaying stance moves a few percent of its
pixels and keeps its small velocities; the looser clip-level test of ``rlzero.pipeline.clip_motion`` only
decides whether one projected pose is worth a warning.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import torch

from ..envs import make
from .state_cnn import stack_indices

MOVED_LEVEL = 8  # of 255: a pixel changed by more than this moved (video compression stays under it)
STILL_SHARE = 0.005  # a stack is still when under this share of its pixels moved


def states_at_rest(domain: str, physics: np.ndarray) -> np.ndarray:
    """The states of ``physics`` (N, physics_dim) with every velocity zeroed: what a still frame of each shows."""
    env = make(domain)
    nq, nv = env.physics.model.nq, env.physics.model.nv
    rest = np.array(physics, np.float64)
    rest[:, nq : nq + nv] = 0.0
    return env.observe_physics(rest)


@lru_cache(maxsize=None)
def velocity_dims(domain: str) -> tuple[int, ...]:
    """State dimensions that are zero for a body at rest in any pose (joint and body velocities, gyros), found
    on the poses of three seeded random-action starts; accelerometers and force sensors do not vanish at rest."""
    rng = np.random.default_rng(0)
    env = make(domain, seed=0)
    physics = []
    for _ in range(3):
        env.reset()
        for _ in range(20):
            env.step(rng.uniform(env.action_low, env.action_high))
            physics.append(env.physics_state())
    rest = states_at_rest(domain, np.asarray(physics))
    return tuple(int(i) for i in np.flatnonzero(np.abs(rest).max(0) < 1e-8))


def still_stacks(frames: np.ndarray, k: int, gap: int = 1) -> np.ndarray:
    """(T,) bool: whether the k frames (``gap`` apart, ending at t) of each stack of ``frames`` (T, H, W, 3)
    uint8 show no motion; a stack padded at the clip's start with its first frame is still only if the
    frames it has are."""
    frames = np.asarray(frames, np.int16)
    idx = stack_indices(torch.arange(len(frames)), k, gap).numpy()
    moved = np.abs(frames[idx] - frames[idx[:, -1:]]).max(-1) > MOVED_LEVEL  # (T, k, H, W)
    return moved.mean((2, 3)).max(1) < STILL_SHARE
