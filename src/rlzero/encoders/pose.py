"""Body pose as an embedding: MediaPipe landmarks of a person on the video side, the same keypoints from
physics states on the dataset side, so a human video can be matched with the stickman's states.

Both sides become 15 planar keypoints (nose/head, shoulders, elbows, wrists, hips, knees, ankles, toes;
left and right kept apart) with y pointing up, centred on the mid-hip and scaled by the torso length
(mid-hip to mid-shoulder), flattened to 30 numbers and L2-normalised. The stickman is seen from its side
camera, which looks along +y, so the world x-z plane is the image plane; its left is +y, as a person's
left is MediaPipe's "left". A person filmed facing the other way (to the image's left) is mirrored with
respect to the stickman, which faces +x in its start pose: pass ``mirror=True`` for such videos.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from .base import Encoder, EncoderError, check_frames, l2_normalize

KEYPOINTS = (
    "nose", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist",
    "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle", "left_toe", "right_toe",
)
# MediaPipe Pose landmark indices of KEYPOINTS (33-landmark BlazePose topology).
MEDIAPIPE_INDEX = (0, 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28, 31, 32)
# Stickman body of each keypoint; a toe is the front end of its foot capsule (see assets/stickman.xml).
_STICKMAN_BODY = (
    "head", "left_upper_arm", "right_upper_arm", "left_lower_arm", "right_lower_arm", "left_hand", "right_hand",
    "left_thigh", "right_thigh", "left_shin", "right_shin", "left_foot", "right_foot", "left_foot", "right_foot",
)
_TOE_OFFSET = np.array([0.14, 0.0, -0.03])
_MIN_SIDE = 256  # MediaPipe misses small bodies; 64x64 renders are upscaled to this side first
CONFIDENT = 0.5  # mean keypoint visibility from which a frame's detection is used; others are filled in
SMOOTHING = 3  # frames in the centred moving average over each keypoint's track
# MediaPipe runs on every n-th frame, the keypoints between interpolated. Every 2nd halves its time (0.71 s
# against 1.36 s a 64-frame clip) but raised the keypoint error on consecutive stickman clips from 0.218 to
# 0.253 torso lengths (benchmarks/results/pose_estimation.md), past the 10% a rule allowed: every frame stays.
DETECT_EVERY = 1
# A clip is read in consecutive parts, one MediaPipe video per usable core in parallel threads: 0.78 s against
# 1.45 s a 64-frame clip, error 0.221 against 0.218 torso lengths (pose_estimation.md; a rule allowed 5%), and
# the pose path's request 1.71 s against 2.52 s on busy cores (pose_latency.md). Each part restarts the tracking
# with a detection, so a part has at least MIN_PART frames.
MIN_PART = 16


def usable_cores() -> int:
    """The cores this process may run on (its affinity, not the machine's count)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def normalize_keypoints(points: np.ndarray) -> np.ndarray:
    """(N, 15, 2) keypoints, y up -> (N, 30): centred on the mid-hip, in units of torso length."""
    points = np.asarray(points, dtype=np.float64)
    hip = points[:, 7:9].mean(axis=1, keepdims=True)
    shoulder = points[:, 1:3].mean(axis=1, keepdims=True)
    torso = np.linalg.norm(shoulder - hip, axis=-1, keepdims=True)
    return ((points - hip) / np.maximum(torso, 1e-6)).reshape(len(points), -1).astype(np.float32)


#: (from, to) keypoints of each body segment: torso (mid-hip to mid-shoulder, as -1 / -2), neck, arms, legs, feet
BONES = ((-1, -2), (-2, 0), (1, 3), (3, 5), (2, 4), (4, 6), (7, 9), (9, 11), (11, 13), (8, 10), (10, 12), (12, 14))
FEATURES = ("bones", "points")


def bone_directions(points: np.ndarray) -> np.ndarray:
    """(N, 15, 2) keypoints -> (N, 2 * 12) unit directions of the body's segments, scaled so a row has unit
    norm: two bodies of different build in the same posture get the same row (the cosine of two rows is the
    mean cosine of their segments' angles), where torso-scaled positions differ by their limbs' lengths."""
    points = np.asarray(points, dtype=np.float64)
    ends = np.concatenate([points, points[:, 7:9].mean(1, keepdims=True), points[:, 1:3].mean(1, keepdims=True)], 1)
    index = {-1: 15, -2: 16}
    a = ends[:, [index.get(i, i) for i, _ in BONES]]
    b = ends[:, [index.get(j, j) for _, j in BONES]]
    d = b - a
    d /= np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-9)
    return (d.reshape(len(points), -1) / np.sqrt(len(BONES))).astype(np.float32)


def confident_tracks(points: np.ndarray, confidence: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The keypoint tracks with the frames below ``CONFIDENT`` filled in and smoothed
    (:func:`fill_and_smooth`), and which frames were confident; an error when none is."""
    valid = np.asarray(confidence) >= CONFIDENT
    if not valid.any():
        raise EncoderError(f"MediaPipe found no person in any of the {len(points)} frames (none with mean "
                           f"keypoint visibility >= {CONFIDENT})")
    return fill_and_smooth(points, valid), valid


def pose_features(points: np.ndarray, kind: str = "bones") -> np.ndarray:
    """Unit rows to compare poses by cosine: segment directions (``bones``) or torso-scaled positions."""
    if kind == "bones":
        return bone_directions(points)
    if kind == "points":
        return l2_normalize(normalize_keypoints(points))
    raise ValueError(f"unknown pose features {kind!r}; choose one of: {', '.join(FEATURES)}")


def stickman_keypoints(physics_states: np.ndarray) -> np.ndarray:
    """(N, 15, 2) x-z keypoints of stickman physics states (forward kinematics of their joint positions)."""
    import mujoco

    from ..envs import make

    physics = make("stickman").physics
    model, data = physics.model.ptr, mujoco.MjData(physics.model.ptr)
    ids = np.array([physics.model.name2id(b, "body") for b in _STICKMAN_BODY])
    qpos = np.asarray(physics_states, dtype=np.float64)[:, : model.nq]
    out = np.empty((len(qpos), len(KEYPOINTS), 2))
    for i, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        pos = data.xpos[ids]
        toes = pos[13:] + data.xmat[ids[13:]].reshape(2, 3, 3) @ _TOE_OFFSET
        out[i, :13], out[i, 13:] = pos[:13, [0, 2]], toes[:, [0, 2]]
    return out


def _landmarks(pose: Any, frame: np.ndarray) -> tuple[np.ndarray, float] | None:
    """(15, 2) keypoints in [0, 1] image coordinates (x right, y down) and their mean visibility."""
    result = pose.process(np.ascontiguousarray(frame))
    if result.pose_landmarks is None:
        return None
    lm = result.pose_landmarks.landmark
    return (np.array([(lm[j].x, lm[j].y) for j in MEDIAPIPE_INDEX]),
            float(np.mean([lm[j].visibility for j in MEDIAPIPE_INDEX])))


def unrotate(unit: np.ndarray, turns: int, h: int, w: int) -> np.ndarray:
    """Keypoints found in ``np.rot90(frame, turns)`` ([0, 1] coordinates, y down) -> pixels of the upright
    (h, w) frame with y up."""
    u, v = unit[:, 0], unit[:, 1]
    if turns == 1:  # the turned frame is (w, h): its x is the frame's row, its y counts columns from the right
        x, y = w * (1 - v), h * u
    elif turns == 2:
        x, y = w * (1 - u), h * (1 - v)
    elif turns == 3:
        x, y = w * v, h * (1 - u)
    else:
        raise ValueError(f"turns must be 1, 2 or 3, got {turns}")
    return np.stack([x, -y], axis=1)


def fill_and_smooth(points: np.ndarray, valid: np.ndarray, window: int = SMOOTHING) -> np.ndarray:
    """Keypoint tracks with the frames not ``valid`` interpolated in time (held at the ends), then averaged
    over a centred window: MediaPipe's per-frame jitter would otherwise pick a different state each frame."""
    points = np.asarray(points, dtype=np.float64)
    hits = np.flatnonzero(valid)
    t = np.arange(len(points))
    flat = points.reshape(len(points), -1)
    filled = np.stack([np.interp(t, hits, flat[hits, c]) for c in range(flat.shape[1])], axis=1)
    if window > 1 and len(points) > 1:
        pad = window // 2
        padded = np.pad(filled, ((pad, pad), (0, 0)), mode="edge")
        kernel = np.ones(window) / window
        filled = np.stack([np.convolve(padded[:, c], kernel, mode="valid") for c in range(flat.shape[1])], axis=1)
    return filled.reshape(points.shape)


class PoseEncoder(Encoder):
    name = "pose"
    native_resolution = True
    uses_physics = True

    def __init__(self, model_complexity: int = 1, min_detection_confidence: float = 0.5, mirror: bool = False,
                 rotations: bool = True, every: int = DETECT_EVERY, workers: int | None = None) -> None:
        if every < 1:
            raise ValueError(f"every must be at least 1, got {every}")
        if workers is not None and workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.model_complexity = model_complexity
        self.min_detection_confidence = min_detection_confidence
        self.mirror = mirror
        self.rotations = rotations
        self.every = every
        self.workers = workers

    @property
    def dim(self) -> int:
        return 2 * len(KEYPOINTS)

    @property
    def config(self) -> dict[str, Any]:
        # detection settings and mirroring change only the query side, which an index need not match
        return {}

    def detect(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MediaPipe keypoints (N, 15, 2) in pixels with y up, and each frame's confidence (0: no body).

        Frames MediaPipe misses upright are tried again turned by a quarter, half and three-quarter turn
        (its detector is trained on upright people and misses bodies lying or upside down), and the
        keypoints turned back. Confidence is the mean visibility MediaPipe gives the 15 keypoints.
        With ``every`` > 1 only every n-th frame is read, and the frames between take the keypoints
        interpolated from their neighbours and the lower of their confidences (MediaPipe is ~25 ms a
        frame, most of a request).
        """
        try:
            import mediapipe as mp
        except ImportError as exc:
            raise EncoderError(
                "the pose encoder needs mediapipe==0.10.21 (pip install --no-deps mediapipe==0.10.21 plus "
                f"its small dependencies; see the Makefile): {exc}"
            ) from exc
        frames = check_frames(frames)
        if self.every == 1:
            return self._read(mp, frames)
        read = np.arange(0, len(frames), self.every)
        points, confidence = self._read(mp, frames[read])
        was_read = np.zeros(len(frames), bool)
        was_read[read] = True
        all_points = np.zeros((len(frames), *points.shape[1:]))
        all_points[read] = points
        t = np.arange(len(frames))
        before = confidence[np.searchsorted(read, t, side="right") - 1]
        after = confidence[np.minimum(np.searchsorted(read, t, side="left"), len(read) - 1)]
        return fill_and_smooth(all_points, was_read, window=1), np.minimum(before, after)

    def _read(self, mp: Any, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`detect` on every one of ``frames``: MediaPipe as a video, then turned retries."""
        h, w = frames.shape[1:3]
        scale = max(1.0, _MIN_SIDE / min(h, w))
        if scale > 1:
            x = torch.from_numpy(np.ascontiguousarray(frames)).permute(0, 3, 1, 2).float()
            x = F.interpolate(x, scale_factor=scale, mode="bilinear", align_corners=False)
            frames = x.round().clamp(0, 255).byte().permute(0, 2, 3, 1).numpy()
            h, w = frames.shape[1:3]
        points = np.zeros((len(frames), len(KEYPOINTS), 2))
        confidence = np.zeros(len(frames))
        settings = {"model_complexity": self.model_complexity, "min_detection_confidence": self.min_detection_confidence}

        def read_video(rows: np.ndarray) -> None:
            with mp.solutions.pose.Pose(static_image_mode=False, **settings) as video:
                for i in rows:
                    found = _landmarks(video, frames[i])
                    if found is not None:
                        points[i], confidence[i] = found[0] * (w, -h), found[1]

        def read_turned(rows: np.ndarray) -> None:
            with mp.solutions.pose.Pose(static_image_mode=True, **settings) as still:
                for i in rows:
                    for turns in (1, 3, 2):
                        found = _landmarks(still, np.rot90(frames[i], turns))
                        if found is not None:
                            points[i], confidence[i] = unrotate(found[0], turns, h, w), found[1]
                            break

        self._in_parts(read_video, np.arange(len(frames)))
        if self.rotations and (confidence == 0).any():
            self._in_parts(read_turned, np.flatnonzero(confidence == 0))
        if self.mirror:
            points[..., 0] *= -1
        return points, confidence

    def _in_parts(self, read: Callable[[np.ndarray], None], rows: np.ndarray) -> None:
        """``read`` over consecutive parts of ``rows`` in parallel threads (MediaPipe releases the GIL), one
        part per usable core unless ``workers`` says otherwise, parts of at least ``MIN_PART`` frames. On a
        machine whose cores other processes keep busy, more threads also win a larger share of them."""
        parts = min(self.workers or usable_cores(), max(1, len(rows) // MIN_PART))
        if parts == 1:
            read(rows)
            return
        with ThreadPoolExecutor(parts) as pool:
            list(pool.map(read, np.array_split(rows, parts)))

    def encode_query(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Embeddings of the gap-filled, smoothed keypoints, and which frames had a confident detection."""
        tracks, valid = confident_tracks(*self.detect(frames))
        return l2_normalize(normalize_keypoints(tracks)), valid

    def encode_images(self, frames: np.ndarray) -> np.ndarray:
        return self.encode_query(frames)[0]

    def encode_physics(self, domain: str, physics: np.ndarray) -> np.ndarray:
        if domain != "stickman":
            raise EncoderError(f"the pose encoder has keypoints for the stickman only, not for {domain!r}")
        return l2_normalize(normalize_keypoints(stickman_keypoints(physics)))
