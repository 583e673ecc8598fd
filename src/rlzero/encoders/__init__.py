"""Frame (and pose) encoders for projection: one interface, four backends, unit-norm embeddings."""

from __future__ import annotations

from typing import Any

from .base import Encoder, EncoderError, l2_normalize

ENCODERS = ("pixels", "efficientnet-lite0", "siglip", "pose")
ALIASES = {"efficientnet": "efficientnet-lite0", "effnet": "efficientnet-lite0"}


def make_encoder(name: str, **config: Any) -> Encoder:
    """Build an encoder by name; ``config`` is its constructor's keywords (``spec["config"]`` rebuilds it)."""
    name = ALIASES.get(name, name)
    if name == "pixels":
        from .pixels import PixelEncoder

        return PixelEncoder(**config)
    if name == "efficientnet-lite0":
        from .efficientnet import EfficientNetEncoder

        return EfficientNetEncoder(**config)
    if name == "siglip":
        from .siglip import SiglipEncoder

        return SiglipEncoder(**config)
    if name == "pose":
        from .pose import PoseEncoder

        return PoseEncoder(**config)
    raise EncoderError(f"unknown encoder {name!r}; choose one of: {', '.join(ENCODERS)}")


def encoder_from_spec(spec: dict[str, Any]) -> Encoder:
    """The encoder a saved ``Encoder.spec`` describes (embeddings, indexes), with the same configuration."""
    return make_encoder(spec["encoder"], **spec["config"])


__all__ = ["ENCODERS", "Encoder", "EncoderError", "encoder_from_spec", "l2_normalize", "make_encoder"]
