"""GPI imitation: per state, the candidate z whose action FB values highest for the clip's reward."""

from __future__ import annotations

import numpy as np
import pytest

from rlzero.imitate import GPIPolicy, gpi_policy
from rlzero.imitate.gpi import GOALS, WINDOWS, GPIChooser, gpi_candidates
from test_grounding import tiny_model


def test_candidates_are_the_closed_form_windows_goals_and_extras():
    model = tiny_model()
    states = np.random.default_rng(0).normal(size=(30, 24)).astype(np.float32)
    indices = np.r_[np.full(10, 7), np.full(8, 3), np.arange(100, 112)]
    extra = {"kernel": model.sample_z(1)[0]}
    names = list(gpi_candidates(model, states, indices, extra))
    assert names[:2] == ["closed form", "kernel"]
    assert sum(n.startswith("window") for n in names) == WINDOWS
    goals = [n for n in names if n.startswith("goal")]
    assert len(goals) == GOALS and goals[:2] == ["goal z (state 7)", "goal z (state 3)"]  # most often projected
    assert not any(n.startswith("goal") for n in gpi_candidates(model, states))


def test_each_state_gets_the_action_of_its_highest_valued_candidate():
    model = tiny_model()
    rng = np.random.default_rng(1)
    candidates = model.sample_z(5)
    reward_z = model.sample_z(1)[0]
    states = rng.normal(size=(6, 24)).astype(np.float32)
    actions, chosen = GPIChooser(model, candidates, reward_z).act_and_choose(states)
    values = np.stack([model.q_values(states, model.act(states, z), z, reward_z).min(0) for z in candidates], 1)
    np.testing.assert_array_equal(chosen, values.argmax(1))
    expected = np.stack([model.act(s, candidates[c]) for s, c in zip(states, chosen)])
    np.testing.assert_allclose(actions, expected, rtol=1e-5, atol=1e-6)
    single, _ = GPIChooser(model, candidates, reward_z).act_and_choose(states[0])
    np.testing.assert_allclose(single, actions[0], rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="at least one candidate"):
        GPIChooser(model, candidates[:0], reward_z)


def test_a_lone_candidate_is_its_own_policy():
    model = tiny_model()
    states = np.random.default_rng(2).normal(size=(1, 24)).astype(np.float32)
    policy, names = gpi_policy(model, states)
    assert isinstance(policy, GPIPolicy) and names == ["closed form", "window 0"]
    probe = np.random.default_rng(3).normal(size=(4, 24)).astype(np.float32)
    # both candidates are functions of the one state, and the chosen action is one of theirs
    options = np.stack([model.act(probe, z) for z in policy.chooser.candidates], 1)
    got = policy.act(probe)
    assert all(np.isclose(options[i], got[i], atol=1e-6).all(-1).any() for i in range(4))
    assert policy.rollout(episodes=2, steps=4).returns.shape == (2,)
