"""Projection of a person's video onto the stickman's grounding set by body pose: the cross-embodied path.

A person's frames are nothing like the stickman's, so no pixel or state encoder trained on the stickman's
renders can read them. Pose can: MediaPipe's keypoints of the person and the same 15 keypoints of every
grounding state (forward kinematics of its joint positions, no frames) are both centred on the hips and
scaled by the torso, and each query frame takes the grounding state with the nearest pose (cosine).

A person walking to the image's left is the stickman's mirror image (the stickman faces +x, to the right
of its side camera). ``mirror=None`` (the default) projects both ways and keeps the one whose poses match
better; ``True`` / ``False`` force it.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

import numpy as np

from ..artifacts import grounding_dir
from ..data.render import render_physics
from ..encoders.pose import PoseEncoder, confident_tracks, pose_features, stickman_keypoints
from .grounding import GroundingSet
from .projection import Projection
from .state_index import GroundingProjector
from .video import resize_frames, same_size, to_rgb_frames

FEATURES = "points"  # how poses are compared (rlzero.encoders.pose.pose_features)
NEIGHBOURS = 8  # kept per frame, as the state index keeps them, for the behaviours they suggest


class PoseIndex(GroundingProjector):
    """The stickman's grounding set, searched by the keypoints of its states."""

    name = "pose"
    k = 1  # one frame's pose is one query: keypoints carry no velocity, so nothing is gained by stacks
    #: mean cosine below which the clip is warned about (a pose the stickman never took): the stickman's own
    #: renders scored 0.97-0.98 through MediaPipe, people's motion capture 0.87-0.94 (cross_embodied.md)
    low_similarity = 0.8
    #: share of frames with a confident detection below which the clip is warned about
    low_detection = 0.7

    def __init__(self, grounding: GroundingSet, encoder: PoseEncoder | None = None, mirror: bool | None = None,
                 features: str = FEATURES) -> None:
        import faiss

        if grounding.domain != "stickman":
            raise ValueError(f"pose projection has keypoints for the stickman only, not for {grounding.domain!r}")
        self.grounding = grounding
        self.domain = grounding.domain
        self.encoder = encoder or PoseEncoder()
        self.mirror = mirror
        self.features = features
        keys = pose_features(stickman_keypoints(grounding.physics(np.arange(len(grounding)))), features)
        self._faiss = faiss.IndexFlatIP(keys.shape[1])
        self._faiss.add(np.ascontiguousarray(keys, dtype=np.float32))

    @classmethod
    def load(cls, domain: str, grounding: str | Path | None = None, mirror: bool | None = None,
             features: str = FEATURES) -> PoseIndex:
        return cls(GroundingSet.load(grounding or grounding_dir(domain), expected_domain=domain), mirror=mirror,
                   features=features)

    @property
    def spec(self) -> dict:
        return {"encoder": self.name, "features": self.features, "rows": len(self.grounding), "mirror": self.mirror}

    def describe(self) -> str:
        return f"{len(self.grounding):,} states of stickman FB rollouts, by MediaPipe pose keypoints"

    def project(self, frames: Sequence[np.ndarray] | np.ndarray, with_frames: bool = True) -> Projection:
        """Each frame replaced by the grounding state whose keypoints are nearest the person's."""
        rgb = to_rgb_frames(frames)
        points, confidence = self.encoder.detect(same_size(rgb))
        return self.project_keypoints(points, confidence, resize_frames(rgb), with_frames)

    def project_keypoints(self, points: np.ndarray, confidence: np.ndarray, query_frames: np.ndarray | None = None,
                          with_frames: bool = True) -> Projection:
        """(T, 15, 2) keypoints (any units, y up) with a confidence per frame -> the nearest grounding states.
        Motion-capture keypoints enter here directly, with confidence 1."""
        points, valid = confident_tracks(points, confidence)
        best = None
        for mirror in ((False, True) if self.mirror is None else (self.mirror,)):
            query = points * ((-1, 1) if mirror else (1, 1))
            sims, neighbours = self._faiss.search(pose_features(query, self.features), NEIGHBOURS)
            if best is None or sims[:, 0].mean() > best[0][:, 0].mean():
                best = (sims, neighbours, mirror)
        sims, neighbours, mirror = best
        rows = neighbours[:, 0]
        physics = self.grounding.physics(rows)
        shown = query_frames if query_frames is not None else np.zeros((0, 64, 64, 3), np.uint8)
        projection = Projection(self.grounding.states[rows], physics, rows, sims[:, 0].astype(np.float32), valid,
                                shown, None, neighbours)
        projection.info = {"mirrored": bool(mirror), "detected_frames": int(valid.sum()),
                           "detection_rate": round(float(valid.mean()), 4),
                           "mean_confidence": round(float(np.mean(confidence)), 4)}
        if with_frames:
            projection.retrieved_frames = render_physics(self.domain, physics)
        return projection

    @cached_property
    def _state_stats(self) -> tuple[np.ndarray, np.ndarray]:
        return self.grounding.states.mean(0), self.grounding.states.std(0) + 1e-6

    def embed(self, states: np.ndarray) -> np.ndarray:
        """Standardised states: the space :mod:`rlzero.imitate.search` compares rollouts in."""
        mean, std = self._state_stats
        return ((np.asarray(states, np.float32) - mean) / std).astype(np.float32)
