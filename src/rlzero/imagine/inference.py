"""Prompts to imagined clips: a video model with the clip encoder it was trained on, loaded once.

A text prompt is embedded by the encoder's text tower and passed through the aligner; a video prompt
(a reference clip) is cut like a training clip (every ``frame_stride``-th frame, ``clip_length`` of
them, fewer if the video is short) and embedded by the same encoder, no aligner. Both give frames
``[clip_length, 64, 64, 3]`` ready for :func:`rlzero.project.project_video`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..artifacts import imagine_dir, missing_imagine_message, missing_mapper_message
from ..bfm import FBModel
from ..encoders import EncoderError
from ..files import atomic_path
from .mapper import LatentMapper
from .model import CONFIG_FILE, ImagineError, ImagineModel
from .video_encoders import ClipEncoder, clip_encoder_from_spec

MAPPER_DIR = "mapper"


def video_clip(video: str | Path | np.ndarray | list, clip_length: int, frame_stride: int) -> np.ndarray:
    """A reference video as a training-like clip of 64x64 uint8 frames."""
    from ..project.video import load_video, resize_frames, to_rgb_frames

    frames = load_video(video) if isinstance(video, (str, Path)) else video
    small = resize_frames(to_rgb_frames(frames))
    return small[::frame_stride][:clip_length]


def load_model(domain: str, model_dir: str | Path | None = None) -> ImagineModel:
    folder = Path(model_dir) if model_dir else imagine_dir(domain)
    if not (folder / CONFIG_FILE).exists() and model_dir is None:
        raise ImagineError(missing_imagine_message(domain))
    return ImagineModel.load(folder, expected_domain=domain)


def load_mapper(domain: str, bfm: FBModel, mapper_dir: str | Path | None = None) -> LatentMapper:
    """The domain's latent mapper, checked to have been trained against ``bfm``."""
    folder = Path(mapper_dir) if mapper_dir else imagine_dir(domain) / MAPPER_DIR
    if not (folder / CONFIG_FILE).exists() and mapper_dir is None:
        raise ImagineError(missing_mapper_message(domain))
    return LatentMapper.load(folder, expected_domain=domain, bfm=bfm)


@dataclass
class Imaginer:
    model: ImagineModel
    encoder: ClipEncoder

    @classmethod
    def load(cls, domain: str, *, model_dir: str | Path | None = None, encoder_model: str | None = None) -> Imaginer:
        """The domain's video model and its encoder; ``encoder_model`` relocates the encoder's weights."""
        model = load_model(domain, model_dir)
        if not model.encoder_spec:
            raise ImagineError(f"the {domain} video model records no encoder; retrain it with `rlzero train-imagine`")
        return cls(model, clip_encoder_from_spec(model.encoder_spec, encoder_model))

    def clip(self, video: str | Path | np.ndarray | list) -> np.ndarray:
        return video_clip(video, self.model.cfg.clip_length, self.model.cfg.frame_stride)

    def embed_video(self, video: str | Path | np.ndarray | list) -> np.ndarray:
        return self.encoder.encode_clips([self.clip(video)])[0]

    def embed_text(self, prompt: str) -> np.ndarray:
        if not prompt.strip():
            raise ImagineError("the prompt is empty")
        if not self.encoder.has_text:
            raise ImagineError(
                f"the {self.model.domain} video model was trained on {self.encoder.name} clip embeddings, which have "
                "no text tower: give a video prompt (--video REF.mp4), or retrain with a video-language encoder "
                "(`rlzero train-imagine --encoder siglip --model PATH` or `--encoder internvideo2 --model PATH`)"
            )
        try:
            return self.encoder.encode_text([prompt])[0]
        except EncoderError as exc:
            raise ImagineError(str(exc)) from exc

    def aligned_text(self, prompt: str) -> np.ndarray:
        """The prompt's embedding after the aligner: what the latent mapper takes for a text prompt."""
        return self.model.align(self.embed_text(prompt))

    def from_text(self, prompt: str, steps: int | None = None) -> np.ndarray:
        return self.model.imagine(self.embed_text(prompt), text=True, steps=steps)

    def from_video(self, video: str | Path | np.ndarray | list, steps: int | None = None) -> np.ndarray:
        return self.model.imagine(self.embed_video(video), steps=steps)


def frame_strip(frames: np.ndarray, path: str | Path, every: int = 4, rows: list[np.ndarray] | None = None) -> Path:
    """A png of every ``every``-th frame in a row (more clips, e.g. real above imagined, as ``rows``)."""
    import imageio.v3 as iio

    clips = [frames] if rows is None else rows
    gap = 2
    h, w = clips[0].shape[1:3]
    cols = len(range(0, max(len(c) for c in clips), every))
    canvas = np.full((len(clips) * (h + gap) - gap, cols * (w + gap) - gap, 3), 255, np.uint8)
    for r, clip in enumerate(clips):
        for c, t in enumerate(range(0, len(clip), every)):
            canvas[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = clip[t]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, canvas, extension=".png")
    return path
