"""The HTTP layer: a static page, a JSON API over :class:`Service`, and the request outputs served back.

    GET  /                      the page
    GET  /api/domains           served domains, their tasks, how many workers hold each, the upload limit
    POST /api/video?domain=&task=&filename=&encoder=&request_id=   body: the video (raw, or a multipart form)
    POST /api/prompt?request_id=   {"domain", "prompt", "task"}
    GET  /api/progress/<id>     a request's stage while it runs (``request_id=`` names it beforehand)
    GET  /outputs/<id>/<file>   what a request wrote

Requests run in ``workers`` processes (:mod:`rlzero.web.workers`) at once; up to ``max_queue`` more wait
(503 beyond), and each is stopped after ``time_limit`` seconds (504).

Why FastAPI and a hand-written page rather than Gradio: the page is three videos, a picture and a
table; raw-body uploads let the server refuse an oversized file while it streams in (Gradio and
multipart forms spool the whole file first); and a plain page with stable element ids is simple to
drive from a real browser in the tests.
"""

from __future__ import annotations

import asyncio
import logging
import multiprocessing
import os
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from starlette.datastructures import UploadFile as StarletteUploadFile
from pydantic import BaseModel

from ..artifacts import artifacts_root
from ..bfm import CheckpointError
from ..pipeline import ArtefactError
from ..project import EmbeddingError, VideoError
from .service import MAX_PROMPT_CHARS, REQUEST_ID, Service, read_progress, write_progress
from .uploads import UploadError, check_upload, save_stream
from .workers import Job, RequestTimeout, WorkerConfig, start, work

STATIC = Path(__file__).parent / "static"
log = logging.getLogger("rlzero.web")


@dataclass
class WebConfig:
    """``rlzero serve``'s settings; ``outputs`` None means a fresh temporary folder."""

    domains: tuple[str, ...] = ("walker",)
    host: str = "127.0.0.1"
    port: int = 7860
    max_upload_mb: float = 50.0
    max_frames: int = 256
    outputs: Path | None = None
    seed: int = 0
    keep_outputs: int = 100
    index_dataset: Path | None = None
    index_kind: str = "chunked"
    workers: int = 2
    time_limit: float = 120.0
    max_queue: int = 32

    @property
    def max_upload_bytes(self) -> int:
        return int(self.max_upload_mb * 1e6)


class PromptRequest(BaseModel):
    domain: str
    prompt: str
    task: str | None = None


def public_message(message: str, outputs: Path) -> str:
    """``message`` without the server's own folders: the artefacts root and the outputs folder are named as
    the user knows them (``artifacts/``, ``outputs/``), not by their absolute paths on this machine."""
    root = artifacts_root()
    for folder, name in ((root.resolve(), "artifacts"), (root, "artifacts"), (outputs.resolve(), "outputs"),
                         (outputs, "outputs")):
        message = message.replace(str(folder), name)
    return message


FORM_OVERHEAD = 64_000  # bytes a multipart body may hold beyond its file: boundaries, headers, small fields


async def _form_file(request: Request, declared: int | None, limit: int):
    """(name, content type, size, chunks) of a multipart form's one file. The form is parsed (spooled to disk)
    before the file can be looked at, so its declared length is checked first: a form without one is
    refused rather than read without a bound."""
    if declared is None:
        raise UploadError(411, "a multipart upload must declare its Content-Length")
    if declared > limit + FORM_OVERHEAD:
        raise UploadError(413, f"the upload is {declared / 1e6:.1f} MB; this server accepts videos up to "
                               f"{limit / 1e6:.1f} MB (rlzero serve --max-upload-mb)")
    try:
        form = await request.form(max_files=1, max_fields=8)
    except Exception as exc:  # starlette raises several types for a malformed body
        raise UploadError(400, f"the multipart form could not be read ({type(exc).__name__}: {exc})") from exc
    files = [v for v in form.values() if isinstance(v, StarletteUploadFile)]
    if not files:
        raise UploadError(400, "the form holds no file; send the video as a file field, e.g. -F video=@clip.mp4")
    upload = files[0]

    async def chunks():
        while block := await upload.read(1 << 20):
            yield block

    return Path(upload.filename or "upload.mp4").name, upload.content_type or "", upload.size, chunks()


class Workers:
    """The pool of worker processes, what is waiting for it, and a fresh pool when a worker dies."""

    def __init__(self, config: WebConfig, outputs: Path) -> None:
        self.config = config
        self.worker_config = WorkerConfig(config.domains, outputs, config.seed, config.max_frames, config.time_limit,
                                          config.index_dataset, config.index_kind)
        self.pool = self._new_pool()
        self.in_flight: list[str] = []  # request ids, in the order they were submitted
        self.holding: dict[str, set[int]] = {}  # domain -> worker processes that have loaded its default pipeline

    def _new_pool(self) -> ProcessPoolExecutor:
        # spawned, not forked: a fork of a process running uvicorn's loop and torch's threads can deadlock
        return ProcessPoolExecutor(self.config.workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=start, initargs=(self.worker_config, os.getpid()))

    def full(self) -> bool:
        return len(self.in_flight) >= self.config.workers + self.config.max_queue

    def ahead(self, rid: str, outputs: Path) -> int:
        """Requests submitted before ``rid`` that no worker has started yet."""
        if rid not in self.in_flight:
            return 0
        earlier = self.in_flight[: self.in_flight.index(rid)]
        return sum(1 for r in earlier if (read_progress(outputs / r) or {}).get("stage") == "queued")

    async def run(self, job: Job) -> dict:
        self.in_flight.append(job.rid)
        try:
            answer = await asyncio.get_running_loop().run_in_executor(self.pool, work, job)
        except BrokenProcessPool:
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = self._new_pool()
            self.holding.clear()
            raise
        finally:
            self.in_flight.remove(job.rid)
        if job.encoder is None:
            self.holding.setdefault(job.domain, set()).add(answer["worker"])
        return answer


def create_app(config: WebConfig, service: Service | None = None) -> FastAPI:
    """The app for ``config``; ``service`` defaults to one over the committed artefacts."""
    outputs = config.outputs or Path(tempfile.mkdtemp(prefix="rlzero-web-"))
    outputs.mkdir(parents=True, exist_ok=True)
    if service is None:
        service = Service(config.domains, outputs, seed=config.seed, keep_outputs=config.keep_outputs)
    workers = Workers(config, outputs)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        yield
        workers.pool.shutdown(wait=False, cancel_futures=True)

    app = FastAPI(title="RLZero", docs_url=None, redoc_url=None, lifespan=lifespan)
    app.state.service = service
    app.state.workers = workers

    def _error(status: int, message: str) -> JSONResponse:
        return JSONResponse({"error": public_message(message, outputs)}, status_code=status)

    def busy() -> JSONResponse:
        return _error(503, f"the server is busy: {len(workers.in_flight)} requests are running or waiting "
                           f"({config.workers} workers, --max-queue {config.max_queue}); try again shortly")

    async def in_worker(job: Job) -> JSONResponse:
        """Run ``job`` in a worker process; every failure becomes a clear JSON error."""
        write_progress(job.folder, "queued")
        try:
            return JSONResponse(await workers.run(job))
        except Exception as exc:
            shutil.rmtree(job.folder, ignore_errors=True)
            if isinstance(exc, UploadError):
                return _error(exc.status, str(exc))
            if isinstance(exc, VideoError):
                return _error(400, f"the video cannot be used: {exc}")
            if isinstance(exc, (ArtefactError, EmbeddingError, CheckpointError)):
                return _error(503, str(exc))
            if isinstance(exc, RequestTimeout):
                return _error(504, str(exc))
            if isinstance(exc, BrokenProcessPool):
                log.error("request %s: a worker process died; the pool was restarted", job.rid)
                return _error(500, "the worker running this request died (out of memory?); the workers were "
                                   "restarted, try again")
            log.exception("request %s failed", job.rid)
            return _error(500, f"internal error ({type(exc).__name__}: {exc}); see the server's log")

    @app.get("/", include_in_schema=False)
    async def page() -> FileResponse:
        return FileResponse(STATIC / "index.html")

    @app.get("/api/domains")
    async def domains() -> dict:
        described = service.describe()
        for d in described:  # requests run in the workers: what they hold is what is loaded
            d["workers_loaded"] = len(workers.holding.get(d["name"], ()))
            d["loaded"] = d["workers_loaded"] > 0
        return {"domains": described, "max_upload_mb": config.max_upload_mb,
                "max_frames": config.max_frames, "workers": config.workers, "time_limit_s": config.time_limit}

    @app.get("/api/progress/{rid}")
    async def progress(rid: str):
        progress = read_progress(outputs / rid) if REQUEST_ID.fullmatch(rid) else None
        if progress is None:
            return _error(404, f"no request {rid!r} is known (yet)")
        return {"stage": progress["stage"], "seconds": round(time.time() - progress["since"], 1),
                "ahead": workers.ahead(rid, outputs)}

    @app.post("/api/video")
    async def video(request: Request, domain: str, task: str | None = None, filename: str = "upload.mp4",
                    encoder: str | None = None, request_id: str | None = None):
        """The video as the raw body (``filename`` names it), or as the one file of a multipart form (what
        ``curl -F video=@clip.mp4`` and browsers' forms send). ``encoder=pose``: a person's video, matched
        to the stickman by body pose."""
        name = Path(filename).name or "upload.mp4"
        declared = request.headers.get("content-length")
        size = int(declared) if declared and declared.isdigit() else None
        content_type = request.headers.get("content-type", "")
        try:
            service.check(domain, task or None, encoder or None)
            if content_type.startswith("multipart/form-data"):
                name, content_type, size, chunks = await _form_file(request, size, config.max_upload_bytes)
            else:
                chunks = request.stream()
            suffix = check_upload(name, content_type, size, config.max_upload_bytes)
        except UploadError as exc:
            return _error(exc.status, str(exc))
        if workers.full():
            return busy()
        rid, folder = service.new_folder(request_id)
        path = folder / f"upload{suffix}"
        try:
            await save_stream(chunks, path, name, config.max_upload_bytes)
        except UploadError as exc:
            shutil.rmtree(folder, ignore_errors=True)
            return _error(exc.status, str(exc))

        return await in_worker(Job(rid, folder, domain, task or None, "video", str(path), name,
                                   None if encoder in (None, "", "state-cnn") else encoder))

    @app.post("/api/prompt")
    async def prompt(body: PromptRequest, request_id: str | None = None):
        text = body.prompt.strip()
        try:
            service.check(body.domain, body.task or None)
            if not text:
                raise UploadError(400, "the prompt is empty; say what the agent should do, e.g. \"do lunges\"")
            if len(text) > MAX_PROMPT_CHARS:
                raise UploadError(400, f"the prompt has {len(text)} characters; keep it under {MAX_PROMPT_CHARS}")
        except UploadError as exc:
            return _error(exc.status, str(exc))
        if workers.full():
            return busy()
        rid, folder = service.new_folder(request_id)
        return await in_worker(Job(rid, folder, body.domain, body.task or None, "prompt", text))

    app.mount("/outputs", StaticFiles(directory=outputs), name="outputs")
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
