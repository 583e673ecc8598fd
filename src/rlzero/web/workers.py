"""Request workers of `rlzero serve`: separate processes, each with its own pipelines and one torch thread.

Processes rather than threads: two requests' rollouts and renders then run at once on two cores (MuJoCo's
and torch's Python glue holds the GIL), a request that overruns its time limit is stopped by an alarm in
its own process, and one torch thread each keeps small networks from thrashing shared cores (one
imitation took 48-186 s instead of 0.7 s with two threads on busy cores). A worker loads a domain's
artefacts on its first request for that domain and keeps them.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from ..pipeline import RLZero
from .service import Service, write_progress
from .uploads import decode_video


class RequestTimeout(RuntimeError):
    """A request ran past the server's time limit and was stopped."""


@dataclass(frozen=True)
class WorkerConfig:
    """What every worker needs to build its pipelines and bound its requests."""

    domains: tuple[str, ...]
    outputs: Path
    seed: int
    max_frames: int
    time_limit: float
    index_dataset: Path | None = None
    index_kind: str = "chunked"


@dataclass(frozen=True)
class Job:
    """One request, as the HTTP layer hands it to a worker."""

    rid: str
    folder: Path
    domain: str
    task: str | None
    kind: str  # "video" or "prompt"
    payload: str  # the saved upload's path, or the prompt
    name: str = ""  # the upload's file name, as the user sent it (for messages)
    encoder: str | None = None


_service: Service | None = None
_config: WorkerConfig | None = None
_alarm = {"fired": False}  # set by the time limit's signal handler, read where its exception may be wrapped


def load_pipeline(config: WorkerConfig, domain: str, encoder: str | None = None) -> RLZero:
    return RLZero.load(domain, index_dataset=config.index_dataset, kind=config.index_kind, encoder=encoder)


def start(config: WorkerConfig, server: int | None = None) -> None:
    """The pool's initializer: one torch thread, and this process's own (lazily loaded) pipelines. With the
    ``server``'s pid, the worker also exits once that process is gone: a pool shut down without waiting (as the
    server does, not to hang on a long request) leaves its spawned workers running otherwise."""
    import torch

    global _service, _config
    if server is not None:
        threading.Thread(target=_exit_with, args=(server,), daemon=True).start()
    torch.set_num_threads(1)
    _config = config
    _service = Service(config.domains, config.outputs, seed=config.seed, loader=partial(load_pipeline, config),
                       keep_outputs=0)


def _exit_with(server: int) -> None:
    while os.getppid() == server:  # an orphan is adopted by another process
        time.sleep(1.0)
    os._exit(0)


def _timeout() -> RequestTimeout:
    return RequestTimeout(f"the request took longer than {_config.time_limit:g} s and was stopped "
                          "(rlzero serve --time-limit)")


def _overrun(signum: int, frame: object) -> None:
    _alarm["fired"] = True
    raise _timeout()


def work(job: Job) -> dict:
    """Run one request to its JSON answer, within the time limit (an alarm in this process)."""
    if _service is None or _config is None:
        raise RuntimeError("work() runs in a worker started by rlzero.web.workers.start")
    write_progress(job.folder, "started")
    if job.kind == "video":
        def make(rz: RLZero):
            write_progress(job.folder, "decoding and projecting")
            start = time.perf_counter()
            frames = decode_video(Path(job.payload), job.name, _config.max_frames)
            decoded_s = time.perf_counter() - start
            result = rz.from_video(frames)
            result.timings["load_video_s"] += decoded_s
            return result
    elif job.kind == "prompt":
        def make(rz: RLZero):
            write_progress(job.folder, "matching captions")
            return rz.from_prompt(job.payload)
    else:
        raise ValueError(f"unknown request kind {job.kind!r}")
    _alarm["fired"] = False
    previous = signal.signal(signal.SIGALRM, _overrun)
    signal.setitimer(signal.ITIMER_REAL, _config.time_limit)
    try:
        return _service.run(job.rid, job.folder, job.domain, job.task, job.kind, make, encoder=job.encoder)
    except Exception as exc:
        # a library the alarm interrupts may wrap the timeout in its own error (safetensors' loader does,
        # and the artefact check then calls the file truncated): the alarm, not the type, says what happened
        if _alarm["fired"] and not isinstance(exc, RequestTimeout):
            raise _timeout() from exc
        raise
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
