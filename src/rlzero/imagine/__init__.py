"""The *imagine* step: a GenRL-style video model (embedding -> 64x64 clip), its trainer, clip encoders,
and the imagination-free latent mapper (embedding -> z)."""

from .config import PRESETS, ImagineConfig, preset
from .mapper import LatentMapper, MapperConfig
from .model import ImagineError, ImagineModel
from .video_encoders import CLIP_ENCODERS, ClipEncoder, clip_encoder_from_spec, make_clip_encoder

__all__ = [
    "CLIP_ENCODERS", "PRESETS", "ClipEncoder", "ImagineConfig", "ImagineError", "ImagineModel", "LatentMapper",
    "MapperConfig", "clip_encoder_from_spec", "make_clip_encoder", "preset",
]
