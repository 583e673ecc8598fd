"""SigLIP image and text towers through ``transformers`` (no torchvision, no OpenCLIP).

This machine reaches no model hub, so weights come from a local checkpoint folder (``config.json`` and
``model.safetensors``, as ``save_pretrained`` writes them) or from an already-filled Hugging Face cache;
a hub name that is not cached fails with an error that says so instead of hanging on the network.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .base import Encoder, EncoderError, encode_in_batches, l2_normalize

DEFAULT_MODEL = "google/siglip-base-patch16-224"
# SigLIP's preprocessing: resize to the tower's input side, then scale [0, 1] to [-1, 1].
_MEAN, _STD = 0.5, 0.5
_TEXT_LENGTH = 64  # SigLIP was trained on text padded to 64 tokens


def _features(out: Any) -> torch.Tensor:
    """``get_*_features`` returns a tensor in transformers 4 and a pooled output object in 5."""
    return out if isinstance(out, torch.Tensor) else out.pooler_output


def _load(loader: Any, model: str) -> Any:
    path = Path(model).expanduser()
    if path.exists():
        if not (path / "config.json").exists():
            raise EncoderError(f"{path} is not a transformers checkpoint folder: config.json is missing")
        return loader.from_pretrained(str(path), local_files_only=True)
    try:
        return loader.from_pretrained(model, local_files_only=True)
    except Exception as exc:  # transformers raises OSError/ValueError variants for a missing checkpoint
        raise EncoderError(
            f"cannot load SigLIP {model!r}: it is neither a local folder nor in the Hugging Face cache, and "
            "this machine cannot download from the hub (no internet except PyPI). Download the checkpoint "
            "elsewhere and pass its local folder path (with config.json and model.safetensors) as the model."
        ) from exc


class SiglipEncoder(Encoder):
    name = "siglip"

    def __init__(self, model: str = DEFAULT_MODEL, batch_size: int = 64, tokenizer: Any = None) -> None:
        from transformers import SiglipModel

        self.model_name = str(model)
        self.batch_size = batch_size
        self.model = _load(SiglipModel, self.model_name).eval()
        self._tokenizer = tokenizer
        self.image_size = int(self.model.config.vision_config.image_size)

    @property
    def key(self) -> str:
        return "siglip-" + re.sub(r"[^A-Za-z0-9._-]+", "_", Path(self.model_name).name or "model")

    @property
    def dim(self) -> int:
        return int(self.model.config.vision_config.hidden_size)

    @property
    def config(self) -> dict[str, Any]:
        return {"model": self.model_name}

    def encode_images(self, frames: np.ndarray) -> np.ndarray:
        return encode_in_batches(frames, lambda x: _features(self.model.get_image_features(pixel_values=x)),
                                 batch_size=self.batch_size, image_size=self.image_size, mean=_MEAN, std=_STD)

    @torch.inference_mode()
    def encode_text(self, texts: list[str]) -> np.ndarray:
        if not texts:
            raise EncoderError("no texts to encode")
        if self._tokenizer is None:
            from transformers import AutoTokenizer

            self._tokenizer = _load(AutoTokenizer, self.model_name)
        max_len = min(_TEXT_LENGTH, int(self.model.config.text_config.max_position_embeddings))
        tokens = self._tokenizer(list(texts), padding="max_length", truncation=True, max_length=max_len,
                                 return_tensors="pt")
        return l2_normalize(_features(self.model.get_text_features(input_ids=tokens["input_ids"])).numpy())
