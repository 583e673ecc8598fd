"""Collection and rendering on a local Ray with 2 CPUs: the same datasets as one process, and a worker
killed mid-episode costs nothing."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

from rlzero.data import Dataset
from rlzero.data.collect import collect
from rlzero.data.explorer_config import RNDConfig
from rlzero.data.store import DatasetError

ray = pytest.importorskip("ray", reason="Ray is the optional extra rlzero[ray] (make installs it)")
from rlzero.data.ray_jobs import collect_ray, render_ray  # noqa: E402

TINY_RND = RNDConfig(hidden=32, batch_size=32, seed_steps=500, update_every=8, buffer_size=5000, rnd_dim=16)


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _arrays(ds: Dataset) -> dict[str, np.ndarray]:
    return ds.load(keys=("state", "action", "next_state", "physics"))


def test_random_collection_on_two_workers_equals_one_process(tmp_path):
    one = collect("walker", "random", 5000, tmp_path / "one", seed=7, progress=False)
    run = collect_ray("walker", "random", 5000, tmp_path / "two", seed=7, workers=2, progress=False)
    assert run.dataset.manifest.checksums == one.manifest.checksums and run.episodes == 5
    for key, value in _arrays(one).items():
        np.testing.assert_array_equal(_arrays(run.dataset)[key], value)


def test_a_worker_killed_mid_episode_is_retried_without_gap_or_duplicate(tmp_path):
    one = collect("walker", "random", 8000, tmp_path / "one", seed=2, progress=False)

    def kill_one(actors):
        pid = ray.get(actors[1].pid.remote())

        def later():
            time.sleep(1.0)  # while the worker is inside one of its episodes
            os.kill(pid, signal.SIGKILL)

        threading.Thread(target=later, daemon=True).start()

    run = collect_ray("walker", "random", 8000, tmp_path / "two", seed=2, workers=2, progress=False, on_start=kill_one)
    assert run.retried >= 1
    episodes = Dataset.open(tmp_path / "two").load(keys=("episode",))["episode"]
    np.testing.assert_array_equal(np.unique(episodes), np.arange(8))  # every episode once, in order
    assert run.dataset.manifest.checksums == one.manifest.checksums


def test_a_learning_explorer_is_reproducible_for_a_number_of_workers_and_resumes_only_on_it(tmp_path):
    first = collect_ray("walker", "rnd", 4000, tmp_path / "a", seed=1, config=TINY_RND, workers=2, progress=False)
    second = collect_ray("walker", "rnd", 4000, tmp_path / "b", seed=1, config=TINY_RND, workers=2, progress=False)
    assert first.dataset.manifest.checksums == second.dataset.manifest.checksums
    assert first.dataset.manifest.workers == 2
    with pytest.raises(DatasetError, match="resumed on the same number"):
        collect_ray("walker", "rnd", 6000, tmp_path / "a", seed=1, config=TINY_RND, workers=1, progress=False)
    more = collect_ray("walker", "rnd", 6000, tmp_path / "a", seed=1, config=TINY_RND, workers=2, progress=False)
    assert more.dataset.num_episodes == 6 and more.dataset.manifest.checksums[:4] == first.dataset.manifest.checksums


def test_rendering_on_ray_gives_the_frames_one_process_gives(tmp_path):
    from rlzero.data.render import render_dataset

    collect("walker", "random", 2000, tmp_path / "a", seed=0, progress=False)
    collect("walker", "random", 2000, tmp_path / "b", seed=0, progress=False)
    render_dataset(tmp_path / "a", workers=1, progress=False)
    render_ray(tmp_path / "b", workers=2, progress=False)
    assert Dataset.open(tmp_path / "a").manifest.frame_checksums == Dataset.open(tmp_path / "b").manifest.frame_checksums


def test_embeddings_on_ray_equal_one_process(tmp_path):
    from rlzero.data.ray_jobs import embed_map
    from rlzero.data.render import render_dataset
    from rlzero.encoders.pixels import PixelEncoder
    from rlzero.project.embeddings import build_embeddings

    ds = collect("walker", "random", 2000, tmp_path / "d", seed=0, progress=False)  # an episode per worker
    render_dataset(ds.root, workers=1, progress=False)
    ds = Dataset.open(ds.root)
    encoder = PixelEncoder()
    local = np.array(build_embeddings(ds, encoder, chunk_episodes=1).frames)
    on_ray = build_embeddings(ds, encoder, chunk_episodes=1, rebuild=True,
                              chunk_map=embed_map(ds.root, encoder.spec, workers=2))
    np.testing.assert_array_equal(np.array(on_ray.frames), local)
