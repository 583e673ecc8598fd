"""Roll a policy out in several seeded episodes at once and score it with a task's ground-truth reward.

The episodes run in lockstep so that one batched policy call serves all of them: at 64-256 wide nets a
policy call costs about as much as a physics step, so batching halves evaluation time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..envs import make

Policy = Callable[[np.ndarray], np.ndarray]  # batch of states (n, state_dim) -> actions (n, action_dim)


@dataclass
class Rollouts:
    returns: np.ndarray  # (episodes,)
    states: np.ndarray = field(repr=False)  # (episodes, steps + 1, state_dim)
    physics: np.ndarray = field(repr=False)  # (episodes, steps + 1, physics_dim)

    @property
    def mean(self) -> float:
        return float(self.returns.mean())

    @property
    def std(self) -> float:
        return float(self.returns.std())


def rollout(
    domain: str,
    policy: Policy,
    *,
    task: str | None = None,
    episodes: int = 10,
    seed: int = 0,
    steps: int | None = None,
) -> Rollouts:
    """Returns of ``policy`` over ``episodes`` episodes of ``task`` (seeds ``seed, seed+1, ...``)."""
    envs = [make(domain, task=task, seed=seed + i) for i in range(episodes)]
    horizon = steps or envs[0].spec.episode_length
    state = np.stack([e.reset() for e in envs])
    states = [state]
    physics = [np.stack([e.physics_state() for e in envs])]
    returns = np.zeros(episodes)
    for _ in range(horizon):
        actions = np.asarray(policy(state), dtype=np.float64)
        results = [e.step(a) for e, a in zip(envs, actions)]
        state = np.stack([r.state for r in results])
        returns += [r.reward for r in results]
        states.append(state)
        physics.append(np.stack([e.physics_state() for e in envs]))
    return Rollouts(returns, np.stack(states, 1), np.stack(physics, 1))
