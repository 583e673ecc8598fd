"""z from projected states by each imitation method, and the policy pi_z it selects."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..bfm import FBModel
from ..evaluate.rollout import Rollouts, rollout
from . import DEFAULT_METHOD, METHODS
from .kernel import kernel_z
from .matching import MatchingConfig, MatchingSample
from .profile import ProfileSample
from .tracking import WINDOW, Phases, tracking_schedule


def infer_z(model: FBModel, states: np.ndarray, method: str = DEFAULT_METHOD,
            dataset_states: np.ndarray | None = None,
            embed: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """z that imitates ``states``; the discriminator, the kernel, matching and the profile need samples of the
    dataset's states as rho, the kernel also the projector's comparison space ``embed``."""
    if method == "closed_form":
        return model.imitation_inference(states)
    if method == "kernel":
        if dataset_states is None or embed is None:
            raise ValueError("the kernel method needs dataset_states (samples of rho) and embed (the projector's "
                             "comparison space)")
        return kernel_z(model, states, dataset_states, embed)
    if method == "profile":
        if dataset_states is None:
            raise ValueError("the profile method needs dataset_states (samples of rho)")
        return ProfileSample.of(model, dataset_states).z(states)
    if method == "matching":
        if dataset_states is None:
            raise ValueError("the matching method needs dataset_states (samples of rho)")
        cfg = MatchingConfig.measured(model.domain)
        return MatchingSample.of(model, dataset_states, cfg).z(model, states, cfg)
    if method == "discriminator":
        if dataset_states is None:
            raise ValueError("the discriminator method needs dataset_states (samples of rho)")
        from ..bfm.discriminator import discriminator_imitation_inference

        return discriminator_imitation_inference(model, states, dataset_states)
    if method == "tracking":
        raise ValueError("the tracking method gives a schedule of z's, not one z; use tracking_policy(model, "
                         "states, dataset_states) or RLZero.from_video(..., method='tracking')")
    if method == "search":
        raise ValueError("the search method picks among candidates a projection suggests; use "
                         "rlzero.pipeline.RLZero.from_video(..., method='search') or rlzero.imitate.search.search_z")
    raise ValueError(f"unknown imitation method {method!r}; choose one of: {', '.join(METHODS)}")


@dataclass
class Policy:
    """pi_z of one FB model: closed-loop, deterministic (the actor's mean)."""

    model: FBModel
    z: np.ndarray

    @property
    def domain(self) -> str:
        return self.model.domain

    def act(self, state: np.ndarray) -> np.ndarray:
        return self.model.act(state, self.z)

    def rollout(self, *, task: str | None = None, episodes: int = 1, seed: int = 0,
                steps: int | None = None) -> Rollouts:
        """Episodes of this policy; returns are those of ``task`` (the domain's first task by default)."""
        if episodes < 1:
            raise ValueError(f"episodes must be at least 1, got {episodes}")
        return rollout(self.domain, self.act, task=task, episodes=episodes, seed=seed, steps=steps)


@dataclass
class TrackingPolicy(Policy):
    """pi_{z(s)}: the z of the clip phase nearest the body's state (:mod:`rlzero.imitate.tracking`).

    ``z`` is the closed form of the whole clip, kept for what reports one z; acting uses ``schedule``.
    """

    schedule: np.ndarray | None = None  # (T, z_dim)
    phases: Phases | None = None

    def act(self, state: np.ndarray) -> np.ndarray:
        return self.model.act(state, self.schedule[self.phases(state)])


def tracking_policy(model: FBModel, states: np.ndarray, dataset_states: np.ndarray,
                    window: int = WINDOW) -> TrackingPolicy:
    """A policy that follows ``states`` (a projected clip, in order) phase by phase."""
    return TrackingPolicy(model, model.imitation_inference(states), tracking_schedule(model, states, window),
                          Phases.fit(states, dataset_states))
