"""RLZero end to end: load a domain's artefacts once, then video (or prompt) -> policy, no training.

    rz = RLZero.load("walker")
    result = rz.from_video("clip.mp4")
    result.policy.rollout(task="stand")

The command line (`rlzero imitate`, `rlzero prompt`) and the demo are thin shells over this class.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from safetensors.numpy import save_file

from .artifacts import bfm_dir, index_dir, missing_bfm_message, missing_index_message
from .bfm import FBModel
from .data import Dataset
from .envs import get_domain
from .evaluate.video import rollout_frames, write_video
from .evaluate.zero_shot import INFERENCE_FILE, InferenceData
from .imitate import Policy, infer_z
from .project import Projection, ProjectionIndex, load_video, project_video, side_by_side

DEFAULT_ENCODER = "pixels"


class ArtefactError(RuntimeError):
    """A trained artefact RLZero needs is missing; the message names the command that makes it."""


@dataclass
class Result:
    policy: Policy
    projection: Projection
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def z(self) -> np.ndarray:
        return self.policy.z


class RLZero:
    """A domain's FB model and frame index, loaded once and reused for every request."""

    def __init__(self, model: FBModel, index: ProjectionIndex, dataset_states: np.ndarray) -> None:
        self.model = model
        self.index = index
        self.dataset_states = dataset_states
        self.domain = model.domain

    @classmethod
    def load(cls, domain: str, *, model_dir: str | Path | None = None, index_dataset: str | Path | None = None,
             encoder: str = DEFAULT_ENCODER, k: int = 3, kind: str = "exact") -> RLZero:
        get_domain(domain)
        model_dir = Path(model_dir) if model_dir else bfm_dir(domain)
        if not (model_dir / "config.json").exists():
            raise ArtefactError(missing_bfm_message(domain) if model_dir == bfm_dir(domain)
                                else f"{model_dir} holds no FB model (config.json missing)")
        model = FBModel.load(model_dir, expected_domain=domain)
        root = Path(index_dataset) if index_dataset else index_dir(domain)
        if not (root / "manifest.json").exists():
            raise ArtefactError(missing_index_message(domain) if root == index_dir(domain)
                                else f"{root} is not an rlzero dataset; cut an index out of a rendered one with "
                                     f"`rlzero publish-index --dataset DIR --out {root}`")
        ds = Dataset.open(root)
        if ds.domain != domain:
            raise ArtefactError(f"{root} holds {ds.domain} data, not {domain}")
        index = ProjectionIndex.load(ds, encoder, k=k, kind=kind)
        inference = model_dir / INFERENCE_FILE
        states = InferenceData.load(inference).states if inference.exists() else ds.load(keys=("state",))["state"]
        return cls(model, index, states)

    def from_video(self, video: str | Path | np.ndarray, *, method: str = "closed_form") -> Result:
        """Project every frame of ``video`` (a path, or frames) onto the dataset and imitate the states."""
        timings: dict[str, float] = {}
        start = time.perf_counter()
        frames = load_video(video) if isinstance(video, (str, Path)) else video
        timings["load_video_s"] = time.perf_counter() - start
        start = time.perf_counter()
        projection = project_video(frames, self.index)
        timings["project_s"] = time.perf_counter() - start
        start = time.perf_counter()
        z = infer_z(self.model, projection.states, method, self.dataset_states)
        timings["imitate_s"] = time.perf_counter() - start
        return Result(Policy(self.model, z), projection, timings)

    def from_prompt(self, prompt: str) -> Result:
        """Imagine a video of ``prompt``, then :meth:`from_video` on it."""
        raise ArtefactError(
            "prompts need a text-video encoder and a trained imagination model, and neither is available "
            "here: no video-language weights can be downloaded on this machine and `rlzero train-imagine` "
            f"is not built yet. Pass a video of the behaviour instead: `rlzero imitate VIDEO --domain {self.domain}`."
        )


def write_outputs(result: Result, out: Path, *, task: str | None, seed: int) -> dict:
    """Side-by-side picture, rollout video, z and summary.json of one request."""
    out.mkdir(parents=True, exist_ok=True)
    side_by_side(result.projection, out / "projection.png")
    start = time.perf_counter()
    episode = result.policy.rollout(task=task, episodes=1, seed=seed)
    result.timings["rollout_s"] = time.perf_counter() - start
    write_video(out / "behaviour.mp4", rollout_frames(result.policy.domain, episode.physics[0]))
    write_video(out / "query.mp4", result.projection.query_frames, fps=10)
    save_file({"z": result.z.astype("float32")}, str(out / "z.safetensors"))
    sims = result.projection.similarities
    summary = {
        "domain": result.policy.domain,
        "frames": int(len(sims)),
        "timings_s": {k.removesuffix("_s"): round(v, 4) for k, v in result.timings.items()},
        "similarity": {"mean": float(sims.mean()), "min": float(sims.min()), "per_frame": sims.round(4).tolist()},
        "dataset_indices": result.projection.indices.tolist(),
        "task": task,
        "return": float(episode.returns[0]) if task else None,
        "outputs": {name: str(out / name) for name in
                    ("projection.png", "behaviour.mp4", "query.mp4", "z.safetensors", "summary.json")},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary
