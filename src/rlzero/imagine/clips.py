"""Training clips: 32 frames every ``frame_stride`` steps, cut from rendered episodes, never across two.

A clip is (episode, start); it covers steps ``start, start + stride, ..., start + (T - 1) * stride`` of
one episode, so a clip that would run past the episode's end is never made. Only the frames a clip can
use (every ``stride``-th) are kept in memory. Clip embeddings are computed once per episode and cached
in the run folder (keyed by the episode's frame checksum); for a pooled frame encoder whose per-frame
embeddings the dataset already holds (``rlzero index``), those are reused instead of re-encoding.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..files import atomic_path
from tqdm import tqdm

from ..data.store import Dataset, DatasetError
from .config import ImagineConfig
from .video_encoders import ClipEncoder, PooledFrameEncoder


@dataclass
class ClipSet:
    """Frames (every stride-th step) of some episodes and the clips cut from them, with embeddings."""

    episodes: list[int]
    frames: np.ndarray  # [n_episodes, steps_kept, 64, 64, 3] uint8
    clip_episode: np.ndarray  # [n_clips] row into ``episodes``
    clip_start: np.ndarray  # [n_clips] first kept frame (dataset step / stride)
    embeddings: np.ndarray  # [n_clips, dim] float32, unit rows
    clip_length: int
    frame_stride: int

    def __len__(self) -> int:
        return len(self.clip_start)

    def clip(self, i: int) -> np.ndarray:
        s = int(self.clip_start[i])
        return self.frames[self.clip_episode[i], s : s + self.clip_length]

    def batch(self, idx: np.ndarray) -> np.ndarray:
        """uint8 ``[len(idx), T, 64, 64, 3]``."""
        return np.stack([self.clip(int(i)) for i in idx])

    def steps(self, i: int) -> np.ndarray:
        """Dataset steps (within its episode) shown by clip ``i``."""
        return (int(self.clip_start[i]) + np.arange(self.clip_length)) * self.frame_stride


def clip_starts(episode_length: int, cfg: ImagineConfig) -> np.ndarray:
    """First steps of every clip of one episode: multiples of ``start_every`` whose span fits."""
    last = episode_length - cfg.span
    if last < 0:
        raise DatasetError(f"episodes of {episode_length} steps are shorter than one clip ({cfg.clip_length} frames "
                           f"every {cfg.frame_stride} steps = {cfg.span} steps)")
    return np.arange(0, last + 1, cfg.start_every)


def split_episodes(rendered: list[int], holdout: int) -> tuple[list[int], list[int]]:
    """(train, held-out): the last ``holdout`` rendered episodes are held out."""
    if holdout < 0 or len(rendered) - holdout < 1:
        raise DatasetError(f"{len(rendered)} rendered episodes cannot leave {holdout} held out and one to train on; "
                           "render more with `rlzero render`")
    return rendered[: len(rendered) - holdout], rendered[len(rendered) - holdout :]


def _saved_frame_embeddings(ds: Dataset, encoder: ClipEncoder):
    """The dataset's own per-frame embeddings of this pooled encoder, if it has valid ones."""
    if not isinstance(encoder, PooledFrameEncoder):
        return None
    from ..project.embeddings import EmbeddingError, open_embeddings

    try:
        return open_embeddings(ds, encoder.frame_encoder)
    except (EmbeddingError, ValueError, TypeError, KeyError, OSError):
        return None


def _episode_embeddings(ds: Dataset, encoder: ClipEncoder, episode: int, frames: np.ndarray, cfg: ImagineConfig,
                        saved, cache: Path | None) -> np.ndarray:
    crc = ds.manifest.frame_checksums[str(episode)]
    path = cache / f"ep{episode}-{crc}.npy" if cache is not None else None
    if path is not None and path.exists():
        return np.load(path)
    starts = clip_starts(ds.manifest.episode_length, cfg) // cfg.frame_stride
    if saved is not None and episode in saved.meta.episodes:
        row0 = saved.meta.episodes.index(episode) * ds.manifest.episode_length
        rows = row0 + np.arange(len(frames)) * cfg.frame_stride
        emb = encoder.pool(np.asarray(saved.frames[rows], dtype=np.float32), starts, cfg.clip_length)
    else:
        emb = encoder.embed_episode(frames, starts, cfg.clip_length)
    emb = emb.astype(np.float32)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path) as tmp:
            np.save(tmp, emb)
    return emb


def build_clip_set(ds: Dataset, encoder: ClipEncoder, episodes: list[int], cfg: ImagineConfig, *,
                   cache: Path | None = None, progress: bool = False) -> ClipSet:
    """Load the kept frames of ``episodes`` and embed all their clips (cached under ``cache``)."""
    if encoder.dim != cfg.embed_dim:
        raise ValueError(f"encoder {encoder.name} gives {encoder.dim}-d embeddings, the config expects {cfg.embed_dim}")
    missing = [e for e in episodes if str(e) not in ds.manifest.frame_checksums]
    if missing:
        raise DatasetError(f"{ds.root}: episodes {missing[:5]} have no frames; run `rlzero render --dataset {ds.root}`")
    L = ds.manifest.episode_length
    starts = clip_starts(L, cfg) // cfg.frame_stride
    saved = _saved_frame_embeddings(ds, encoder)
    frames, embs = [], []
    for e in tqdm(episodes, disable=not progress, desc="embed clips", unit="episode"):
        kept = ds.frames(e * L, (e + 1) * L)[:: cfg.frame_stride]
        frames.append(kept)
        embs.append(_episode_embeddings(ds, encoder, e, kept, cfg, saved, cache))
    n = len(starts)
    return ClipSet(
        episodes=list(episodes),
        frames=np.stack(frames),
        clip_episode=np.repeat(np.arange(len(episodes)), n),
        clip_start=np.tile(starts, len(episodes)),
        embeddings=np.concatenate(embs),
        clip_length=cfg.clip_length,
        frame_stride=cfg.frame_stride,
    )
