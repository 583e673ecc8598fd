"""An LLM-free judge of cross-embodied imitation: which of N clips a stickman rollout resembles most.

Both sides are 15 planar keypoints centred on the mid-hip and scaled by the torso
(:func:`rlzero.encoders.pose.normalize_keypoints`): a person's from motion capture or MediaPipe, the
stickman's from forward kinematics of the rollout. The distance of a rollout to a clip is the best
time alignment of the clip inside the rollout: the mean keypoint error over the clip's frames, minimised
over where the clip starts. A rollout imitates clip i when clip i is the nearest of the N clips; the rank
of the true clip (1 = nearest) is reported beside it, chance being 1/N and (N + 1) / 2.
"""

from __future__ import annotations

import numpy as np

from ..encoders.pose import normalize_keypoints


def aligned_distance(rollout: np.ndarray, clip: np.ndarray, stride: int = 5) -> float:
    """Mean per-frame keypoint distance (torso lengths) of ``clip`` (T, 15, 2) at its best offset in
    ``rollout`` (S, 15, 2), the clip's frames at the rollout's rate; a clip longer than the rollout is cut."""
    a, b = normalize_keypoints(rollout), normalize_keypoints(clip)
    a, b = a.reshape(len(a), -1, 2), b.reshape(len(b), -1, 2)
    b = b[: len(a)]
    starts = range(0, len(a) - len(b) + 1, stride)
    return float(min(np.linalg.norm(a[s : s + len(b)] - b, axis=-1).mean() for s in starts))


def rank_clips(rollout: np.ndarray, clips: list[np.ndarray]) -> np.ndarray:
    """Distances of one rollout to every clip."""
    return np.array([aligned_distance(rollout, c) for c in clips])


def true_rank(distances: np.ndarray, truth: int, same: np.ndarray | None = None) -> int:
    """1 + the number of clips nearer than the true one; clips flagged in ``same`` (the same motion as the
    truth, e.g. two walks) do not count against it."""
    nearer = distances < distances[truth]
    if same is not None:
        nearer &= ~np.asarray(same, bool)
    return int(nearer.sum()) + 1
