"""Raw pixels, the baseline: a frame downsampled to ``size`` x ``size``, standardised per image.

Per-image standardisation (zero mean, unit variance over all values) makes the cosine similarity of two
frames their Pearson correlation, so global brightness does not dominate the match.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import Encoder, check_frames, l2_normalize, resize_batch


class PixelEncoder(Encoder):
    name = "pixels"

    def __init__(self, size: int = 16) -> None:
        if not 1 <= size <= 64:
            raise ValueError(f"pixel size must be in [1, 64], got {size}")
        self.size = size

    @property
    def dim(self) -> int:
        return 3 * self.size * self.size

    @property
    def config(self) -> dict[str, Any]:
        return {"size": self.size}

    def encode_images(self, frames: np.ndarray) -> np.ndarray:
        x = resize_batch(check_frames(frames), self.size).reshape(len(frames), -1).numpy()
        x = x - x.mean(axis=1, keepdims=True)
        return l2_normalize(x)
