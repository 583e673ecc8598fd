"""Selecting z by a short simulated look: which candidate's behaviour matches the projected states?

FB's closed form and the discriminator each give one z, and a z for one pose is a lottery: with an earlier
state encoder, z = mean B of the walker demo's wide stance dropped the walker into a split, as did goal z's
of the stance's neighbours, while the z under which a grounding rollout held that stance kept it from some
starts but not others. So several candidates are proposed (the closed form, the z's of the rollout
stretches the projection landed in, goal z's of the most often projected states;
:meth:`rlzero.pipeline.RLZero.imitate`) and each is rolled out in the simulator for ``horizon`` steps from
seeded resets, with no reward and no training. A candidate's
score is the symmetric Chamfer distance, in the projection's scaled state space, between its states
(after the first ``skip`` steps) and the projected states: the rollout must stay near the clip's states
and visit all of them, so one pose of a walk does not win. The lowest score is kept.

It costs ``candidates x seeds x horizon`` simulated steps, batched: about 7 x 4 x 200 on walker, 5.5 s on
idle cores and 7 s on busy ones (benchmarks/results/request_latency.md), against 0.2 s for the closed form.
What it earns is in :mod:`rlzero.imitate`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from ..bfm import FBModel
from ..evaluate.rollout import rollout


@dataclass(frozen=True)
class SearchConfig:
    horizon: int = 200
    skip: int = 50
    seeds: int = 4
    seed: int = 12_345  # resets of the look-ahead: not the evaluation's seeds


@dataclass
class SearchResult:
    name: str
    z: np.ndarray
    scores: dict[str, float] = field(default_factory=dict)


def chamfer(a: torch.Tensor, b: torch.Tensor) -> float:
    """Mean squared distance from each row of ``a`` to its nearest row of ``b``, and back, summed."""
    d = torch.cdist(a, b).square()
    return float(d.min(1).values.mean() + d.min(0).values.mean())


def search_z(model: FBModel, candidates: dict[str, np.ndarray], target: np.ndarray,
             embed: Callable[[np.ndarray], np.ndarray], cfg: SearchConfig = SearchConfig()) -> SearchResult:
    """The candidate z whose simulated rollouts best match ``target`` states, compared through ``embed``."""
    if not candidates:
        raise ValueError("search_z needs at least one candidate z")
    if cfg.horizon <= cfg.skip:
        raise ValueError(f"horizon ({cfg.horizon}) must exceed skip ({cfg.skip})")
    names = list(candidates)
    zs = np.repeat(np.stack([candidates[n] for n in names]).astype(np.float32), cfg.seeds, 0)
    runs = rollout(model.domain, lambda s: model.act(s, zs), episodes=len(zs), seed=cfg.seed, steps=cfg.horizon)
    goal = torch.from_numpy(embed(target))
    flat = embed(runs.states[:, cfg.skip + 1 :].reshape(-1, runs.states.shape[-1]))
    visited = torch.from_numpy(flat).view(len(zs), -1, goal.shape[1])
    per_run = np.array([chamfer(visited[i], goal) for i in range(len(zs))]).reshape(len(names), cfg.seeds)
    scores = dict(zip(names, per_run.mean(1).tolist()))
    best = min(scores, key=scores.get)
    return SearchResult(best, candidates[best], scores)
