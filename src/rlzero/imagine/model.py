"""The video model (GenRL-style): clip embedding -> latent states -> 64x64 frames; inference and disk format.

Per time step t of a clip the condition is ``c_t = [e, onehot(t mod clip_length)]`` (e: the aligned
embedding). The *connector* maps ``c_0`` to the first deterministic state h_0; the *sequence model*
(a GRU) steps ``h_t = GRU([s_{t-1}, c_t], h_{t-1})``; the *dynamics predictor*, an ensemble of MLPs,
gives a Normal over the stochastic state s_t from h_t (its mean, averaged over the ensemble, is used to
imagine); a conv *decoder* renders ``[h_t, s_t]`` as a frame. For training and for reconstruction a
conv *encoder* of the real frame feeds the posterior ``q(s_t | h_t, x_t)``.

A saved model is a folder with ``config.json`` (format tag, domain, :class:`ImagineConfig`, the clip
encoder's spec) and ``model.safetensors``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from ..files import (
    CONFIG_FILE,
    load_model_weights,
    read_model_folder,
    save_model_folder,
)
from .aligner import Aligner
from .config import FRAME_SIZE, ImagineConfig

FORMAT = "rlzero.imagine"
FORMAT_VERSION = 1


class ImagineError(RuntimeError):
    """A video model that cannot be loaded as asked, or input it cannot take; the message says which."""


class ConvEncoder(nn.Module):
    """64x64 RGB in [0, 1] -> features: four stride-2 convolutions down to 4x4."""

    def __init__(self, depth: int, top_mult: int) -> None:
        super().__init__()
        chans = [3, depth, 2 * depth, 4 * depth, top_mult * depth]
        layers: list[nn.Module] = []
        for ci, co in zip(chans[:-1], chans[1:]):
            layers += [nn.Conv2d(ci, co, 4, 2, 1), nn.GroupNorm(1, co), nn.SiLU()]
        self.net = nn.Sequential(*layers, nn.Flatten())
        self.out_dim = top_mult * depth * 4 * 4

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x - 0.5)


class ConvDecoder(nn.Module):
    """Features -> 64x64 RGB in [0, 1]: a linear map to 4x4, four stride-2 transposed convolutions."""

    def __init__(self, in_dim: int, depth: int, top_mult: int) -> None:
        super().__init__()
        self.top = top_mult * depth
        self.linear = nn.Linear(in_dim, self.top * 4 * 4)
        chans = [self.top, 4 * depth, 2 * depth, depth]
        layers: list[nn.Module] = []
        for ci, co in zip(chans[:-1], chans[1:]):
            layers += [nn.ConvTranspose2d(ci, co, 4, 2, 1), nn.GroupNorm(1, co), nn.SiLU()]
        self.net = nn.Sequential(*layers, nn.ConvTranspose2d(depth, 3, 4, 2, 1))

    def forward(self, feat: torch.Tensor) -> torch.Tensor:
        x = self.linear(feat).view(-1, self.top, 4, 4)
        return torch.sigmoid(self.net(x))


class EnsembleLinear(nn.Module):
    """``k`` independent linear layers in one batched matmul: ``[n, in]`` or ``[k, n, in]`` -> ``[k, n, out]``."""

    def __init__(self, k: int, i: int, o: int) -> None:
        super().__init__()
        bound = 1 / i**0.5
        self.weight = nn.Parameter(torch.empty(k, i, o).uniform_(-bound, bound))
        self.bias = nn.Parameter(torch.empty(k, 1, o).uniform_(-bound, bound))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dim() == 2:
            x = x.unsqueeze(0).expand(self.weight.shape[0], -1, -1)
        return torch.baddbmm(self.bias, x, self.weight)


class Dynamics(nn.Module):
    """The dynamics predictor: an ensemble of MLPs h_t -> raw Normal statistics of s_t, ``[k, n, 2 * stoch]``."""

    def __init__(self, cfg: ImagineConfig) -> None:
        super().__init__()
        self.l1 = EnsembleLinear(cfg.ensemble, cfg.deter, cfg.hidden)
        self.l2 = EnsembleLinear(cfg.ensemble, cfg.hidden, 2 * cfg.stoch)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        return self.l2(F.silu(self.l1(h)))


def _mlp(i: int, hidden: int, o: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(i, hidden), nn.LayerNorm(hidden), nn.SiLU(), nn.Linear(hidden, o))


def time_onehot(steps: int, clip_length: int) -> torch.Tensor:
    """``[steps, clip_length]``: one-hot of t mod clip_length, so longer videos repeat the clip's clock."""
    return F.one_hot(torch.arange(steps) % clip_length, clip_length).float()


class ImagineModel(nn.Module):
    """Every network of the video model; :meth:`imagine` and :meth:`reconstruct` are the public calls."""

    def __init__(self, cfg: ImagineConfig, domain: str = "", encoder_spec: dict[str, Any] | None = None) -> None:
        super().__init__()
        self.cfg = cfg
        self.domain = domain
        self.encoder_spec = encoder_spec or {}
        self.aligner = Aligner(cfg.embed_dim, cfg.aligner_hidden)
        self.condition = nn.Sequential(nn.Linear(cfg.embed_dim + cfg.clip_length, cfg.cond_dim),
                                       nn.LayerNorm(cfg.cond_dim), nn.SiLU())
        self.connector = _mlp(cfg.cond_dim, cfg.hidden, cfg.deter)
        self.sequence = nn.GRUCell(cfg.stoch + cfg.cond_dim, cfg.deter)
        self.dynamics = Dynamics(cfg)
        self.frame_encoder = ConvEncoder(cfg.depth, cfg.top_mult)
        self.posterior = _mlp(cfg.deter + self.frame_encoder.out_dim, cfg.hidden, 2 * cfg.stoch)
        self.decoder = ConvDecoder(cfg.deter + cfg.stoch, cfg.depth, cfg.top_mult)
        if cfg.embed_norm:
            self.register_buffer("embed_mean", torch.zeros(cfg.embed_dim))
            self.register_buffer("embed_scale", torch.ones(cfg.embed_dim))

    def fit_embedding_stats(self, embeddings: np.ndarray | torch.Tensor) -> None:
        """Per-dimension mean and scale of (unit) training embeddings, for ``embed_norm``. The scale is
        floored at a tenth of the mean std, so dimensions that never vary in training cannot blow up."""
        if not self.cfg.embed_norm:
            raise ImagineError("this model's config has embed_norm off; it keeps no embedding statistics")
        e = F.normalize(torch.as_tensor(np.asarray(embeddings, dtype=np.float32)), dim=-1)
        std = e.std(0)
        self.embed_mean.copy_(e.mean(0))
        self.embed_scale.copy_(torch.sqrt(std**2 + (0.1 * std.mean()) ** 2))

    # ---- the latent dynamics ---------------------------------------------------------------------

    def stats(self, raw: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, std = raw.chunk(2, dim=-1)
        return mean, F.softplus(std) + self.cfg.min_std

    def conditions(self, e: torch.Tensor, steps: int) -> torch.Tensor:
        """``[B, steps, cond_dim]`` from unit embeddings ``[B, embed_dim]``."""
        if self.cfg.embed_norm:
            e = (e - self.embed_mean) / self.embed_scale
        time = time_onehot(steps, self.cfg.clip_length).to(e.dtype)
        x = torch.cat([e[:, None].expand(-1, steps, -1), time[None].expand(e.shape[0], -1, -1)], dim=-1)
        return self.condition(x)

    def _first(self, cond: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.connector(cond[:, 0]))

    def _step(self, h: torch.Tensor, s: torch.Tensor, cond_t: torch.Tensor) -> torch.Tensor:
        return self.sequence(torch.cat([s, cond_t], dim=-1), h)

    def imagine_latents(self, e: torch.Tensor, steps: int) -> tuple[torch.Tensor, torch.Tensor]:
        """Open loop from the embedding alone: h and s (the ensemble's mean prediction), ``[B, steps, .]``."""
        cond = self.conditions(e, steps)
        h = self._first(cond)
        hs, ss = [], []
        for t in range(steps):
            if t:
                h = self._step(h, ss[-1], cond[:, t])
            s = self.stats(self.dynamics(h))[0].mean(0)
            hs.append(h), ss.append(s)
        return torch.stack(hs, 1), torch.stack(ss, 1)

    def observe(self, frames: torch.Tensor, e: torch.Tensor, generator: torch.Generator | None = None,
                sample: bool = True) -> dict[str, torch.Tensor]:
        """Posterior pass over real frames ``[B, T, 3, 64, 64]``: states and both Normals' statistics.

        ``sample=False`` follows the posterior mean (reconstruction); training samples with ``generator``.
        """
        b, steps = frames.shape[:2]
        feats = self.frame_encoder(frames.flatten(0, 1)).view(b, steps, -1)
        cond = self.conditions(e, steps)
        h = self._first(cond)
        out: dict[str, list[torch.Tensor]] = {k: [] for k in ("h", "s", "post_mean", "post_std", "prior_mean",
                                                               "prior_std")}
        for t in range(steps):
            if t:
                h = self._step(h, out["s"][-1], cond[:, t])
            prior_mean, prior_std = self.stats(self.dynamics(h))
            post_mean, post_std = self.stats(self.posterior(torch.cat([h, feats[:, t]], dim=-1)))
            s = post_mean
            if sample:
                s = post_mean + post_std * torch.randn(post_mean.shape, generator=generator)
            for k, v in (("h", h), ("s", s), ("post_mean", post_mean), ("post_std", post_std),
                         ("prior_mean", prior_mean), ("prior_std", prior_std)):
                out[k].append(v)
        return {k: torch.stack(v, 2 if k.startswith("prior") else 1) for k, v in out.items()}

    def decode(self, h: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
        """``[B, T, deter]``, ``[B, T, stoch]`` -> frames ``[B, T, 3, 64, 64]`` in [0, 1]."""
        b, steps = h.shape[:2]
        return self.decoder(torch.cat([h, s], dim=-1).flatten(0, 1)).view(b, steps, 3, FRAME_SIZE, FRAME_SIZE)

    # ---- public inference ------------------------------------------------------------------------

    def _embeddings(self, embedding: np.ndarray | torch.Tensor) -> tuple[torch.Tensor, bool]:
        e = torch.as_tensor(np.asarray(embedding, dtype=np.float32))
        single = e.dim() == 1
        e = e.reshape(-1, e.shape[-1]) if e.dim() else e
        if e.dim() != 2 or e.shape[1] != self.cfg.embed_dim:
            raise ImagineError(f"embedding has shape {tuple(np.shape(embedding))}; this model takes "
                               f"{self.cfg.embed_dim}-d embeddings of {self.encoder_spec.get('encoder', 'its encoder')}")
        if not torch.isfinite(e).all() or (e.norm(dim=-1) == 0).any():
            raise ImagineError("embedding has NaN, infinite or all-zero rows")
        return F.normalize(e, dim=-1), single

    @torch.no_grad()
    def align(self, embedding: np.ndarray | torch.Tensor) -> np.ndarray:
        """A text embedding moved into the video-embedding region (for the latent mapper, or to inspect)."""
        e, single = self._embeddings(embedding)
        out = self.aligner(e).numpy()
        return out[0] if single else out

    @torch.no_grad()
    def imagine(self, embedding: np.ndarray | torch.Tensor, *, text: bool = False,
                steps: int | None = None) -> np.ndarray:
        """uint8 frames ``[steps, 64, 64, 3]`` (``[B, ...]`` for a batch) imagined from a clip embedding;
        ``text=True`` passes a text embedding through the aligner first."""
        e, single = self._embeddings(embedding)
        steps = steps or self.cfg.clip_length
        if steps < 1:
            raise ImagineError(f"steps must be positive, got {steps}")
        if text:
            e = self.aligner(e)
        frames = _to_uint8(self.decode(*self.imagine_latents(e, steps)))
        return frames[0] if single else frames

    @torch.no_grad()
    def reconstruct(self, frames: np.ndarray, embedding: np.ndarray | torch.Tensor) -> np.ndarray:
        """Frames rebuilt through the posterior (the world model's view of a real clip), uint8."""
        x = np.asarray(frames)
        single = x.ndim == 4
        x = x[None] if single else x
        if x.ndim != 5 or x.shape[2:] != (FRAME_SIZE, FRAME_SIZE, 3) or x.dtype != np.uint8:
            raise ImagineError(f"expected uint8 clips [T, 64, 64, 3] (or [B, T, ...]), got {x.dtype} {x.shape}")
        e, _ = self._embeddings(embedding)
        if e.shape[0] != x.shape[0]:
            raise ImagineError(f"{x.shape[0]} clips but {e.shape[0]} embeddings")
        post = self.observe(frames_to_tensor(x), e, sample=False)
        out = _to_uint8(self.decode(post["h"], post["s"]))
        return out[0] if single else out

    # ---- persistence -----------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> Path:
        """Write ``model.safetensors`` then ``config.json``, each atomically."""
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "domain": self.domain, "encoder": self.encoder_spec,
                "config": self.cfg.to_dict()}
        return save_model_folder(path, meta, self)

    @classmethod
    def load(cls, path: str | os.PathLike, *, expected_domain: str | None = None) -> ImagineModel:
        """Load a saved model; every failure raises :class:`ImagineError` naming the file at fault."""
        meta, cfg = read_model_folder(path, fmt=FORMAT, version=FORMAT_VERSION, error=ImagineError,
                                      what="video model", hint="`rlzero train-imagine` writes one",
                                      parse=lambda m: ImagineConfig.from_dict(m["config"]))
        domain = str(meta.get("domain", ""))
        if expected_domain is not None and domain != expected_domain:
            raise ImagineError(f"{Path(path) / CONFIG_FILE}: the video model is for domain {domain!r}, "
                               f"not {expected_domain!r}")
        model = cls(cfg, domain, meta.get("encoder", {}))
        load_model_weights(model, path, ImagineError)
        return model.eval()


def frames_to_tensor(clips: np.ndarray) -> torch.Tensor:
    """uint8 ``[B, T, 64, 64, 3]`` -> float ``[B, T, 3, 64, 64]`` in [0, 1]."""
    return torch.from_numpy(np.ascontiguousarray(clips)).permute(0, 1, 4, 2, 3).float().div_(255.0)


def _to_uint8(x: torch.Tensor) -> np.ndarray:
    return x.mul(255.0).round().clamp(0, 255).byte().permute(0, 1, 3, 4, 2).numpy()
