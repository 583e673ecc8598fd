"""The grounding set: the states a video is projected onto, and the rollouts it is cut from.

The paper projects onto the frames of its reward-free dataset, which needs every frame (or its image
embedding) at request time: 1M frames are 12 GB, and the 10 episodes that fitted in the repository held
nothing like most clips. Here the index holds *states* only (the learned state encoder maps a clip's
frames into state space, :mod:`rlzero.encoders.state_cnn`), so a large set fits in a few MB.

The states are those the domain's FB model reaches: rollouts of pi_z with z switched every
``z_every`` steps, half drawn uniformly on the sqrt(d) sphere and half goal z's B(s) of states of the
model's reward-free training sample (``inference.safetensors``), the two halves FB trains on. No task
reward is used. A video is thereby grounded in states the policy can actually reach, which is what the
imitation step needs; the RND data the model trained on would be the paper's choice, but it is 1M steps
per domain that must be collected again on a fresh machine (~70 min of one core each), while a set of
rollouts takes ~2 min. Its weak point is coverage: few states of fast running (docs/results.md).

One seeded command remakes a set (``rlzero ground --domain walker --seed 0``); the committed copy keeps
every ``stride``-th step in fp16 with the joint positions for rendering the picture.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch
from safetensors.numpy import load_file

from ..bfm import FBModel
from ..data.balance import cluster_balanced_weights
from ..encoders.state_cnn import StateEncoder
from ..encoders.state_cnn_trainer import TrainConfig, held_out_segments, train_state_encoder
from ..encoders.state_cnn_trainer import calibrate as calibrate_encoder
from ..envs import get_domain, make
from ..files import (TABLE_KEYS, WEIGHTS_FILE, atomic_write_text, file_sha256, read_table_folder, save_table_folder,
                     save_tensors)

GROUNDING_FORMAT = "rlzero-grounding"
GROUNDING_VERSION = 1
STATES_FILE = "states.safetensors"
META_FILE = "grounding.json"


class GroundingError(RuntimeError):
    """A grounding set that is missing, damaged, or of another domain."""


@dataclass(frozen=True)
class GroundingConfig:
    """How a set is rolled out: ``episodes`` of 1000 steps, z switched every ``z_every`` steps.
    ``goal_balance`` > 0 draws goal states evenly over that many clusters of the training sample
    (:mod:`rlzero.data.balance`) rather than uniformly over its steps."""

    episodes: int = 200
    z_every: int = 250
    goal_fraction: float = 0.5
    batch: int = 50
    seed: int = 0
    goal_balance: int = 0


@dataclass
class Rollouts:
    """Full-precision rollouts (what the encoder trains on): states, physics and episode ids per step."""

    domain: str
    states: np.ndarray  # (N, state_dim) float32
    physics: np.ndarray  # (N, physics_dim) float64
    episode: np.ndarray  # (N,) int32
    step: np.ndarray  # (N,) int32, position within its episode
    segment: np.ndarray  # (N,) int32, row of ``z`` that was acting at this step
    z: np.ndarray  # (segments, z_dim) float32: the z of each stretch of ``z_every`` steps

    def extended(self, other: Rollouts) -> Rollouts:
        """These rollouts followed by ``other``'s, its episode and segment ids renumbered after these."""
        if other.domain != self.domain:
            raise ValueError(f"cannot join {other.domain} rollouts to {self.domain} ones")
        first_episode, first_segment = int(self.episode.max()) + 1, len(self.z)
        return Rollouts(self.domain, np.concatenate([self.states, other.states]),
                        np.concatenate([self.physics, other.physics]),
                        np.concatenate([self.episode, other.episode + first_episode]),
                        np.concatenate([self.step, other.step]),
                        np.concatenate([self.segment, other.segment + first_segment]),
                        np.concatenate([self.z, other.z]))


@dataclass(frozen=True)
class ExtraEpisodes:
    """Episodes the state encoder trains on besides the set's own rollouts, which they do not join: ``make``
    rolls them out given those rollouts, and ``meta`` says how, so that a resumed build can check it."""

    meta: dict
    make: Callable[[Rollouts], Rollouts]


def roll_out(model: FBModel, cfg: GroundingConfig, goal_states: np.ndarray, progress: bool = False) -> Rollouts:
    """Episodes of pi_z with z switched every ``cfg.z_every`` steps, ``cfg.batch`` episodes in lockstep."""
    domain = model.domain
    rng = np.random.default_rng(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    length = get_domain(domain).spec.episode_length
    goal_b = model.project_z(model.backward(goal_states))
    goal_p = cluster_balanced_weights(goal_states, cfg.goal_balance, cfg.seed) if cfg.goal_balance else None
    out: dict[str, list[np.ndarray]] = {"states": [], "physics": [], "episode": [], "step": [], "segment": []}
    z_table: list[np.ndarray] = []
    for first in range(0, cfg.episodes, cfg.batch):
        n = min(cfg.batch, cfg.episodes - first)
        envs = [make(domain, seed=cfg.seed * 100_003 + first + i) for i in range(n)]
        state = np.stack([e.reset() for e in envs])
        z = np.zeros((n, model.cfg.z_dim), np.float32)
        for t in range(length):
            if t % cfg.z_every == 0:
                goal = rng.random(n) < cfg.goal_fraction
                z = model.sample_z(n, gen)
                n_goal = int(goal.sum())
                pick = rng.integers(len(goal_b), size=n_goal) if goal_p is None else rng.choice(len(goal_b), n_goal,
                                                                                                p=goal_p)
                z[goal] = goal_b[pick]
                segment = np.arange(len(z_table), len(z_table) + n, dtype=np.int32)
                z_table.extend(z)
            out["states"].append(state)
            out["physics"].append(np.stack([e.physics_state() for e in envs]))
            out["episode"].append(np.arange(first, first + n, dtype=np.int32))
            out["step"].append(np.full(n, t, np.int32))
            out["segment"].append(segment)
            actions = model.act(state, z)
            state = np.stack([e.step(a).state for e, a in zip(envs, actions)])
        if progress:
            print(f"grounding {domain}: {first + n}/{cfg.episodes} episodes", flush=True)
    # step-major lists -> episode-major rows: each episode's steps contiguous and in order; episodes by position in
    # their batch, then batch (ids 0, 50, 100, 150, 1, ... for 4 batches of 50), so an id is not its place
    arrays = {k: np.stack(v, 1).reshape(-1, *np.shape(v[0])[1:]) for k, v in out.items()}
    return Rollouts(domain, arrays["states"].astype(np.float32), arrays["physics"], arrays["episode"], arrays["step"],
                    arrays["segment"], np.stack(z_table).astype(np.float32))


def save_rollouts(rollouts: Rollouts, path: Path, record: dict) -> None:
    """The rollouts, then a json beside them with ``record`` (how they were made; ``{"config": ...}`` for a set's)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    save_tensors(path, {"states": rollouts.states, "physics": rollouts.physics, "episode": rollouts.episode,
                        "step": rollouts.step, "segment": rollouts.segment, "z": rollouts.z})
    atomic_write_text(path.with_suffix(".json"), json.dumps({"domain": rollouts.domain, **record}))


def load_rollouts(path: Path) -> tuple[Rollouts, dict]:
    """Saved rollouts and the record of how they were made (the json beside, written last)."""
    t = load_file(str(path))
    meta = json.loads(path.with_suffix(".json").read_text())
    record = {k: v for k, v in meta.items() if k != "domain"}
    return Rollouts(meta["domain"], t["states"], t["physics"], t["episode"], t["step"], t["segment"], t["z"]), record


def qpos_dim(domain: str) -> int:
    return int(make(domain).physics.model.nq)


@lru_cache(maxsize=None)
def physics_size(domain: str) -> int:
    """Length of the domain's full physics state (built once: an environment costs ~80 ms)."""
    return int(make(domain).physics_state().shape[0])


def physics_from_qpos(domain: str, qpos: np.ndarray) -> np.ndarray:
    """Physics states with these joint positions and zero velocities: enough to render the poses."""
    qpos = np.asarray(qpos)
    out = np.zeros((len(qpos), physics_size(domain)))
    out[:, : qpos.shape[1]] = qpos
    return out


@dataclass
class GroundingSet:
    """The committed projection targets of one domain: states (for B and the index) and joint positions
    (for pictures), with where each row came from."""

    domain: str
    states: np.ndarray  # (N, state_dim) float32
    qpos: np.ndarray  # (N, nq) float32
    episode: np.ndarray  # (N,) int32
    step: np.ndarray  # (N,) int32
    segment: np.ndarray  # (N,) int32: row of ``z`` whose policy was acting
    z: np.ndarray  # (segments, z_dim) float32: the z of each stretch of a rollout
    meta: dict

    def __len__(self) -> int:
        return len(self.states)

    @classmethod
    def from_rollouts(cls, rollouts: Rollouts, stride: int, cfg: GroundingConfig, model_dir: str,
                      model_sha256: str = "") -> GroundingSet:
        keep = rollouts.step % stride == 0
        nq = qpos_dim(rollouts.domain)
        meta = {"config": asdict(cfg), "stride": stride, "model": model_dir, "model_sha256": model_sha256,
                "source": "rollouts of the FB model (random and goal z), no task reward"}
        return cls(rollouts.domain, rollouts.states[keep], rollouts.physics[keep, :nq].astype(np.float32),
                   rollouts.episode[keep], rollouts.step[keep], rollouts.segment[keep], rollouts.z, meta)

    def save(self, folder: str | Path) -> Path:
        return save_table_folder(folder, META_FILE, STATES_FILE, {
            "states": self.states.astype(np.float16), "qpos": self.qpos.astype(np.float16),
            "episode": self.episode.astype(np.int32), "step": self.step.astype(np.int16),
            "segment": self.segment.astype(np.int32), "z": self.z.astype(np.float16)},
            {"format": GROUNDING_FORMAT, "version": GROUNDING_VERSION, "domain": self.domain, "rows": len(self),
             **self.meta})

    @classmethod
    def load(cls, folder: str | Path, expected_domain: str | None = None) -> GroundingSet:
        """Open a saved set; its weights file must match the checksum its json records."""
        meta, t = read_table_folder(folder, META_FILE, STATES_FILE, fmt=GROUNDING_FORMAT, version=GROUNDING_VERSION,
                                    what="grounding set", hint="make a set with `rlzero ground --domain DOMAIN`",
                                    error=GroundingError, expected_domain=expected_domain)
        domain = str(meta["domain"])
        meta = {k: v for k, v in meta.items() if k not in TABLE_KEYS}
        return cls(domain, t["states"].astype(np.float32), t["qpos"].astype(np.float32), t["episode"],
                   t["step"].astype(np.int32), t["segment"], t["z"].astype(np.float32), meta)

    def behaviours(self, rows: np.ndarray, n: int) -> dict[str, np.ndarray]:
        """The z's of the ``n`` rollout stretches that ``rows`` fall in most often: behaviours the model
        has shown in these states (candidates for :func:`rlzero.imitate.search.search_z`)."""
        segments, counts = np.unique(self.segment[np.asarray(rows).reshape(-1)], return_counts=True)
        top = segments[np.argsort(-counts, kind="stable")[:n]]
        return {f"retrieved z (stretch {int(s)})": self.z[s] for s in top}

    def check_model(self, model_sha256: str, what: str) -> None:
        """Refuse to hand the rollouts' z's (``what`` needs them) to another FB model than the one that made them:
        a z means nothing to another model's actor. A set that records no model (made before session 34) passes."""
        made_with = self.meta.get("model_sha256", "")
        if made_with and made_with != model_sha256:
            raise GroundingError(f"{what} uses the z's of the {self.domain} grounding set, which was rolled out with "
                                 f"another FB model (weights {made_with[:16]}..., this one {model_sha256[:16]}...); "
                                 f"rebuild the set for this model with `rlzero ground --domain {self.domain} --model "
                                 f"DIR --publish`")

    def physics(self, rows: np.ndarray) -> np.ndarray:
        """Physics states of ``rows`` (velocities zero), for rendering the retrieved poses."""
        return physics_from_qpos(self.domain, self.qpos[np.asarray(rows)])


def _describe_model(model_dir: Path) -> tuple[str, str]:
    """The FB model a set was rolled out with: its folder (relative to the artefacts when inside them) with the
    start of its weights' sha256, for people; and the whole sha256, for :meth:`GroundingSet.check_model`."""
    from ..artifacts import artifacts_root

    weights = file_sha256(model_dir / WEIGHTS_FILE)
    where = model_dir.resolve()
    root = artifacts_root().resolve()
    shown = where.relative_to(root) if where.is_relative_to(root) else where
    return f"{shown} (weights sha256 {weights[:16]}...)", weights


def _check_resumed(path: Path, what: str, stored: dict, asked: dict, ignore: tuple[str, ...] = ()) -> None:
    """A resumed stage must be the one asked for: a run folder's rollouts or encoder made with other settings
    would otherwise be reused (and published) silently."""
    differ = {k: (stored.get(k), v) for k, v in asked.items() if k not in ignore and stored.get(k) != v}
    if differ:
        said = ", ".join(f"{k} {old!r} (asked {new!r})" for k, (old, new) in differ.items())
        raise GroundingError(f"{path} holds {what} made with {said}; resume with the same settings, or build into "
                             "another --run")


def build(domain: str, run: str | Path, *, cfg: GroundingConfig = GroundingConfig(), train: TrainConfig | None = None,
          stride: int = 2, model_dir: str | Path | None = None, publish: str | Path | None = None,
          extra: ExtraEpisodes | None = None, calibrate: np.ndarray | None = None,
          progress: bool = True) -> GroundingSet:
    """Everything projection needs for ``domain``, into ``run``: rollouts (~2 min), ``extra`` episodes for the
    encoder alone, the state encoder (rendering and training, ~15-25 min on one core); each stage is skipped when
    its output exists, so an interrupted build resumes, and the build stops if that output was made with other
    settings. ``calibrate``: state dimensions the encoder's readings are calibrated on (its held-out segments,
    :func:`rlzero.encoders.state_cnn_trainer.calibrate`); a resumed encoder trained without is calibrated then.
    ``publish``: also write the set and encoder under that artefact root.
    """
    from ..artifacts import bfm_dir
    from ..evaluate.zero_shot import INFERENCE_FILE, InferenceData

    run = Path(run)
    model_dir = Path(model_dir) if model_dir else bfm_dir(domain)
    train = train or TrainConfig()
    path = run / "rollouts.safetensors"
    if path.with_suffix(".json").exists():
        rollouts, stored = load_rollouts(path)
        _check_resumed(path, "rollouts", stored.get("config", {}), asdict(cfg))
    else:
        model = FBModel.load(model_dir, expected_domain=domain)
        goals = InferenceData.load(model_dir / INFERENCE_FILE, domain).states
        rollouts = roll_out(model, cfg, goals, progress=progress)
        save_rollouts(rollouts, path, {"config": asdict(cfg)})
    trained_on, extra_meta = rollouts, None
    if extra is not None:
        extra_path, extra_meta = run / "extra.safetensors", json.loads(json.dumps(extra.meta))
        if extra_path.with_suffix(".json").exists():
            more, stored = load_rollouts(extra_path)
            _check_resumed(extra_path, "extra episodes", stored.get("extra", {}), extra_meta)
        else:
            more = extra.make(rollouts)
            save_rollouts(more, extra_path, {"extra": extra_meta})
        trained_on = rollouts.extended(more)
    encoder_path = run / "encoder"
    if (encoder_path / "config.json").exists():
        encoder = StateEncoder.load(encoder_path, expected_domain=domain)
        try:
            stored = asdict(TrainConfig.from_dict(encoder.training.get("config", {})))
        except ValueError as exc:
            raise GroundingError(f"{encoder_path}: its training record cannot be read ({exc})") from exc
        done = encoder.training.get("calibration", {}).get("asked")
        _check_resumed(encoder_path, "an encoder",
                       {**stored, "extra": encoder.training.get("extra"), "calibrate": done},
                       {**asdict(train), "extra": extra_meta,
                        "calibrate": None if calibrate is None else [int(d) for d in calibrate]},
                       ignore=("max_minutes",) + (("calibrate",) if done is None else ()))
        if done is None and calibrate is not None:  # trained before it was asked: calibrate it now
            calibrate_encoder(encoder, *held_out_segments(trained_on, encoder, run), calibrate)
            encoder.save(encoder_path)
    else:
        backward = None
        if train.b_weight > 0:
            model = FBModel.load(model_dir, expected_domain=domain).requires_grad_(False)
            backward = model.backward_raw
        encoder = train_state_encoder(trained_on, train, run, progress=progress, backward=backward,
                                      record={"extra": extra_meta} if extra_meta else None, calibrate_dims=calibrate)
    grounding = GroundingSet.from_rollouts(rollouts, stride, cfg, *_describe_model(model_dir))
    if publish is not None:
        root = Path(publish) / domain
        grounding.save(root / "grounding")
        encoder.save(root / "state_encoder")
    return grounding
