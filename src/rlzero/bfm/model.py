"""The inference-only FB model: networks, z inference in closed form, and its on-disk format.

A saved model is a folder with ``config.json`` (format tag, domain, :class:`FBConfig`) and
``model.safetensors`` (the state dict). Loading needs only this module, the networks and the config,
never the training code, so serving a policy cannot drag in optimisers or the data pipeline.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch
from torch import nn

from rlzero.bfm.config import FBConfig
from rlzero.bfm.networks import Actor, BackwardMap, ForwardMap, ObsNormalizer, project_z
from rlzero.files import (
    CONFIG_FILE,
    WEIGHTS_FILE,
    load_model_weights,
    read_model_folder,
    save_model_folder,
)

FORMAT = "rlzero.fb"
FORMAT_VERSION = 1

ArrayLike = np.ndarray | torch.Tensor


class CheckpointError(RuntimeError):
    """A model folder that cannot be loaded as asked; the message names the file at fault."""


def as_tensor(x: ArrayLike) -> torch.Tensor:
    if isinstance(x, torch.Tensor):
        return x.detach().to(torch.float32)
    return torch.as_tensor(np.asarray(x, dtype=np.float32))


def z_from_weighted_b(b: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
    """normalise(E[w(s) B(s)]): the closed form shared by reward, imitation and discriminator inference."""
    return project_z((weights.to(b.dtype).unsqueeze(-1) * b).mean(0))


class FBModel(nn.Module):
    """B, F, the actor and the observation normaliser of a trained FB agent, for inference.

    Public methods take numpy arrays or tensors, one state (``[obs_dim]``) or a batch (``[n, obs_dim]``),
    and return float32 numpy arrays with the same leading shape.
    """

    def __init__(self, cfg: FBConfig, domain: str = "") -> None:
        super().__init__()
        self.cfg = cfg
        self.domain = domain
        # what the model was trained on and for how long (written by the trainer; {} when unknown)
        self.provenance: dict = {}
        self.sha256 = ""  # of the weights file it was loaded from: what artefacts made with it record
        self.obs_normalizer = ObsNormalizer(cfg.obs_dim)
        self.backward_map = BackwardMap(cfg)
        self.forward_map = ForwardMap(cfg)
        self.actor = Actor(cfg)

    # ---- inference -------------------------------------------------------------------------------

    def _states(self, states: ArrayLike) -> torch.Tensor:
        s = as_tensor(states)
        if s.shape[-1] != self.cfg.obs_dim:
            raise ValueError(f"states have dimension {s.shape[-1]}, the model expects {self.cfg.obs_dim}")
        return s

    def backward_raw(self, states: torch.Tensor) -> torch.Tensor:
        """B of raw states, with gradients: for a loss that flows through B (the state encoder's B term)."""
        return self.backward_map(self.obs_normalizer(states))

    @torch.no_grad()
    def backward_torch(self, states: torch.Tensor, chunk: int = 16384) -> torch.Tensor:
        """B of a ``[n, obs_dim]`` tensor, in chunks so that whole datasets fit in memory."""
        out = [self.backward_raw(states[i : i + chunk]) for i in range(0, states.shape[0], chunk)]
        return torch.cat(out) if out else torch.zeros(0, self.cfg.z_dim)

    def backward(self, states: ArrayLike) -> np.ndarray:
        s = self._states(states)
        return self.backward_torch(s.reshape(-1, self.cfg.obs_dim)).reshape(*s.shape[:-1], self.cfg.z_dim).numpy()

    @torch.no_grad()
    def act(self, state: ArrayLike, z: ArrayLike, mean: bool = True) -> np.ndarray:
        """pi_z(s); ``mean=False`` adds the training-time clipped noise (for exploration or diversity)."""
        s = self._states(state)
        zt = as_tensor(z)
        if zt.shape[-1] != self.cfg.z_dim:
            raise ValueError(f"z has dimension {zt.shape[-1]}, the model expects {self.cfg.z_dim}")
        single = s.dim() == 1
        s2, z2 = s.reshape(-1, self.cfg.obs_dim), zt.reshape(-1, self.cfg.z_dim)
        if z2.shape[0] == 1 and s2.shape[0] > 1:
            z2 = z2.expand(s2.shape[0], -1)
        obs = self.obs_normalizer(s2)
        if mean:
            action = self.actor(obs, z2)
        else:
            action = self.actor.sample(obs, z2, self.cfg.actor_noise_std, self.cfg.actor_noise_clip).clamp(-1, 1)
        return (action[0] if single else action).numpy()

    @torch.no_grad()
    def q_values(self, state: ArrayLike, action: ArrayLike, z: ArrayLike) -> np.ndarray:
        """F(s, a, z) . z per head, ``[heads, n]``: the successor-feature value of (s, a) for reward B . z."""
        s = self._states(state).reshape(-1, self.cfg.obs_dim)
        a = as_tensor(action).reshape(-1, self.cfg.action_dim)
        zt = as_tensor(z).reshape(-1, self.cfg.z_dim).expand(s.shape[0], -1)
        f = self.forward_map(self.obs_normalizer(s), a, zt)
        return (f * zt).sum(-1).numpy()

    def project_z(self, z: ArrayLike) -> np.ndarray:
        return project_z(as_tensor(z)).numpy()

    def sample_z(self, n: int, generator: torch.Generator | None = None) -> np.ndarray:
        """``n`` z drawn uniformly on the sqrt(d) sphere (the Gaussian half of FB's training z)."""
        return project_z(torch.randn(n, self.cfg.z_dim, generator=generator)).numpy()

    def reward_inference(self, states: ArrayLike, rewards: ArrayLike, *, center: bool = False) -> np.ndarray:
        """z_r = normalise(E[r(s) B(s)]) over states drawn from the training distribution.

        ``center`` subtracts the sample's mean reward first. In episodes without termination (all of DMC's)
        a constant reward shift changes no policy's ranking, and with exact F and B it shifts every Q by the
        same constant; but it adds E[r] E[B], a pull toward the data's average state, which a learnt F does
        not cancel. The paper's z is the uncentred one (the default).
        """
        s = self._states(states).reshape(-1, self.cfg.obs_dim)
        r = as_tensor(rewards).reshape(-1)
        if r.shape[0] != s.shape[0]:
            raise ValueError(f"{s.shape[0]} states but {r.shape[0]} rewards")
        return z_from_weighted_b(self.backward_torch(s), r - r.mean() if center else r).numpy()

    def goal_inference(self, state: ArrayLike) -> np.ndarray:
        s = self._states(state).reshape(-1, self.cfg.obs_dim)
        if s.shape[0] != 1:
            raise ValueError("goal_inference takes one goal state")
        return project_z(self.backward_torch(s)[0]).numpy()

    def imitation_inference(self, states: ArrayLike) -> np.ndarray:
        """RLZero's closed form: z_imit = normalise(mean over demonstration states of B(s))."""
        s = self._states(states).reshape(-1, self.cfg.obs_dim)
        if s.shape[0] == 0:
            raise ValueError("imitation_inference needs at least one state")
        return z_from_weighted_b(self.backward_torch(s), torch.ones(s.shape[0])).numpy()

    # ---- persistence -----------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> Path:
        """Write ``model.safetensors`` then ``config.json``, each atomically."""
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "domain": self.domain, "config": self.cfg.to_dict(),
                "training": self.provenance}
        return save_model_folder(path, meta, self)

    @classmethod
    def load(
        cls, path: str | os.PathLike, *, expected_domain: str | None = None, expected_obs_dim: int | None = None
    ) -> FBModel:
        """Load a saved model; every failure raises :class:`CheckpointError` naming the file at fault."""
        meta, cfg = read_model_folder(path, fmt=FORMAT, version=FORMAT_VERSION, error=CheckpointError,
                                      what="FB model", parse=lambda m: FBConfig.from_dict(m["config"]))
        cfg_path = Path(path) / CONFIG_FILE
        domain = str(meta.get("domain", ""))
        if expected_domain is not None and domain != expected_domain:
            raise CheckpointError(f"{cfg_path}: checkpoint is for domain {domain!r}, not {expected_domain!r}")
        if expected_obs_dim is not None and cfg.obs_dim != expected_obs_dim:
            raise CheckpointError(
                f"{cfg_path}: checkpoint expects observations of dimension {cfg.obs_dim}, not {expected_obs_dim}"
            )
        model = cls(cfg, domain)
        model.provenance = dict(meta.get("training") or {})
        model.sha256 = str(meta["sha256"][WEIGHTS_FILE])
        load_model_weights(model, path, CheckpointError)
        return model.eval()
