"""Tiny datasets for the projection tests: a few short episodes, rendered, built in seconds."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rlzero.data.render import render_dataset
from rlzero.data.store import Dataset
from rlzero.envs import make


def tiny_dataset(root: Path, domain: str, episodes: int = 3, length: int = 40, seed: int = 0,
                 render: bool = True) -> Dataset:
    env = make(domain, seed=seed)
    ds = Dataset.create(root, domain=domain, state_dim=env.spec.state_dim, action_dim=env.spec.action_dim,
                        physics_dim=env.physics_state().shape[0], episode_length=length, explorer="random", seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(episodes):
        buf = {k: [] for k in ("state", "action", "next_state", "physics")}
        state = env.reset()
        for _ in range(length):
            buf["physics"].append(env.physics_state())
            action = rng.uniform(-1, 1, env.spec.action_dim).astype(np.float32)
            nxt = env.step(action).state
            buf["state"].append(state), buf["action"].append(action), buf["next_state"].append(nxt)
            state = nxt
        ds.append_episode({**{k: np.stack(v) for k, v in buf.items()}, "final_physics": env.physics_state()})
    if render:
        render_dataset(root, workers=1, progress=False)
    return Dataset.open(root)
