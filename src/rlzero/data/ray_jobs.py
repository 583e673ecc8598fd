"""Collection and rendering on Ray: the same datasets, made by many workers, committed by one process.

Collection. Episode ``i`` of an N-worker run is made by worker ``i mod N`` and committed by the driver,
in episode order, with the checksums a one-process run writes; workers never touch the manifest. Episode
``i`` starts from the environment seeded by ``(seed, i)`` whatever the worker, so the random explorer
gives the same dataset on 1 or N workers. A learning explorer (RND, task) lives in its worker, seeded from
the run's seed and the worker's index, and sees only that worker's episodes: such a run is reproducible
for a given N, and its manifest records N so that it is resumed with the same N.

Failures. A worker that dies mid-episode (killed, out of memory, its node lost) is restarted by Ray and
the driver asks it for the same episode again: nothing is lost, nothing is committed twice. A restarted
learning worker reloads the explorer checkpoint it wrote after its last episode; its replay buffer is
refilled from its committed episodes, so it resumes close to, not bit for bit at, where it was. A killed
driver is resumed like a one-process run: rerun the same command.

Rendering. Each episode is a Ray task that writes its own frame chunk and returns its checksum; the
driver commits the checksums. Embedding (``rlzero index --ray``): Ray workers, each with the encoder
loaded once, embed chunks of episodes and the driver writes them in order. On a cluster the dataset
folder must be on storage every node can reach.

Ray is an optional extra (``pip install 'rlzero[ray]'``).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ..envs import get_domain
from .collect import open_run, refill, run_episode
from .explorer_config import ActorCriticConfig
from .explorers import ActorCriticExplorer, make_explorer
from .store import Dataset, DatasetError

RAY_HINT = "pip install 'rlzero[ray]'"
RESTARTS = 3  # times Ray restarts a dead worker before the run gives up


def init_ray(address: str | None, workers: int):
    """The ``ray`` module, connected to ``address`` (a running cluster) or to a local Ray of ``workers`` CPUs."""
    try:
        import ray
    except ImportError as exc:
        raise RuntimeError(f"--ray needs Ray, which is not installed: {RAY_HINT}") from exc
    if not ray.is_initialized():
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    return ray


def dead_worker_errors(ray) -> tuple[type[BaseException], ...]:
    """The errors Ray raises for a call whose worker died (their names vary across Ray versions)."""
    return tuple(getattr(ray.exceptions, name) for name in ("RayActorError", "ActorUnavailableError", "ActorDiedError")
                 if hasattr(ray.exceptions, name))


def worker_seed(seed: int, worker: int, workers: int) -> int:
    """A learning explorer's seed: the run's own on one worker (a one-process run's explorer), else one
    drawn from (seed, worker, workers)."""
    if workers == 1:
        return seed
    return int(np.random.SeedSequence([seed, worker, workers]).generate_state(1)[0] % 2**31)


def checkpoint_path(out: Path, worker: int) -> Path:
    return Path(out) / "ray" / f"explorer-{worker}.pt"


class EpisodeWorker:
    """One Ray worker: an explorer (restored from its checkpoint after a restart) making its episodes."""

    def __init__(self, out: str, explorer: str, config: ActorCriticConfig | None, task: str | None, worker: int,
                 workers: int) -> None:
        import torch

        torch.set_num_threads(1)
        self.ds = Dataset.open(out)
        self.task, self.worker, self.workers = task, worker, workers
        self.seed = self.ds.manifest.seed
        spec = get_domain(self.ds.domain).spec
        self.agent = make_explorer(explorer, spec.state_dim, spec.action_dim,
                                   seed=worker_seed(self.seed, worker, workers), config=config, domain=self.ds.domain)
        self.ckpt = checkpoint_path(Path(out), worker)
        if isinstance(self.agent, ActorCriticExplorer) and self.ckpt.exists():
            self.agent.load(self.ckpt)
            self.ds = Dataset.open(out)  # what the driver has committed since
            mine = [e for e in range(self.ds.num_episodes) if e % workers == worker]
            refill(self.agent, self.ds, task, mine)

    def pid(self) -> int:
        return os.getpid()

    def episode(self, index: int) -> dict[str, np.ndarray]:
        start = time.perf_counter()
        buf = run_episode(self.ds, self.task, self.agent, self.seed, index)
        if isinstance(self.agent, ActorCriticExplorer):
            self.ckpt.parent.mkdir(exist_ok=True)
            self.agent.save(self.ckpt, index + 1)
        buf["seconds"] = np.float64(time.perf_counter() - start)
        return buf


@dataclass
class RayCollection:
    """What a run did, for the scale-out benchmark: wall time, and time spent in the driver committing."""

    dataset: Dataset
    episodes: int
    wall_s: float
    commit_s: float
    worker_s: float  # summed time the workers spent making episodes
    retried: int


def collect_ray(domain: str, explorer: str, steps: int, out: str | Path, *, seed: int = 0, task: str | None = None,
                config: ActorCriticConfig | None = None, workers: int = 2, address: str | None = None,
                progress: bool = True, on_start: Any = None) -> RayCollection:
    """:func:`rlzero.data.collect.collect` on ``workers`` Ray workers (``address``: a running cluster).

    ``on_start(actors)`` is called once the workers exist (the tests use it to kill one).
    """
    if steps <= 0 or workers < 1:
        raise ValueError(f"steps and workers must be positive, got steps={steps}, workers={workers}")
    make_explorer(explorer, 1, 1, config=config, domain=domain)  # bad names and settings fail before Ray starts
    ds, task = open_run(domain, explorer, out, seed, task)
    learning = explorer != "random"
    if learning:
        if ds.num_episodes and ds.manifest.workers != workers:
            raise DatasetError(f"{out} was collected on {ds.manifest.workers} worker(s); a learning explorer's run "
                               f"is resumed on the same number (--workers {ds.manifest.workers})")
        if ds.manifest.workers != workers:
            ds.manifest.workers = workers
            ds.commit()
    ray = init_ray(address, workers)
    remote = ray.remote(num_cpus=1, max_restarts=RESTARTS, max_task_retries=0)(EpisodeWorker)
    actors = [remote.remote(str(out), explorer, config, task, w, workers) for w in range(workers)]
    if on_start is not None:
        on_start(actors)
    length = ds.manifest.episode_length
    episodes = -(-steps // length)
    bar = tqdm(total=episodes * length, initial=ds.num_steps, disable=not progress, unit="step",
               desc=f"collect {domain}/{explorer} on {workers} Ray workers")
    start, commit_s, worker_s, retried = time.perf_counter(), 0.0, 0.0, 0
    pending = {}
    for w in range(workers):  # each worker's next episode: the first of its share not yet committed
        first = ds.num_episodes + (w - ds.num_episodes) % workers
        if first < episodes:
            pending[actors[w].episode.remote(first)] = (first, w)
    done: dict[int, dict] = {}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        index, w = pending.pop(ready[0])
        try:
            buf = ray.get(ready[0])
        except dead_worker_errors(ray):
            retried += 1  # the worker died (and is being restarted): ask it for the same episode again
            pending[actors[w].episode.remote(index)] = (index, w)
            continue
        worker_s += float(buf.pop("seconds"))
        done[index] = buf
        if index + workers < episodes:
            pending[actors[w].episode.remote(index + workers)] = (index + workers, w)
        t0 = time.perf_counter()
        while ds.num_episodes in done:
            ds.append_episode(done.pop(ds.num_episodes))
            bar.update(length)
        commit_s += time.perf_counter() - t0
    bar.close()
    for actor in actors:
        ray.kill(actor)
    return RayCollection(ds, episodes, time.perf_counter() - start, commit_s, worker_s, retried)


def render_ray(root: str | Path, *, workers: int = 2, address: str | None = None, max_steps: int | None = None,
               progress: bool = True) -> Dataset:
    """:func:`rlzero.data.render.render_dataset` with one Ray task per episode."""
    from .render import _render_episode, commit_frames, render_plan

    ds = Dataset.open(root)
    todo, bar = render_plan(ds, max_steps, progress, " on Ray")
    ray = init_ray(address, workers)
    task = ray.remote(num_cpus=1, max_retries=RESTARTS)(_render_episode)

    def finished(pending: list):
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            yield ray.get(ready[0])

    commit_frames(ds, finished([task.remote((str(ds.root), e)) for e in todo]), bar)
    bar.close()
    return ds


class EmbedWorker:
    """One Ray worker holding an encoder (loaded once: EfficientNet or SigLIP weights are not per chunk)."""

    def __init__(self, root: str, spec: dict) -> None:
        import torch

        from ..encoders import encoder_from_spec

        torch.set_num_threads(1)
        self.ds = Dataset.open(root)
        self.encoder = encoder_from_spec(spec)

    def embed(self, episodes: list[int]) -> np.ndarray:
        from ..project.embeddings import embed_episodes

        return embed_episodes(self.ds, self.encoder, episodes)


def embed_map(root: str | Path, spec: dict, *, workers: int = 2, address: str | None = None):
    """A ``chunk_map`` for :func:`rlzero.project.embeddings.build_embeddings`: chunks on Ray workers,
    embeddings yielded in chunk order."""
    ray = init_ray(address, workers)
    remote = ray.remote(num_cpus=1, max_restarts=RESTARTS, max_task_retries=RESTARTS)(EmbedWorker)
    actors = [remote.remote(str(root), spec) for _ in range(workers)]

    def run(groups: list[list[int]]):
        refs = [actors[i % workers].embed.remote(g) for i, g in enumerate(groups)]
        try:
            for ref in refs:
                yield ray.get(ref)
        finally:
            for actor in actors:
                ray.kill(actor)

    return run
