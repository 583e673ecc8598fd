"""Imitation settings that the command line reads for its defaults, kept apart from torch so ``rlzero --help``
answers at once."""

from __future__ import annotations

from dataclasses import dataclass


RETRIEVALS = ("sum", "balanced")


@dataclass(frozen=True)
class RepertoireConfig:
    """How a repertoire (:mod:`rlzero.imitate.repertoire`) proposes z's and observes them."""

    rewards: int = 768  # random linear state rewards; every second one on 1-3 state dimensions
    windows: int = 256  # matching z's of grounding windows
    window: int = 32  # grounding rows per window (64 steps at the sets' stride of 2)
    episodes: int = 2  # rollouts per z, from different resets
    horizon: int = 300
    skip: int = 100  # the transient from a reset, left out of the description
    batch: int = 64  # episodes in lockstep
    seed: int = 700_000  # resets and proposals: apart from every evaluation's seeds
    #: how a clip's description is compared with the rows': "sum" of every squared term, or "balanced", the
    #: sustained motion's terms weighed as much as all the others together
    retrieval: str = "sum"
    #: also reward inference on every pair of state dimensions, each up or down: 4 C(D, 2) more z's (walker 1104)
    pairs: bool = False

    def __post_init__(self) -> None:
        if self.retrieval not in RETRIEVALS:
            raise ValueError(f"retrieval must be one of {', '.join(RETRIEVALS)}, got {self.retrieval!r}")
        if self.horizon <= self.skip:
            raise ValueError(f"horizon ({self.horizon}) must exceed skip ({self.skip})")
        if min(self.rewards, self.windows) < 0 or min(self.episodes, self.window, self.batch) < 1:
            raise ValueError("rewards and windows must be >= 0; episodes, window and batch >= 1")
