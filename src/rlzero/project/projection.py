"""Project a video onto the dataset: every frame replaced by the nearest real frame stack, read off
the paired proprioceptive and physics states.

A query video shorter than k is not an error: like every start of history, its stacks repeat the first
frame (the paper's rule), so a single image projects too.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..data.render import render_physics
from ..encoders import Encoder, encoder_from_spec
from ..files import atomic_path
from .index import ProjectionIndex
from .stacks import stack_embeddings
from .video import VideoError, resize_frames, same_size, to_rgb_frames


@dataclass
class Projection:
    """Per query frame: the retrieved dataset step, its state and physics, and the cosine similarity.

    ``states`` is what imitation reads: the retrieved steps' states, or, for the state index, the state
    encoder's predictions (:mod:`rlzero.project.state_index`); ``physics`` always shows the retrieved steps.

    ``valid`` is False where the encoder could not read the frame (pose: no body found); such a frame
    borrowed the embedding of its nearest valid neighbour in time.
    """

    states: np.ndarray
    physics: np.ndarray
    indices: np.ndarray
    similarities: np.ndarray
    valid: np.ndarray
    query_frames: np.ndarray
    retrieved_frames: np.ndarray | None
    neighbours: np.ndarray | None = None  # (T, K) rows of the K nearest states, where the index gives them
    info: dict = field(default_factory=dict)  # what the projector decided or measured (pose: mirroring, detections)


def _read_rows(index: ProjectionIndex, key: str, steps: np.ndarray) -> np.ndarray:
    """Rows of ``key`` at dataset ``steps``, one read per episode: a read decodes the episode's whole
    chunk (12 MB of frames), so reading step by step cost ~20 ms a frame. States and physics come from
    whole episodes checked against the manifest's checksums, so a damaged chunk a request reads is refused
    (a flipped byte in a state chunk otherwise changed the return unseen)."""
    ds = index.dataset
    length = ds.manifest.episode_length
    steps = np.asarray(steps, dtype=np.int64)
    episodes = steps // length
    out: np.ndarray | None = None
    for episode in np.unique(episodes):
        mine = episodes == episode
        if key == "frame":
            lo, hi = int(steps[mine].min()), int(steps[mine].max()) + 1
            rows, offset = ds.read(key, lo, hi), lo
        else:
            rows, offset = ds.episode(int(episode))[key], int(episode) * length
        if out is None:
            out = np.empty((len(steps), *rows.shape[1:]), rows.dtype)
        out[mine] = rows[steps[mine] - offset]
    return out


def retrieved_frames(index: ProjectionIndex, steps: np.ndarray) -> np.ndarray | None:
    """The dataset frames at ``steps``, or None where one of them lies in an episode without frames
    (an index embedded from physics)."""
    ds = index.dataset
    rendered = set(ds.rendered_episodes)
    if not all(int(s) // ds.manifest.episode_length in rendered for s in steps):
        return None
    if not ds.manifest.frames_stored:
        return render_physics(ds.domain, _read_rows(index, "physics", steps))
    return _read_rows(index, "frame", steps)


def project_video(frames: Sequence[np.ndarray] | np.ndarray, index: ProjectionIndex, *,
                  encoder: Encoder | None = None, with_frames: bool = True) -> Projection:
    """Nearest dataset stack of each frame of ``frames`` (any size, gray/RGB/RGBA, uint8 or float).

    ``encoder`` defaults to the one the index was built with (rebuilt from its stored config); one
    passed in must have the same spec, or :class:`IndexMismatchError` is raised.
    """
    encoder = encoder or encoder_from_spec(index.spec)
    index.check_encoder(encoder)
    rgb = to_rgb_frames(frames)
    small = resize_frames(rgb)
    emb, valid = encoder.encode_query(same_size(rgb) if encoder.native_resolution else small)
    if not np.isfinite(emb).all():
        raise VideoError("the encoder returned non-finite embeddings for this video")
    stacks = stack_embeddings(emb, np.arange(len(emb)), index.k, index.stack)
    sims, steps = index.search(stacks, topk=1)
    steps, sims = steps[:, 0], sims[:, 0]
    retrieved = retrieved_frames(index, steps) if with_frames else None
    return Projection(_read_rows(index, "state", steps), _read_rows(index, "physics", steps), steps, sims, valid,
                      small, retrieved)


class FrameIndexProjector:
    """The paper's frame-stack retrieval (pixels, EfficientNet-Lite0, SigLIP, pose) behind the interface
    :class:`rlzero.project.state_index.StateIndex` has: ``project(frames)`` and ``frames(rows)``."""

    low_similarity = None  # cosines of frame embeddings: no calibrated threshold

    def __init__(self, index: ProjectionIndex) -> None:
        self.index = index
        # built once: rebuilding per request (EfficientNet, SigLIP load weights) would dominate latency
        self.encoder = encoder_from_spec(index.spec)
        self.name = self.encoder.name

    @property
    def spec(self) -> dict:
        return self.index.spec

    @property
    def k(self) -> int:
        return self.index.k

    def describe(self) -> str:
        return f"{self.index.embeddings.meta.num_rows:,} frames of {self.index.dataset.root}, {self.name} encoder"

    def project(self, frames: Sequence[np.ndarray] | np.ndarray, with_frames: bool = True) -> Projection:
        return project_video(frames, self.index, encoder=self.encoder, with_frames=with_frames)

    def frames(self, rows: np.ndarray) -> np.ndarray | None:
        return retrieved_frames(self.index, rows)

    @cached_property
    def _state_stats(self) -> tuple[np.ndarray, np.ndarray]:
        states = self.index.dataset.load(keys=("state",))["state"]
        return states.mean(0), states.std(0) + 1e-6

    def embed(self, states: np.ndarray) -> np.ndarray:
        """Standardised states (by the index's own): the space :mod:`rlzero.imitate.search` compares in."""
        mean, std = self._state_stats
        return ((np.asarray(states, np.float32) - mean) / std).astype(np.float32)

    def candidates(self, projection: Projection, n: int = 4) -> dict[str, np.ndarray]:
        return {}  # a frame index knows no behaviours


def side_by_side(projection: Projection, path: str | Path, columns: int = 16) -> Path:
    """A png of query frames (top of each pair of rows) over the retrieved dataset frames (bottom)."""
    import imageio.v3 as iio

    query = projection.query_frames
    retrieved = projection.retrieved_frames if projection.retrieved_frames is not None else np.zeros_like(query)
    n, h, w = query.shape[:3]
    columns = min(columns, n)
    rows = -(-n // columns)
    gap = 2
    canvas = np.full((rows * (2 * h + 3 * gap), columns * (w + gap), 3), 255, np.uint8)
    for i in range(n):
        r, c = divmod(i, columns)
        top, left = r * (2 * h + 3 * gap), c * (w + gap)
        canvas[top : top + h, left : left + w] = query[i]
        canvas[top + h + gap : top + 2 * h + gap, left : left + w] = retrieved[i]
        if not projection.valid[i]:
            canvas[top : top + 2, left : left + w] = (255, 0, 0)  # red bar: the encoder could not read it
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, canvas, extension=".png")
    return path
