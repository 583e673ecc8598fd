"""Frame stacks: the k frames ending at t, never reaching back past the start of t's episode.

Where the history is shorter than k (the first frames of an episode or of a query video) the earliest
frame is repeated, as in the paper. A stack is the **mean** of its k unit frame embeddings, normalised
again (default): it keeps the index at the encoder's dimension (k times smaller than concatenation, which
matters at 1M stacks). ``concat`` (oldest frame first) is the order-aware option: its cosine is the
average of the k frame-to-frame cosines, i.e. the paper's comparison of aligned subsequences.
"""

from __future__ import annotations

import numpy as np

from ..encoders.base import l2_normalize

STACK_MODES = ("mean", "concat")


def check_stack(k: int, mode: str) -> None:
    if k < 1:
        raise ValueError(f"k (frames per stack) must be at least 1, got {k}")
    if mode not in STACK_MODES:
        raise ValueError(f"unknown stack mode {mode!r}; choose one of: {', '.join(STACK_MODES)}")


def stack_dim(dim: int, k: int, mode: str) -> int:
    return dim * k if mode == "concat" else dim


def stack_embeddings(emb: np.ndarray, positions: np.ndarray, k: int, mode: str = "mean", start: int = 0,
                     stop: int | None = None) -> np.ndarray:
    """Stacks for rows [start, stop) of ``emb`` (N, D); ``positions[i]`` is row i's step within its episode.

    Only rows ``start - k + 1`` to ``stop`` of ``emb`` are read, so ``emb`` may be a memory map.
    """
    check_stack(k, mode)
    stop = len(emb) if stop is None else min(stop, len(emb))
    pos = np.asarray(positions[start:stop])
    lo = max(0, start - (k - 1))
    block = np.asarray(emb[lo:stop], dtype=np.float32)
    rows = np.arange(start, stop) - lo
    parts = [block[rows - np.minimum(j, pos)] for j in range(k - 1, -1, -1)]  # oldest first
    out = np.concatenate(parts, axis=1) if mode == "concat" else np.sum(parts, axis=0)
    return l2_normalize(out)


def episode_positions(num_rows: int, episode_length: int) -> np.ndarray:
    """Step-in-episode of each row of back-to-back episodes of one length."""
    return np.arange(num_rows) % episode_length
