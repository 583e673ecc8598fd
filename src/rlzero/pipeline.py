"""RLZero end to end: load a domain's artefacts once, then video (or prompt) -> policy, no training.

    rz = RLZero.load("walker")
    result = rz.from_video("clip.mp4")
    result.policy.rollout(task="stand")

The command line (`rlzero imitate`, `rlzero prompt`) and the demo are thin shells over this class.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from .artifacts import (
    bfm_dir,
    grounding_dir,
    index_dir,
    language_dir,
    missing_bfm_message,
    missing_grounding_message,
    missing_index_message,
    missing_language_message,
    missing_repertoire_message,
    repertoire_dir,
    state_encoder_dir,
)
from .bfm import FBModel
from .data import Dataset
from .data.render import render_physics
from .encoders import EncoderError
from .encoders.text import TextEncoder
from .envs import get_domain
from .evaluate.video import rollout_frames, write_strip, write_video
from .evaluate.zero_shot import INFERENCE_FILE, InferenceData
from .files import atomic_write_text, save_tensors
from .imagine import ImagineError
from .imagine.inference import Imaginer
from .imagine.mapper import LatentMapper
from .imitate import IMAGINED_METHOD, Policy, TrackingPolicy, default_method, infer_z, tracking_policy
from .imitate.kernel import KernelSample
from .imitate.matching import MatchingConfig, MatchingSample
from .imitate.profile import ProfileSample
from .imitate.repertoire import Repertoire, RepertoireConfig, RepertoireError, build_repertoire
from .imitate.search import search_z
from .language.bridge import load_bridge
from .language import DEFAULT_ROUTE, ROUTES
from .language.build import load_mapper
from .language.library import CaptionLibrary, LanguageError
from .language.sides import named
from .project import Projection, ProjectionIndex, load_video, side_by_side
from .project.video import conversion_note
from .project.grounding import GroundingError, physics_from_qpos
from .project.projection import FrameIndexProjector
from .project.pose_index import PoseIndex
from .project.state_index import ENCODER_NAME, StateIndex

#: The learned state encoder over the grounding set: on held-out clips of every domain it projects
#: closer to the true states than frame retrieval on the committed frame index
#: (benchmarks/results/grounding_quality.md). ``encoder="pixels"`` etc. select the paper's frame-stack
#: retrieval, on the committed frame index or any rendered dataset (``index_dataset``).
DEFAULT_ENCODER = ENCODER_NAME
Projector = StateIndex | PoseIndex | FrameIndexProjector
GOAL_CANDIDATES = 2  # goal z's of the most often projected states, among the search's candidates
SHOWN_FRAMES = 64  # frames of the retrieved clips rendered for the outputs


class ArtefactError(RuntimeError):
    """A trained artefact RLZero needs is missing; the message names the command that makes it."""


@dataclass
class Result:
    """One request's policy, its projection, the stage timings, and (for a prompt) the imagined video."""

    policy: Policy
    projection: Projection
    timings: dict[str, float] = field(default_factory=dict)
    imagined: np.ndarray | None = None  # [T, 64, 64, 3] uint8 frames the imagination model made
    projected_onto: str = ""  # what the projection searched (the grounding set, or a frame index)
    imitation: dict = field(default_factory=dict)  # the method, and for ``search`` the candidates' scores
    low_similarity: float | None = None  # the projector's warning threshold on the mean similarity
    prompt: dict = field(default_factory=dict)  # for a text prompt: its route, nearest captions, warning

    @property
    def z(self) -> np.ndarray:
        return self.policy.z


class RLZero:
    """A domain's FB model and projection index, loaded once and reused for every request."""

    def __init__(self, model: FBModel, projector: Projector, dataset_states: np.ndarray) -> None:
        self.model = model
        self.projector = projector
        self.dataset_states = dataset_states
        self.domain = model.domain
        self._imaginer: Imaginer | None = None
        self._libraries: dict[str, CaptionLibrary] = {}
        self._absent: dict[str, tuple[list[str], np.ndarray]] = {}  # per library kind, its absent phrasings
        self._text = TextEncoder()  # weights load on the first prompt
        self._mapper: LatentMapper | None = None
        self._bridge: LatentMapper | None = None
        self._kernel: KernelSample | None = None
        self._matching: MatchingSample | None = None
        self._profile: ProfileSample | None = None
        self._repertoire: Repertoire | None = None
        self.matching = MatchingConfig.measured(model.domain)  # the matching method's; set before its first request

    @classmethod
    def load(cls, domain: str, *, model_dir: str | Path | None = None, index_dataset: str | Path | None = None,
             encoder: str | None = None, k: int = 3, kind: str = "chunked", threads: int | None = 1,
             mirror: bool | None = None, snap: bool = False) -> RLZero:
        """The committed FB model and, by default, the grounding set searched with the state encoder.

        ``encoder="pose"`` searches the stickman's grounding set by body pose instead (a person's video;
        ``mirror`` None tries both facings, see :mod:`rlzero.project.pose_index`). Another frame encoder
        (pixels, efficientnet-lite0, siglip) selects the paper's frame-stack retrieval over the committed
        frame index or the rendered dataset ``index_dataset`` (which implies ``pixels`` when none is named).

        ``snap`` imitates the grounding states nearest the state encoder's predictions instead of the
        predictions themselves (:mod:`rlzero.project.state_index` says which earned more).

        ``threads`` sets torch's thread count for the process (None leaves it): the request-time networks
        are small, and with two threads on cores other jobs keep busy one request's imitation took 48-186 s
        instead of 0.7 s; with one it took 2 s and gave the same z.
        """
        get_domain(domain)
        if threads is not None:
            torch.set_num_threads(threads)
        encoder = encoder or ("pixels" if index_dataset else DEFAULT_ENCODER)
        model_dir = Path(model_dir) if model_dir else bfm_dir(domain)
        if not (model_dir / "config.json").exists():
            raise ArtefactError(missing_bfm_message(domain) if model_dir == bfm_dir(domain)
                                else f"{model_dir} holds no FB model (config.json missing)")
        model = FBModel.load(model_dir, expected_domain=domain)
        inference = model_dir / INFERENCE_FILE
        if mirror is not None and encoder != "pose":
            raise ValueError("mirror applies to the pose encoder only (a person's video)")
        if encoder == ENCODER_NAME or (encoder == "pose" and index_dataset is None):  # the grounding set
            projector = cls._grounding_projector(domain, encoder, index_dataset, mirror, snap)
            states = InferenceData.load(inference, domain).states if inference.exists() else projector.grounding.states
            return cls(model, projector, states)
        root = Path(index_dataset) if index_dataset else index_dir(domain)
        if not (root / "manifest.json").exists():
            raise ArtefactError(missing_index_message(domain) if root == index_dir(domain)
                                else f"{root} is not an rlzero dataset; cut an index out of a rendered one with "
                                     f"`rlzero publish-index --dataset DIR --out {root}`")
        ds = Dataset.open(root)
        if ds.domain != domain:
            raise ArtefactError(f"{root} holds {ds.domain} data, not {domain}")
        index = ProjectionIndex.load(ds, encoder, k=k, kind=kind)
        states = InferenceData.load(inference, domain).states if inference.exists() else ds.load(keys=("state",))["state"]
        return cls(model, FrameIndexProjector(index), states)

    @staticmethod
    def _grounding_projector(domain: str, encoder: str, index_dataset: str | Path | None, mirror: bool | None,
                             snap: bool) -> StateIndex | PoseIndex:
        """The projector onto the committed grounding set: by pose (a person's video) or the state encoder."""
        if encoder == "pose":
            if domain != "stickman":
                raise ArtefactError(f"the pose encoder matches a person's keypoints with the stickman's; {domain} "
                                    "has no keypoints of a human body (use --domain stickman)")
            try:
                return PoseIndex.load(domain, mirror=mirror)
            except GroundingError as exc:
                raise ArtefactError(str(exc)) from exc
        if index_dataset is not None:
            raise ArtefactError(f"the {ENCODER_NAME} encoder projects onto the grounding set, not onto a frame "
                                f"dataset; name a frame encoder (pixels, efficientnet-lite0) for {index_dataset}")
        try:
            return StateIndex.load(domain, snap=snap)
        except (GroundingError, EncoderError) as exc:
            if not grounding_dir(domain).exists() or not state_encoder_dir(domain).exists():
                raise ArtefactError(missing_grounding_message(domain)) from exc
            raise ArtefactError(str(exc)) from exc

    def from_video(self, video: str | Path | np.ndarray, *, method: str | None = None,
                   with_frames: bool = True) -> Result:
        """Project every frame of ``video`` (a path, or frames) onto the dataset and imitate the states
        with ``method`` (by default the one measured best for this domain and projector, ``default_method``).

        The retrieved dataset frames (for the side-by-side picture) are read after the policy exists,
        timed apart as ``frames_s``: the policy needs states only, and each episode's frames are a 12 MB
        chunk to decode. ``with_frames=False`` skips them.
        """
        if not isinstance(video, (str, Path, np.ndarray, list, tuple)):
            raise TypeError(f"video must be a path or frames (an array [T, H, W, 3] or a list of frames), "
                            f"not {type(video).__name__}")
        timings: dict[str, float] = {}
        start = time.perf_counter()
        frames = load_video(video) if isinstance(video, (str, Path)) else video
        timings["load_video_s"] = time.perf_counter() - start
        start = time.perf_counter()
        projection = self.projector.project(frames, with_frames=False)
        timings["project_s"] = time.perf_counter() - start
        if note := conversion_note(frames):
            projection.info["converted"] = note
        start = time.perf_counter()
        policy, chosen = self.imitate(projection, method or self.default_method)
        timings["imitate_s"] = time.perf_counter() - start
        if with_frames:
            start = time.perf_counter()
            projection.retrieved_frames = self.projector.frames(projection.indices)
            timings["frames_s"] = time.perf_counter() - start
        return Result(policy, projection, timings, projected_onto=self.projector.describe(),
                      imitation=chosen, low_similarity=self.projector.low_similarity)

    @property
    def default_method(self) -> str:
        """How a video is imitated when no method is named (:func:`rlzero.imitate.default_method`)."""
        return default_method(self.domain, getattr(self.projector, "name", ""))

    def imitate(self, projection: Projection, method: str) -> tuple[Policy, dict]:
        """A policy imitating the projected states, and what chose it (for ``search``: every candidate's score)."""
        if method == "tracking":
            return tracking_policy(self.model, projection.states, self.dataset_states), {"method": method}
        if method == "kernel":
            z = self.kernel_sample().z(self.projector.embed(np.asarray(projection.states, np.float32)))
            return Policy(self.model, z), {"method": method}
        if method == "profile":
            return Policy(self.model, self.profile_sample().z(projection.states)), {"method": method}
        if method == "matching":
            z = self.matching_sample().z(self.model, projection.states, self.matching)
            return Policy(self.model, z), {"method": method, "starts": self.matching.starts}
        if method == "repertoire":
            table = self.repertoire()
            rows, distances = table.nearest(projection.states)
            return Policy(self.model, table.z[rows[0]].copy()), {
                "method": method, "row": int(rows[0]), "distance": round(float(distances[0]), 3)}
        if method != "search":
            z = infer_z(self.model, projection.states, method, self.dataset_states, self.projector.embed)
            return Policy(self.model, z), {"method": method}
        self._check_grounding_model("the search method")
        candidates = {"closed form": infer_z(self.model, projection.states, "closed_form")}
        candidates.update(self.projector.candidates(projection))
        rows, first, counts = np.unique(projection.indices, return_index=True, return_counts=True)
        for j in np.argsort(-counts, kind="stable")[:GOAL_CANDIDATES]:
            candidates[f"goal z (state {int(rows[j])})"] = self.model.goal_inference(projection.states[first[j]])
        found = search_z(self.model, candidates, projection.states, self.projector.embed)
        return Policy(self.model, found.z), {"method": method, "chosen": found.name,
                         "scores": {k: round(v, 3) for k, v in found.scores.items()}}

    def _check_grounding_model(self, what: str) -> None:
        """``what`` takes z's from the grounding rollouts: refuse them if another FB model made them."""
        grounding = getattr(self.projector, "grounding", None)
        if grounding is not None:
            try:
                grounding.check_model(self.model.sha256, what)
            except GroundingError as exc:
                raise ArtefactError(str(exc)) from exc

    def kernel_sample(self) -> KernelSample:
        """rho as the kernel method reads it, computed on the first kernel request and kept."""
        if self._kernel is None:
            self._kernel = KernelSample.of(self.model, self.dataset_states, self.projector.embed)
        return self._kernel

    def matching_sample(self) -> MatchingSample:
        """rho as distribution matching reads it (E_rho[B B^T]), computed on the first matching request and kept."""
        if self._matching is None:
            self._matching = MatchingSample.of(self.model, self.dataset_states, self.matching)
        return self._matching

    def profile_sample(self) -> ProfileSample:
        """rho as the profile method reads it (normalised, through B), computed on the first profile request and
        kept."""
        if self._profile is None:
            self._profile = ProfileSample.of(self.model, self.dataset_states)
        return self._profile

    def repertoire(self) -> Repertoire:
        """The domain's repertoire (:mod:`rlzero.imitate.repertoire`), loaded and checked on first use."""
        if self._repertoire is None:
            folder = repertoire_dir(self.domain)
            if not folder.exists():
                raise ArtefactError(missing_repertoire_message(self.domain))
            try:
                self._repertoire = Repertoire.load(folder, self.domain, model_sha256=self.model.sha256)
            except RepertoireError as exc:
                raise ArtefactError(str(exc)) from exc
        return self._repertoire

    def build_repertoire(self, cfg: RepertoireConfig = RepertoireConfig(),
                         progress: Callable[[int, int], None] | None = None) -> Repertoire:
        """Propose reward-free z's for this model and observe each in the simulator (offline; minutes)."""
        grounding = getattr(self.projector, "grounding", None)
        if grounding is None:
            raise ArtefactError("a repertoire is built from the grounding set; load the pipeline with its default "
                                "encoder")
        self._check_grounding_model("a repertoire")

        def match(states: np.ndarray) -> np.ndarray:
            return self.matching_sample().z(self.model, states, self.matching)

        return build_repertoire(self.model, grounding.states, grounding.episode, grounding.z, self.dataset_states,
                                match, cfg, self.model.sha256, progress)

    def imaginer(self) -> Imaginer:
        """The domain's video model and clip encoder, loaded on first use (video requests never need it)."""
        if self._imaginer is None:
            try:
                self._imaginer = Imaginer.load(self.domain)
            except (ImagineError, EncoderError) as exc:
                raise ArtefactError(str(exc)) from exc
        return self._imaginer

    def library(self, kind: str) -> CaptionLibrary:
        """A caption library (``grounding`` clips or z ``behaviours``), loaded and verified on first use."""
        if kind not in self._libraries:
            folder = language_dir(self.domain) / kind
            if not folder.exists():
                raise ArtefactError(missing_language_message(self.domain))
            try:
                self._libraries[kind] = CaptionLibrary.load(folder, grounding_dir(self.domain),
                                                            expected_domain=self.domain)
            except LanguageError as exc:
                raise ArtefactError(str(exc)) from exc
        return self._libraries[kind]

    def embed_prompt(self, prompt: str) -> np.ndarray:
        if not isinstance(prompt, str) or not prompt.strip():
            raise ValueError("the prompt is empty; say what the agent should do, e.g. \"stand up\"")
        return self._embed([prompt.strip()])[0]

    def _embed(self, texts: list[str]) -> np.ndarray:
        try:
            return self._text.encode(texts)
        except EncoderError as exc:
            raise ArtefactError(str(exc)) from exc

    def absent_phrases(self, kind: str) -> tuple[list[str], np.ndarray]:
        """The phrasings of what the ``kind`` library holds no clip of, with their embeddings, computed once: a
        prompt nearer one of them than every caption is warned that the library cannot do it."""
        if kind not in self._absent:
            phrases = self.library(kind).absent_phrases()
            self._absent[kind] = (phrases, self._embed(phrases) if phrases else np.zeros((0, 0), np.float32))
        return self._absent[kind]

    def mapper(self) -> LatentMapper:
        """The caption -> z mapper beside the caption libraries (imagination-free RLZero), loaded on first use."""
        if self._mapper is None:
            try:
                self._mapper = load_mapper(language_dir(self.domain), self.model)
            except ImagineError as exc:
                raise ArtefactError(str(exc)) from exc
        return self._mapper

    def from_prompt(self, prompt: str, *, method: str = IMAGINED_METHOD, route: str = DEFAULT_ROUTE,
                    with_frames: bool = True) -> Result:
        """A policy for a text prompt.

        ``route="behaviours"`` (default, offline): the z whose own rollout is captioned nearest the prompt;
        where several are about as near, the most typical (:meth:`CaptionLibrary.typical`) of those whose
        caption the library's check rollouts earned most often (:attr:`Match.steadiest`).
        ``route="captions"``: the nearest captioned clips of the grounding set stand in for the imagined
        clip, and their states are imitated like a projected video's. ``route="mapper"``: the prompt's
        embedding mapped to z. ``Result.imagined`` holds frames of the matched clips, rendered from their
        joint positions, and ``Result.prompt`` the nearest captions.
        ``route="imagine"``: the paper's chain, a video model imagines a clip that is projected and imitated.
        The prompt reaches the video model through its encoder's text tower, or, for an encoder without one
        (the committed walker model's EfficientNet-Lite0), through the text bridge learnt from the agent's
        captioned clips (:mod:`rlzero.language.bridge`).
        """
        if route not in ROUTES:
            raise ValueError(f"unknown route {route!r}; choose one of: {', '.join(ROUTES)}")
        if route in ("behaviours", "mapper") and method != IMAGINED_METHOD:
            raise ValueError(f"the {route} route gives a z without imitating states, so method {method!r} does "
                             "not apply; use route 'captions' or 'imagine' to choose an imitation method")
        if route != "imagine":
            return self._from_captions(prompt, route, method, with_frames)
        imaginer = self.imaginer()
        start = time.perf_counter()
        try:
            if imaginer.encoder.has_text:
                frames = imaginer.from_text(prompt)
            else:
                frames = imaginer.model.imagine(self.bridge(imaginer).infer(self.embed_prompt(prompt)))
        except (ImagineError, EncoderError) as exc:
            raise ArtefactError(str(exc)) from exc
        return self._from_imagined(frames, time.perf_counter() - start, method)

    def bridge(self, imaginer: Imaginer) -> LatentMapper:
        """The caption -> clip embedding bridge of a video model without a text tower, loaded on first use."""
        if self._bridge is None:
            try:
                self._bridge = load_bridge(language_dir(self.domain), self.domain)
            except ImagineError as exc:
                raise ArtefactError(str(exc)) from exc
            if self._bridge.cfg.z_dim != imaginer.model.cfg.embed_dim:
                raise ArtefactError(f"the text bridge gives {self._bridge.cfg.z_dim}-d embeddings, the video model "
                                    f"takes {imaginer.model.cfg.embed_dim}-d ones; remake it with `rlzero caption "
                                    f"--domain {self.domain} --publish`")
        return self._bridge

    def from_video_prompt(self, video: str | Path | np.ndarray, *, method: str = IMAGINED_METHOD) -> Result:
        """A reference video as the prompt: embed it, imagine the domain's version, project and imitate that."""
        imaginer = self.imaginer()
        start = time.perf_counter()
        frames = imaginer.from_video(video)
        return self._from_imagined(frames, time.perf_counter() - start, method)

    def _from_captions(self, prompt: str, route: str, method: str, with_frames: bool) -> Result:
        """``captions``: imitate the states of the nearest grounding clips (``method``); ``behaviours``: the z
        whose rollouts are captioned nearest, as it ran; ``mapper``: the prompt's embedding mapped to z."""
        start = time.perf_counter()
        embedding = self.embed_prompt(prompt)
        kind = "grounding" if route == "captions" else "behaviours"
        library = self.library(kind)
        found = library.match(embedding, self.absent_phrases(kind), named(prompt))
        timings = {"match_s": time.perf_counter() - start}
        if kind == "grounding":
            if not isinstance(self.projector, StateIndex):
                raise ArtefactError("the captions route imitates grounding states: load the default projector "
                                    "(no --encoder or --index-dataset)")
            rows = np.concatenate([library.clip_rows[c] for c in found.clips])
            per_clip = [len(library.clip_rows[c]) for c in found.clips]
            states, physics = self.projector.grounding.states[rows], self.projector.grounding.physics(rows)
        else:
            rows = np.repeat(found.clips, library.shown.shape[1])
            per_clip = [library.shown.shape[1]] * len(found.clips)
            states = library.shown_states[found.clips].reshape(len(rows), -1)
            physics = physics_from_qpos(self.domain, library.shown[found.clips].reshape(len(rows), -1))
        sims = np.repeat(found.scores, per_clip).astype(np.float32)
        projection = Projection(states, physics, rows, sims, np.ones(len(rows), bool),
                                np.zeros((0, 64, 64, 3), np.uint8), None)
        start = time.perf_counter()
        if route == "mapper":
            policy, chosen = Policy(self.model, self.mapper().infer(embedding)), {"method": "mapper"}
        elif route == "behaviours":
            steadiest = found.steadiest
            clip = library.typical(steadiest)
            policy = Policy(self.model, library.source_z[clip])
            chosen = {"method": "replay", "rollout": clip, "matched_rollouts": int(len(found.clips)),
                      "steadiest_rollouts": int(len(steadiest))}
        else:
            policy, chosen = self.imitate(projection, method)
        timings["imitate_s"] = time.perf_counter() - start
        result = Result(policy, projection, timings, projected_onto=library.meta["source"],
                        imitation=chosen)
        result.prompt = {"route": route, "text": prompt, "clips": int(len(found.clips)),
                         "best_cosine": round(found.best, 4),
                         "nearest_captions": [[c, round(s, 4)] for c, s in found.nearest],
                         "kept_to_sides": [list(side) for side in found.kept_to],
                         "warning": found.warning()}
        if with_frames:
            start = time.perf_counter()
            shown = np.linspace(0, len(rows) - 1, min(SHOWN_FRAMES, len(rows))).round().astype(int)
            result.imagined = render_physics(self.domain, physics[shown])
            timings["frames_s"] = time.perf_counter() - start
        return result

    def _from_imagined(self, frames: np.ndarray, imagine_s: float, method: str) -> Result:
        result = self.from_video(frames, method=method)
        result.imagined = frames
        result.timings = {"imagine_s": imagine_s, **result.timings}
        return result


STILL_CLIP = 1.0  # mean absolute change between consecutive 64x64 frames (0-255) below which a clip is still


def clip_motion(frames: np.ndarray) -> float:
    """Mean absolute change between consecutive frames (0-255 scale); 0 for a single frame."""
    frames = np.asarray(frames, np.float32)
    return float(np.abs(np.diff(frames, axis=0)).mean()) if len(frames) > 1 else 0.0


def projection_warnings(indices: np.ndarray, frames: np.ndarray | None = None,
                        similarities: np.ndarray | None = None, low_similarity: float | None = None,
                        info: dict | None = None) -> list[str]:
    """What a user should know about a projection before trusting its policy.

    A moving clip whose frames all retrieve one or two states (at most one per 16 frames) gives the z of a
    pose, not of a motion: the index holds nothing close to it and its nearest states are one and the same.
    A still clip (``frames`` barely change, see :func:`clip_motion`) rightly projects onto one pose and is
    not flagged. A mean similarity below the projector's ``low_similarity`` says the index holds nothing close.
    A pose projection in which few frames had a confident detection (``info``) rests on filled-in keypoints.
    """
    warnings = []
    if (info or {}).get("converted"):
        warnings.append(info["converted"])
    rate = (info or {}).get("detection_rate")
    if rate is not None and rate < PoseIndex.low_detection:
        warnings.append(f"a body was detected with confidence in {rate:.0%} of the frames; the others' keypoints were "
                        "filled in from their neighbours in time, so the projection may miss parts of the motion "
                        "(a body seen small, cut off, lying or turned away is detected less often)")
    distinct = len(np.unique(indices))
    still = frames is not None and clip_motion(frames) < STILL_CLIP
    if len(indices) >= 16 and distinct <= len(indices) // 16 and not still:
        warnings.append(f"the projection mapped all {len(indices)} frames of a moving clip to {distinct} state(s), so "
                        "z imitates a pose, not a motion; the index holds nothing like it (see projection.png)")
    if low_similarity is not None and similarities is not None and float(np.mean(similarities)) < low_similarity:
        warnings.append(f"mean similarity {float(np.mean(similarities)):.2f} is low: the index holds nothing close to "
                        "what the frames show (a motion it lacks, or another body, camera or style), so the "
                        "projected states may be far from the clip's")
    return warnings


OUTPUT_FILES = ("projection.png", "behaviour.mp4", "behaviour.png", "query.mp4", "imagined.mp4", "projected.mp4",
                "z.safetensors", "summary.json")


def write_outputs(result: Result, out: Path, *, task: str | None, seed: int) -> dict:
    """Side-by-side picture, query / imagined / projected / rollout videos, z and summary.json of one
    request; summary["outputs"] lists the files written."""
    out.mkdir(parents=True, exist_ok=True)
    for name in OUTPUT_FILES:  # a reused folder must not keep another request's imagined or projected video
        (out / name).unlink(missing_ok=True)
    written = []
    has_query = len(result.projection.query_frames) > 0  # a text prompt retrieved states: no query video
    if has_query:
        side_by_side(result.projection, out / "projection.png")
        written.append("projection.png")
    start = time.perf_counter()
    episode = result.policy.rollout(task=task, episodes=1, seed=seed)
    result.timings["rollout_s"] = time.perf_counter() - start
    start = time.perf_counter()
    write_video(out / "behaviour.mp4", rollout_frames(result.policy.domain, episode.physics[0]))
    write_strip(out / "behaviour.png", result.policy.domain, episode.physics[0])
    result.timings["render_s"] = time.perf_counter() - start
    written += ["behaviour.mp4", "behaviour.png"]
    if has_query:
        write_video(out / "query.mp4", result.projection.query_frames, fps=10)
        written.append("query.mp4")
    if result.imagined is not None:
        write_video(out / "imagined.mp4", result.imagined, fps=10)
        written.append("imagined.mp4")
    if result.projection.retrieved_frames is not None:
        write_video(out / "projected.mp4", result.projection.retrieved_frames, fps=10)
        written.append("projected.mp4")
    _save_z(result.policy, out / "z.safetensors")
    written += ["z.safetensors", "summary.json"]
    sims = result.projection.similarities
    summary = {
        "domain": result.policy.domain,
        "frames": int(len(sims)),
        "projected_onto": result.projected_onto,
        "imitation": result.imitation,
        "timings_s": {k.removesuffix("_s"): round(v, 4) for k, v in result.timings.items()},
        "similarity": {"mean": float(sims.mean()), "min": float(sims.min()), "per_frame": sims.round(4).tolist()},
        "dataset_indices": result.projection.indices.tolist(),
        "distinct_states": int(len(np.unique(result.projection.indices))),
        **({"projection": result.projection.info} if result.projection.info else {}),
        "warnings": (projection_warnings(result.projection.indices, result.projection.query_frames, sims,
                                         result.low_similarity, result.projection.info) if has_query else [])
                    + ([result.prompt["warning"]] if result.prompt.get("warning") else []),
        "task": task,
        "return": float(episode.returns[0]) if task else None,
        **({"prompt": result.prompt} if result.prompt else {}),
        "outputs": {name: str(out / name) for name in written},
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
    return summary


def _save_z(policy: Policy, path: Path) -> None:
    """z, and for a tracking policy its schedule and the standardised clip states that pick a row of it."""
    tensors = {"z": policy.z.astype("float32")}
    if isinstance(policy, TrackingPolicy):
        tensors.update(schedule=policy.schedule.astype("float32"), phase_keys=policy.phases.keys,
                       phase_mean=policy.phases.mean, phase_scale=policy.phases.scale)
    save_tensors(path, tensors)
