"""The learned in-domain encoder: a small CNN over a stack of k frames that predicts the body's state.

Projection needs frames only on the query side: the CNN maps each query frame stack (the k frames ending
at t, the first repeated where history is short, as in the paper) to the state it shows, and the index
holds states. The stack is what carries velocity (walking and standing can share a pose); ``gap`` spaces
its frames further apart where motion is slow in the image (the cheetah's encoder: 4 control steps, since
its camera follows the body and the speed shows only as the floor sliding under it).

Both sides meet in a *scaled state space*: each state dimension is standardised over the training states,
then divided by the CNN's residual error on held-out frames. The squared distance there is the
prediction's negative log-likelihood under a Gaussian error model, so dimensions a video cannot show
(quadruped's force sensors, the speed of a limb hidden behind another) count little and well-predicted
ones (height, torso angle) count much. The nearest stored state in that space is the projection.

Model folder: ``config.json`` (architecture, statistics, training record) + ``model.safetensors``.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from ..files import WEIGHTS_FILE, load_model_weights, read_model_folder, save_model_folder
from .base import EncoderError, check_frames, resize_batch

FORMAT = "rlzero-state-cnn"
FORMAT_VERSION = 1
MIN_RESIDUAL = 0.05  # in standard deviations: no dimension is trusted more than this


@dataclass
class StateCNNConfig:
    """Architecture and the statistics that map states into the scaled space."""

    domain: str
    state_dim: int
    k: int = 3
    gap: int = 1  # control steps between stacked frames: >1 shows slow image motion (a tracked body's floor)
    size: int = 64
    channels: tuple[int, ...] = (16, 32, 64, 64)
    hidden: int = 256
    pool: int = 0  # >0: the conv features are average-pooled to pool x pool (a larger input keeps a small head)
    crop: float = 1.0  # the central share of a (square) frame it reads: <1 zooms on a small, centred body
    state_mean: list[float] = field(default_factory=list)
    state_std: list[float] = field(default_factory=list)
    residual: list[float] = field(default_factory=list)  # held-out RMS error per dim, in std units

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> StateCNNConfig:
        d = dict(d)
        d["channels"] = tuple(d["channels"])
        return cls(**d)


class StateCNN(nn.Module):
    """(B, 3k, size, size) frames in [0, 1] -> (B, state_dim) standardised state."""

    def __init__(self, cfg: StateCNNConfig) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 3 * cfg.k
        kernels = (4, 4, 3, 3)
        strides = (2, 2, 2, 1)
        for c_out, kernel, stride in zip(cfg.channels, kernels, strides):
            layers += [nn.Conv2d(c_in, c_out, kernel, stride), nn.GroupNorm(8, c_out), nn.SiLU()]
            c_in = c_out
        if cfg.pool:
            layers.append(nn.AdaptiveAvgPool2d(cfg.pool))
        self.conv = nn.Sequential(*layers)
        with torch.no_grad():
            flat = self.conv(torch.zeros(1, 3 * cfg.k, cfg.size, cfg.size)).numel()
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(flat, cfg.hidden), nn.SiLU(), nn.Linear(cfg.hidden, cfg.state_dim))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.conv(x))


def stack_indices(t: torch.Tensor, k: int, gap: int = 1) -> torch.Tensor:
    """(N,) frame positions -> (N, k): k positions ``gap`` apart ending at each, oldest first, clamped at 0
    (the first frame repeated where history is short)."""
    return (t[:, None] + gap * torch.arange(-(k - 1), 1)[None]).clamp(min=0)


def stack_frames(frames: torch.Tensor, k: int, gap: int = 1) -> torch.Tensor:
    """(T, 3, H, W) -> (T, 3k, H, W): the k frames ``gap`` apart ending at each t, oldest first."""
    return frames[stack_indices(torch.arange(len(frames)), k, gap)].flatten(1, 2)


class StateEncoder:
    """Frames -> scaled predicted states, and states -> the same space; one request thread."""

    name = "state-cnn"

    def __init__(self, cfg: StateCNNConfig, net: StateCNN | None = None) -> None:
        self.cfg = cfg
        self.net = (net or StateCNN(cfg)).eval()
        self.training: dict[str, Any] = {}
        self.sha256 = ""  # of the weights it was loaded from (what a video model conditioned on it records)
        self._mean = np.asarray(cfg.state_mean, np.float32)
        self._scale = np.asarray(cfg.state_std, np.float32) * np.maximum(np.asarray(cfg.residual, np.float32),
                                                                         MIN_RESIDUAL)

    @property
    def spec(self) -> dict[str, Any]:
        return {"encoder": self.name, "domain": self.cfg.domain, "k": self.cfg.k, "gap": self.cfg.gap}

    def encode_states(self, states: np.ndarray) -> np.ndarray:
        """States (N, state_dim) in the scaled space the index searches."""
        return ((np.asarray(states, np.float32) - self._mean) / self._scale).astype(np.float32)

    def prepare(self, rgb) -> np.ndarray:
        """RGB frames of any size -> the frames :meth:`predict` reads: cropped to ``cfg.crop`` of the centre
        and resized to ``cfg.size``, as the training renders were."""
        from ..project.video import resize_frames

        return resize_frames(rgb, self.cfg.size, self.cfg.crop)

    @torch.inference_mode()
    def predict(self, frames: np.ndarray, batch: int = 256) -> np.ndarray:
        """Predicted states (T, state_dim) of a clip's uint8 frames as :meth:`prepare` makes them, one per
        frame stack."""
        frames = check_frames(frames)
        if frames.shape[1:3] != (self.cfg.size, self.cfg.size):
            raise EncoderError(f"the state encoder reads {self.cfg.size}x{self.cfg.size} frames, got {frames.shape[1:3]}; "
                               "prepare them with StateEncoder.prepare")
        stacks = stack_frames(resize_batch(frames, self.cfg.size), self.cfg.k, self.cfg.gap)
        out = torch.cat([self.net(stacks[i : i + batch]) for i in range(0, len(stacks), batch)]).numpy()
        return out * np.asarray(self.cfg.state_std, np.float32) + self._mean

    def encode_clip(self, frames: np.ndarray) -> np.ndarray:
        """A clip's frames in the scaled space (T, state_dim)."""
        return self.encode_states(self.predict(frames))

    def save(self, folder: str | os.PathLike) -> Path:
        """``config.json`` (with the ``training`` record) + ``model.safetensors``, each written atomically."""
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "domain": self.cfg.domain,
                "config": asdict(self.cfg), "training": self.training}
        return save_model_folder(folder, meta, self.net)

    @classmethod
    def load(cls, folder: str | os.PathLike, expected_domain: str | None = None) -> StateEncoder:
        meta, cfg = read_model_folder(folder, fmt=FORMAT, version=FORMAT_VERSION, error=EncoderError,
                                      what="state encoder", parse=lambda m: StateCNNConfig.from_dict(m["config"]),
                                      hint="make one with `rlzero ground --domain DOMAIN --publish`")
        if expected_domain is not None and cfg.domain != expected_domain:
            raise EncoderError(f"{Path(folder) / 'config.json'}: a {cfg.domain} state encoder, not {expected_domain}")
        net = StateCNN(cfg)
        load_model_weights(net, folder, EncoderError)
        encoder = cls(cfg, net)
        encoder.training = meta.get("training", {})
        encoder.sha256 = meta["sha256"][WEIGHTS_FILE]
        return encoder
