"""Imitation methods on a tiny FB model built here: the kernel and profile rewards, distribution matching through
F and the per-domain default."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rlzero.imitate import DEFAULT_METHOD, METHODS, default_method, infer_z
from rlzero.imitate.kernel import kernel_reward, kernel_z
from rlzero.imitate.matching import MatchingConfig, MatchingSample, reset_states
from rlzero.imitate.profile import ProfileSample, profile_reward

from test_grounding import tiny_model


def test_kernel_reward_is_the_clips_mean_similarity():
    clip = np.zeros((2, 4), np.float32)
    clip[1, 0] = 2.0
    data = np.array([[0, 0, 0, 0], [2, 0, 0, 0], [10, 0, 0, 0]], np.float32)
    r = kernel_reward(clip, data, chunk=2)  # chunks smaller than the data give the same answer
    expected = [(1 + np.exp(-0.5 * 4 / 4)) / 2] * 2 + [(np.exp(-0.5 * 100 / 4) + np.exp(-0.5 * 64 / 4)) / 2]
    np.testing.assert_allclose(r, expected, rtol=1e-5)
    with pytest.raises(ValueError, match="width"):
        kernel_reward(clip, data[:, :3])
    with pytest.raises(ValueError, match="at least one"):
        kernel_reward(np.zeros((0, 4)), data)


def test_kernel_z_is_reward_inference_on_the_kernel_and_prefers_the_clips_region():
    model = tiny_model()
    rng = np.random.default_rng(0)
    data = rng.normal(size=(300, 24)).astype(np.float32)
    clip = data[:5] + 0.01
    z = kernel_z(model, clip, data, lambda s: s)
    np.testing.assert_allclose(z, model.reward_inference(data, kernel_reward(clip, data)), rtol=1e-5)
    assert np.isclose(np.linalg.norm(z), np.sqrt(model.cfg.z_dim), rtol=1e-4)
    # the clip's own states earn more under the z's reward B(s)^T z than the data's average state
    b = model.backward(data)
    assert (b[:5] @ z).mean() > (b @ z).mean()
    np.testing.assert_allclose(infer_z(model, clip, "kernel", data, lambda s: s), z, rtol=1e-6)
    with pytest.raises(ValueError, match="embed"):
        infer_z(model, clip, "kernel", data)


def test_profile_reward_weighs_the_dimensions_the_clip_holds_steady():
    # the clip holds dimension 0 at 1 and sweeps dimension 1 over [-2, 2]
    clip = np.stack([np.ones(5), np.linspace(-2, 2, 5)], 1).astype(np.float32)
    data = np.array([[1, 0], [1, 2], [0, 0], [1, 9]], np.float32)
    r = profile_reward(clip, data, tau=0.1)
    var = clip.var(0) + 0.01
    np.testing.assert_allclose(r, np.exp(-0.5 * (np.square(data - clip.mean(0)) / var).mean(1)), rtol=1e-5)
    # off the steady dimension by 1 costs more than off the swept one by 2
    assert r[0] > r[1] > r[2]
    with pytest.raises(ValueError, match="at least 2"):
        profile_reward(clip[:1], data)
    with pytest.raises(ValueError, match="width"):
        profile_reward(clip, data[:, :1])
    with pytest.raises(ValueError, match="tau"):
        profile_reward(clip, data, tau=0.0)


def test_profile_z_is_reward_inference_on_the_normalised_profile():
    model = tiny_model()
    rng = np.random.default_rng(0)
    data = (3.0 + 2.0 * rng.normal(size=(300, 24))).astype(np.float32)
    clip = data[:1] + 0.05 * rng.normal(size=(8, 24)).astype(np.float32)  # a clip that stays near data[0]
    sample = ProfileSample.of(model, data)
    normalised = (data - data.mean(0)) / (data.std(0) + 1e-6)
    z = sample.z(clip)
    reward = profile_reward((clip - data.mean(0)) / (data.std(0) + 1e-6), normalised)
    np.testing.assert_allclose(z, model.reward_inference(data, reward), rtol=1e-4, atol=1e-5)
    assert np.isclose(np.linalg.norm(z), np.sqrt(model.cfg.z_dim), rtol=1e-4)
    b = model.backward(data)
    assert b[0] @ z > (b @ z).mean()  # where the clip stays earns more than the average state
    np.testing.assert_allclose(infer_z(model, clip, "profile", data), z, rtol=1e-6)
    with pytest.raises(ValueError, match="dataset_states"):
        infer_z(model, clip, "profile")


def test_matching_descends_the_occupancy_mismatch_from_the_closed_form():
    model = tiny_model()
    rng = np.random.default_rng(0)
    data = rng.normal(size=(300, 24)).astype(np.float32)
    clip = data[:16] + 0.01
    sample = MatchingSample.of(model, data)
    b = model.backward(data)
    np.testing.assert_allclose(sample.cov.numpy(), b.T @ b / len(b), rtol=1e-4, atol=1e-6)
    closed = model.imitation_inference(clip)
    np.testing.assert_allclose(sample.z(model, clip, MatchingConfig(steps=0)), closed, rtol=1e-5)
    z = sample.z(model, clip)
    assert np.isclose(np.linalg.norm(z), np.sqrt(model.cfg.z_dim), rtol=1e-4)
    obs = model.obs_normalizer(torch.from_numpy(clip))
    with torch.no_grad():
        target = model.backward_map(obs).mean(0)
        loss = [float(sample.loss(model, obs, torch.from_numpy(v), target)) for v in (closed, z)]
    assert loss[1] < loss[0]
    np.testing.assert_allclose(infer_z(model, clip, "matching", data), z, rtol=1e-4, atol=1e-5)
    with pytest.raises(ValueError, match="samples of rho"):
        infer_z(model, clip, "matching")
    with pytest.raises(ValueError, match="at least one clip state"):
        sample.z(model, clip[:0])


def test_matching_can_start_the_occupancy_at_the_environments_resets():
    model = tiny_model()
    data = np.random.default_rng(1).normal(size=(200, 24)).astype(np.float32)
    clip = data[:8]
    both = MatchingConfig(starts="both", resets=4, steps=5)
    sample = MatchingSample.of(model, data, both)
    assert sample.resets.shape == (4, 24) and len(np.unique(sample.resets, axis=0)) == 4
    np.testing.assert_allclose(sample.resets, reset_states("walker", 4, both.reset_seed))  # seeded
    z = sample.z(model, clip, both)
    assert np.isclose(np.linalg.norm(z), np.sqrt(model.cfg.z_dim), rtol=1e-4)
    assert not np.allclose(z, sample.z(model, clip, MatchingConfig(steps=5)))  # the starts change the answer
    with pytest.raises(ValueError, match="need reset states"):
        MatchingSample.of(model, data).z(model, clip, both)
    with pytest.raises(ValueError, match="starts must be one of"):
        MatchingConfig(starts="anywhere")
    assert MatchingConfig.measured("quadruped").starts == "both" and MatchingConfig.measured("walker").starts == "clip"


def test_default_method_is_the_measured_one_per_domain_and_projector():
    assert default_method("stickman", "state-cnn") == "repertoire"  # the kernel until session 32
    assert default_method("stickman", "pose") == DEFAULT_METHOD  # the pose path was not measured with it
    assert default_method("quadruped", "state-cnn") == default_method("walker", "pose") == "closed_form"
    assert DEFAULT_METHOD == "closed_form"
    assert default_method("walker", "state-cnn") == "matching"
    assert default_method("cheetah", "state-cnn") == default_method("stickman", "state-cnn") == "repertoire"
    assert {"kernel", "repertoire"} <= set(METHODS)
