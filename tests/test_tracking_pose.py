"""Tracking imitation (a z per phase of the clip) and the pose projection onto the stickman's states."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rlzero.bfm.model import z_from_weighted_b
from rlzero.encoders.pose import PoseEncoder, fill_and_smooth, stickman_keypoints, unrotate
from rlzero.imitate import TrackingPolicy, tracking_policy
from rlzero.imitate.tracking import Phases, tracking_schedule
from rlzero.pipeline import projection_warnings
from rlzero.project.grounding import GroundingConfig, GroundingSet, roll_out
from rlzero.project.pose_index import PoseIndex
from test_grounding import tiny_model


def test_schedule_rows_are_the_closed_form_of_the_states_ahead():
    model = tiny_model()
    states = np.random.default_rng(0).normal(size=(20, 24)).astype(np.float32)
    zs = tracking_schedule(model, states, window=4)
    assert zs.shape == (20, 8)
    b = torch.from_numpy(model.backward(states))
    np.testing.assert_allclose(zs[3], z_from_weighted_b(b[4:8], torch.ones(4)).numpy(), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(zs[18], z_from_weighted_b(b[19:20], torch.ones(1)).numpy(), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(zs[19], model.goal_inference(states[19]), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="at least one"):
        tracking_schedule(model, states[:0])


def test_phases_pick_the_nearest_clip_state_in_standardised_units():
    rng = np.random.default_rng(1)
    dataset = rng.normal(size=(500, 3)) * [1.0, 100.0, 0.01]
    clip = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    phases = Phases.fit(clip, dataset)
    # 60 units off along the widest axis is less than one of its standard deviations: still phase 1
    np.testing.assert_array_equal(phases(np.array([[1.1, 60.0, 0.0], [1.9, 0.0, 0.0], [-5, 0, 0]])), [1, 2, 0])


def test_tracking_policy_acts_with_the_z_of_each_rows_phase():
    model = tiny_model()
    rng = np.random.default_rng(2)
    clip = rng.normal(size=(12, 24)).astype(np.float32)
    policy = tracking_policy(model, clip, rng.normal(size=(300, 24)).astype(np.float32), window=3)
    assert isinstance(policy, TrackingPolicy)
    batch = clip[[0, 5, 11]] + 1e-3
    expected = np.stack([model.act(s, policy.schedule[j]) for s, j in zip(batch, [0, 5, 11])])
    np.testing.assert_allclose(policy.act(batch), expected, rtol=1e-5, atol=1e-6)
    assert policy.rollout(episodes=2, steps=5).returns.shape == (2,)


def test_keypoints_found_in_turned_frames_are_turned_back():
    h, w, r, c = 40, 70, 7, 52
    frame = np.zeros((h, w))
    frame[r, c] = 1
    for turns in (1, 2, 3):
        turned = np.rot90(frame, turns)
        rr, cc = np.argwhere(turned)[0]
        unit = np.array([[(cc + 0.5) / turned.shape[1], (rr + 0.5) / turned.shape[0]]])
        np.testing.assert_allclose(unrotate(unit, turns, h, w), [[c + 0.5, -(r + 0.5)]])


def test_missing_detections_are_interpolated_and_tracks_smoothed():
    points = np.zeros((5, 15, 2))
    points[:, :, 0] = np.arange(5)[:, None] * 2.0
    valid = np.array([True, False, False, True, True])
    filled = fill_and_smooth(points, valid, window=1)
    np.testing.assert_allclose(filled[:, 0, 0], [0, 2, 4, 6, 8])
    jitter = points.copy()
    jitter[2, :, 1] = 3.0
    assert np.abs(fill_and_smooth(jitter, np.ones(5, bool), window=3)[2, 0, 1]) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def pose_index() -> PoseIndex:
    model = tiny_model("stickman")
    goals = np.random.default_rng(0).normal(size=(20, model.cfg.obs_dim)).astype(np.float32)
    rollouts = roll_out(model, GroundingConfig(episodes=2, z_every=100, batch=2, seed=3), goals)
    return PoseIndex(GroundingSet.from_rollouts(rollouts, 5, GroundingConfig(episodes=2), "tiny"))


class _Detector(PoseEncoder):
    """MediaPipe's part played by the true keypoints of known states (as a person's, in pixels)."""

    def __init__(self, points: np.ndarray, confidence: np.ndarray) -> None:
        super().__init__()
        self.points, self.confidence = points, confidence

    def detect(self, frames):
        return self.points, self.confidence


def test_a_held_pose_projects_onto_itself_and_a_mirrored_person_is_turned_round(pose_index):
    rows = np.arange(100, 140, 2)
    points = stickman_keypoints(pose_index.grounding.physics(rows)) * 300.0 + 7.0  # pixels, another origin
    frames = np.zeros((len(rows), 32, 32, 3), np.uint8)
    for sign, mirrored in ((1, False), (-1, True)):
        pose_index.encoder = _Detector(points * (sign, 1), np.ones(len(rows)))
        projection = pose_index.project(frames, with_frames=False)
        assert projection.info["mirrored"] is mirrored and projection.info["detection_rate"] == 1.0
        np.testing.assert_allclose(projection.similarities, 1.0, atol=1e-4)
        same = stickman_keypoints(projection.physics)
        np.testing.assert_allclose(same - same[:, 7:9].mean(1, keepdims=True),
                                   (points - points[:, 7:9].mean(1, keepdims=True)) / 300.0, atol=2e-3)


def test_few_confident_detections_are_filled_in_and_warned_about(pose_index):
    rows = np.arange(0, 20)
    points = stickman_keypoints(pose_index.grounding.physics(rows))
    confidence = np.where(np.arange(20) % 3 == 0, 0.9, 0.1)
    pose_index.encoder = _Detector(points, confidence)
    projection = pose_index.project(np.zeros((20, 32, 32, 3), np.uint8), with_frames=False)
    assert projection.info["detected_frames"] == 7 and not projection.valid[1]
    warnings = projection_warnings(projection.indices, None, projection.similarities, PoseIndex.low_similarity,
                                   projection.info)
    assert any("detected with confidence in 35%" in w for w in warnings)
    pose_index.encoder = _Detector(points, np.zeros(20))
    with pytest.raises(Exception, match="no person"):
        pose_index.project(np.zeros((20, 32, 32, 3), np.uint8))


def test_pose_projection_is_for_the_stickman_only():
    model = tiny_model()
    goals = np.random.default_rng(0).normal(size=(5, 24)).astype(np.float32)
    rollouts = roll_out(model, GroundingConfig(episodes=1, z_every=100, batch=1, seed=3), goals)
    with pytest.raises(ValueError, match="stickman only"):
        PoseIndex(GroundingSet.from_rollouts(rollouts, 50, GroundingConfig(episodes=1), "tiny"))


def test_the_judge_finds_a_clip_inside_a_rollout_and_ranks_it_first():
    from rlzero.evaluate.pose_judge import aligned_distance, rank_clips, true_rank
    from rlzero.encoders.pose import bone_directions

    rng = np.random.default_rng(4)
    rollout = rng.normal(size=(200, 15, 2))
    rollout[:, 1:3] += (0, 3)  # shoulders above the hips: a torso to scale by
    inside = rollout[50:90] * 2.0 + 5.0  # another size and place: the judge compares normalised poses
    other = rng.normal(size=(40, 15, 2)) + (0, 3) * (np.arange(15)[:, None] < 3)
    assert aligned_distance(rollout, inside, stride=5) == pytest.approx(0.0, abs=1e-5)
    distances = rank_clips(rollout, [other, inside])
    assert true_rank(distances, 1) == 1 and true_rank(distances, 0) == 2
    assert true_rank(distances, 0, same=np.array([True, True])) == 1  # the same motion does not count against it
    # segment directions do not change with the body's build: longer legs, same posture
    longer = rollout[:5].copy()
    for knee, ankle, toe in ((9, 11, 13), (10, 12, 14)):
        shift = 0.5 * (longer[:, ankle] - longer[:, knee])
        longer[:, ankle] += shift
        longer[:, toe] += shift
    np.testing.assert_allclose(bone_directions(longer), bone_directions(rollout[:5]), atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(bone_directions(rollout[:5]), axis=1), 1.0, rtol=1e-5)
