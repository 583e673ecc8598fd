"""The *imitate* step: a z from projected states, and the policy pi_z it selects.

RLZero's closed form matches the state distribution of the projected states: z = normalise(mean B(s)).
The Theorem 1 variant learns nu = log(rho_E / rho) with a small classifier and uses z = E_rho[nu B].

The discriminator is the default. With the committed walker model and a task agent's clip, it earns 877 / 359 /
120 on stand / walk / run against the closed form's 472 / 30 / 98 (benchmarks/results/ground_truth.md). Imitating
the models' own rollouts (imitation.md), it is as good or better on 10 of 14 tasks; it loses walker flip, stickman
walk and cheetah's two backward tasks, and wins cheetah walk 2.12 to 0.03 of the demonstration. It costs
about 0.7 s of classifier training per request. The paper's closed form stays one argument away:
``method="closed_form"``.

Imagined clips are the exception, and default to the closed form (``IMAGINED_METHOD``). On held-out
walker expert clips (benchmarks/results/imagine_chain_walker.md, 2 episodes x 6 windows), the clip
the video model imagines earns 497 / 238 on stand / walk imitated in closed form, 413 / 99 with the
discriminator, although the discriminator does better on the expert clips themselves (646 / 360 against
500 / 299); on two other expert episodes (imagine_chain_walker_seed900.md) 331 / 181 against 330 / 77.
An imagined clip is a blur of the poses its embedding allows, so its projection is a spread
of near misses: the mean of B averages them, while a classifier trained to separate those 32 states
from the data weights a few of them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bfm import FBModel
from ..evaluate.rollout import Rollouts, rollout

METHODS = ("closed_form", "discriminator", "search")
DEFAULT_METHOD = "discriminator"
IMAGINED_METHOD = "closed_form"


def infer_z(model: FBModel, states: np.ndarray, method: str = DEFAULT_METHOD,
            dataset_states: np.ndarray | None = None) -> np.ndarray:
    """z that imitates ``states``; the discriminator needs samples of the dataset's states as rho."""
    if method == "closed_form":
        return model.imitation_inference(states)
    if method == "discriminator":
        if dataset_states is None:
            raise ValueError("the discriminator method needs dataset_states (samples of rho)")
        from ..bfm.discriminator import discriminator_imitation_inference

        return discriminator_imitation_inference(model, states, dataset_states)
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
        return rollout(self.domain, self.act, task=task, episodes=episodes, seed=seed, steps=steps)
