"""Cut a small, committed frame index out of a large rendered dataset (for the demo and fresh clones).

The first ``episodes`` rendered episodes are copied, frames included, into a new dataset, embedded with
8x8 pixels (192-d: a 10-episode index is a few MB) and indexed exactly.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..data import Dataset, DatasetError
from ..encoders import make_encoder
from .index import build_index


def publish_index(source: str | Path, target: str | Path, *, episodes: int = 10, pixel_size: int = 8) -> Path:
    src = Dataset.open(source)
    chosen = src.rendered_episodes[:episodes]
    if len(chosen) < episodes:
        raise DatasetError(f"{source} has only {len(chosen)} rendered episodes, {episodes} asked; "
                           f"run `rlzero render --dataset {source}` first")
    target = Path(target)
    if target.exists():
        shutil.rmtree(target)
    m = src.manifest
    dst = Dataset.create(target, domain=m.domain, state_dim=m.state_dim, action_dim=m.action_dim,
                         physics_dim=m.physics_dim, episode_length=m.episode_length,
                         explorer=f"{m.explorer} (episodes {chosen[0]}..{chosen[-1]} of {Path(source).name})",
                         seed=m.seed)
    dst.ensure_frame_array()
    length = m.episode_length
    for i, e in enumerate(chosen):
        dst.append_episode(src.episode(e))
        frames = src.frames(e * length, (e + 1) * length)
        dst.ensure_frame_array()
        dst.write_frames(i, frames)
        dst.manifest.frame_checksums[str(i)] = src.manifest.frame_checksums[str(e)]
        dst.commit()
    build_index(Dataset.open(target), make_encoder("pixels", size=pixel_size), k=3, kind="exact")
    return target
