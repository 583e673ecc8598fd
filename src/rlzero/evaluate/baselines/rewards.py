"""Embedding-similarity rewards for the reward-based baselines (TD3, IQL), from a dataset's stored embeddings.

The paper's baselines reward each dataset step by the cosine between its frame stack and the prompt's
text embedding (SigLIP, 3 frames). Encoders without a text tower (pixels, EfficientNet) are given the
reference video instead: its query is the normalised mean of the video's own frame stacks, made with the
same encoder, k and stacking as the dataset's, so both sides live in one space.

A transition (s, a, s') is rewarded for the stack of the frame it *reaches* (step t + 1 of the same
episode), as DMC rewards the next state; the last step of an episode, whose next frame is not stored,
keeps its own stack's similarity.
"""

from __future__ import annotations

import numpy as np

from ...encoders import Encoder, encoder_from_spec
from ...encoders.base import l2_normalize
from ...project.embeddings import FrameEmbeddings
from ...project.stacks import stack_embeddings
from ...project.video import resize_frames, to_rgb_frames
from .common import OfflineData


def embedding_encoder(emb: FrameEmbeddings) -> Encoder:
    """The encoder that made ``emb``, rebuilt from its stored spec (so a query cannot use another one)."""
    return encoder_from_spec(emb.meta.spec)


def video_query(frames: np.ndarray, encoder: Encoder, k: int = 3, mode: str = "mean") -> np.ndarray:
    """Unit query vector of a reference video: the mean of its k-frame stack embeddings."""
    rgb = to_rgb_frames(frames)
    emb, _ = encoder.encode_query(rgb if encoder.native_resolution else resize_frames(rgb))
    stacks = stack_embeddings(emb, np.arange(len(emb)), k, mode)
    return l2_normalize(stacks.mean(0))


def text_query(prompt: str, encoder: Encoder) -> np.ndarray:
    """Unit query vector of a prompt (encoders with a text tower; others raise ``EncoderError``)."""
    return l2_normalize(encoder.encode_text([prompt])[0])


def similarity_rewards(emb: FrameEmbeddings, query: np.ndarray, *, k: int = 3, mode: str = "mean",
                       chunk: int = 100_000) -> np.ndarray:
    """Cosine of every embedded transition's next frame stack with ``query``: one reward per row of ``emb``."""
    stacks = emb.stacks(k, mode)
    query = np.asarray(query, np.float32)
    if query.ndim != 1 or query.shape[0] != stacks.shape[1]:
        raise ValueError(f"the query has shape {query.shape}, the dataset's k={k} {mode} stacks of "
                         f"{emb.meta.spec['encoder']} are {stacks.shape[1]}-d; build the query with the same encoder")
    sims = np.concatenate([np.asarray(stacks[a : a + chunk], np.float32) @ query
                           for a in range(0, len(stacks), chunk)])
    rows = np.arange(len(sims))
    last = emb.positions == emb.meta.episode_length - 1
    return sims[np.where(last, rows, rows + 1)]


def standardise(rewards: np.ndarray) -> np.ndarray:
    """Zero mean, unit std. Why: cosines sit in a narrow band (walker, EfficientNet stacks: 0.66-0.93 from the
    5th to the 95th percentile) and DMC episodes never terminate, so an affine map leaves every policy's
    ranking unchanged while giving the critics rewards of the scale their default learning rates expect."""
    rewards = np.asarray(rewards, np.float64)
    std = rewards.std()
    if not np.isfinite(std) or std < 1e-8:
        raise ValueError("the similarity rewards are constant: the query cannot tell the dataset's steps apart")
    return ((rewards - rewards.mean()) / std).astype(np.float32)


def embedded_transitions(emb: FrameEmbeddings, rewards: np.ndarray | None = None) -> OfflineData:
    """The dataset's transitions of the embedded episodes, in the order of ``emb``'s rows."""
    ds, length = emb.dataset, emb.meta.episode_length
    parts = {key: np.concatenate([ds.read(key, e * length, (e + 1) * length) for e in emb.meta.episodes])
             for key in ("state", "action", "next_state")}
    if rewards is not None and len(rewards) != len(parts["state"]):
        raise ValueError(f"{len(rewards)} rewards for {len(parts['state'])} embedded transitions")
    return OfflineData(parts["state"], parts["action"], parts["next_state"], rewards)
