"""Hyperparameters of the video model as one flat dataclass, with a `paper` and a `cpu` preset.

The model's ``config.json`` holds this dataclass, so a saved model says exactly how to rebuild its
networks. The RLZero paper gives the generation model's size (~43M parameters), the 32-frame clips and
the one-hot time embedding (t mod 32); GenRL (which it follows) runs DMC with action repeat 2, hence
``frame_stride=2``. The layer widths of `paper` are chosen to reach that size; they are not listed in
the paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..configs import Config, from_preset

FRAME_SIZE = 64


@dataclass
class ImagineConfig(Config):
    """Everything needed to build and train the imagination model.

    ``depth`` sets the conv channels ``depth * (1, 2, 4, top_mult)`` of the 64x64 encoder and decoder. Clips are
    ``clip_length`` frames taken every ``frame_stride`` steps; training clips start every ``start_every``
    steps. ``decode_frames`` time steps per clip are decoded for the pixel losses (0: all of them), the
    CPU saver: the GRU still runs over the whole clip. Only the first ``posterior_clips`` clips of a
    batch (0: all) take the posterior (frame encoder) pass; every clip trains the imagination pass.

    ``embed_norm`` standardises each embedding dimension (statistics of the training clips) before it
    conditions the model. Clip embeddings of one domain are nearly parallel (pooled EfficientNet features
    of walker clips: mean pairwise cosine 0.91, their mean has norm 0.95), so unstandardised they barely
    move the condition and the model learns one generic clip; the paper's InternVideo2 space is less
    crowded, so `paper` leaves it off.

    ``balance`` draws training clips uniformly over that many k-means clusters of their embeddings, then
    uniformly within a cluster (0: every clip alike). RND data holds few clips of rare bodies (a standing
    walker on ~3% of steps), so drawn alike the model learns them least and imagines them as a blur.
    """

    embed_dim: int
    clip_length: int = 32
    frame_stride: int = 2
    start_every: int = 4
    deter: int = 1024
    stoch: int = 256
    hidden: int = 1024
    ensemble: int = 5
    cond_dim: int = 512
    depth: int = 64
    top_mult: int = 8
    min_std: float = 0.1
    aligner_hidden: int = 1024
    aligner_noise: float = 1.0
    kl_free: float = 1.0
    kl_dyn: float = 0.5
    kl_rep: float = 0.1
    imagine_weight: float = 1.0
    aligner_weight: float = 1.0
    lr: float = 1e-4
    grad_clip: float = 1000.0
    batch_size: int = 16
    decode_frames: int = 0
    posterior_clips: int = 0
    num_steps: int = 300_000
    embed_norm: bool = False
    balance: int = 0

    def __post_init__(self) -> None:
        if self.embed_dim <= 0:
            raise ValueError(f"embed_dim must be positive, got {self.embed_dim}")
        if self.clip_length < 2:
            raise ValueError(f"clip_length must be at least 2 frames, got {self.clip_length}")
        if self.frame_stride < 1 or self.start_every < 1 or self.start_every % self.frame_stride:
            raise ValueError(f"start_every ({self.start_every}) must be a positive multiple of frame_stride "
                             f"({self.frame_stride})")
        if not 0 <= self.decode_frames <= self.clip_length:
            raise ValueError(f"decode_frames must lie in [0, clip_length={self.clip_length}], got {self.decode_frames}")
        if not 0 <= self.posterior_clips <= self.batch_size:
            raise ValueError(f"posterior_clips must lie in [0, batch_size={self.batch_size}], got {self.posterior_clips}")
        for name in ("deter", "stoch", "hidden", "ensemble", "cond_dim", "depth", "top_mult", "aligner_hidden", "batch_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.balance < 0:
            raise ValueError(f"balance must be 0 (off) or a number of clusters, got {self.balance}")
        if self.aligner_hidden < 2:
            raise ValueError("aligner_hidden must be at least 2 (the UNet halves it)")

    @property
    def span(self) -> int:
        """Dataset steps one clip covers."""
        return (self.clip_length - 1) * self.frame_stride + 1


PRESETS: dict[str, dict[str, Any]] = {
    # ~43M parameters with a 768-d (InternVideo2-sized) embedding, the size the paper quotes.
    "paper": {},
    # Sized for a share of one CPU thread: ~6 MB of weights, ~0.4 s per step on a free core.
    "cpu": dict(
        deter=192,
        stoch=32,
        hidden=192,
        ensemble=3,
        cond_dim=128,
        depth=16,
        top_mult=4,
        aligner_hidden=64,
        lr=6e-4,
        batch_size=8,
        decode_frames=4,
        posterior_clips=2,
        num_steps=20_000,
        embed_norm=True,
    ),
}


def preset(name: str, embed_dim: int, **overrides: Any) -> ImagineConfig:
    """A named preset for an encoder of ``embed_dim``, with any field overridden by keyword."""
    return from_preset(ImagineConfig, PRESETS, name, "imagine", embed_dim=embed_dim, **overrides)
