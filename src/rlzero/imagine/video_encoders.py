"""Clip encoders: a short video in, one unit vector out (and, for video-language models, text too).

The video model is conditioned on the embedding of a clip; at request time a prompt's text embedding
takes its place. Four backends:

* ``efficientnet-lite0`` (pooled): ImageNet features averaged over the clip's frames. Its weights ship
  in a package, so it works offline; it has no text tower, so it serves video prompts only.
* ``siglip`` (pooled): SigLIP image embeddings averaged over the clip, with SigLIP's text tower, the
  light video-text option; weights from a local checkpoint folder.
* ``internvideo2``: the paper's video-language model, loaded with ``trust_remote_code`` from a local
  copy of its Hugging Face folder and called through its ``get_vid_feat`` / ``get_txt_feat`` methods.
* ``state-cnn``: the domain's own state encoder (:mod:`rlzero.encoders.state_cnn`) reads the clip; the
  embedding is where the body is over the clip and where it goes, in the encoder's scaled state space.
  It pins the pose down where ImageNet features of a 64 px body do not, and a caption, being a function
  of the states, maps onto it (:mod:`rlzero.language.bridge`). In-domain clips only, no text tower.

``pixels`` (pooled) exists for tests: tiny and deterministic.
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..encoders import Encoder, EncoderError, l2_normalize, make_encoder
from ..encoders.base import check_frames, resize_batch

POOLED = ("efficientnet-lite0", "siglip", "pixels")
STATE_CLIP = "state-cnn"
CLIP_ENCODERS = (*POOLED, "internvideo2", STATE_CLIP)
_ALIASES = {"efficientnet": "efficientnet-lite0", "effnet": "efficientnet-lite0"}
# InternVideo2's preprocessing (its demo): ImageNet statistics at 224x224, 8 frames per clip.
_IV2_MEAN = torch.tensor([0.485, 0.456, 0.406]).view(1, 1, 3, 1, 1)
_IV2_STD = torch.tensor([0.229, 0.224, 0.225]).view(1, 1, 3, 1, 1)


def _check_clip(clip: np.ndarray, i: int) -> np.ndarray:
    try:
        return check_frames(clip)
    except EncoderError as exc:
        raise EncoderError(f"clip {i}: {exc}") from exc


class ClipEncoder(ABC):
    """Maps clips (uint8 ``[T, H, W, 3]``) to unit vectors; ``spec`` identifies it on disk."""

    name: str

    @property
    @abstractmethod
    def dim(self) -> int: ...

    @property
    @abstractmethod
    def config(self) -> dict[str, Any]:
        """Everything that changes the embedding, JSON-serialisable (``make_clip_encoder(name, **config)``)."""

    @property
    def has_text(self) -> bool:
        return False

    @property
    def key(self) -> str:
        """A folder-safe name of this encoder and configuration (for caches)."""
        return self.name

    @property
    def spec(self) -> dict[str, Any]:
        return {"encoder": self.name, "config": self.config, "dim": self.dim}

    @abstractmethod
    def encode_clips(self, clips: Sequence[np.ndarray]) -> np.ndarray:
        """float32 ``[len(clips), dim]``, unit rows."""

    def embed_episode(self, frames: np.ndarray, starts: np.ndarray, length: int) -> np.ndarray:
        """Embeddings of the clips ``frames[s : s + length]`` for every ``s`` in ``starts``."""
        return self.encode_clips([frames[s : s + length] for s in np.asarray(starts)])

    def encode_text(self, texts: list[str]) -> np.ndarray:
        raise EncoderError(
            f"clip encoder {self.name!r} has no text tower, so it embeds video prompts only; for text prompts "
            "train the video model with --encoder siglip or --encoder internvideo2 (local weights)"
        )


class PooledFrameEncoder(ClipEncoder):
    """A frame encoder's unit embeddings averaged over the clip and renormalised."""

    def __init__(self, frame_encoder: Encoder) -> None:
        self.frame_encoder = frame_encoder
        self.name = frame_encoder.name

    @property
    def dim(self) -> int:
        return self.frame_encoder.dim

    @property
    def config(self) -> dict[str, Any]:
        return self.frame_encoder.config

    @property
    def has_text(self) -> bool:
        return self.name == "siglip"

    @property
    def key(self) -> str:
        return f"{self.frame_encoder.key}-pooled"

    @staticmethod
    def pool(frame_embeddings: np.ndarray, starts: np.ndarray, length: int) -> np.ndarray:
        """Mean of ``frame_embeddings[s : s + length]`` for each start, by cumulative sums, renormalised."""
        emb = np.asarray(frame_embeddings, dtype=np.float64)
        starts = np.asarray(starts, dtype=np.int64)
        if len(starts) and (starts.min() < 0 or starts.max() + length > len(emb)):
            raise ValueError(f"clips of {length} frames starting at {starts.min()}..{starts.max()} do not fit in "
                             f"{len(emb)} frames")
        csum = np.concatenate([np.zeros((1, emb.shape[1])), np.cumsum(emb, axis=0)])
        return l2_normalize((csum[starts + length] - csum[starts]) / length)

    def encode_clips(self, clips: Sequence[np.ndarray]) -> np.ndarray:
        clips = [_check_clip(c, i) for i, c in enumerate(clips)]
        if not clips:
            raise EncoderError("no clips to encode")
        emb = self.frame_encoder.encode_images(np.concatenate(clips))
        bounds = np.cumsum([0] + [len(c) for c in clips])
        return l2_normalize(np.stack([emb[a:b].mean(0) for a, b in zip(bounds[:-1], bounds[1:])]))

    def embed_episode(self, frames: np.ndarray, starts: np.ndarray, length: int) -> np.ndarray:
        return self.pool(self.frame_encoder.encode_images(check_frames(frames)), starts, length)

    def encode_text(self, texts: list[str]) -> np.ndarray:
        if not self.has_text:
            return super().encode_text(texts)
        return self.frame_encoder.encode_text(texts)


class InternVideo2Encoder(ClipEncoder):
    """InternVideo2 (stage 2) from a local Hugging Face folder with its remote code."""

    name = "internvideo2"

    def __init__(self, model: str, num_frames: int = 8, image_size: int = 224, batch_size: int = 8) -> None:
        path = Path(model).expanduser()
        if not (path / "config.json").is_file():
            raise EncoderError(
                f"cannot load InternVideo2 from {model!r}: it is not a local model folder with config.json. This "
                "machine cannot download from the hub; download the InternVideo2 stage-2 checkpoint (with its "
                "modeling code) elsewhere and pass its folder with --model"
            )
        from transformers import AutoModel

        try:
            self.model = AutoModel.from_pretrained(str(path), trust_remote_code=True, local_files_only=True).eval()
        except Exception as exc:  # remote code raises anything from ImportError to OSError
            raise EncoderError(f"cannot load InternVideo2 from {path}: {type(exc).__name__}: {exc}") from exc
        for method in ("get_vid_feat", "get_txt_feat"):
            if not callable(getattr(self.model, method, None)):
                raise EncoderError(f"{path} is not an InternVideo2 stage-2 model: it has no {method}()")
        self.model_path = str(path)
        self.num_frames = num_frames
        self.image_size = image_size
        self.batch_size = batch_size
        self._dim = int(self._features(np.zeros((1, num_frames, image_size, image_size, 3), np.uint8)).shape[1])

    @property
    def dim(self) -> int:
        return self._dim

    @property
    def config(self) -> dict[str, Any]:
        return {"model": self.model_path, "num_frames": self.num_frames, "image_size": self.image_size}

    @property
    def has_text(self) -> bool:
        return True

    @property
    def key(self) -> str:
        return "internvideo2-" + re.sub(r"[^A-Za-z0-9._-]+", "_", Path(self.model_path).name or "model")

    @torch.inference_mode()
    def _features(self, clips: np.ndarray) -> np.ndarray:
        """``[B, T, H, W, 3]`` uint8 with T = num_frames -> raw video features ``[B, dim]``."""
        b, t = clips.shape[:2]
        x = resize_batch(clips.reshape(b * t, *clips.shape[2:]), self.image_size)
        x = x.reshape(b, t, 3, self.image_size, self.image_size)
        return np.asarray(self.model.get_vid_feat((x - _IV2_MEAN) / _IV2_STD), dtype=np.float32).reshape(b, -1)

    def encode_clips(self, clips: Sequence[np.ndarray]) -> np.ndarray:
        clips = [_check_clip(c, i) for i, c in enumerate(clips)]
        if not clips:
            raise EncoderError("no clips to encode")
        # the model sees num_frames frames spread evenly over each clip (a short clip repeats frames)
        picked = np.stack([c[np.linspace(0, len(c) - 1, self.num_frames).round().astype(int)]
                           for c in (np.asarray(c) for c in clips)])
        out = [self._features(picked[i : i + self.batch_size]) for i in range(0, len(picked), self.batch_size)]
        return l2_normalize(np.concatenate(out))

    @torch.inference_mode()
    def encode_text(self, texts: list[str]) -> np.ndarray:
        if not texts:
            raise EncoderError("no texts to encode")
        return l2_normalize(np.stack([np.asarray(self.model.get_txt_feat(t), dtype=np.float32).reshape(-1)
                                      for t in texts]))


class StateClipEncoder(ClipEncoder):
    """A clip as the domain's state encoder reads it: [mean scaled state, second half's mean - first half's,
    a constant], unit-normalised. The constant keeps the distance from the data's mean, which normalising
    the other parts alone would lose. ``sha256`` pins the encoder's weights: a video model trained on one
    encoder's readings is refused another's."""

    name = STATE_CLIP

    def __init__(self, domain: str, sha256: str | None = None, model: str | None = None) -> None:
        from ..artifacts import state_encoder_dir
        from ..encoders.state_cnn import StateEncoder

        folder = Path(model) if model else state_encoder_dir(domain)
        self.encoder = StateEncoder.load(folder, expected_domain=domain)
        if sha256 is not None and self.encoder.sha256 != sha256:
            raise EncoderError(f"{folder}: state encoder {self.encoder.sha256[:12]}, but the clips were embedded "
                               f"with {sha256[:12]}; retrain the video model on this encoder")
        self.domain = domain
        self.model = str(model) if model else None  # None: the domain's committed encoder

    @property
    def dim(self) -> int:
        return 2 * self.encoder.cfg.state_dim + 1

    @property
    def config(self) -> dict[str, Any]:
        return {"domain": self.domain, "sha256": self.encoder.sha256, "model": self.model}

    @property
    def key(self) -> str:
        return f"{STATE_CLIP}-{self.domain}-{self.encoder.sha256[:12]}"

    def _read(self, frames: np.ndarray) -> np.ndarray:
        """Checked frames -> the clip's predicted states in the encoder's scaled space."""
        return self.encoder.encode_clip(self.encoder.prepare(frames))

    def _embed(self, scaled: np.ndarray) -> np.ndarray:
        half = max(1, len(scaled) // 2)
        drift = scaled[half:].mean(0) - scaled[:half].mean(0) if len(scaled) > 1 else np.zeros(scaled.shape[1])
        return np.concatenate([scaled.mean(0), drift, [np.sqrt(scaled.shape[1])]])

    def encode_clips(self, clips: Sequence[np.ndarray]) -> np.ndarray:
        clips = [_check_clip(c, i) for i, c in enumerate(clips)]
        if not clips:
            raise EncoderError("no clips to encode")
        return l2_normalize(np.stack([self._embed(self._read(c)) for c in clips])).astype(np.float32)

    def embed_episode(self, frames: np.ndarray, starts: np.ndarray, length: int) -> np.ndarray:
        """One pass of the encoder over the episode; a clip's first stacks then reach back before its start,
        where :meth:`encode_clips` repeats its first frame (``k`` - 1 frames of ``length``)."""
        scaled = self._read(check_frames(frames))
        return l2_normalize(np.stack([self._embed(scaled[s : s + length]) for s in np.asarray(starts)])).astype(
            np.float32)


def make_clip_encoder(name: str, **config: Any) -> ClipEncoder:
    """A clip encoder by name; ``config`` is what its ``spec['config']`` holds (a model path, sizes)."""
    name = _ALIASES.get(name, name.removesuffix("-pooled"))
    if name in POOLED:
        return PooledFrameEncoder(make_encoder(name, **config))
    if name == "internvideo2":
        if "model" not in config:
            raise EncoderError("--encoder internvideo2 needs the local folder of its weights (--model PATH)")
        return InternVideo2Encoder(**config)
    if name == STATE_CLIP:
        if "domain" not in config:
            raise EncoderError("--encoder state-cnn reads clips with a domain's state encoder: name the domain")
        return StateClipEncoder(**config)
    raise EncoderError(f"unknown clip encoder {name!r}; choose one of: {', '.join(CLIP_ENCODERS)}")


def clip_encoder_from_spec(spec: dict[str, Any], model: str | None = None) -> ClipEncoder:
    """Rebuild the encoder a video model was trained with; ``model`` relocates its weights folder."""
    config = dict(spec["config"])
    if model is not None:
        if "model" not in config:
            raise EncoderError(f"encoder {spec['encoder']!r} takes no model folder")
        config["model"] = model
    encoder = make_clip_encoder(spec["encoder"], **config)
    if encoder.dim != spec["dim"]:
        raise EncoderError(f"encoder {spec['encoder']} gives {encoder.dim}-d embeddings, the model expects {spec['dim']}")
    return encoder
