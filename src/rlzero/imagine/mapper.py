"""Imagination-free RLZero: a latent mapper from a clip (or aligned text) embedding straight to z.

Training data (the paper's appendix): roll the FB model out with z drawn uniformly on its sphere, keep
every ``subsample``-th step, cut each episode into clips of ``clip_frames`` kept frames, embed each clip
with the video-language encoder, and take as target the z that *imitates* the clip's states,
z_imit = normalise(mean B(s)), not the z that generated it (many z give one behaviour; the imitation z
is unique per state distribution). The mapper, a 3-layer MLP (hidden 512), is trained with the negative
cosine between m(e) and z_imit. Data are generated in chunks of episodes saved as they finish, so a
killed run resumes at the next chunk.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from safetensors.numpy import load_file as load_numpy
from safetensors.numpy import save_file as save_numpy
from torch import nn
from tqdm import tqdm

from ..bfm import FBModel
from ..configs import Config
from ..data.render import render_physics
from ..evaluate.rollout import rollout
from ..files import (
    CONFIG_FILE,
    atomic_path,
    atomic_write_text,
    load_model_weights,
    read_model_folder,
    save_model_folder,
)
from .model import ImagineError
from .video_encoders import ClipEncoder

FORMAT = "rlzero.mapper"
FORMAT_VERSION = 1


@dataclass
class MapperConfig(Config):
    embed_dim: int
    z_dim: int
    hidden: int = 512
    layers: int = 3
    clip_frames: int = 8
    subsample: int = 8
    episodes: int = 64
    episode_steps: int = 1000
    chunk_episodes: int = 16
    lr: float = 1e-3
    batch_size: int = 256
    num_steps: int = 3000

    def __post_init__(self) -> None:
        if self.layers < 2:
            raise ValueError(f"the mapper needs at least 2 layers, got {self.layers}")
        if self.clip_frames < 1 or self.subsample < 1:
            raise ValueError("clip_frames and subsample must be positive")
        if self.episode_steps // self.subsample < self.clip_frames:
            raise ValueError(f"an episode of {self.episode_steps} steps subsampled by {self.subsample} holds no clip "
                             f"of {self.clip_frames} frames")


def bfm_fingerprint(model: FBModel) -> str:
    """sha256 of the FB model's weights: a mapper's targets are one model's z, meaningless for any other."""
    digest = hashlib.sha256()
    for name, tensor in sorted(model.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().contiguous().numpy().tobytes())
    return digest.hexdigest()


class LatentMapper(nn.Module):
    """e -> z on the FB sphere (radius sqrt(z_dim)) of the FB model whose fingerprint is ``bfm``."""

    def __init__(self, cfg: MapperConfig, domain: str = "", encoder_spec: dict | None = None, bfm: str = "") -> None:
        super().__init__()
        self.cfg = cfg
        self.domain = domain
        self.encoder_spec = encoder_spec or {}
        self.bfm = bfm
        dims = [cfg.embed_dim] + [cfg.hidden] * (cfg.layers - 1)
        layers: list[nn.Module] = []
        for i, o in zip(dims[:-1], dims[1:]):
            layers += [nn.Linear(i, o), nn.ReLU()]
        self.net = nn.Sequential(*layers, nn.Linear(dims[-1], cfg.z_dim))

    def forward(self, e: torch.Tensor) -> torch.Tensor:
        return self.net(e)

    @torch.no_grad()
    def infer(self, embedding: np.ndarray) -> np.ndarray:
        """z (``[z_dim]``, or ``[n, z_dim]`` for a batch) normalised like every FB z."""
        e = np.asarray(embedding, dtype=np.float32)
        if e.shape[-1] != self.cfg.embed_dim or e.ndim not in (1, 2):
            raise ImagineError(f"embedding has shape {e.shape}; the mapper takes {self.cfg.embed_dim}-d embeddings")
        z = self(F.normalize(torch.from_numpy(e).reshape(-1, e.shape[-1]), dim=-1))
        z = (self.cfg.z_dim**0.5 * F.normalize(z, dim=-1)).numpy()
        return z[0] if e.ndim == 1 else z

    def save(self, path: str | os.PathLike) -> Path:
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "domain": self.domain, "encoder": self.encoder_spec,
                "bfm_sha256": self.bfm, "config": self.cfg.to_dict()}
        return save_model_folder(path, meta, self)

    @classmethod
    def load(cls, path: str | os.PathLike, *, expected_domain: str | None = None,
             bfm: FBModel | None = None) -> LatentMapper:
        """Load a mapper; with ``bfm``, refuse one trained against another FB model."""
        meta, cfg = read_model_folder(path, fmt=FORMAT, version=FORMAT_VERSION, error=ImagineError,
                                      what="latent mapper", hint="`rlzero train-mapper` writes one",
                                      parse=lambda m: MapperConfig.from_dict(m["config"]))
        cfg_path = Path(path) / CONFIG_FILE
        if expected_domain is not None and meta.get("domain") != expected_domain:
            raise ImagineError(f"{cfg_path}: the mapper is for domain {meta.get('domain')!r}, not {expected_domain!r}")
        if bfm is not None and meta.get("bfm_sha256") != bfm_fingerprint(bfm):
            raise ImagineError(f"{cfg_path}: the mapper was trained against another FB model than the one loaded; "
                               f"retrain it with `rlzero train-mapper --domain {meta.get('domain')} --publish`")
        model = cls(cfg, meta.get("domain", ""), meta.get("encoder", {}), meta.get("bfm_sha256", ""))
        load_model_weights(model, path, ImagineError)
        return model.eval()


def clips_of_episode(frames: np.ndarray, states: np.ndarray, clip_frames: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Consecutive, non-overlapping clips of already-subsampled frames and their paired states."""
    n = len(frames) // clip_frames
    return ([frames[i * clip_frames : (i + 1) * clip_frames] for i in range(n)],
            [states[i * clip_frames : (i + 1) * clip_frames] for i in range(n)])


def _chunk(model: FBModel, encoder: ClipEncoder, cfg: MapperConfig, episodes: int, seed: int) -> dict[str, np.ndarray]:
    gen = torch.Generator().manual_seed(seed)
    z = model.sample_z(episodes, generator=gen)
    runs = rollout(model.domain, lambda s: model.act(s, z), episodes=episodes, seed=seed, steps=cfg.episode_steps)
    emb, zimit, zsrc = [], [], []
    for e in range(episodes):
        keep = np.arange(0, cfg.episode_steps + 1, cfg.subsample)
        frames = render_physics(model.domain, runs.physics[e, keep])
        clip_frames, clip_states = clips_of_episode(frames, runs.states[e, keep], cfg.clip_frames)
        emb.append(encoder.encode_clips(clip_frames))
        zimit.append(np.stack([model.imitation_inference(s) for s in clip_states]))
        zsrc.append(np.repeat(z[e][None], len(clip_frames), 0))
    return {"embedding": np.concatenate(emb).astype(np.float32), "z_imit": np.concatenate(zimit).astype(np.float32),
            "z_rollout": np.concatenate(zsrc).astype(np.float32)}


def generate_data(model: FBModel, encoder: ClipEncoder, cfg: MapperConfig, out: str | os.PathLike, *, seed: int = 0,
                  progress: bool = True) -> dict[str, np.ndarray]:
    """(embedding, z_imit) pairs from random-z rollouts; chunks are saved under ``out`` and reused."""
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    meta = {"domain": model.domain, "encoder": encoder.spec, "config": cfg.to_dict(), "seed": seed,
            "bfm_sha256": bfm_fingerprint(model)}
    meta_path = folder / "meta.json"
    if meta_path.exists() and json.loads(meta_path.read_text()) != json.loads(json.dumps(meta)):
        raise ValueError(f"{folder} holds mapper data of another setting ({meta_path}); choose another --out")
    atomic_write_text(meta_path, json.dumps(meta))
    parts = []
    starts = range(0, cfg.episodes, cfg.chunk_episodes)
    for i, first in enumerate(tqdm(starts, disable=not progress, desc="mapper data", unit="chunk")):
        path = folder / f"chunk-{i:04d}.safetensors"
        if not path.exists():
            n = min(cfg.chunk_episodes, cfg.episodes - first)
            chunk = _chunk(model, encoder, cfg, n, seed * 100_003 + first)
            with atomic_path(path) as tmp:
                save_numpy(chunk, str(tmp))
        parts.append(load_numpy(str(path)))
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def cosine_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    return -F.cosine_similarity(pred, target, dim=-1).mean()


def rollout_groups(z_rollout: np.ndarray) -> np.ndarray:
    """Per pair, the index of the rollout it was cut from (each rollout has its own z, drawn at random)."""
    return np.unique(np.asarray(z_rollout), axis=0, return_inverse=True)[1].reshape(-1)


def train_mapper(cfg: MapperConfig, embeddings: np.ndarray, z: np.ndarray, *, groups: np.ndarray | None = None,
                 domain: str = "", encoder_spec: dict | None = None, bfm: str = "", seed: int = 0,
                 val_fraction: float = 0.1, progress: bool = False) -> tuple[LatentMapper, dict[str, float]]:
    """Fit the mapper on (e, z_imit); returns it and its cosines: validation before and after training, and
    that of the constant guess (the training targets' mean), the bar a mapper must clear.

    With ``groups`` (the rollout of each pair, ``rollout_groups``) validation holds out whole rollouts:
    clips of one rollout look alike and have near-equal targets, so a split of single clips measures
    memory rather than generalisation."""
    if len(embeddings) != len(z) or len(z) < 2:
        raise ValueError(f"need at least two (embedding, z) pairs of equal count, got {len(embeddings)} and {len(z)}")
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed)
    ids = np.arange(len(z)) if groups is None else np.asarray(groups).reshape(-1)
    if len(ids) != len(z):
        raise ValueError(f"groups has {len(ids)} entries for {len(z)} pairs")
    unique = np.unique(ids)
    if len(unique) < 2:
        raise ValueError("validation needs at least two groups (rollouts)")
    order = unique[torch.randperm(len(unique), generator=gen).numpy()]
    held = order[: max(1, int(round(val_fraction * len(unique))))]
    is_val = np.isin(ids, held)
    val, tr = torch.from_numpy(np.flatnonzero(is_val)), torch.from_numpy(np.flatnonzero(~is_val))
    n_val = len(val)
    e = F.normalize(torch.from_numpy(np.asarray(embeddings, np.float32)), dim=-1)
    zt = torch.from_numpy(np.asarray(z, np.float32))
    mapper = LatentMapper(cfg, domain, encoder_spec, bfm)
    opt = torch.optim.Adam(mapper.parameters(), lr=cfg.lr)

    def val_cos() -> float:
        with torch.no_grad():
            return -float(cosine_loss(mapper(e[val]), zt[val]))

    mean_z = zt[tr].mean(0, keepdim=True).expand(n_val, -1)
    stats = {"val_cos_start": val_cos(), "val_cos_mean_z": -float(cosine_loss(mean_z, zt[val]))}
    first = None
    for _ in tqdm(range(cfg.num_steps), disable=not progress, desc="mapper", unit="step"):
        idx = tr[torch.randint(len(tr), (min(cfg.batch_size, len(tr)),), generator=gen)]
        loss = cosine_loss(mapper(e[idx]), zt[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        first = float(loss.detach()) if first is None else first
    stats.update({"train_loss_first": first, "train_loss_last": float(loss.detach()), "val_cos_end": val_cos(),
                  "train_pairs": len(tr), "val_pairs": n_val, "val_split": "pairs" if groups is None else "rollouts"})
    return mapper.eval(), stats
