"""What the page asks for, independent of HTTP: which domains are served, each domain's artefacts
loaded once (lazily) and reused, and one request turned into an output folder and a JSON answer.

The HTTP layer runs :meth:`Service.run` in worker processes (:mod:`rlzero.web.workers`), each with its own
Service; a request's stage is written to its folder's ``progress.json`` as it goes, for the page to poll.
"""

from __future__ import annotations

import re
import shutil
import threading
import time
import uuid
import json
import os
from collections.abc import Callable
from pathlib import Path

from ..artifacts import bfm_dir, grounding_dir, missing_bfm_message, missing_grounding_message, state_encoder_dir
from ..envs import DOMAINS, get_domain
from ..files import atomic_write_text
from ..pipeline import Result, RLZero, write_outputs
from .uploads import UploadError

# files of an output folder the page shows, by the role it shows them in
FILES = {"query": "query.mp4", "imagined": "imagined.mp4", "projected": "projected.mp4",
         "projection": "projection.png", "behaviour": "behaviour.mp4", "z": "z.safetensors",
         "summary": "summary.json"}
MAX_PROMPT_CHARS = 500
#: projections a video request may name besides the default: a person's video onto the stickman by pose
ENCODERS: dict[str, tuple[str, ...]] = {d: ("state-cnn", "pose") if d == "stickman" else ("state-cnn",)
                                        for d in DOMAINS}
REQUEST_ID = re.compile(r"[0-9a-f]{12}")  # the names of the folders this service makes (and may delete)


PROGRESS_FILE = "progress.json"


def write_progress(folder: Path, stage: str) -> None:
    """Record a request's current stage (queued, loading, projecting, rolling out, done) for the page."""
    atomic_write_text(folder / PROGRESS_FILE, json.dumps({"stage": stage, "since": time.time()}))


def read_progress(folder: Path) -> dict | None:
    try:
        return json.loads((folder / PROGRESS_FILE).read_text())
    except (OSError, json.JSONDecodeError):
        return None


def missing_artefacts(domain: str) -> str | None:
    """Why ``domain`` cannot be served (naming the command that makes what is missing), or None."""
    if not (bfm_dir(domain) / "config.json").exists():
        return missing_bfm_message(domain)
    if not (grounding_dir(domain) / "grounding.json").exists() or \
            not (state_encoder_dir(domain) / "config.json").exists():
        return missing_grounding_message(domain)
    return None


class Service:
    """The served domains, their loaded pipelines, and the folder where request outputs go."""

    def __init__(self, domains: tuple[str, ...], outputs: Path, *, seed: int = 0,
                 loader: Callable[[str], RLZero] = RLZero.load, keep_outputs: int = 100) -> None:
        self.domains = domains
        self.outputs = outputs
        self.seed = seed
        self.keep_outputs = keep_outputs
        self._loader = loader
        self._loaded: dict[tuple[str, str | None], RLZero] = {}
        self._load_lock = threading.Lock()

    def describe(self) -> list[dict]:
        """Per domain: its tasks, encoders, and whether this process holds its default pipeline."""
        return [{"name": d, "tasks": list(get_domain(d).spec.tasks), "loaded": (d, None) in self._loaded,
                 "encoders": list(ENCODERS[d])} for d in self.domains]

    def check(self, domain: str, task: str | None, encoder: str | None = None) -> None:
        if domain not in self.domains:
            raise UploadError(400, f"unknown domain {domain!r}; this server serves: {', '.join(self.domains)}")
        if encoder is not None and encoder not in ENCODERS[domain]:
            raise UploadError(400, f"encoder {encoder!r} is not served for {domain}; choose one of: "
                                   f"{', '.join(ENCODERS[domain])} (pose: a person's video, stickman only)")
        if task and task not in get_domain(domain).spec.tasks:
            raise UploadError(400, f"unknown task {task!r} for {domain}; known: "
                                   f"{', '.join(get_domain(domain).spec.tasks)}")

    def pipeline(self, domain: str, encoder: str | None = None) -> tuple[RLZero, float]:
        """The domain's pipeline (with ``encoder``'s projection; None: the default) and the seconds it took
        to load now (0 when it was loaded before)."""
        key = (domain, encoder)
        with self._load_lock:
            if key in self._loaded:
                return self._loaded[key], 0.0
            start = time.perf_counter()
            self._loaded[key] = self._loader(domain) if encoder is None else self._loader(domain, encoder=encoder)
            return self._loaded[key], time.perf_counter() - start

    def new_folder(self, rid: str | None = None) -> tuple[str, Path]:
        """A fresh request folder, named ``rid`` when the client chose a free, well-formed one (to poll its
        progress while it waits); beyond ``keep_outputs`` (0: keep all) the oldest request folders go."""
        if rid is None or not REQUEST_ID.fullmatch(rid) or (self.outputs / rid).exists():
            rid = uuid.uuid4().hex[:12]
        folder = self.outputs / rid
        folder.mkdir(parents=True)
        if self.keep_outputs:
            with self._load_lock:
                ours = [p for p in self.outputs.iterdir() if p.is_dir() and REQUEST_ID.fullmatch(p.name)]
                ours.sort(key=lambda p: p.stat().st_mtime_ns)
                for old in ours[: max(0, len(ours) - self.keep_outputs)]:
                    if old != folder:
                        shutil.rmtree(old, ignore_errors=True)
        return rid, folder

    def run(self, rid: str, folder: Path, domain: str, task: str | None, kind: str,
            make: Callable[[RLZero], Result], extra_timings: dict[str, float] | None = None,
            encoder: str | None = None) -> dict:
        """Load (once), ``make`` the policy, roll it out and write the outputs; the page's JSON answer."""
        write_progress(folder, f"loading {domain}")
        rz, load_s = self.pipeline(domain, encoder)
        result = make(rz)
        result.timings.update(extra_timings or {})
        write_progress(folder, "rolling out and rendering")
        summary = write_outputs(result, folder, task=task, seed=self.seed)
        write_progress(folder, "done")
        timings = summary["timings_s"]
        policy_stages = ("imagine", "load_video", "project", "match", "imitate")
        return {
            "id": rid, "kind": kind, "domain": domain, "task": task, "return": summary["return"],
            "worker": os.getpid(),
            "frames": summary["frames"], "similarity": {k: summary["similarity"][k] for k in ("mean", "min")},
            "distinct_states": summary["distinct_states"], "warnings": summary["warnings"],
            "projection": summary.get("projection"),
            "timings_s": timings, "load_artefacts_s": round(load_s, 4), "prompt": summary.get("prompt"),
            "policy_latency_s": round(sum(timings.get(s, 0.0) for s in policy_stages), 4),
            "files": {role: f"/outputs/{rid}/{name}" for role, name in FILES.items()
                      if name in summary["outputs"]},
        }
