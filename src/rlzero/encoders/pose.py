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


def normalize_keypoints(points: np.ndarray) -> np.ndarray:
    """(N, 15, 2) keypoints, y up -> (N, 30): centred on the mid-hip, in units of torso length."""
    points = np.asarray(points, dtype=np.float64)
    hip = points[:, 7:9].mean(axis=1, keepdims=True)
    shoulder = points[:, 1:3].mean(axis=1, keepdims=True)
    torso = np.linalg.norm(shoulder - hip, axis=-1, keepdims=True)
    return ((points - hip) / np.maximum(torso, 1e-6)).reshape(len(points), -1).astype(np.float32)


def stickman_keypoints(physics_states: np.ndarray) -> np.ndarray:
    """(N, 15, 2) x-z keypoints of stickman physics states (forward kinematics only)."""
    from ..envs import make

    env = make("stickman")
    physics = env.physics
    ids = np.array([physics.model.name2id(b, "body") for b in _STICKMAN_BODY])
    out = np.empty((len(physics_states), len(KEYPOINTS), 2))
    for i, state in enumerate(np.asarray(physics_states, dtype=np.float64)):
        env.set_physics_state(state)
        pos = physics.data.xpos[ids].copy()
        rot = physics.data.xmat[ids[13:]].reshape(2, 3, 3)
        pos[13:] += rot @ _TOE_OFFSET
        out[i] = pos[:, [0, 2]]
    return out


class PoseEncoder(Encoder):
    name = "pose"
    native_resolution = True
    uses_physics = True

    def __init__(self, model_complexity: int = 1, min_detection_confidence: float = 0.5, mirror: bool = False) -> None:
        self.model_complexity = model_complexity
        self.min_detection_confidence = min_detection_confidence
        self.mirror = mirror

    @property
    def dim(self) -> int:
        return 2 * len(KEYPOINTS)

    @property
    def config(self) -> dict[str, Any]:
        # detection settings and mirroring change only the query side, which an index need not match
        return {}

    def detect(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MediaPipe keypoints (N, 15, 2) in pixels with y up, and which frames had a body (as a video)."""
        try:
            import mediapipe as mp
        except ImportError as exc:
            raise EncoderError(
                "the pose encoder needs mediapipe==0.10.21 (pip install --no-deps mediapipe==0.10.21 plus "
                f"its small dependencies; see the Makefile): {exc}"
            ) from exc
        frames = check_frames(frames)
        h, w = frames.shape[1:3]
        scale = max(1.0, _MIN_SIDE / min(h, w))
        if scale > 1:
            x = torch.from_numpy(np.ascontiguousarray(frames)).permute(0, 3, 1, 2).float()
            x = F.interpolate(x, scale_factor=scale, mode="bilinear", align_corners=False)
            frames = x.round().clamp(0, 255).byte().permute(0, 2, 3, 1).numpy()
            h, w = frames.shape[1:3]
        points = np.zeros((len(frames), len(KEYPOINTS), 2))
        found = np.zeros(len(frames), dtype=bool)
        with mp.solutions.pose.Pose(static_image_mode=False, model_complexity=self.model_complexity,
                                    min_detection_confidence=self.min_detection_confidence) as pose:
            for i, frame in enumerate(frames):
                result = pose.process(np.ascontiguousarray(frame))
                if result.pose_landmarks is None:
                    continue
                lm = result.pose_landmarks.landmark
                points[i] = [(lm[j].x * w, -lm[j].y * h) for j in MEDIAPIPE_INDEX]
                found[i] = True
        if self.mirror:
            points[..., 0] *= -1
        return points, found

    def encode_query(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Frames without a detected body take the pose of the nearest frame with one (reported as invalid)."""
        points, found = self.detect(frames)
        if not found.any():
            raise EncoderError(f"MediaPipe found no person in any of the {len(points)} frames")
        hits = np.flatnonzero(found)
        nearest = hits[np.abs(np.arange(len(points))[:, None] - hits[None]).argmin(axis=1)]
        return l2_normalize(normalize_keypoints(points[nearest])), found

    def encode_images(self, frames: np.ndarray) -> np.ndarray:
        return self.encode_query(frames)[0]

    def encode_physics(self, domain: str, physics: np.ndarray) -> np.ndarray:
        if domain != "stickman":
            raise EncoderError(f"the pose encoder has keypoints for the stickman only, not for {domain!r}")
        return l2_normalize(normalize_keypoints(stickman_keypoints(physics)))
