"""Render a dataset's frames from its stored physics states, in parallel worker processes.

Physics is cheap and rendering is not (about 125 frames/s per process at 64x64 here), so collection stores
physics states and frames are filled in afterwards. Each worker owns whole episodes, and each episode is
one chunk of the frame array, so workers never write the same file; only the parent commits the
manifest, after a worker reports an episode done. A killed render resumes with the episodes not yet
committed.
"""

from __future__ import annotations

import multiprocessing as mp
import threading
import zlib
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..envs import Env, make
from .store import Dataset


_RENDERERS = threading.local()


def renderer(domain: str, fast_rendering: bool = True) -> Env:
    """An environment of ``domain`` kept for rendering stored states, one per quality and thread: making one
    and its first frame cost ~0.5-2 s, as much as 50-200 frames, and a request renders up to four times."""
    envs = _RENDERERS.__dict__.setdefault("envs", {})
    if (domain, fast_rendering) not in envs:
        envs[domain, fast_rendering] = make(domain, fast_rendering=fast_rendering)
    return envs[domain, fast_rendering]


def render_physics(domain: str, physics: np.ndarray, size: int = 64, fast_rendering: bool = True) -> np.ndarray:
    """Frames (N, size, size, 3) for stored physics states of ``domain``; ``fast_rendering=False`` renders
    at dm_control's default quality (shadows, multisampling), as a user's own clip would be."""
    env = renderer(domain, fast_rendering)
    frames = np.empty((len(physics), size, size, 3), np.uint8)
    for i, ps in enumerate(physics):
        env.set_physics_state(ps)
        frames[i] = env.render(size)
    return frames


def _render_episode(args: tuple[str, int]) -> tuple[int, int]:
    root, episode = args
    ds = Dataset.open(root)
    frames = render_physics(ds.domain, ds.episode(episode)["physics"])
    ds.write_frames(episode, frames)
    return episode, zlib.crc32(frames.tobytes())


def render_dataset(root: str | Path, *, workers: int = 2, max_steps: int | None = None, progress: bool = True) -> Dataset:
    """Render every episode (or those covering the first ``max_steps`` steps) that has no frames yet."""
    ds = Dataset.open(root)
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    todo, bar = render_plan(ds, max_steps, progress)
    jobs = [(str(ds.root), e) for e in todo]
    if workers == 1:
        results = map(_render_episode, jobs)
        commit_frames(ds, results, bar)
    else:
        with mp.get_context("spawn").Pool(workers) as pool:
            commit_frames(ds, pool.imap_unordered(_render_episode, jobs), bar)
    bar.close()
    return ds


def render_plan(ds: Dataset, max_steps: int | None, progress: bool, where: str = "") -> tuple[list[int], tqdm]:
    """The episodes still to render (those covering the first ``max_steps`` steps, or all), the frame
    array made ready for them, and a progress bar that counts the rendered ones as done."""
    length = ds.manifest.episode_length
    last = ds.num_episodes if max_steps is None else min(ds.num_episodes, -(-max_steps // length))
    todo = [e for e in range(last) if str(e) not in ds.manifest.frame_checksums]
    ds.ensure_frame_array()
    bar = tqdm(total=last * length, initial=(last - len(todo)) * length, disable=not progress, unit="frame",
               desc=f"render {ds.domain}{where}")
    return todo, bar


def commit_frames(ds: Dataset, results, bar: tqdm) -> None:
    """Record each rendered ``(episode, checksum)`` in the manifest as it arrives."""
    for episode, crc in results:
        ds.manifest.frame_checksums[str(episode)] = crc
        ds.commit()
        bar.update(ds.manifest.episode_length)
