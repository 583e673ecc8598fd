"""The encoder interface every projection backend implements: frames (or states) in, unit vectors out.

Retrieval compares embeddings by cosine similarity, so every encoder returns float32 rows of unit L2 norm.
``spec`` names the encoder and its configuration; it is written next to every embedding file and index
so that a query encoded by another model (or another configuration) is refused instead of silently
compared with incompatible vectors.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F


class EncoderError(RuntimeError):
    """An encoder that cannot be built (missing weights, missing package) or input it cannot encode."""


def l2_normalize(x: np.ndarray, eps: float = 1e-8) -> np.ndarray:
    """Rows scaled to unit norm (zero rows stay zero), as float32."""
    x = np.asarray(x, dtype=np.float32)
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), eps)


def check_frames(frames: np.ndarray) -> np.ndarray:
    """Frames must be uint8 RGB (N, H, W, 3); conversion of other inputs is ``project.video``'s job."""
    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[-1] != 3 or frames.dtype != np.uint8:
        raise EncoderError(
            f"expected uint8 RGB frames of shape (N, H, W, 3), got {frames.dtype} {frames.shape}; "
            "convert them with rlzero.project.video.to_rgb_frames"
        )
    if len(frames) == 0:
        raise EncoderError("no frames to encode")
    return frames


def resize_batch(frames: np.ndarray, size: int) -> torch.Tensor:
    """uint8 (N, H, W, 3) -> float (N, 3, size, size) in [0, 1]; antialiased so downsampling averages."""
    x = torch.from_numpy(np.ascontiguousarray(frames)).permute(0, 3, 1, 2).float().div_(255.0)
    if x.shape[-2:] != (size, size):
        x = F.interpolate(x, size=(size, size), mode="bilinear", antialias=True, align_corners=False)
    return x


@torch.inference_mode()
def encode_in_batches(frames: np.ndarray, features: Callable[[torch.Tensor], torch.Tensor], *, batch_size: int,
                      image_size: int, mean: float | torch.Tensor, std: float | torch.Tensor) -> np.ndarray:
    """Unit-norm features of a network over uint8 frames, resized and normalised batch by batch."""
    frames = check_frames(frames)
    out = [features((resize_batch(frames[i : i + batch_size], image_size) - mean) / std).numpy()
           for i in range(0, len(frames), batch_size)]
    return l2_normalize(np.concatenate(out))


class Encoder(ABC):
    """Maps frames to unit vectors; ``name`` and ``config`` identify it on disk."""

    name: str
    #: Pose works on the video's own resolution; image encoders see every query resized to 64x64 first,
    #: exactly like the dataset's frames.
    native_resolution: bool = False
    #: Encoders whose dataset side is computed from physics states, not frames (pose).
    uses_physics: bool = False

    @property
    def key(self) -> str:
        """Folder name of this encoder's embeddings inside a dataset."""
        return self.name

    @property
    @abstractmethod
    def dim(self) -> int: ...

    @property
    @abstractmethod
    def config(self) -> dict[str, Any]:
        """Everything that changes the embedding (model, input size, ...), JSON-serialisable."""

    @abstractmethod
    def encode_images(self, frames: np.ndarray) -> np.ndarray:
        """uint8 RGB (N, H, W, 3) -> float32 (N, dim), unit rows."""

    def encode_query(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Embeddings of a query video and which frames were really encoded (pose may miss a body)."""
        emb = self.encode_images(frames)
        return emb, np.ones(len(emb), dtype=bool)

    def encode_text(self, texts: list[str]) -> np.ndarray:
        raise EncoderError(f"encoder {self.name!r} has no text tower")

    def encode_physics(self, domain: str, physics: np.ndarray) -> np.ndarray:
        raise EncoderError(f"encoder {self.name!r} encodes frames, not physics states")

    @property
    def spec(self) -> dict[str, Any]:
        return {"encoder": self.name, "config": self.config, "dim": self.dim}
