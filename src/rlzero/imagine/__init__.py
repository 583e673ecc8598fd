"""The *imagine* step: a GenRL-style video model (embedding -> 64x64 clip), its trainer, clip encoders,
and the imagination-free latent mapper (embedding -> z)."""

from ..lazy import lazy_attributes

_WHERE = {
    **dict.fromkeys(("PRESETS", "ImagineConfig", "preset"), "config"),
    **dict.fromkeys(("LatentMapper", "MapperConfig"), "mapper"),
    **dict.fromkeys(("ImagineError", "ImagineModel"), "model"),
    **dict.fromkeys(("CLIP_ENCODERS", "ClipEncoder", "clip_encoder_from_spec", "make_clip_encoder"), "video_encoders"),
}
__all__ = sorted(_WHERE)
# ``rlzero.imagine.cli`` registers commands on every ``rlzero`` call; the networks load only when one runs.
__getattr__ = lazy_attributes(__name__, _WHERE)
