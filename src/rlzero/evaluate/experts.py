"""Expert reference clips for the ground-truth benchmark, cut from a dataset.

For a task, the clip is the window of ``length`` steps (32 by default) with the highest mean true reward
in a dataset. That dataset is best the replay of an agent trained online on the task's reward
(``rlzero collect --explorer task:<task>``), an expert that shares nothing with the methods compared; it
can also be the reward-free data itself, among episodes that RLZero's retrieval index does not hold (and
any others the caller excludes, such as a baseline's training episodes), so that retrieval cannot simply
find the clip itself. Its frames are rendered from the window's stored physics states, exactly like the
dataset's.

Windows start after the reset transient (``skip`` steps, 100 by default): DMC drops the body from a
random pose above the floor, and while it falls its torso is high and upright enough to score as
standing, a state no policy returns to. On walker's RND data this matters: counting the transient, the
best stand window is the fall itself (mean reward ~0.7-0.8); from step 50 on, the best window of 60
sampled episodes scores 0.35 (RND rarely gets up).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ..data import Dataset
from ..data.render import render_physics
from ..envs import get_domain, make
from .rollout import rollout


@dataclass
class ExpertClip:
    domain: str
    task: str
    episode: int
    start: int
    mean_reward: float
    candidates: int
    physics: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)

    @property
    def length(self) -> int:
        return len(self.physics)

    def frames(self) -> np.ndarray:
        """The clip's 64x64 frames, rendered from its physics states."""
        return render_physics(self.domain, self.physics)

    def summary(self) -> dict:
        return {"domain": self.domain, "task": self.task, "episode": self.episode, "start": self.start,
                "length": self.length, "mean_reward": self.mean_reward, "candidate_episodes": self.candidates}

    @classmethod
    def from_summary(cls, ds: Dataset, summary: dict) -> ExpertClip:
        """The clip a :meth:`summary` describes, read back from ``ds`` (no relabelling)."""
        if summary["domain"] != ds.domain:
            raise ValueError(f"a {summary['domain']} clip cannot come from {ds.root}, a {ds.domain} dataset")
        a = summary["episode"] * ds.manifest.episode_length + summary["start"]
        b = a + summary["length"]
        return cls(ds.domain, summary["task"], summary["episode"], summary["start"], summary["mean_reward"],
                   summary["candidate_episodes"], ds.read("physics", a, b), ds.read("state", a, b))


def episodes_in(source: Dataset, subset: Dataset) -> list[int]:
    """Episodes of ``source`` that ``subset`` holds a copy of (a published index copies episodes verbatim,
    so their checksums identify them)."""
    held = set(subset.manifest.checksums)
    return [e for e, crc in enumerate(source.manifest.checksums) if crc in held]


def candidate_episodes(ds: Dataset, exclude: set[int], pool: int) -> list[int]:
    """``pool`` episodes spread evenly over the collection (early and late exploration alike), none excluded."""
    eligible = [e for e in range(ds.num_episodes) if e not in exclude]
    if not eligible:
        raise ValueError(f"every episode of {ds.root} is excluded; no held-out episode can provide a clip")
    if pool >= len(eligible):
        return eligible
    return [eligible[i] for i in np.linspace(0, len(eligible) - 1, pool).round().astype(int)]


def best_window(rewards: np.ndarray, length: int) -> tuple[int, int, float]:
    """(row, start, mean) of the ``length``-step window with the highest mean, over rows of (episodes, steps)."""
    rewards = np.asarray(rewards, np.float64)
    if rewards.ndim != 2 or not 1 <= length <= rewards.shape[1]:
        raise ValueError(f"need (episodes, steps) rewards with steps >= {length}, got {rewards.shape}")
    csum = np.concatenate([np.zeros((len(rewards), 1)), np.cumsum(rewards, 1)], 1)
    means = (csum[:, length:] - csum[:, :-length]) / length
    row, start = np.unravel_index(int(np.argmax(means)), means.shape)
    return int(row), int(start), float(means[row, start])


def find_expert_clip(ds: Dataset, task: str, exclude: set[int] | list[int], *, length: int = 32,
                     pool: int = 100, skip: int = 100) -> ExpertClip:
    """The best ``length``-step window of ``task`` starting at step ``skip`` or later in ``pool`` held-out
    episodes of ``ds``, relabelled from physics (``pool`` bounds the cost: relabelling runs at a few
    thousand steps per second)."""
    env = make(ds.domain)
    if task not in env.spec.tasks:
        raise ValueError(f"unknown task {task!r} for {ds.domain}; known: {', '.join(env.spec.tasks)}")
    L = ds.manifest.episode_length
    if not 0 <= skip <= L - length:
        raise ValueError(f"skip must lie in [0, {L - length}] for {length}-step windows of {L}-step episodes, "
                         f"got {skip}")
    episodes = candidate_episodes(ds, set(exclude), pool)
    rewards = np.stack([env.reward(task, ds.read("physics", e * L + skip, (e + 1) * L)) for e in episodes])
    row, start, mean = best_window(rewards, length)
    start += skip
    return ExpertClip.from_summary(ds, {"domain": ds.domain, "task": task, "episode": episodes[row], "start": start,
                                        "length": length, "mean_reward": mean, "candidate_episodes": len(episodes)})


def replay_clip(ds: Dataset, task: str, episode: int, *, start: int = 300, length: int = 64) -> ExpertClip:
    """A fixed window of a task agent's replay (not the best one: a clip such as a user would film of an
    agent at work), relabelled from physics for its mean reward."""
    L = ds.manifest.episode_length
    if not 0 <= episode < ds.num_episodes or not 0 <= start <= L - length:
        raise ValueError(f"{ds.root} has episodes 0-{ds.num_episodes - 1} of {L} steps; no {length}-step window "
                         f"at step {start} of episode {episode}")
    a = episode * L + start
    mean = float(make(ds.domain).reward(task, ds.read("physics", a, a + length)).mean())
    return ExpertClip.from_summary(ds, {"domain": ds.domain, "task": task, "episode": episode, "start": start,
                                        "length": length, "mean_reward": mean, "candidate_episodes": 1})


def find_expert_episode(ds: Dataset, task: str, *, pool: int = 100) -> tuple[int, np.ndarray, float]:
    """(episode, its states, its return) of the highest-return episode of ``task`` among ``pool`` episodes of
    ``ds``, relabelled from physics. The return sums the rewards of the episode's stored transitions (one
    fewer than its steps: the last state has no successor in the episode)."""
    env = make(ds.domain)
    if task not in env.spec.tasks:
        raise ValueError(f"unknown task {task!r} for {ds.domain}; known: {', '.join(env.spec.tasks)}")
    L = ds.manifest.episode_length
    episodes = candidate_episodes(ds, set(), pool)
    returns = [float(env.reward(task, ds.read("physics", e * L + 1, (e + 1) * L)).sum()) for e in episodes]
    best = episodes[int(np.argmax(returns))]
    return best, ds.read("state", best * L, (best + 1) * L), max(returns)


def policy_clip(domain: str, policy, task: str, *, seed: int, length: int = 64, skip: int = 100,
                label: str = "policy") -> ExpertClip:
    """The best ``length``-step window of ``task`` (from step ``skip`` on) in one seeded episode of
    ``policy`` (a batch policy, e.g. pi_z of reward inference): an expert clip where no task agent's replay
    is at hand. ``episode`` records the seed."""
    runs = rollout(domain, policy, task=task, episodes=1, seed=seed)
    rewards = make(domain).reward(task, runs.physics[0, 1:])
    _, start, mean = best_window(rewards[None, skip:], length)
    start += skip + 1  # rewards[i] scores the state after step i
    return ExpertClip(domain, f"{task} ({label})", seed, start, mean, 1, runs.physics[0, start : start + length],
                      runs.states[0, start : start + length])


def policy_clips(domain: str, policy, task: str, reference: float, *, count: int, seed: int, min_share: float,
                 skipped: list[dict] | None = None, label: str = "policy") -> Iterator[ExpertClip]:
    """``count`` clips of ``policy`` doing ``task``, the i-th from the episode of seed ``seed + 100 i``: an
    episode whose best window earns less a step than ``min_share`` of ``reference`` (the policy's return)
    never did the task, is noted in ``skipped`` and replaced by the next seed. Raises after 3 ``count``
    episodes without enough clips."""
    floor = min_share * reference / get_domain(domain).spec.episode_length
    found = 0
    for i in range(3 * count):
        clip = policy_clip(domain, policy, task, seed=seed + 100 * i, label=label)
        if clip.mean_reward < floor:
            if skipped is not None:
                skipped.append({"clip_seed": clip.episode, "clip_mean_reward": clip.mean_reward})
            continue
        yield clip
        found += 1
        if found == count:
            return
    raise RuntimeError(f"{domain} {task}: only {found} of {3 * count} episodes had a window of mean reward "
                       f"{floor:.3f}")
