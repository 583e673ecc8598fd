"""Text -> the video model's clip embedding: the paper's imagine chain for a text prompt, offline.

The walker video model is conditioned on EfficientNet-Lite0 clip embeddings, which have no text tower, so
a prompt could not be imagined. The bridge learns the missing half from the agent's own captioned clips:
for windows of the grounding set, each caption's sentence embedding (MiniLM) and the clip embedding of the
window's first frames, rendered from the stored joint positions at the video model's clip length and
frame stride. It is a :class:`~rlzero.imagine.mapper.LatentMapper` (the mapper's MLP and training, whole
windows held out for validation) whose target is that clip embedding. At request time a prompt's
embedding goes through it and is imagined as a video prompt's embedding would be, then projected and
imitated (``RLZero.from_prompt(..., route="imagine")``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..data.render import render_physics
from ..encoders.text import TextEncoder
from ..imagine import ImagineError
from ..imagine.inference import Imaginer
from ..imagine.mapper import LatentMapper, MapperConfig, train_mapper
from ..project.grounding import GroundingSet
from .library import CaptionLibrary

BRIDGE_DIR = "bridge"
BRIDGE_CLIPS = 800  # grounding windows embedded (of 2,400): the rendering and EfficientNet passes dominate
BRIDGE_HIDDEN = 512


def window_clips(library: CaptionLibrary, grounding: GroundingSet, imaginer: Imaginer,
                 clips: np.ndarray) -> list[np.ndarray]:
    """The first frames of each window, at the video model's clip length and frame stride (in env steps)."""
    cfg = imaginer.model.cfg
    stride = max(1, cfg.frame_stride // max(1, int(np.diff(grounding.step[:2])[0])))  # grounding rows per frame
    out = []
    for c in clips:
        rows = library.clip_rows[c][::stride][: cfg.clip_length]
        rows = np.concatenate([rows, np.repeat(rows[-1:], cfg.clip_length - len(rows))])
        out.append(render_physics(grounding.domain, grounding.physics(rows)))
    return out


def build_bridge(library: CaptionLibrary, grounding: GroundingSet, imaginer: Imaginer, *, steps: int = 3000,
                 clips: int = BRIDGE_CLIPS, seed: int = 0) -> tuple[LatentMapper, dict[str, float]]:
    """Train the bridge on ``clips`` windows spread over the grounding library."""
    if library.kind != "grounding" or library.clip_rows is None:
        raise ValueError("the bridge learns from a grounding caption library (its windows' rows)")
    chosen = np.linspace(0, len(library.clip_rows) - 1, min(clips, len(library.clip_rows))).round().astype(int)
    targets = imaginer.encoder.encode_clips(window_clips(library, grounding, imaginer, chosen))
    ids = [library.clip_captions[c] for c in chosen]
    text = library.embeddings[np.concatenate(ids)]
    group = np.repeat(np.arange(len(chosen)), [len(i) for i in ids])
    cfg = MapperConfig(embed_dim=text.shape[1], z_dim=targets.shape[1], hidden=BRIDGE_HIDDEN, num_steps=steps)
    return train_mapper(cfg, text, targets[group], groups=group, domain=library.domain,
                        encoder_spec=TextEncoder().spec, bfm="", seed=seed)


def load_bridge(folder: str | Path, domain: str) -> LatentMapper:
    path = Path(folder) / BRIDGE_DIR
    if not (path / "config.json").exists():
        raise ImagineError(f"no text bridge at {path}: only a domain with a video model has one "
                           f"(`rlzero caption --domain {domain} --publish` makes it)")
    return LatentMapper.load(path, expected_domain=domain)
