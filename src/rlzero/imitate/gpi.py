"""Generalised policy improvement over a few z's, each judged by the FB model's own value of the clip.

Every imitation method bets on one z, and which bet pays differs by clip: the closed form settles the walker,
the kernel the stickman's stand, a window of the clip a gait. FB gives, for any policy pi_z and any reward
r = B . w, the value Q(s, a) = F(s, a, z) . w without a rollout. So with w = E_clip[B] (the closed form's
reward, "be where the clip's states are"), a set of candidate policies can be compared at every state, and
acting with the best of them (Barreto et al.'s GPI) is, where F is right, at least as good as each
candidate on that reward. The value is the smaller of F's heads, the pessimism FB training uses.

Candidates: the closed form, the kernel z (where the projector has a comparison space), the closed forms
of ``WINDOWS`` windows spread over the clip (:func:`rlzero.imitate.tracking.tracking_schedule`) and the
goal z's of the ``GOALS`` most often projected states. Acting costs one actor and one F pass for all
candidates together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bfm import FBModel
from .tracking import tracking_schedule

WINDOWS = 8
GOALS = 4


def gpi_candidates(model: FBModel, states: np.ndarray, indices: np.ndarray | None = None,
                   extra: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """Named candidate z's for ``states`` (a projected clip, in order); ``indices`` (the dataset rows the
    states were projected onto) pick the goal states, ``extra`` adds z's another method inferred."""
    states = np.asarray(states, dtype=np.float32)
    candidates = {"closed form": model.imitation_inference(states)}
    candidates.update(extra or {})
    schedule = tracking_schedule(model, states)
    for j in np.unique(np.linspace(0, len(states) - 1, WINDOWS).round().astype(int)):
        candidates[f"window {j}"] = schedule[j]
    if indices is not None:
        rows, first, counts = np.unique(indices, return_index=True, return_counts=True)
        for k in np.argsort(-counts, kind="stable")[:GOALS]:
            candidates[f"goal z (state {int(rows[k])})"] = model.goal_inference(states[first[k]])
    return candidates


@dataclass
class GPIChooser:
    """Per state, the candidate whose action has the highest pessimistic value for reward B . ``reward_z``."""

    model: FBModel
    candidates: np.ndarray  # (K, z_dim)
    reward_z: np.ndarray  # (z_dim,)

    def __post_init__(self) -> None:
        if len(self.candidates) == 0:
            raise ValueError("GPI needs at least one candidate z")

    def act_and_choose(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Actions (n, action_dim) for ``state`` (n, obs_dim) or (obs_dim,), and which candidate gave each."""
        s = np.atleast_2d(np.asarray(state, dtype=np.float32))
        n, k = len(s), len(self.candidates)
        states = np.repeat(s, k, axis=0)
        zs = np.tile(self.candidates, (n, 1))
        actions = self.model.act(states, zs)
        values = self.model.q_values(states, actions, zs, self.reward_z).min(0).reshape(n, k)
        best = values.argmax(1)
        chosen = actions.reshape(n, k, -1)[np.arange(n), best]
        return (chosen[0] if np.ndim(state) == 1 else chosen), best
