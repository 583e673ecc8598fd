"""Cut a small, committed frame index out of a large rendered dataset (for the demo and fresh clones).

A projection can only return states the index holds, so the few episodes that ship should cover as much
of the dataset as possible. By default they are chosen reward-free, by greedy facility location on the
very embeddings the projection searches (``frames``: 8x8 pixels of every 10th frame): each pick is the
episode that most shortens the mean distance from a random sample of all rendered frames to its nearest
chosen frame. ``states`` does the same on the proprioceptive states, ``first`` takes the first episodes
(benchmarks/index_selection.py compares them). The chosen episodes are copied into a new dataset
without their frames (``frames_stored=False``: they are rendered again from physics when shown, and for
embedding here), embedded with 8x8 pixels (192-d) and searched exactly by chunked matmul, so an episode
costs ~1 MB instead of ~4 MB with frames and a FAISS copy of the stacks.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from ..data import Dataset, DatasetError
from ..encoders import make_encoder
from .index import build_index

SELECTIONS = ("frames", "states", "first")
INDEX_KIND = "chunked"  # what RLZero.load searches a published index with


def standardised_sample(pool: np.ndarray, refs: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``refs`` rows drawn from ``pool`` and standardised by its per-column mean and std (also returned)."""
    pool = pool.astype(np.float64)
    mean, std = pool.mean(0), pool.std(0) + 1e-6
    rng = np.random.default_rng(seed)
    return (pool[rng.choice(len(pool), size=min(refs, len(pool)), replace=False)] - mean) / std, mean, std


def nearest_distances(ref: np.ndarray, rows: np.ndarray, chunk: int = 2000) -> np.ndarray:
    """Euclidean distance from each row of ``ref`` to its nearest row of ``rows`` (in chunks of rows)."""
    ref_sq = (ref**2).sum(1)
    best = np.full(len(ref), np.inf)
    for a in range(0, len(rows), chunk):
        part = rows[a : a + chunk]
        best = np.minimum(best, (ref_sq[:, None] - 2 * ref @ part.T + (part**2).sum(1)[None]).min(1))
    return np.sqrt(np.maximum(best, 0.0))


def select_covering(episode_rows: list[np.ndarray], n: int, *, refs: int = 4000, seed: int = 0) -> list[int]:
    """Indices of ``n`` episodes chosen greedily to minimise the mean nearest-row distance of ``refs`` rows
    sampled from all of them (per-episode feature rows: states or frame embeddings, standardised over the
    pool)."""
    if not 1 <= n <= len(episode_rows):
        raise ValueError(f"cannot choose {n} of {len(episode_rows)} episodes")
    ref, mean, std = standardised_sample(np.concatenate(episode_rows), refs, seed)
    # nearest[r, e]: distance from reference row r to the closest row of episode e
    nearest = np.stack([nearest_distances(ref, (rows - mean) / std) for rows in episode_rows], axis=1)
    chosen: list[int] = []
    current = np.full(len(ref), np.inf)
    for _ in range(n):
        cost = np.minimum(current[:, None], nearest).mean(0)
        cost[chosen] = np.inf
        best = int(np.argmin(cost))
        chosen.append(best)
        current = np.minimum(current, nearest[:, best])
    return chosen


def publish_index(source: str | Path, target: str | Path, *, episodes: int = 10, select: str = "frames",
                  pixel_size: int = 8, stride: int = 10) -> Path:
    """Copy ``episodes`` rendered episodes, chosen by ``select`` (see the module), into an indexed dataset."""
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
    encoder = make_encoder("pixels", size=pixel_size)
    if select == "first":
        chosen = rendered[:episodes]
    else:
        if select == "states":
            features = [src.read("state", e * length, (e + 1) * length)[::stride] for e in rendered]
        else:
            features = [encoder.encode_images(src.frames(e * length, (e + 1) * length)[::stride]) for e in rendered]
        chosen = sorted(rendered[i] for i in select_covering(features, episodes))
    target = Path(target)
    if target.exists():
        shutil.rmtree(target)
    m = src.manifest
    dst = Dataset.create(target, domain=m.domain, state_dim=m.state_dim, action_dim=m.action_dim,
                         physics_dim=m.physics_dim, episode_length=m.episode_length,
                         explorer=f"{m.explorer} (episodes {', '.join(map(str, chosen))} of {Path(source).name}, "
                                  f"chosen by {select})",
                         seed=m.seed)
    dst.manifest.frames_stored = False
    for i, e in enumerate(chosen):
        dst.append_episode(src.episode(e))
        dst.manifest.frame_checksums[str(i)] = src.manifest.frame_checksums[str(e)]
        dst.commit()
    build_index(Dataset.open(target), encoder, k=3, kind=INDEX_KIND)
    return target
