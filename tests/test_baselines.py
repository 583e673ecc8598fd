"""Offline baselines (TD3+BC, IQL, SMODICE), their similarity rewards and the expert clips, on tiny problems."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from _tiny import tiny_dataset

from rlzero.encoders import EncoderError, make_encoder
from rlzero.envs import make
from rlzero.evaluate.baselines import (OfflineData, embedded_transitions, iql_config, similarity_rewards,
                                       smodice_config, standardise, td3_config, text_query, train_iql, train_smodice,
                                       train_td3, video_query)
from rlzero.evaluate.experts import (
    ExpertClip,
    best_window,
    candidate_episodes,
    episodes_in,
    find_expert_clip,
    find_expert_episode,
    policy_clip,
    policy_clips,
    replay_clip,
)
from rlzero.evaluate.rollout import rollout
from rlzero.project import EmbeddingError, build_embeddings, open_embeddings
from rlzero.project.stacks import stack_embeddings

torch.set_num_threads(1)

SMALL = dict(hidden=32, layers=2, batch_size=128)


def signed_bandit(n: int = 2000, seed: int = 0) -> OfflineData:
    """Random 2-D states, uniform 1-D actions, reward a * sign(s_0): the best action is sign(s_0)."""
    rng = np.random.default_rng(seed)
    s = rng.normal(size=(n, 2)).astype(np.float32)
    a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
    return OfflineData(s, a, rng.normal(size=(n, 2)), a[:, 0] * np.sign(s[:, 0]))


@pytest.mark.parametrize("train, config", [(train_td3, td3_config(steps=400, discount=0.5, **SMALL)),
                                           (train_iql, iql_config(steps=400, discount=0.5, lr=1e-3, **SMALL))],
                         ids=["td3", "iql"])
def test_reward_based_methods_pick_the_rewarded_action(train, config):
    data = signed_bandit()
    policy = train(data, config, seed=0)
    probe = np.random.default_rng(1).normal(size=(200, 2)).astype(np.float32)
    actions = policy(probe)[:, 0]
    # behaviour cloning of the uniform actions would answer ~0 everywhere
    assert np.mean(np.sign(actions) == np.sign(probe[:, 0])) > 0.85
    assert np.mean(actions * np.sign(probe[:, 0])) > 0.15


def chain(n: int = 3000, seed: int = 0) -> OfflineData:
    """A 1-D chain on [-1, 1]: s' = clip(s + 0.2 a) with a = +-1 at random."""
    rng = np.random.default_rng(seed)
    s = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
    a = rng.choice([-1.0, 1.0], (n, 1)).astype(np.float32)
    return OfflineData(s, a, np.clip(s + 0.2 * a, -1, 1))


def test_smodice_weights_moves_towards_the_expert_states_and_imitates_them():
    data = chain(2000)
    expert = np.random.default_rng(2).uniform(0.8, 1.0, (64, 1)).astype(np.float32)
    config = smodice_config(steps=600, discount=0.8, lr_value=1e-3, lr_actor=1e-3, disc_steps=500, disc_hidden=32,
                            disc_grad_penalty=0.1, **SMALL)
    policy = train_smodice(data, expert, config, seed=0)
    w = policy.weights(data.states, data.next_states)
    towards = data.actions[:, 0] > 0
    assert w[towards].mean() > 1.5 * w[~towards].mean()
    near, far = data.states[:, 0] > 0.6, data.states[:, 0] < -0.6
    assert policy.log_ratio(torch.from_numpy(data.states[near])).mean() > \
        policy.log_ratio(torch.from_numpy(data.states[far])).mean()
    # from the middle of the chain, the weighted clone walks towards the expert
    assert policy(np.linspace(-0.5, 0.5, 11, dtype=np.float32)[:, None]).mean() > 0.3


@pytest.mark.parametrize("method", ["td3", "iql", "smodice"])
def test_training_is_deterministic_under_a_seed(method):
    data = signed_bandit(400)
    expert = data.states[:20]
    runs = {
        "td3": lambda seed: train_td3(data, td3_config(steps=20, **SMALL), seed=seed),
        "iql": lambda seed: train_iql(data, iql_config(steps=20, **SMALL), seed=seed),
        "smodice": lambda seed: train_smodice(data, expert, smodice_config(steps=20, disc_steps=20, **SMALL),
                                              seed=seed),
    }[method]
    probe = data.states[:50]
    a, b, c = runs(3)(probe), runs(3)(probe), runs(4)(probe)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_policies_run_in_the_rollout_loop():
    env = make("walker")
    rng = np.random.default_rng(0)
    n = 300
    data = OfflineData(rng.normal(size=(n, env.spec.state_dim)), rng.uniform(-1, 1, (n, env.spec.action_dim)),
                       rng.normal(size=(n, env.spec.state_dim)), rng.normal(size=n))
    policy = train_td3(data, td3_config(steps=2, **SMALL))
    r = rollout("walker", policy, task="stand", episodes=2, steps=5)
    assert r.returns.shape == (2,) and r.states.shape == (2, 6, env.spec.state_dim)
    assert policy(data.states[0]).shape == (env.spec.action_dim,)


def test_bad_inputs_are_refused_with_clear_errors():
    data = signed_bandit(100)
    no_rewards = OfflineData(data.states, data.actions, data.next_states)
    with pytest.raises(ValueError, match="TD3 learns from rewards"):
        train_td3(no_rewards, td3_config(steps=1, **SMALL))
    with pytest.raises(ValueError, match="IQL learns from rewards"):
        train_iql(no_rewards, iql_config(steps=1, **SMALL))
    with pytest.raises(ValueError, match=r"expert states must be \(n >= 1, 2\)"):
        train_smodice(data, np.zeros((5, 3)), smodice_config(steps=1, **SMALL))
    with pytest.raises(ValueError, match="next_states"):
        OfflineData(data.states, data.actions, data.next_states[:, :1])
    with pytest.raises(ValueError, match=r"rewards must have shape \(100,\)"):
        OfflineData(data.states, data.actions, data.next_states, np.zeros(99))
    with pytest.raises(ValueError, match=r"actions must lie in \[-1, 1\]"):
        OfflineData(data.states, 3 * data.actions, data.next_states)
    with pytest.raises(ValueError, match="NaN"):
        OfflineData(np.full_like(data.states, np.nan), data.actions, data.next_states)
    policy = train_iql(data, iql_config(steps=1, **SMALL))
    with pytest.raises(ValueError, match=r"states must be \(2,\) or \(n, 2\)"):
        policy(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="unknown TD3 preset"):
        td3_config("huge")
    with pytest.raises(ValueError, match="unknown divergence"):
        smodice_config(divergence="tv")
    assert td3_config("paper").steps == iql_config("paper").steps == 1_000_000


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """3 rendered walker episodes of 30 steps with 4x4-pixel embeddings of the first 2."""
    ds = tiny_dataset(tmp_path_factory.mktemp("gt") / "walker", "walker", episodes=3, length=30)
    return ds, build_embeddings(ds, make_encoder("pixels", size=4), max_steps=60)


def test_similarity_rewards_rank_next_stacks_by_cosine(tiny):
    _, emb = tiny
    stacks = np.asarray(emb.stacks(3), np.float32)
    query = stacks[47]  # row 47 is step 17 of episode 1
    rewards = similarity_rewards(emb, query, k=3)
    assert rewards.shape == (60,)
    assert rewards[46] == pytest.approx(1.0, abs=1e-3)  # the transition that reaches the query's stack
    last = np.arange(60) % 30 == 29
    expected = np.where(last, stacks @ query, np.roll(stacks @ query, -1))
    np.testing.assert_allclose(rewards, expected, atol=1e-5)
    assert rewards[46] >= rewards.max() - 1e-3
    z = standardise(rewards)
    assert abs(z.mean()) < 1e-5 and z.std() == pytest.approx(1, abs=1e-4)
    assert np.array_equal(np.argsort(z, kind="stable"), np.argsort(rewards, kind="stable"))


def test_video_query_is_the_mean_stack_of_the_clip(tiny):
    ds, emb = tiny
    enc = make_encoder("pixels", size=4)
    frames = ds.frames(30, 60)
    q = video_query(frames, enc, k=3)
    own = stack_embeddings(enc.encode_images(frames), np.arange(30), 3)
    np.testing.assert_allclose(q, own.mean(0) / np.linalg.norm(own.mean(0)), atol=1e-6)
    r = similarity_rewards(emb, q)
    assert r[30:60].mean() > r[0:30].mean()  # the clip's own episode looks most like it
    with pytest.raises(ValueError, match="query has shape"):
        similarity_rewards(emb, np.ones(10))
    with pytest.raises(EncoderError, match="no text tower"):
        text_query("walk like a human", enc)


def test_embedded_transitions_follow_the_embedding_rows(tiny):
    ds, emb = tiny
    data = embedded_transitions(emb, np.zeros(60))
    assert len(data) == 60 and emb.meta.episodes == [0, 1]
    np.testing.assert_array_equal(data.states[30:60], ds.read("state", 30, 60))
    np.testing.assert_array_equal(data.next_states, ds.load(keys=("next_state",))["next_state"][:60])
    with pytest.raises(ValueError, match="3 rewards for 60"):
        embedded_transitions(emb, np.zeros(3))
    with pytest.raises(EmbeddingError, match="no efficientnet-lite0 embeddings.*rlzero index"):
        open_embeddings(ds, "efficientnet-lite0")


def test_best_window_and_candidates():
    rewards = np.zeros((3, 10))
    rewards[1, 4:7] = 1.0
    rewards[2, 0] = 2.5
    assert best_window(rewards, 3) == (1, 4, 1.0)
    assert best_window(rewards, 1) == (2, 0, 2.5)
    with pytest.raises(ValueError, match="steps >= 11"):
        best_window(rewards, 11)


def test_expert_clip_is_the_best_held_out_window(tiny):
    ds, _ = tiny
    assert candidate_episodes(ds, {0, 2}, 10) == [1]
    assert candidate_episodes(ds, set(), 2) == [0, 2]
    with pytest.raises(ValueError, match="every episode"):
        candidate_episodes(ds, {0, 1, 2}, 5)
    clip = find_expert_clip(ds, "stand", exclude=[0], length=8, pool=10, skip=0)
    assert clip.episode != 0 and clip.length == 8 and clip.candidates == 2
    env = make("walker")
    per_episode = {e: env.reward("stand", ds.read("physics", e * 30, (e + 1) * 30)) for e in (1, 2)}
    windows = [r[i : i + 8].mean() for r in per_episode.values() for i in range(23)]
    assert clip.mean_reward == pytest.approx(max(windows), abs=1e-6)
    assert clip.mean_reward == pytest.approx(per_episode[clip.episode][clip.start : clip.start + 8].mean(), abs=1e-6)
    frames = clip.frames()
    assert frames.shape == (8, 64, 64, 3)
    a = clip.episode * 30 + clip.start
    np.testing.assert_array_equal(frames, ds.frames(a, a + 8))  # rendered exactly like the dataset's frames
    again = ExpertClip.from_summary(ds, clip.summary())
    np.testing.assert_array_equal(again.states, clip.states)
    assert episodes_in(ds, ds) == [0, 1, 2]
    late = find_expert_clip(ds, "stand", exclude=[0], length=8, pool=10, skip=15)
    assert late.start >= 15
    with pytest.raises(ValueError, match="skip must lie in"):
        find_expert_clip(ds, "stand", exclude=[0], length=8, skip=25)


def test_replay_clip_is_the_asked_window_with_its_reward(tiny):
    ds, _ = tiny
    clip = replay_clip(ds, "stand", 2, start=10, length=8)
    np.testing.assert_array_equal(clip.states, ds.read("state", 70, 78))
    np.testing.assert_array_equal(clip.physics, ds.read("physics", 70, 78))
    assert clip.mean_reward == pytest.approx(make("walker").reward("stand", ds.read("physics", 70, 78)).mean())
    for episode, start in [(3, 0), (-1, 0), (0, 23)]:
        with pytest.raises(ValueError, match="no 8-step window"):
            replay_clip(ds, "stand", episode, start=start, length=8)


def test_expert_episode_is_the_highest_return_episode(tiny):
    ds, _ = tiny
    env = make("walker")
    returns = [env.reward("walk", ds.read("physics", e * 30 + 1, (e + 1) * 30)).sum() for e in range(3)]
    episode, states, ret = find_expert_episode(ds, "walk", pool=10)
    assert episode == int(np.argmax(returns)) and ret == pytest.approx(max(returns))
    np.testing.assert_array_equal(states, ds.read("state", episode * 30, (episode + 1) * 30))
    with pytest.raises(ValueError, match="unknown task 'fly'"):
        find_expert_episode(ds, "fly")


def test_policy_clips_take_seeds_in_steps_of_100_and_replace_episodes_that_never_did_the_task():
    def still(states: np.ndarray) -> np.ndarray:
        return np.zeros((len(states), 6))

    clips = list(policy_clips("walker", still, "stand", 0.0, count=2, seed=7, min_share=0.5))
    assert [c.episode for c in clips] == [7, 107]
    np.testing.assert_array_equal(clips[1].states, policy_clip("walker", still, "stand", seed=107).states)
    skipped: list[dict] = []
    with pytest.raises(RuntimeError, match="only 0 of 3 episodes"):
        list(policy_clips("walker", still, "stand", 1e9, count=1, seed=7, min_share=0.5, skipped=skipped))
    assert [s["clip_seed"] for s in skipped] == [7, 107, 207]
