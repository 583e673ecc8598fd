"""Cut a small, committed frame index out of a large rendered dataset (for the demo and fresh clones).

A projection can only return states the index holds, so the few episodes that ship should cover as much
of the dataset as possible. By default they are chosen reward-free, by greedy facility location on the
standardised proprioceptive states: each pick is the episode that most shortens the mean distance from a
random sample of all rendered states to its nearest chosen state. The chosen episodes are copied, frames
included, into a new dataset, embedded with 8x8 pixels (192-d: a 10-episode index is a few MB) and indexed
exactly.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..data import Dataset, DatasetError
from ..encoders import make_encoder
from .index import build_index

SELECTIONS = ("coverage", "first")


def select_covering(episode_states: list[np.ndarray], n: int, *, refs: int = 4000, seed: int = 0) -> list[int]:
    """Indices of ``n`` episodes chosen greedily to minimise the mean nearest-state distance of ``refs``
    states sampled from all of them (features standardised over the pool)."""
    if not 1 <= n <= len(episode_states):
        raise ValueError(f"cannot choose {n} of {len(episode_states)} episodes")
    pool = np.concatenate(episode_states).astype(np.float64)
    mean, std = pool.mean(0), pool.std(0) + 1e-6
    rng = np.random.default_rng(seed)
    ref = (pool[rng.choice(len(pool), size=min(refs, len(pool)), replace=False)] - mean) / std
    ref_sq = (ref**2).sum(1)
    # nearest[r, e]: distance from reference state r to the closest state of episode e
    nearest = np.empty((len(ref), len(episode_states)))
    for e, states in enumerate(episode_states):
        x = (states - mean) / std
        d2 = ref_sq[:, None] - 2 * ref @ x.T + (x**2).sum(1)[None]
        nearest[:, e] = np.sqrt(np.maximum(d2.min(1), 0.0))
    chosen: list[int] = []
    current = np.full(len(ref), np.inf)
    for _ in range(n):
        cost = np.minimum(current[:, None], nearest).mean(0)
        cost[chosen] = np.inf
        best = int(np.argmin(cost))
        chosen.append(best)
        current = np.minimum(current, nearest[:, best])
    return chosen


def publish_index(source: str | Path, target: str | Path, *, episodes: int = 10, select: str = "coverage",
                  pixel_size: int = 8, stride: int = 10) -> Path:
    """Copy ``episodes`` rendered episodes (``select``: ``coverage`` or the ``first``) into an indexed dataset."""
    if select not in SELECTIONS:
        raise ValueError(f"unknown selection {select!r}; known: {', '.join(SELECTIONS)}")
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    src = Dataset.open(source)
    rendered = src.rendered_episodes
    if len(rendered) < episodes:
        raise DatasetError(f"{source} has only {len(rendered)} rendered episodes, {episodes} asked; "
                           f"run `rlzero render --dataset {source}` first")
    length = src.manifest.episode_length
    if select == "first":
        chosen = rendered[:episodes]
    else:
        states = [src.read("state", e * length, (e + 1) * length)[::stride] for e in rendered]
        chosen = sorted(rendered[i] for i in select_covering(states, episodes))
    target = Path(target)
    if target.exists():
        shutil.rmtree(target)
    m = src.manifest
    dst = Dataset.create(target, domain=m.domain, state_dim=m.state_dim, action_dim=m.action_dim,
                         physics_dim=m.physics_dim, episode_length=m.episode_length,
                         explorer=f"{m.explorer} (episodes {', '.join(map(str, chosen))} of {Path(source).name}, "
                                  f"chosen by {select})",
                         seed=m.seed)
    dst.ensure_frame_array()
    for i, e in enumerate(chosen):
        dst.append_episode(src.episode(e))
        frames = src.frames(e * length, (e + 1) * length)
        dst.ensure_frame_array()
        dst.write_frames(i, frames)
        dst.manifest.frame_checksums[str(i)] = src.manifest.frame_checksums[str(e)]
        dst.commit()
    build_index(Dataset.open(target), make_encoder("pixels", size=pixel_size), k=3, kind="exact")
    return target
