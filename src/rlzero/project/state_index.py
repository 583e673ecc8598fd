"""Projection onto the grounding set: a clip's frame stacks -> predicted states -> nearest stored states.

This is the default *project* step. The state encoder predicts, for each query frame, the state its
stack of k frames shows; FAISS (exact L2, in the encoder's scaled space) returns the nearest state the
FB model has reached (:mod:`rlzero.project.grounding`). No frame of the dataset is needed at request
time; the retrieved poses are rendered from their stored joint positions when a picture is asked for.

What is imitated is the predicted states themselves (``snap=False``, the default), not their nearest
stored states: the grounding set covers fast motion thinly (a cheetah's walk is 7.4 scaled units from its
nearest stored states, its prediction 6.4), and snapping threw the difference away. On the 9 tasks of
benchmarks/results/video_to_behaviour_oracle.md the predictions earned 0.737 of reward inference against
0.615 snapped (held out: 0.661 against 0.606), by a rule fixed before the run. The nearest stored states
still give the picture, the similarity and the warnings, and the behaviours ``search`` tries.

``similarity`` is exp(-d²/2D) of the scaled squared distance d² over D dimensions: 1 when the
prediction is a stored state, about 0.6 when it is one held-out residual away in every dimension.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..artifacts import grounding_dir, state_encoder_dir
from ..data.render import render_physics
from ..encoders.state_cnn import StateEncoder
from .grounding import GroundingSet
from .projection import Projection
from .video import resize_frames, to_rgb_frames

ENCODER_NAME = "state-cnn"
NEIGHBOURS = 8  # kept per frame: where the projection landed, for the behaviours it suggests


class GroundingProjector:
    """What every projector onto a grounding set shares: the behaviours its rows were reached by, as
    :mod:`rlzero.imitate.search`'s candidates, and pictures of its rows."""

    grounding: GroundingSet
    domain: str

    def candidates(self, projection: Projection, n: int = 4) -> dict[str, np.ndarray]:
        """z's of the rollout stretches the projection's neighbours fall in most often."""
        rows = projection.neighbours if projection.neighbours is not None else projection.indices
        return self.grounding.behaviours(rows, n)

    def frames(self, rows: np.ndarray) -> np.ndarray:
        """64x64 frames of grounding rows, rendered from their joint positions."""
        return render_physics(self.domain, self.grounding.physics(rows))



class StateIndex(GroundingProjector):
    """The grounding set of one domain, searched with its state encoder's predictions."""

    name = ENCODER_NAME
    #: mean similarity below which a clip is warned about: held-out in-domain clips scored 0.26-0.99
    #: (cheetah's fast runs lowest, benchmarks/results/grounding_quality.json)
    low_similarity = 0.2

    def __init__(self, grounding: GroundingSet, encoder: StateEncoder, snap: bool = False) -> None:
        import faiss

        if grounding.domain != encoder.cfg.domain:
            raise ValueError(f"a {grounding.domain} grounding set cannot be searched by a {encoder.cfg.domain} encoder")
        if grounding.states.shape[1] != encoder.cfg.state_dim:
            raise ValueError(f"grounding states have {grounding.states.shape[1]} dims, the encoder predicts "
                             f"{encoder.cfg.state_dim}")
        self.grounding = grounding
        self.encoder = encoder
        self.snap = snap
        self.domain = grounding.domain
        vectors = np.ascontiguousarray(encoder.encode_states(grounding.states))
        self._faiss = faiss.IndexFlatL2(vectors.shape[1])
        self._faiss.add(vectors)

    @classmethod
    def load(cls, domain: str, grounding: str | Path | None = None, encoder: str | Path | None = None,
             snap: bool = False) -> StateIndex:
        return cls(GroundingSet.load(grounding or grounding_dir(domain), expected_domain=domain),
                   StateEncoder.load(encoder or state_encoder_dir(domain), expected_domain=domain), snap)

    @property
    def spec(self) -> dict:
        return {**self.encoder.spec, "rows": len(self.grounding)}

    @property
    def k(self) -> int:
        return self.encoder.cfg.k

    def describe(self) -> str:
        imitated = "the nearest of them imitated" if self.snap else "the encoder's predicted states imitated"
        return f"{len(self.grounding):,} states of {self.domain} FB rollouts, state-cnn encoder ({imitated})"

    def search(self, queries: np.ndarray, topk: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Scaled squared distances and grounding rows of the ``topk`` nearest states of each query."""
        d2, rows = self._faiss.search(np.ascontiguousarray(queries, dtype=np.float32), topk)
        return d2, rows

    def project(self, frames: Sequence[np.ndarray] | np.ndarray, with_frames: bool = True) -> Projection:
        """Each frame of ``frames`` (any size, gray/RGB/RGBA) -> its predicted state and nearest grounding state;
        ``Projection.states`` holds the predictions (or, with ``snap``, the nearest states)."""
        rgb = to_rgb_frames(frames)
        small = resize_frames(rgb)  # what the picture shows beside the 64 px renders of the retrieved states
        same = (self.encoder.cfg.size, self.encoder.cfg.crop) == (small.shape[1], 1.0)
        predicted = self.encoder.predict(small if same else self.encoder.prepare(rgb))
        d2, neighbours = self.search(self.encoder.encode_states(predicted), NEIGHBOURS)
        rows, d2 = neighbours[:, 0], d2[:, 0]
        sims = np.exp(-0.5 * d2 / self.encoder.cfg.state_dim).astype(np.float32)
        physics = self.grounding.physics(rows)
        states = self.grounding.states[rows] if self.snap else predicted.astype(np.float32)
        projection = Projection(states, physics, rows, sims, np.ones(len(rows), bool), small, None, neighbours)
        projection.info = {"imitated": "nearest grounding states" if self.snap else "predicted states"}
        if with_frames:
            projection.retrieved_frames = render_physics(self.domain, physics)
        return projection

    def embed(self, states: np.ndarray) -> np.ndarray:
        """States in the space the index searches (what :mod:`rlzero.imitate.search` compares in)."""
        return self.encoder.encode_states(states)
