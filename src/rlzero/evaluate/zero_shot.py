"""Zero-shot reward inference on ground-truth DMC rewards: the check that the BFM really behaves.

z_r = normalise(E_data[r(s) B(s)]) over a subsample of the training data relabelled for the task, then
pi_z is rolled out and scored with the same task's true reward. The subsample (states and every task's
rewards) ships beside a trained model, so evaluation works without the dataset.
"""

from __future__ import annotations

from collections.abc import Sequence
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from safetensors.numpy import load_file, save_file

from ..bfm import CheckpointError, FBModel
from ..data import Dataset
from ..envs import make
from ..files import atomic_path, atomic_write_text, file_sha256
from .rollout import Rollouts, rollout

INFERENCE_FILE = "inference.safetensors"


INFERENCE_FORMAT = "rlzero.inference"


def inference_beside(model_dir: str | os.PathLike) -> Path:
    """The relabelled sample a model was trained beside: a published folder keeps it inside, a run folder next
    to ``model/``. A model fine-tuned on other data infers poorly from another model's sample."""
    inside = Path(model_dir) / INFERENCE_FILE
    return inside if inside.exists() else Path(model_dir).parent / INFERENCE_FILE


def checksum_path(path: Path) -> Path:
    """Where a saved :class:`InferenceData` file's domain and sha256 are kept: ``inference.json`` beside it."""
    return Path(path).with_suffix(".json")


@dataclass
class InferenceData:
    """States sampled from the training data with every task's reward on them."""

    states: np.ndarray
    rewards: dict[str, np.ndarray]
    domain: str = ""

    @classmethod
    def from_dataset(cls, dataset: Dataset | Sequence[Dataset], samples: int = 20_000, seed: int = 0) -> InferenceData:
        """Sample ``next_state``s (the states B is trained on) and relabel them for every task.

        Several datasets (of one domain) are sampled as one, as the trainer sees their concatenation.
        """
        datasets = [dataset] if isinstance(dataset, Dataset) else list(dataset)
        domains = sorted({d.domain for d in datasets})
        if len(domains) != 1:
            raise ValueError(f"datasets of one domain are needed, got {', '.join(domains)}")
        parts = [d.load(keys=("next_state", "physics")) for d in datasets]
        next_state = np.concatenate([p["next_state"] for p in parts])
        physics = np.concatenate([p["physics"] for p in parts])
        # physics is stored for `state`; the physics of next_state t is that of state t+1 within an episode
        # (a dataset ends with an episode, so t+1 never crosses into the next dataset)
        last = np.concatenate([np.arange(d.num_steps) % d.manifest.episode_length == d.manifest.episode_length - 1
                               for d in datasets])
        n = len(next_state)
        idx = np.sort(np.random.default_rng(seed).choice(n, min(samples, n), replace=False))
        keep = idx[~last[idx]]
        env = make(domains[0])
        rewards = {t: env.reward(t, physics[keep + 1]) for t in env.spec.tasks}
        return cls(next_state[keep].astype(np.float32), rewards, domains[0])

    def save(self, path: Path) -> None:
        """The tensors, then their domain and sha256 beside them (``inference.json``), each atomically."""
        with atomic_path(path) as tmp:
            save_file({"states": self.states, **{f"reward/{t}": r for t, r in self.rewards.items()}}, str(tmp))
        meta = {"format": INFERENCE_FORMAT, "domain": self.domain, "states": len(self.states),
                "sha256": file_sha256(path)}
        atomic_write_text(checksum_path(path), json.dumps(meta, indent=2))

    @classmethod
    def load(cls, path: str | os.PathLike, expected_domain: str | None = None) -> InferenceData:
        """Open a saved sample; it must match the domain and sha256 beside it (flipped bytes inside a tensor
        would otherwise load as other states and rewards, and every reward-inference z would shift unseen)."""
        path = Path(path)
        if not path.is_file():
            raise CheckpointError(f"{path}: missing (it is written by `rlzero train` beside the model)")
        recorded = checksum_path(path)
        if not recorded.is_file():
            raise CheckpointError(f"{path}: no {recorded.name} beside it, so it cannot be checked; rerun "
                                  "`rlzero train` on its run folder to write one")
        try:
            meta = json.loads(recorded.read_text())
        except json.JSONDecodeError as exc:
            raise CheckpointError(f"{recorded}: not JSON ({exc})") from exc
        if not isinstance(meta, dict) or meta.get("format") != INFERENCE_FORMAT:
            raise CheckpointError(f"{recorded}: not an rlzero reward-inference sample's metadata")
        if expected_domain is not None and meta.get("domain") != expected_domain:
            raise CheckpointError(f"{path}: a {meta.get('domain')} sample, not {expected_domain}")
        if file_sha256(path) != meta.get("sha256"):
            raise CheckpointError(f"{path} is damaged or was replaced: its sha256 is not the one in {recorded}")
        try:
            tensors = load_file(str(path))
        except Exception as exc:  # safetensors raises its own error types for damaged files
            raise CheckpointError(f"{path}: unreadable or truncated safetensors file: {exc}") from exc
        rewards = {k.split("/", 1)[1]: v for k, v in tensors.items() if k.startswith("reward/")}
        return cls(tensors["states"], rewards, str(meta.get("domain", "")))


def zero_shot(model: FBModel, data: InferenceData, task: str, *, episodes: int = 10, seed: int = 0,
              center: bool = False) -> Rollouts:
    """pi_z for the task's inferred z (``center``: from mean-centred rewards, see ``reward_inference``)."""
    if task not in data.rewards:
        raise ValueError(f"no rewards for task {task!r}; known: {', '.join(data.rewards)}")
    z = model.reward_inference(data.states, data.rewards[task], center=center)
    return rollout(model.domain, lambda s: model.act(s, z), task=task, episodes=episodes, seed=seed)
