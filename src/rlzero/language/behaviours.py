"""Rollouts of z's from fresh resets, kept for captioning: what each z makes the body do on its own.

The paper trains its latent mapper on exactly such pairs (a z's rollout, embedded, and the z). Here each
z of the grounding set's table (half uniform on the sphere, half goal z's) is rolled out for a whole
episode from a seeded reset, and the second half, where the start no longer matters, is kept: the joint
positions every ``stride`` steps (for captions and pictures) and the states (for the closed form).
Rollouts are saved in chunks as they finish, so an interrupted run resumes, and a longer list of z's that
starts with the same ones reuses their chunks (each chunk is checked against the z's it is asked for; the
shorter list's last, partial chunk is rolled out again whole, its episodes seeded as before; batched wider, their
actions can differ in the last float bits).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from safetensors.numpy import load_file

from ..bfm import FBModel
from ..evaluate.rollout import rollout
from ..files import atomic_write_text, save_tensors
from ..project.grounding import qpos_dim


@dataclass(frozen=True)
class BehaviourConfig:
    steps: int = 1000  # episode length
    keep_from: int = 500  # first kept step: behaviour after the start has worn off
    stride: int = 5
    batch: int = 50
    seed: int = 0


@dataclass
class Behaviours:
    z: np.ndarray  # [n, z_dim] the z each rollout ran
    qpos: np.ndarray  # [n, T, nq] kept joint positions
    states: np.ndarray  # [n, T, state_dim] kept states


def roll_out_behaviours(model: FBModel, z: np.ndarray, folder: str | Path,
                        cfg: BehaviourConfig = BehaviourConfig(), progress: bool = True) -> Behaviours:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    meta = {"domain": model.domain, "config": asdict(cfg)}
    meta_path = folder / "behaviours.json"
    if meta_path.exists() and json.loads(meta_path.read_text()) != meta:
        raise ValueError(f"{folder} holds behaviour rollouts of another setting ({meta_path})")
    atomic_write_text(meta_path, json.dumps(meta))
    nq = qpos_dim(model.domain)
    parts = []
    for first in range(0, len(z), cfg.batch):
        path = folder / f"chunk-{first // cfg.batch:04d}.safetensors"
        zs = np.asarray(z[first : first + cfg.batch], np.float32)
        part = load_file(str(path)) if path.exists() else None
        if part is None or _is_shorter_prefix(part["z"], zs):  # a shorter list's last chunk is rolled out again
            runs = rollout(model.domain, lambda s, zs=zs: model.act(s, zs), episodes=len(zs),
                           seed=cfg.seed * 100_003 + first, steps=cfg.steps)
            keep = slice(cfg.keep_from, cfg.steps + 1, cfg.stride)
            part = {"z": zs, "qpos": runs.physics[:, keep, :nq].astype(np.float32),
                    "states": runs.states[:, keep].astype(np.float32)}
            save_tensors(path, part)
            if progress:
                print(f"behaviours {model.domain}: {min(first + cfg.batch, len(z))}/{len(z)}", flush=True)
        if _is_shorter_prefix(zs, part["z"]):  # a shorter list's last chunk, cached whole by a longer one
            part = {k: v[: len(zs)] for k, v in part.items()}
        if not np.array_equal(part["z"], zs):
            raise ValueError(f"{path} holds rollouts of other z's than the ones asked for; give another --run folder")
        parts.append(part)
    return Behaviours(*(np.concatenate([p[k] for p in parts]) for k in ("z", "qpos", "states")))


def _is_shorter_prefix(a: np.ndarray, b: np.ndarray) -> bool:
    """``a`` holds fewer rows than ``b``, and ``b`` begins with them."""
    return len(a) < len(b) and np.array_equal(a, b[: len(a)])
