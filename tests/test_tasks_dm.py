"""The paper's task sets, the seed runner and its table, and the distribution-matching return on a toy case."""

from __future__ import annotations

from collections import Counter
from dataclasses import FrozenInstanceError

import numpy as np
import pytest
import torch

from rlzero.evaluate.distribution_matching import DMReward, distribution_matching_return
from rlzero.evaluate.tasks import PromptTask, VideoTask, prompts, results_table, run_over_seeds, video_tasks

torch.set_num_threads(1)  # tiny nets on a shared 2-core machine (see tests/test_bfm.py)


def test_prompt_tasks_match_the_paper():
    tasks = prompts()
    assert len(tasks) == 25 and len(set(tasks)) == 25
    assert Counter(t.domain for t in tasks) == {"walker": 7, "quadruped": 6, "cheetah": 6, "stickman": 6}
    assert PromptTask("cheetah", "Jump on back legs and backflip") in prompts("cheetah")
    assert [t.prompt for t in prompts("stickman")] == ["Lie down stable", "Lunges", "Praying", "Headstand", "Punch",
                                                       "Plank"]
    with pytest.raises(FrozenInstanceError):
        tasks[0].prompt = "x"
    with pytest.raises(ValueError, match="choose one of"):
        prompts("humanoid")


def test_video_tasks_match_the_paper():
    tasks = video_tasks()
    assert len(tasks) == 17 and Counter(t.domain for t in tasks) == {"stickman": 10, "smpl": 7}
    assert [t.name for t in video_tasks("smpl")] == ["kick", "handstand", "arabesque", "cartwheel", "running",
                                                     "crunches", "plank"]
    assert all(t.video is None for t in tasks)
    with_video = video_tasks("stickman", videos={"warrior_iii": "clips/warrior.mp4"})
    assert {t.name: t.video for t in with_video if t.video} == {"warrior_iii": "clips/warrior.mp4"}
    assert VideoTask("stickman", "warrior_iii", "Warrior III pose", "clips/warrior.mp4") in with_video
    with pytest.raises(ValueError, match="unknown task names"):
        video_tasks("smpl", videos={"warrior_iii": "x.mp4"})


def test_runner_and_table():
    tasks = prompts("quadruped")[:2] + video_tasks("smpl")[:1]
    rows = run_over_seeds(tasks, lambda t, s: {"win": s % 2 == 0, "dm_return": 10.0 * s}, seeds=(0, 1, 2, 3))
    assert len(rows) == 12 and rows[0] == {"domain": "quadruped", "task": "Cartwheel", "seed": 0, "win": True,
                                           "dm_return": 0.0}
    table = results_table(rows).splitlines()
    assert table[0] == "| domain | task | n | win | dm_return |" and len(table) == 2 + 3
    # win: 2 of 4 -> 0.5 ± 0.5; dm_return: 0, 10, 20, 30 -> 15 ± 11.18 (population std)
    assert table[2] == "| quadruped | Cartwheel | 4 | 0.5 ± 0.5 | 15 ± 11 |"
    assert table[4].startswith("| smpl | kick | 4 |")
    plain = run_over_seeds(tasks[:1], lambda t, s: float(s), seeds=(1, 3))
    assert [r["value"] for r in plain] == [1.0, 3.0]
    assert "| quadruped | Cartwheel | 2 | 2 ± 1 |" in results_table(plain)


@pytest.fixture(scope="module")
def toy() -> tuple[DMReward, np.random.Generator]:
    """Dataset uniform on [-3, 3]^2, expert a tight cluster at (1.5, 1.5)."""
    rng = np.random.default_rng(0)
    dataset = rng.uniform(-3, 3, size=(4000, 2))
    expert = rng.normal((1.5, 1.5), 0.3, size=(400, 2))
    return DMReward.fit(expert, dataset, steps=400, seed=0), rng


def test_dm_reward_is_higher_near_the_expert(toy):
    reward, _ = toy
    r = reward(np.array([[1.5, 1.5], [1.3, 1.7], [-2.0, -2.0], [2.5, -2.5]]))
    assert r.shape == (4,) and np.all(r > 0) and np.all(r <= np.exp(reward.max_log_ratio))
    assert min(r[:2]) > 3 * max(r[2:])


def test_dm_return_ranks_a_matching_policy_higher(toy):
    reward, rng = toy
    matching = rng.normal((1.5, 1.5), 0.3, size=(3, 51, 2))  # (episodes, steps + 1, dim) like Rollouts.states
    wandering = rng.uniform(-3, 3, size=(3, 51, 2))
    elsewhere = rng.normal((-2.0, 2.0), 0.3, size=(3, 51, 2))
    scores = [distribution_matching_return(reward, s) for s in (matching, wandering, elsewhere)]
    assert scores[0] > scores[1] > scores[2]
    single = distribution_matching_return(reward, matching[0])
    assert single == pytest.approx(float(reward(matching[0, 1:]).sum()))
    with pytest.raises(ValueError):
        distribution_matching_return(reward, matching[0, :1])
