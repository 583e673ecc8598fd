"""The aligner: closes the gap between text and video embeddings without a single text label.

GenRL's trick: text and video embeddings of one video-language model occupy different regions of the
shared space (the modality gap), but a text embedding is close to its videos' embeddings up to a
perturbation. So the aligner is trained as a denoiser on video embeddings alone (noisy video embedding
in, clean one out) and at request time it receives the text embedding as if it were a noisy video
embedding. It is a small UNet over the embedding vector: two MLP levels down, two up, with skips.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn


def _block(i: int, o: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(i, o), nn.LayerNorm(o), nn.SiLU())


class Aligner(nn.Module):
    """Unit embedding in, unit embedding out; the skip from the input makes the identity easy to learn."""

    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.down1 = _block(dim, hidden)
        self.down2 = _block(hidden, hidden // 2)
        self.up2 = _block(hidden // 2, hidden)
        self.up1 = nn.Linear(2 * hidden, dim)

    def forward(self, e: torch.Tensor) -> torch.Tensor:
        d1 = self.down1(e)
        u2 = self.up2(self.down2(d1))
        return F.normalize(e + self.up1(torch.cat([u2, d1], dim=-1)), dim=-1)


def add_noise(e: torch.Tensor, max_norm: float, generator: torch.Generator | None = None) -> torch.Tensor:
    """Unit embeddings plus Gaussian noise of a norm drawn uniformly in [0, max_norm], renormalised."""
    n = e.shape[0]
    direction = F.normalize(torch.randn(e.shape, generator=generator), dim=-1)
    scale = max_norm * torch.rand(n, 1, generator=generator)
    return F.normalize(e + scale * direction, dim=-1)


def aligner_loss(aligner: Aligner, e: torch.Tensor, max_norm: float,
                 generator: torch.Generator | None = None) -> torch.Tensor:
    """1 - cos(aligner(noisy e), e), averaged."""
    return (1 - (aligner(add_noise(e, max_norm, generator)) * e).sum(-1)).mean()
