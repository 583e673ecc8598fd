"""The grounding set, the state encoder and the state index, on tiny models and data built here."""

from __future__ import annotations

import json
from dataclasses import asdict, replace

import numpy as np
import pytest
import torch

from rlzero.bfm import FBConfig, FBModel
from rlzero.data.render import render_physics
from rlzero.encoders import EncoderError
from rlzero.encoders.state_cnn import StateCNNConfig, StateEncoder, stack_frames
from rlzero.encoders.state_cnn_trainer import (MIN_SLOPE, RenderMix, TrainConfig, augment, calibrate,
                                                held_out_segments, segment_starts, train_state_encoder)
from rlzero.project.grounding import GroundingConfig, GroundingError, GroundingSet, Rollouts, roll_out
from rlzero.project.state_index import StateIndex
from rlzero.project.video import resize_frames


def tiny_model(domain: str = "walker") -> FBModel:
    torch.manual_seed(0)
    from rlzero.envs import get_domain

    spec = get_domain(domain).spec
    cfg = FBConfig(obs_dim=spec.state_dim, action_dim=spec.action_dim, z_dim=8, f_hidden=32, b_hidden=32,
                   actor_hidden=32)
    return FBModel(cfg, domain).eval()


@pytest.fixture(scope="module")
def rollouts() -> Rollouts:
    model = tiny_model()
    goals = np.random.default_rng(0).normal(size=(50, 24)).astype(np.float32)
    return roll_out(model, GroundingConfig(episodes=3, z_every=100, batch=3, seed=1), goals)


def test_rollouts_are_seeded_whole_episodes(rollouts):
    assert rollouts.states.shape == (3000, 24) and rollouts.physics.shape == (3000, 18)
    np.testing.assert_array_equal(np.bincount(rollouts.episode), [1000, 1000, 1000])
    np.testing.assert_array_equal(rollouts.step[:1000], np.arange(1000))
    again = roll_out(tiny_model(), GroundingConfig(episodes=3, z_every=100, batch=3, seed=1),
                     np.random.default_rng(0).normal(size=(50, 24)).astype(np.float32))
    np.testing.assert_array_equal(again.states, rollouts.states)


def test_grounding_set_round_trip_and_damage(rollouts, tmp_path):
    cfg = GroundingConfig(episodes=3)
    gs = GroundingSet.from_rollouts(rollouts, 2, cfg, "tiny")
    assert len(gs) == 1500 and gs.qpos.shape == (1500, 9)
    gs.save(tmp_path / "g")
    back = GroundingSet.load(tmp_path / "g", expected_domain="walker")
    np.testing.assert_allclose(back.states, gs.states, rtol=1e-2, atol=1e-2)  # fp16 on disk
    with pytest.raises(GroundingError, match="not cheetah"):
        GroundingSet.load(tmp_path / "g", expected_domain="cheetah")
    data = bytearray((tmp_path / "g" / "states.safetensors").read_bytes())
    data[len(data) // 2] ^= 0xFF
    (tmp_path / "g" / "states.safetensors").write_bytes(bytes(data))
    with pytest.raises(GroundingError, match="checksum"):
        GroundingSet.load(tmp_path / "g")
    with pytest.raises(GroundingError, match="missing"):
        GroundingSet.load(tmp_path / "nothing")


def test_frame_stacks_repeat_the_first_frame():
    frames = torch.arange(4.0).view(4, 1, 1, 1).expand(4, 3, 2, 2)
    stacks = stack_frames(frames, 3)
    assert stacks.shape == (4, 9, 2, 2)
    np.testing.assert_array_equal(stacks[:, ::3, 0, 0].numpy(), [[0, 0, 0], [0, 0, 1], [0, 1, 2], [1, 2, 3]])


def test_augment_keeps_shape_range_and_changes_frames():
    x = torch.rand(6, 9, 64, 64)
    y = augment(x.clone(), torch.Generator().manual_seed(0))
    assert y.shape == x.shape and y.min() >= 0 and y.max() <= 1
    assert (y - x).abs().mean() > 0.01


class OracleEncoder(StateEncoder):
    """Predicts the true state of each frame (looked up by frame identity): isolates the index's logic."""

    def __init__(self, cfg: StateCNNConfig, table: dict[bytes, np.ndarray]) -> None:
        super().__init__(cfg)
        self.table = table

    def predict(self, frames: np.ndarray, batch: int = 256) -> np.ndarray:
        return np.stack([self.table[f.tobytes()] for f in frames])


def _oracle_index(rollouts, rows: np.ndarray) -> tuple[StateIndex, np.ndarray]:
    gs = GroundingSet.from_rollouts(rollouts, 1, GroundingConfig(), "tiny")
    frames = render_physics("walker", rollouts.physics[rows])
    states = rollouts.states
    cfg = StateCNNConfig("walker", 24, state_mean=states.mean(0).tolist(), state_std=(states.std(0) + 1e-6).tolist(),
                         residual=[0.5] * 24)
    table = {f.tobytes(): rollouts.states[r] for f, r in zip(frames, rows)}
    return StateIndex(gs, OracleEncoder(cfg, table)), frames


def test_a_held_pose_projects_onto_itself_and_a_motion_onto_many_states(rollouts):
    still = np.full(16, 1010)
    moving = np.arange(1000, 1032)  # the body falls from its spawn pose: every state differs
    index, frames = _oracle_index(rollouts, np.concatenate([still, moving]))
    held = index.project(frames[:16], with_frames=False)
    assert len(set(held.indices)) == 1 and held.similarities.min() > 0.999
    np.testing.assert_allclose(held.states, rollouts.states[still], atol=1e-2)  # fp16 rounding aside
    motion = index.project(frames[16:])
    assert len(np.unique(motion.indices)) >= 25  # of 32 frames: a moving clip is not one pose
    assert motion.retrieved_frames.shape == (32, 64, 64, 3)


def test_state_encoder_learns_and_round_trips(rollouts, tmp_path):
    cfg = TrainConfig(segments=3, segment_length=60, steps=150, batch=32, lr=2e-3, holdout=0.34,
                      mix=RenderMix(default_quality=0.0, sizes=(64,)))
    encoder = train_state_encoder(rollouts, cfg, tmp_path / "run", progress=False)
    # held-out residual in std units: 1.0 is predicting the mean; the CNN must do better on the visible state
    residual = np.asarray(encoder.cfg.residual)
    assert residual.min() < 0.8
    held = encoder.training["held_out_episode_ids"]  # recorded, so a held-out benchmark need not re-derive them
    assert len(held) == encoder.training["held_out_episodes"] == 1 and set(held) <= set(rollouts.episode.tolist())
    back = StateEncoder.load(tmp_path / "run" / "encoder", expected_domain="walker")
    frames = render_physics("walker", rollouts.physics[:5])
    np.testing.assert_allclose(back.predict(frames), encoder.predict(frames), rtol=1e-5, atol=1e-5)
    with pytest.raises(EncoderError, match="64x64"):
        back.predict(np.zeros((2, 32, 32, 3), np.uint8))
    with pytest.raises(EncoderError, match="not cheetah"):
        StateEncoder.load(tmp_path / "run" / "encoder", expected_domain="cheetah")


def test_the_b_term_brings_b_of_the_predicted_states_closer_to_b_of_the_true_ones(rollouts, tmp_path):
    # a B that turns with every state dimension (a random map of the standardised state), as a trained one does
    mean, std = torch.from_numpy(rollouts.states.mean(0)), torch.from_numpy(rollouts.states.std(0) + 1e-6)
    w = torch.randn(24, 8, generator=torch.Generator().manual_seed(0))
    backward = lambda s: torch.nn.functional.normalize((s - mean) / std @ w, dim=-1)  # noqa: E731
    cfg = TrainConfig(segments=3, segment_length=60, steps=150, batch=32, lr=2e-3, holdout=0.34,
                      mix=RenderMix(default_quality=0.0, sizes=(64,)))
    with pytest.raises(ValueError, match="needs the FB model's B"):
        train_state_encoder(rollouts, replace(cfg, b_weight=1.0), tmp_path / "run", progress=False)
    plain = train_state_encoder(rollouts, cfg, tmp_path / "run", progress=False)
    aware = train_state_encoder(rollouts, replace(cfg, b_weight=100.0), tmp_path / "run", progress=False,
                                backward=backward)
    frames, states = render_physics("walker", rollouts.physics[:300]), torch.from_numpy(rollouts.states[:300])

    def b_error(encoder: StateEncoder) -> float:
        pred = torch.from_numpy(encoder.predict(frames))
        return (1 - torch.nn.functional.cosine_similarity(backward(pred), backward(states), dim=-1)).mean().item()

    assert b_error(aware) < 0.8 * b_error(plain)  # 0.038 against 0.059 when written
    assert aware.training["config"]["b_weight"] == 100.0


class SpyEncoder(StateEncoder):
    """A state encoder that records the frames the index hands it."""

    def __init__(self, cfg: StateCNNConfig) -> None:
        super().__init__(cfg)
        self.seen: list[np.ndarray] = []

    def predict(self, frames: np.ndarray, batch: int = 256) -> np.ndarray:
        self.seen.append(frames)
        return super().predict(frames, batch)


def _spied_index(rollouts, **cfg) -> tuple[StateIndex, SpyEncoder]:
    states = rollouts.states
    encoder = SpyEncoder(StateCNNConfig("walker", 24, state_mean=states.mean(0).tolist(),
                                        state_std=(states.std(0) + 1e-6).tolist(), residual=[0.5] * 24, **cfg))
    return StateIndex(GroundingSet.from_rollouts(rollouts, 4, GroundingConfig(), "tiny"), encoder), encoder


def test_an_encoder_of_another_input_size_is_queried_at_its_size(rollouts):
    index, encoder = _spied_index(rollouts, size=96)
    clip = render_physics("walker", rollouts.physics[:6], 128, False)
    projection = index.project(clip, with_frames=False)
    assert [f.shape for f in encoder.seen] == [(6, 96, 96, 3)] and projection.query_frames.shape == (6, 64, 64, 3)
    with pytest.raises(EncoderError, match="96x96"):
        encoder.predict(clip[:, :64, :64])


def test_an_encoder_that_crops_reads_the_centre_of_queries_and_of_its_training_renders(rollouts):
    from rlzero.encoders.state_cnn_trainer import render_segments

    index, encoder = _spied_index(rollouts, crop=0.5)
    clip = render_physics("walker", rollouts.physics[:4], 128, False)
    index.project(clip, with_frames=False)
    np.testing.assert_array_equal(encoder.seen[0], resize_frames(clip, 64, 0.5))
    assert np.abs(encoder.seen[0].astype(int) - resize_frames(clip, 64).astype(int)).mean() > 5  # zoomed in
    mix = RenderMix(default_quality=1.0, sizes=(128,))  # the clip's quality and size
    frames, _ = render_segments("walker", rollouts.physics, np.array([0]), 4, mix, seed=0, crop=0.5)
    np.testing.assert_array_equal(frames[0], resize_frames(clip, 64, 0.5))  # trained on what queries become


def test_pooling_keeps_the_head_of_a_larger_input_small_and_changes_nothing_at_64_px():
    from rlzero.encoders.state_cnn import StateCNN

    torch.manual_seed(0)
    plain = StateCNN(StateCNNConfig("walker", 24))
    pooled = StateCNN(StateCNNConfig("walker", 24, pool=4))
    pooled.load_state_dict(plain.state_dict())  # the same parameters: pooling has none
    x = torch.rand(3, 9, 64, 64)
    torch.testing.assert_close(pooled(x), plain(x))  # 64 px convolutions end at 4x4 already
    big = StateCNN(StateCNNConfig("walker", 24, size=128, pool=4))
    assert sum(p.numel() for p in big.parameters()) == sum(p.numel() for p in plain.parameters())
    assert big(torch.rand(2, 9, 128, 128)).shape == (2, 24)


def test_segments_can_be_rendered_through_an_mp4_as_a_user_recording_is(rollouts):
    from rlzero.encoders.state_cnn_trainer import render_segments
    from rlzero.project.video import h264_round_trip

    starts = np.array([0, 100])
    fast64 = {"default_quality": 0.0, "sizes": (64,)}
    plain, settings = render_segments("walker", rollouts.physics, starts, 8, RenderMix(**fast64), seed=0)
    assert all("h264" not in s for s in settings)  # off by default: committed encoders' renders are unchanged
    coded, settings = render_segments("walker", rollouts.physics, starts, 8, RenderMix(**fast64, h264=1.0), seed=0)
    assert all(2 <= s["h264"] <= 8 for s in settings) and coded.shape == plain.shape
    error = np.abs(coded.astype(int) - plain.astype(int))
    assert 0 < error.mean() < 12  # compressed: changed, but still the same picture
    assert h264_round_trip(plain[0]).shape == plain[0].shape


def test_search_picks_the_candidate_whose_rollout_the_target_is():
    from rlzero.evaluate.rollout import rollout
    from rlzero.imitate.search import SearchConfig, search_z

    model = tiny_model()
    cfg = SearchConfig(horizon=60, skip=10, seeds=1)
    za, zb = model.sample_z(2, torch.Generator().manual_seed(3))
    target = rollout("walker", lambda s: model.act(s, za[None]), episodes=1, seed=cfg.seed, steps=60).states[0, 11:]
    found = search_z(model, {"a": za, "b": zb}, target, lambda s: np.asarray(s, np.float32), cfg)
    assert found.name == "a" and found.scores["a"] < 1e-3 and found.scores["b"] > 100 * found.scores["a"]
    with pytest.raises(ValueError, match="at least one"):
        search_z(model, {}, target, lambda s: s, cfg)


def test_frame_stacks_with_a_gap_reach_further_back():
    frames = torch.arange(10.0).view(10, 1, 1, 1).expand(10, 3, 2, 2)
    stacks = stack_frames(frames, 3, gap=4)
    np.testing.assert_array_equal(stacks[[0, 5, 9], ::3, 0, 0].numpy(), [[0, 0, 0], [0, 1, 5], [1, 5, 9]])


def test_cluster_balanced_weights_give_a_rare_kind_of_state_its_share():
    from rlzero.data.balance import cluster_balanced_weights

    rng = np.random.default_rng(0)
    common = rng.normal(0, 0.1, size=(950, 3))
    rare = rng.normal(5, 0.1, size=(50, 3))  # 5% of the steps
    w = cluster_balanced_weights(np.concatenate([common, rare]), clusters=2)
    assert w.min() > 0 and w.sum() == pytest.approx(1.0)
    assert w[950:].sum() == pytest.approx(0.5, abs=1e-6)  # one of two clusters: half the draws
    with pytest.raises(ValueError, match="clusters"):
        cluster_balanced_weights(common, clusters=0)
    with pytest.raises(ValueError, match="non-empty"):
        cluster_balanced_weights(np.zeros((0, 3)), clusters=1)


def test_balanced_goals_and_segments_change_the_draws_and_stay_seeded(rollouts, tmp_path):
    goals = np.random.default_rng(0).normal(size=(50, 24)).astype(np.float32)
    cfg = GroundingConfig(episodes=3, z_every=100, batch=3, seed=1, goal_balance=4)
    balanced = roll_out(tiny_model(), cfg, goals)
    assert not np.array_equal(balanced.z, rollouts.z)  # the goal draws moved
    np.testing.assert_array_equal(roll_out(tiny_model(), cfg, goals).z, balanced.z)
    train = TrainConfig(segments=4, segment_length=20, steps=2, batch=8, holdout=0.34, balance=3,
                        mix=RenderMix(default_quality=0.0, sizes=(64,)))
    train_state_encoder(rollouts, train, tmp_path / "run", progress=False)
    starts = np.array(json.loads((tmp_path / "run" / "frames.json").read_text())["starts"])
    steps = starts % 1000
    assert len(starts) == 4 and (steps <= 1000 - 20).all()  # every segment inside its episode


def test_segments_lie_in_the_episode_drawn_when_rollouts_come_in_several_lockstep_batches():
    # 4 episodes in batches of 2: rows hold episodes 0, 2, 1, 3, so an episode's id is not its position
    rollouts = roll_out(tiny_model(), GroundingConfig(episodes=4, z_every=100, batch=2, seed=1),
                        np.random.default_rng(0).normal(size=(50, 24)).astype(np.float32))
    assert rollouts.episode[::1000].tolist() != [0, 1, 2, 3]
    for balance in (0, 3):
        cfg = TrainConfig(segments=12, segment_length=20, balance=balance)
        chosen, starts = segment_starts(rollouts, cfg, np.random.default_rng(0))
        rows = starts[:, None] + np.arange(20)
        assert (rollouts.episode[rows] == chosen[:, None]).all()  # whole segments of the episode drawn
        assert (np.diff(rollouts.step[rows], axis=1) == 1).all()
    with pytest.raises(ValueError, match="whole episodes"):
        segment_starts(replace(rollouts, step=rollouts.step[::-1].copy()), cfg, np.random.default_rng(0))


def test_rendered_segments_are_reused_only_for_the_same_render_mix(rollouts, tmp_path):
    cfg = TrainConfig(segments=3, segment_length=10, steps=1, batch=4, holdout=0.34,
                      mix=RenderMix(default_quality=0.0, sizes=(64,)))
    train_state_encoder(rollouts, cfg, tmp_path / "run", progress=False)
    train_state_encoder(rollouts, replace(cfg, mix=RenderMix(default_quality=1.0, sizes=(64,))), tmp_path / "run",
                        progress=False)
    settings = json.loads((tmp_path / "run" / "frames.json").read_text())["settings"]
    assert {s["quality"] for s in settings} == {"default"}  # rendered again, not the fast frames of the first mix


def test_extended_rollouts_renumber_the_episodes_and_segments_they_add(rollouts):
    both = rollouts.extended(rollouts)
    assert len(both.states) == 2 * len(rollouts.states) and len(both.z) == 2 * len(rollouts.z)
    assert both.episode[len(rollouts.states):].min() == rollouts.episode.max() + 1
    np.testing.assert_array_equal(both.z[both.segment[-1]], rollouts.z[rollouts.segment[-1]])
    with pytest.raises(ValueError, match="cannot join cheetah rollouts to walker"):
        rollouts.extended(replace(rollouts, domain="cheetah"))


def _run_folder(rollouts, tmp_path, monkeypatch, segments: int):
    """A run folder holding ``rollouts`` as a finished first stage, a tiny encoder recipe, and no model to hash."""
    from rlzero.project import grounding as g

    cfg = GroundingConfig(episodes=3, z_every=100, batch=3, seed=1)
    g.save_rollouts(rollouts, tmp_path / "run" / "rollouts.safetensors", {"config": asdict(cfg)})
    train = TrainConfig(segments=segments, segment_length=10, steps=1, batch=4, holdout=0.34,
                        mix=RenderMix(default_quality=0.0, sizes=(64,)))
    monkeypatch.setattr(g, "_describe_model", lambda model_dir: ("tiny", "0" * 64))
    return g, cfg, train


def test_extra_episodes_train_the_encoder_alone_and_resume_checked(rollouts, tmp_path, monkeypatch):
    g, cfg, train = _run_folder(rollouts, tmp_path, monkeypatch, segments=4)
    made = []

    def first_episode(base):
        made.append(1)
        keep = base.episode == base.episode[0]
        return g.Rollouts(base.domain, base.states[keep], base.physics[keep], base.episode[keep] * 0,
                          base.step[keep], base.segment[keep] - base.segment[keep].min(), base.z[:10])

    extra = g.ExtraEpisodes({"coverage": 1}, first_episode)
    built = g.build("walker", tmp_path / "run", cfg=cfg, train=train, extra=extra, progress=False)
    assert len(built) == len(rollouts.states) // 2  # the set is the rollouts' own
    encoder = StateEncoder.load(tmp_path / "run" / "encoder")
    assert encoder.training["extra"] == {"coverage": 1}
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, extra=extra, progress=False)
    assert made == [1], "resumed: the saved extra episodes are reused"
    with pytest.raises(GroundingError, match=r"extra episodes made with coverage 1 \(asked 2\)"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=train, extra=g.ExtraEpisodes({"coverage": 2}, first_episode))
    with pytest.raises(GroundingError, match=r"an encoder made with extra \{'coverage': 1\} \(asked None\)"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=train, progress=False)


def test_a_resumed_build_refuses_a_run_folder_made_with_other_settings(rollouts, tmp_path, monkeypatch):
    g, cfg, train = _run_folder(rollouts, tmp_path, monkeypatch, segments=3)
    built = g.build("walker", tmp_path / "run", cfg=cfg, train=train, progress=False)
    assert len(built) == len(rollouts.states) // 2
    weights = tmp_path / "run" / "encoder" / "model.safetensors"
    trained = weights.stat().st_mtime_ns
    g.build("walker", tmp_path / "run", cfg=cfg, train=replace(train, max_minutes=9), progress=False)
    assert weights.stat().st_mtime_ns == trained  # the same settings resume (a time limit changes nothing made)
    with pytest.raises(GroundingError, match=r"rollouts made with episodes 3 \(asked 4\)"):
        g.build("walker", tmp_path / "run", cfg=replace(cfg, episodes=4), train=train)
    with pytest.raises(GroundingError, match=r"an encoder made with steps 1 \(asked 2\)"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=replace(train, steps=2))
    meta_path = tmp_path / "run" / "encoder" / "config.json"
    meta = json.loads(meta_path.read_text())
    meta["training"]["config"]["from_a_newer_version"] = 1
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(GroundingError, match="training record cannot be read.*from_a_newer_version"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=train)


def test_calibration_makes_a_shrunk_reading_unbiased_and_leaves_a_noisy_one():
    """States whose dimension 3 the net reads as 0.2 + 0.5 x the truth: after calibration it reads the truth; a
    dimension read with a slope under MIN_SLOPE is left as it was, and so is every dimension not asked for."""
    torch.manual_seed(0)
    encoder = StateEncoder(StateCNNConfig("walker", 24, state_mean=[0.5] * 24, state_std=[2.0] * 24,
                                          residual=[1.0] * 24))
    frames = np.random.default_rng(0).integers(0, 255, size=(3, 12, 64, 64, 3), dtype=np.uint8)
    before = np.stack([encoder.predict(seg) for seg in frames])  # (3, 12 - k + 1, 24)
    states = np.zeros((3, 12, 24), np.float32)
    states[:, -before.shape[1]:] = before
    states[:, -before.shape[1]:, 3] = (before[..., 3] - 0.2) / 0.5
    states[:, -before.shape[1]:, 5] = before[..., 5] / (MIN_SLOPE / 2)
    record = calibrate(encoder, frames, states, np.array([3, 5]))
    assert record["asked"] == [3, 5] and record["dims"] == [3]
    assert record["slope"][0] == pytest.approx(0.5, abs=1e-4) and record["offset"][0] == pytest.approx(0.2, abs=1e-4)
    after = np.stack([encoder.predict(seg) for seg in frames])
    np.testing.assert_allclose(after[..., 3], states[:, -before.shape[1]:, 3], atol=1e-4)
    keep = [d for d in range(24) if d != 3]
    np.testing.assert_allclose(after[..., keep], before[..., keep], atol=1e-6)
    assert encoder.training["calibration"] is record


def test_a_fresh_build_calibrates_the_encoder_it_trains(rollouts, tmp_path, monkeypatch):
    g, cfg, train = _run_folder(rollouts, tmp_path, monkeypatch, segments=3)
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, calibrate=np.array([16, 17]), progress=False)
    encoder = StateEncoder.load(tmp_path / "run" / "encoder")
    assert encoder.training["calibration"]["asked"] == [16, 17]
    with pytest.raises(GroundingError, match=r"an encoder made with calibrate \[16, 17\] \(asked \[16\]\)"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=train, calibrate=np.array([16]), progress=False)


def test_a_resumed_build_calibrates_its_encoder_once_and_refuses_to_drop_it(rollouts, tmp_path, monkeypatch):
    g, cfg, train = _run_folder(rollouts, tmp_path, monkeypatch, segments=3)
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, progress=False)
    plain = StateEncoder.load(tmp_path / "run" / "encoder")
    assert "calibration" not in plain.training
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, calibrate=np.array([16, 17]), progress=False)
    calibrated = StateEncoder.load(tmp_path / "run" / "encoder")
    # the same calibration as the trained encoder's own held-out segments give
    expected = calibrate(plain, *held_out_segments(rollouts, plain, tmp_path / "run"), np.array([16, 17]))
    assert calibrated.training["calibration"] == json.loads(json.dumps(expected)) and expected["asked"] == [16, 17]
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, calibrate=np.array([16, 17]), progress=False)
    assert StateEncoder.load(tmp_path / "run" / "encoder").sha256 == calibrated.sha256  # not calibrated twice
    with pytest.raises(GroundingError, match=r"an encoder made with calibrate \[16, 17\] \(asked None\)"):
        g.build("walker", tmp_path / "run", cfg=cfg, train=train, progress=False)


def test_an_encoder_that_did_not_record_its_held_out_episodes_gets_the_same_ones_drawn_again(
        rollouts, tmp_path, monkeypatch):
    g, cfg, train = _run_folder(rollouts, tmp_path, monkeypatch, segments=3)
    g.build("walker", tmp_path / "run", cfg=cfg, train=train, progress=False)
    encoder = StateEncoder.load(tmp_path / "run" / "encoder")
    frames, states = held_out_segments(rollouts, encoder, tmp_path / "run")
    assert len(frames) == encoder.training["held_out_segments"] > 0
    del encoder.training["held_out_episode_ids"]
    again, again_states = held_out_segments(rollouts, encoder, tmp_path / "run")
    np.testing.assert_array_equal(again, frames)
    np.testing.assert_array_equal(again_states, states)
