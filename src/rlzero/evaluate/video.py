"""Videos of behaviour: frames re-rendered from a rollout's physics states, written atomically."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from ..data.render import render_physics
from ..files import atomic_path


def rollout_frames(domain: str, physics: np.ndarray, *, stride: int = 2, limit: int = 500) -> np.ndarray:
    """Every ``stride``-th frame of the first ``limit`` steps of one episode's physics states."""
    return render_physics(domain, physics[:limit:stride])


def write_video(path: str | Path, frames: np.ndarray, fps: int = 20, upscale: int = 2) -> Path:
    """An mp4 (or gif, by suffix) of uint8 frames, upscaled with nearest neighbours so 64x64 is visible."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    big = np.repeat(np.repeat(frames, upscale, axis=1), upscale, axis=2)
    with atomic_path(path) as tmp:
        if path.suffix == ".gif":
            imageio.mimwrite(tmp, big, format="GIF", duration=1000 / fps, loop=0)
        else:
            imageio.mimwrite(tmp, big, format="FFMPEG", fps=fps, macro_block_size=1)
    return path


def write_strip(path: str | Path, domain: str, physics: np.ndarray, frames: int = 10, upscale: int = 2) -> Path:
    """A png of ``frames`` frames evenly spaced over a whole episode's physics states (first to last step),
    side by side: the behaviour at a glance, including the second half the video leaves out."""
    import imageio.v3 as iio

    steps = np.linspace(0, len(physics) - 1, frames).round().astype(int)
    shots = render_physics(domain, physics[steps])
    strip = np.concatenate(list(np.repeat(np.repeat(shots, upscale, axis=1), upscale, axis=2)), axis=1)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, strip, extension=".png")
    return path
