"""Imitation by retrieval: the z of a behaviour the model was *seen* to perform that looks most like the clip.

Every other method finds z through the model's own predictions (B for the closed form and the kernel, F for
matching), and on walk clips those predictions are where the loss is. On 12 walker and cheetah walk clips,
the reward-inference policy's rollouts lay nearer the clip than the matching and closed-form policies' did, in
state statistics and in mean B alike (session 32, docs/results.md): the objective ranks behaviours right, and
F's optimisation of z misses the behaviour it ranks best. So the repertoire replaces prediction with
observation, once per model and offline:

1. propose z's without any task reward: reward inference on random linear rewards of the normalised state
   (dense, and on 1-3 of its dimensions), distribution matching of windows of the grounding rollouts, the
   z's those rollouts were made with, and optionally reward inference on every pair of state dimensions,
   each up or down (``pairs``: random rewards rarely weigh the two entries a gait needs, and the walker's
   tables held 3-4 upright rows faster than 0.8 m/s among 1824);
2. roll each out from seeded resets and keep the statistics of the states it visits after a transient
   (per-dimension mean and spread, in the grounding set's normalised units).

A request describes its clip's projected states the same way and takes the z of the nearest description: a
table look-up, with no simulation and no gradient at request time.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.model import z_from_weighted_b
from ..envs import make
from ..evaluate.rollout import rollout
from ..files import TABLE_KEYS, read_table_folder, save_table_folder
from ..project.grounding import Rollouts
from .configs import RepertoireConfig

FORMAT, VERSION = "rlzero.repertoire", 1
TABLE_FILE, META_FILE = "repertoire.safetensors", "repertoire.json"
#: how each row's z was proposed
FAMILIES = ("dense reward", "sparse reward", "matching of a grounding window", "grounding rollout z", "pair reward")


class RepertoireError(RuntimeError):
    """A repertoire that is missing, damaged, of another domain or of another model."""


def describe(states: np.ndarray, mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """A stretch of behaviour as one vector: per-dimension mean and spread of its normalised states."""
    x = (np.asarray(states, np.float64).reshape(-1, len(mean)) - mean) / std
    if len(x) < 2:
        raise ValueError(f"describing a behaviour needs at least 2 states, got {len(x)}")
    return np.concatenate([x.mean(0), x.std(0)]).astype(np.float32)


@dataclass
class Repertoire:
    """Proposed z's and what each did: ``stats[i]`` describes the states pi_{z[i]} visited."""

    domain: str
    z: np.ndarray  # (N, z_dim) float32
    stats: np.ndarray  # (N, 2 state_dim) float32
    family: np.ndarray  # (N,) int: index into FAMILIES
    mean: np.ndarray  # (state_dim,) the normaliser: the grounding set's mean and std
    std: np.ndarray
    meta: dict

    def __len__(self) -> int:
        return len(self.z)

    def nearest(self, states: np.ndarray, k: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Rows of the ``k`` behaviours described most like ``states``, and their squared distances. A table
        built with ``retrieval="balanced"`` weighs the sustained motion (:func:`motion_dims`' means) as much as
        everything else together, so a clip's speed is not outvoted by its posture (the cheetah's walk, session 35)."""
        states = np.asarray(states, np.float32)
        if states.ndim != 2 or states.shape[1] != len(self.mean):
            raise ValueError(f"{self.domain} states have {len(self.mean)} dimensions, got shape {states.shape}")
        d2 = np.square(self.stats - describe(states, self.mean, self.std))
        if self.meta.get("config", {}).get("retrieval", "sum") == "balanced":
            motion = np.zeros(d2.shape[1], bool)
            motion[motion_dims(self.domain)] = True
            d = d2[:, motion].mean(1) + d2[:, ~motion].mean(1)
        else:
            d = d2.sum(1)
        rows = np.argsort(d, kind="stable")[:k]
        return rows, d[rows]

    def save(self, folder: str | Path) -> Path:
        return save_table_folder(folder, META_FILE, TABLE_FILE, {
            "z": self.z.astype(np.float32), "stats": self.stats.astype(np.float16),
            "family": self.family.astype(np.int8), "mean": self.mean.astype(np.float32),
            "std": self.std.astype(np.float32)},
            {"format": FORMAT, "version": VERSION, "domain": self.domain, "rows": len(self), "families": list(FAMILIES),
             **self.meta})

    @classmethod
    def load(cls, folder: str | Path, expected_domain: str | None = None,
             model_sha256: str | None = None) -> Repertoire:
        """Open a saved repertoire; its table must match the checksum its json records and, where
        ``model_sha256`` is given, it must have been made with that model's weights."""
        meta, t = read_table_folder(folder, META_FILE, TABLE_FILE, fmt=FORMAT, version=VERSION, what="repertoire",
                                    hint="make one with `rlzero repertoire --domain DOMAIN --publish`",
                                    error=RepertoireError, expected_domain=expected_domain)
        if model_sha256 is not None and meta.get("model_sha256") != model_sha256:
            raise RepertoireError(f"{Path(folder) / META_FILE}: made with another FB model than the one loaded; remake "
                                  f"it with `rlzero repertoire --domain {meta.get('domain')} --publish`")
        rest = {k: v for k, v in meta.items() if k not in (*TABLE_KEYS, "families")}
        return cls(str(meta["domain"]), t["z"], t["stats"].astype(np.float32), t["family"].astype(np.int64),
                   t["mean"], t["std"], rest)


@lru_cache(maxsize=None)
def motion_dims(domain: str) -> np.ndarray:
    """The state dimensions of the observation entries named for a velocity: their means over a stretch of
    behaviour are the motion it sustains (walking forward, backing up, spinning), the rest being posture."""
    entries = make(domain).observation_entries()
    return np.concatenate([np.arange(s.start, s.stop) for name, s in entries.items() if "velocity" in name])


def coverage_rows(table: Repertoire, covered: np.ndarray, dims: np.ndarray, count: int) -> list[int]:
    """Rows picked one by one, each the behaviour described farthest (over the means of ``dims``) from
    ``covered`` (descriptions of what data already holds) and from the rows picked before it."""
    if count > len(table):
        raise ValueError(f"the {table.domain} repertoire has {len(table)} rows; {count} asked")
    stats = table.stats[:, dims].astype(np.float64)
    held = np.asarray(covered, np.float64)[:, dims]
    gap = np.min(((stats[:, None] - held[None]) ** 2).sum(-1), axis=1)
    rows: list[int] = []
    for _ in range(count):
        row = int(np.argmax(gap))
        rows.append(row)
        gap = np.minimum(gap, ((stats - stats[row]) ** 2).sum(-1))
    return rows


def coverage_episodes(model: FBModel, table: Repertoire, base: Rollouts, count: int, seed: int) -> Rollouts:
    """One episode from a seeded reset of each of the ``count`` sustained motions of ``table`` that ``base``
    covers least (:func:`coverage_rows`; ``base`` described by the last 200 steps of each of its z's stretches).

    The state encoder learns to read speed only from fast motion it has seen, and rollouts of random and goal
    z's rarely run (its speed read on cheetah run clips 0.5 of 4.6 m/s, docs/results.md); the repertoire's
    runners, backers and spinners are the motion a video brings that those rollouts lack."""
    covered = np.stack([describe(base.states[base.segment == s][-200:], table.mean, table.std)
                        for s in np.unique(base.segment)])
    rows = coverage_rows(table, covered, motion_dims(table.domain), count)
    z = table.z[rows]
    runs = rollout(table.domain, lambda s: model.act(s, z), episodes=count, seed=seed)
    length = runs.states.shape[1] - 1  # the state after the last action has no physics row
    return Rollouts(table.domain, runs.states[:, :length].reshape(count * length, -1).astype(np.float32),
                    runs.physics[:, :length].reshape(count * length, -1),
                    np.repeat(np.arange(count, dtype=np.int32), length),
                    np.tile(np.arange(length, dtype=np.int32), count),
                    np.repeat(np.arange(count, dtype=np.int32), length), z.astype(np.float32))


def pair_weights(dim: int) -> np.ndarray:
    """(4 C(dim, 2), dim): every pair of state dimensions, each weighted +1 or -1, the rest 0."""
    rows = []
    for pair in itertools.combinations(range(dim), 2):
        for signs in itertools.product((1.0, -1.0), repeat=2):
            w = np.zeros(dim, np.float32)
            w[list(pair)] = signs
            rows.append(w)
    return np.stack(rows) if rows else np.zeros((0, dim), np.float32)


def linear_reward_z(model: FBModel, sample: np.ndarray, mean: np.ndarray, std: np.ndarray,
                    weights: np.ndarray) -> np.ndarray:
    """Reward inference on each row of ``weights`` as a linear reward of the normalised ``sample`` states."""
    x = torch.from_numpy(((sample - mean) / std).astype(np.float32))
    b = torch.from_numpy(model.backward(sample.astype(np.float32)))
    zs = [z_from_weighted_b(b, x @ torch.from_numpy(np.asarray(w, np.float32))).numpy() for w in weights]
    return np.stack(zs).astype(np.float32).reshape(-1, model.cfg.z_dim)


def propose(model: FBModel, sample: np.ndarray, windows: list[np.ndarray], cfg: RepertoireConfig,
            match: Callable[[np.ndarray], np.ndarray], mean: np.ndarray, std: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Reward-free z's: random linear rewards of the normalised ``sample`` states (rho), then ``match`` of
    each window. Returns (z, family)."""
    rng = np.random.default_rng(cfg.seed)
    weights = []
    for i in range(cfg.rewards):
        w = rng.standard_normal(sample.shape[1])
        if i % 2:  # a sparse reward: a few dimensions of the state, each up or down
            w *= np.isin(np.arange(len(w)), rng.choice(len(w), rng.integers(1, 4), replace=False))
        weights.append(w)
    zs = [linear_reward_z(model, sample, mean, std, np.array(weights))] if weights else []
    zs += [np.asarray(match(w), np.float32).reshape(1, -1) for w in windows]
    family = [i % 2 for i in range(cfg.rewards)] + [2] * len(windows)
    z = np.concatenate(zs) if zs else np.zeros((0, model.cfg.z_dim), np.float32)
    return z.reshape(-1, model.cfg.z_dim), np.array(family, np.int64)


def observe(model: FBModel, z: np.ndarray, cfg: RepertoireConfig, mean: np.ndarray, std: np.ndarray,
            progress: Callable[[int, int], None] | None = None) -> np.ndarray:
    """(N, 2 state_dim): each z rolled out ``cfg.episodes`` times from seeded resets, its visited states after
    ``cfg.skip`` steps described together."""
    runs = np.repeat(np.arange(len(z)), cfg.episodes)
    visited: list[list[np.ndarray]] = [[] for _ in z]
    for first in range(0, len(runs), cfg.batch):
        rows = runs[first : first + cfg.batch]
        zb = z[rows]
        out = rollout(model.domain, lambda s, zb=zb: model.act(s, zb), episodes=len(rows), seed=cfg.seed + first,
                      steps=cfg.horizon)
        for row, states in zip(rows, out.states[:, cfg.skip + 1 :]):
            visited[row].append(states)
        if progress is not None:
            progress(min(first + cfg.batch, len(runs)), len(runs))
    return np.stack([describe(np.concatenate(v), mean, std) for v in visited])


def build_repertoire(model: FBModel, grounding_states: np.ndarray, grounding_episode: np.ndarray,
                     grounding_z: np.ndarray, sample: np.ndarray, match: Callable[[np.ndarray], np.ndarray],
                     cfg: RepertoireConfig = RepertoireConfig(), model_sha256: str = "",
                     progress: Callable[[int, int], None] | None = None) -> Repertoire:
    """Propose z's (random rewards over ``sample``, ``match`` of grounding windows, the grounding's own z's and,
    with ``cfg.pairs``, every pair of state dimensions as a reward), observe what each does, and keep both."""
    states = np.asarray(grounding_states, np.float32)
    mean, std = states.mean(0), states.std(0) + 1e-6
    rng = np.random.default_rng(cfg.seed + 1)
    episodes = [np.flatnonzero(grounding_episode == e) for e in np.unique(grounding_episode)]
    episodes = [rows for rows in episodes if len(rows) >= cfg.window]
    if cfg.windows and not episodes:
        raise ValueError(f"no grounding episode holds a window of {cfg.window} rows")
    windows = []
    for _ in range(cfg.windows):
        rows = episodes[rng.integers(len(episodes))]
        start = rng.integers(len(rows) - cfg.window + 1)
        windows.append(states[rows[start : start + cfg.window]])
    z, family = propose(model, np.asarray(sample, np.float32), windows, cfg, match, mean, std)
    z = np.concatenate([z, np.asarray(grounding_z, np.float32).reshape(-1, model.cfg.z_dim)])
    family = np.concatenate([family, np.full(len(grounding_z), 3)])
    if cfg.pairs:  # last, so a table with them begins with the rows (and rollout seeds) of one without
        pairs = linear_reward_z(model, np.asarray(sample, np.float32), mean, std, pair_weights(states.shape[1]))
        z = np.concatenate([z, pairs])
        family = np.concatenate([family, np.full(len(pairs), FAMILIES.index("pair reward"))])
    stats = observe(model, z, cfg, mean, std, progress)
    meta = {"config": asdict(cfg), "model_sha256": model_sha256,
            "source": "rollouts of the FB model from seeded resets; no task reward"}
    return Repertoire(model.domain, z, stats, family, mean, std, meta)
