"""FB hyperparameters as one flat dataclass, with the paper's settings and a CPU-sized preset.

The model's ``config.json`` is this dataclass (plus the domain), so a checkpoint says exactly how to
rebuild its networks without importing the training code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rlzero.configs import Config, from_preset


@dataclass
class FBConfig(Config):
    """Everything needed to build and train an FB agent.

    Layer counts are hidden layers along one input-to-output path. F and the actor start with two
    embeddings (of (s, a) and (s, z) for F; of (s, z) and s for the actor), each ``Linear -> LayerNorm
    -> tanh -> Linear -> ReLU`` to half width, concatenated back to full width; the remaining
    ``layers - 2`` hidden layers are ``Linear -> ReLU``. B is ``Linear -> LayerNorm -> tanh`` followed by
    ``b_layers - 1`` ``Linear -> ReLU`` layers.

    Pessimism ``k`` combines the F heads as ``mean - k * |Q1 - Q2|`` (for two heads ``k = 0.5`` is the
    minimum, ``k = 0`` the mean), for the FB target (``fb_pessimism``) and the actor (``actor_pessimism``).
    The target uses the mean, as Meta Motivo does: the minimum, taken entry-wise over the whole
    successor-measure matrix, compounds through ~1/(1 - discount) backups; on walker it drove the mean
    target M from -2 to -68 over 10k steps, where the true mean is positive.

    Training z's: a share ``z_window_ratio`` of each batch is B averaged over ``z_window`` consecutive
    next-states of one episode (projected to the sphere), the z imitation asks for when it encodes a clip;
    Meta Motivo's tracking prior draws its z's so. Of the rest, ``z_from_b_ratio`` are B of a single
    next-state (a goal) and the others uniform on the sphere.
    """

    obs_dim: int
    action_dim: int
    z_dim: int = 128
    f_hidden: int = 1024
    f_layers: int = 3
    num_f_heads: int = 2
    b_hidden: int = 256
    b_layers: int = 2
    actor_hidden: int = 1024
    actor_layers: int = 3
    batch_size: int = 1024
    discount: float = 0.98
    lr_f_b: float = 3e-4
    lr_actor: float = 3e-4
    target_momentum: float = 0.99
    actor_noise_std: float = 0.2
    actor_noise_clip: float = 0.3
    ortho_coef: float = 1.0
    z_from_b_ratio: float = 0.5
    z_window_ratio: float = 0.0
    z_window: int = 32
    num_steps: int = 2_000_000
    bf16: bool = False
    fb_pessimism: float = 0.0
    actor_pessimism: float = 0.5
    obs_norm: bool = False

    def __post_init__(self) -> None:
        if self.obs_dim <= 0 or self.action_dim <= 0 or self.z_dim <= 0:
            raise ValueError(f"obs_dim, action_dim and z_dim must be positive, got {self}")
        if self.f_layers < 2 or self.actor_layers < 2 or self.b_layers < 1:
            raise ValueError("f_layers and actor_layers must be >= 2 (the embeddings), b_layers >= 1")
        if self.f_hidden % 2 or self.actor_hidden % 2:
            raise ValueError("f_hidden and actor_hidden must be even (two half-width embeddings)")
        if self.num_f_heads < 1:
            raise ValueError("num_f_heads must be >= 1")
        if not 0.0 <= self.z_from_b_ratio <= 1.0:
            raise ValueError("z_from_b_ratio must lie in [0, 1]")
        if not 0.0 <= self.z_window_ratio <= 1.0:
            raise ValueError("z_window_ratio must lie in [0, 1]")
        if self.z_window < 1:
            raise ValueError("z_window must be >= 1 (next-states per window)")
        if not 0.0 <= self.target_momentum <= 1.0:
            raise ValueError("target_momentum must lie in [0, 1]")


PRESETS: dict[str, dict[str, Any]] = {
    # Table "Hyperparameters for zero-shot RL with FB" of the paper (runs at ~2 steps/s on 2 CPU cores).
    "paper": {},
    # Sized for 2 CPU cores: 52-68 steps/s on two AVX512 cores (two sessions), 30-50 on one beside another job
    # (benchmarks/results/fb_throughput.md); the paper preset runs 0.6-2.7 steps/s in fp32 there.
    "cpu": dict(
        z_dim=50,
        f_hidden=256,
        f_layers=3,
        b_hidden=256,
        b_layers=2,
        actor_hidden=256,
        actor_layers=3,
        batch_size=256,
        num_steps=150_000,
        obs_norm=True,
    ),
}


def preset(name: str, obs_dim: int, action_dim: int, **overrides: Any) -> FBConfig:
    """A named preset for the given dimensions, with any field overridden by keyword."""
    return from_preset(FBConfig, PRESETS, name, "FB", obs_dim=obs_dim, action_dim=action_dim, **overrides)
