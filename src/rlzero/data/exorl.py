"""ExoRL's public layout: one ``.npz`` per episode with ``observation, action, reward, discount, physics``.

Each file holds T+1 rows: row 0 is the reset observation with a dummy (zero) action, row t+1 the result of
action t. Rewards are those of one task, computed from the physics, so exported files are ExoRL-compatible
and imported ones are relabelled by us anyway.
"""

from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..envs import get_domain, make
from ..files import atomic_write_bytes
from .store import Dataset, DatasetError

EXORL_KEYS = ("observation", "action", "reward", "discount", "physics")


def export_exorl(root: str | Path, out: str | Path, *, task: str | None = None, progress: bool = True) -> list[Path]:
    ds = Dataset.open(root)
    env = make(ds.domain)
    task = task or env.spec.tasks[0]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for e in tqdm(range(ds.num_episodes), disable=not progress, desc="export"):
        ep = ds.episode(e)
        physics = np.concatenate([ep["physics"], ep["final_physics"][None]])
        observation = np.concatenate([ep["state"][:1], ep["next_state"]])
        action = np.concatenate([np.zeros_like(ep["action"][:1]), ep["action"]])
        reward = np.concatenate([[0.0], env.reward(task, physics[1:])]).astype(np.float32)[:, None]
        discount = np.ones_like(reward)
        length = len(ep["action"])
        path = out / f"{e:06d}_{length}.npz"
        atomic_write_bytes(path, _npz_bytes(observation=observation, action=action, reward=reward,
                                            discount=discount, physics=physics))
        paths.append(path)
    return paths


def _npz_bytes(**arrays: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _episode_files(folder: Path) -> list[Path]:
    files = sorted(folder.glob("*.npz"), key=lambda p: [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", p.name)])
    if not files:
        raise DatasetError(f"{folder} holds no .npz episode files")
    return files


def import_exorl(folder: str | Path, root: str | Path, *, domain: str, progress: bool = True) -> Dataset:
    """Build an rlzero dataset from ExoRL episode files (all of one length, as ExoRL writes them)."""
    folder = Path(folder)
    spec = get_domain(domain).spec
    files = _episode_files(folder)
    ds = None
    for path in tqdm(files, disable=not progress, desc="import"):
        try:
            with np.load(path, allow_pickle=False) as f:
                missing = [k for k in ("observation", "action", "physics") if k not in f.files]
                if missing:
                    raise DatasetError(f"{path} lacks keys {missing}; ExoRL files have {', '.join(EXORL_KEYS)}")
                obs, act, phys = f["observation"], f["action"], f["physics"]
        except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
            raise DatasetError(f"{path} is not a readable .npz: {exc}") from exc
        if obs.ndim != 2 or obs.shape[1] != spec.state_dim or act.shape[1:] != (spec.action_dim,):
            raise DatasetError(
                f"{path}: observation {obs.shape} / action {act.shape} do not match {domain} "
                f"(state {spec.state_dim}, action {spec.action_dim})"
            )
        if not len(obs) == len(act) == len(phys):
            raise DatasetError(f"{path}: observation, action and physics have different lengths")
        if ds is None:
            ds = Dataset.create(root, domain=domain, state_dim=spec.state_dim, action_dim=spec.action_dim,
                                physics_dim=phys.shape[1], episode_length=len(obs) - 1, explorer="exorl-import")
            if ds.num_episodes:
                raise DatasetError(f"{root} already holds data; import into an empty folder")
        ds.append_episode({"state": obs[:-1], "action": act[1:], "next_state": obs[1:], "physics": phys[:-1],
                           "final_physics": phys[-1]})
    return ds
