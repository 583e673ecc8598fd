import json
import signal
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
import torch

from rlzero.data import collect as collect_module
from rlzero.data.collect import EXPLORER_CHECKPOINT, collect, next_physics
from rlzero.data.exorl import export_exorl, import_exorl
from rlzero.data.explorer_config import RNDConfig, TaskConfig
from rlzero.data.explorers import TaskExplorer, make_explorer
from rlzero.data.render import render_dataset, render_physics, renderer
from rlzero.data.store import Dataset, DatasetError
from rlzero.envs import make

SHORT = 3000  # three 1000-step episodes
# learns from step 800 on (so episode 0's checkpoint matters), and the buffer never wraps, so a resumed run
# can equal an uninterrupted one
TINY_TASK = TaskConfig(hidden=32, batch_size=32, seed_steps=800, update_every=4, buffer_size=5000)


@pytest.fixture(scope="module")
def walker_ds(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("data") / "walker"
    collect("walker", "random", SHORT, root, seed=0, progress=False)
    return root


def test_write_read_and_contents(walker_ds):
    ds = Dataset.open(walker_ds)
    assert ds.num_steps == SHORT and ds.num_episodes == 3
    data = ds.load(keys=("state", "action", "next_state", "physics", "episode"))
    assert data["state"].shape == (SHORT, 24) and data["action"].shape == (SHORT, 6)
    np.testing.assert_array_equal(data["episode"], np.repeat(np.arange(3), 1000))
    # next_state of step t is state of step t+1 inside an episode
    np.testing.assert_array_equal(data["next_state"][:999], data["state"][1:1000])
    # the stored physics reproduces the stored state
    env = make("walker")
    np.testing.assert_allclose(env.observe_physics(data["physics"][:50]), data["state"][:50], atol=1e-5)
    ep = ds.episode(1)
    np.testing.assert_allclose(env.observe_physics(ep["final_physics"][None])[0], ep["next_state"][-1], atol=1e-5)


def test_collection_is_reproducible_and_extends(tmp_path, walker_ds):
    collect("walker", "random", 2000, tmp_path / "a", seed=0, progress=False)
    a = Dataset.open(tmp_path / "a").load()
    b = Dataset.open(walker_ds).load()
    np.testing.assert_array_equal(a["state"], b["state"][:2000])
    collect("walker", "random", 3000, tmp_path / "a", seed=0, progress=False)
    np.testing.assert_array_equal(Dataset.open(tmp_path / "a").load()["state"], b["state"])


def _run_cli(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rlzero.cli", *args], capture_output=True, text=True, **kw)


def _wait_for_episodes(root: Path, n: int, proc: subprocess.Popen, timeout: float = 120) -> None:
    start = time.time()
    while time.time() - start < timeout:
        try:
            if json.loads((root / "manifest.json").read_text())["num_episodes"] >= n:
                return
        except (FileNotFoundError, json.JSONDecodeError):
            pass
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else "collector exited"
        time.sleep(0.05)
    raise TimeoutError("collector too slow")


@pytest.mark.parametrize("explorer", ["random", "rnd", "task:stand"])
def test_kill_9_then_resume_loses_and_duplicates_nothing(tmp_path, walker_ds, explorer):
    root = tmp_path / "killed"
    cmd = [sys.executable, "-m", "rlzero.cli", "collect", "--domain", "walker", "--steps", str(SHORT),
           "--out", str(root), "--explorer", explorer, "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _wait_for_episodes(root, 1, proc)
    time.sleep(0.3)  # land the kill somewhere inside episode 1
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    committed = Dataset.open(root).num_episodes
    assert 1 <= committed < 3
    result = _run_cli(*cmd[3:])
    assert result.returncode == 0, result.stderr
    data = Dataset.open(root).load(keys=("state", "episode"))
    np.testing.assert_array_equal(data["episode"], np.repeat(np.arange(3), 1000))
    # every explorer here acts uniformly from the episode's seeded stream (the actor-critics during their
    # 4000 seed steps), so the resumed run equals the uninterrupted random one
    np.testing.assert_array_equal(data["state"], Dataset.open(walker_ds).load()["state"])
    assert Dataset.open(root).manifest.explorer == explorer


def test_truncated_and_corrupted_files_are_named(tmp_path, walker_ds):
    import shutil

    root = tmp_path / "broken"
    shutil.copytree(walker_ds, root)
    chunk = root / "arrays.zarr" / "state" / "c" / "1" / "0"
    chunk.write_bytes(chunk.read_bytes()[:-20])
    with pytest.raises(DatasetError, match=r"chunk file .*state/c/1/0 is unreadable"):
        Dataset.open(root).load()

    shutil.rmtree(root)
    shutil.copytree(walker_ds, root)
    chunk = root / "arrays.zarr" / "action" / "c" / "2" / "0"
    chunk.unlink()
    with pytest.raises(DatasetError, match=r"action/c/2/0 of episode 2 is missing"):
        Dataset.open(root)

    shutil.rmtree(root)
    shutil.copytree(walker_ds, root)
    ds = Dataset.open(root)
    ds.read("physics", 0, 1)
    arr = ds._group["physics"]
    arr[1500] = arr[1500] + 1.0  # a well-formed chunk with different content
    with pytest.raises(DatasetError, match="episode 1 .* corrupted: checksum mismatch"):
        Dataset.open(root).load()

    (root / "manifest.json").write_text("{not json")
    with pytest.raises(DatasetError, match="manifest.json is corrupted"):
        Dataset.open(root)
    with pytest.raises(DatasetError, match="manifest.json is missing"):
        Dataset.open(tmp_path)


def test_existing_output_of_another_domain_is_refused(walker_ds):
    with pytest.raises(DatasetError, match="already holds a walker dataset"):
        collect("cheetah", "random", 1000, walker_ds, progress=False)


def test_stored_states_render_on_one_kept_environment_per_thread_and_quality():
    import threading

    kept = renderer("walker")
    assert renderer("walker") is kept and renderer("walker", fast_rendering=False) is not kept
    elsewhere = []
    thread = threading.Thread(target=lambda: elsewhere.append(renderer("walker")))
    thread.start()
    thread.join()
    assert elsewhere[0] is not kept  # threads never share one simulator's state
    live = make("walker", seed=3)
    live.reset()
    physics, frames = [], []
    for _ in range(4):
        live.step(np.full(6, 0.5))
        physics.append(live.physics_state())
        frames.append(live.render())
    np.testing.assert_array_equal(render_physics("walker", np.array(physics)), np.array(frames))


def test_render_is_parallel_resumable_and_matches_live_frames(tmp_path, walker_ds):
    import shutil

    root = tmp_path / "r"
    shutil.copytree(walker_ds, root)
    render_dataset(root, workers=1, max_steps=1000, progress=False)
    assert Dataset.open(root).rendered_episodes == [0]
    render_dataset(root, workers=2, progress=False)
    ds = Dataset.open(root)
    assert ds.rendered_episodes == [0, 1, 2]
    frames = ds.frames(990, 1010)
    env = make("walker")
    physics = ds.load(keys=("physics",))["physics"]
    for i in (0, 10, 19):
        env.set_physics_state(physics[990 + i])
        np.testing.assert_array_equal(frames[i], env.render())
    fresh = Dataset.open(walker_ds)
    with pytest.raises(DatasetError, match="have no frames; run `rlzero render"):
        fresh.frames(0, 10)


def test_exorl_round_trip(tmp_path, walker_ds):
    files = export_exorl(walker_ds, tmp_path / "exorl", task="walk", progress=False)
    assert len(files) == 3
    with np.load(files[0], allow_pickle=False) as f:
        assert set(f.files) == {"observation", "action", "reward", "discount", "physics"}
        assert f["observation"].shape == (1001, 24) and f["action"].shape == (1001, 6)
        np.testing.assert_array_equal(f["action"][0], 0)
        env = make("walker")
        np.testing.assert_allclose(f["reward"][1:, 0], env.reward("walk", f["physics"][1:]), atol=1e-6)
    back = import_exorl(tmp_path / "exorl", tmp_path / "back", domain="walker", progress=False)
    a, b = Dataset.open(walker_ds), back
    for key, va in a.load(keys=("state", "action", "next_state", "physics")).items():
        np.testing.assert_array_equal(va, b.load(keys=(key,))[key], err_msg=key)
    np.testing.assert_array_equal(a.episode(2)["final_physics"], b.episode(2)["final_physics"])
    with pytest.raises(DatasetError, match="do not match cheetah"):
        import_exorl(tmp_path / "exorl", tmp_path / "wrong", domain="cheetah", progress=False)
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "0.npz").write_bytes(b"garbage")
    with pytest.raises(DatasetError, match="0.npz is not a readable .npz"):
        import_exorl(tmp_path / "bad", tmp_path / "bad_out", domain="walker", progress=False)


def test_cli_errors_on_bad_arguments(tmp_path, walker_ds):
    r = _run_cli("collect", "--domain", "humanoidx", "--steps", "10", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "unknown domain 'humanoidx'" in r.stderr
    r = _run_cli("collect", "--domain", "walker", "--steps", "-5", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "--steps must be positive" in r.stderr
    r = _run_cli("collect", "--domain", "cheetah", "--steps", "1000", "--out", str(walker_ds))
    assert r.returncode == 2 and "already holds a walker dataset" in r.stderr
    r = _run_cli("collect", "--domain", "walker", "--steps", "10", "--out", str(tmp_path / "y"), "--explorer", "ppo")
    assert r.returncode == 2 and "unknown explorer 'ppo'" in r.stderr
    r = _run_cli("info", str(tmp_path))
    assert r.returncode == 2 and "manifest.json is missing" in r.stderr
    assert not (tmp_path / "x").exists()


def test_collect_rnd_settings_are_checked(tmp_path):
    out = tmp_path / "rnd"
    r = _run_cli("collect", "--domain", "walker", "--steps", "10", "--out", str(out), "--set", "widht=3")
    assert r.returncode == 2 and "--set 'widht=3'" in r.stderr and "update_every" in r.stderr
    r = _run_cli("collect", "--domain", "walker", "--steps", "10", "--out", str(out), "--explorer", "random",
                 "--set", "update_every=2")
    assert r.returncode == 2 and "--set configures the rnd and task:<task> explorers; random has no" in r.stderr
    r = _run_cli("collect", "--domain", "walker", "--steps", "1000", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    r = _run_cli("collect", "--domain", "walker", "--steps", "2000", "--out", str(out), "--quiet",
                 "--set", "update_every=8")
    assert r.returncode == 2 and "explorer config" in r.stderr and "differs" in r.stderr
    assert Dataset.open(out).num_episodes == 1


def _collect_keeping_explorer(*args, **kw) -> TaskExplorer:
    """Run :func:`collect` on one torch thread, as `rlzero collect` does (two threads on the two busy cores
    are 15x slower), and return the explorer it built, to look at what it learnt from."""
    made = []

    def keep(*a, **k):
        made.append(make_explorer(*a, **k))
        return made[-1]

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(collect_module, "make_explorer", keep)
            collect(*args, **kw)
    finally:
        torch.set_num_threads(threads)
    return made[0]


@pytest.fixture(scope="module")
def stickman_stand(tmp_path_factory) -> tuple[Path, TaskExplorer]:
    root = tmp_path_factory.mktemp("task") / "stickman-stand"
    agent = _collect_keeping_explorer("stickman", "task:stand", 2000, root, config=TINY_TASK, progress=False)
    return root, agent


def test_task_explorer_learns_from_the_rewards_relabelled_from_stored_physics(stickman_stand):
    root, agent = stickman_stand
    ds = Dataset.open(root)
    assert ds.manifest.explorer == "task:stand" and agent.name == "task:stand" and ds.num_steps == 2000
    episodes = [ds.episode(e) for e in range(ds.num_episodes)]
    after = np.concatenate([np.concatenate([ep["physics"][1:], ep["final_physics"][None]]) for ep in episodes])
    np.testing.assert_array_equal(next_physics(ds, 0, 2000), after)
    np.testing.assert_array_equal(next_physics(ds, 1500, 2000), after[1500:])
    relabelled = make("stickman").reward("stand", after)
    assert relabelled.std() > 0.01, "stand rewards should vary along the episodes"
    # what the explorer was trained on: the dataset's transitions with the online rewards, equal bit for bit
    assert agent._size == 2000 and agent.steps == 2000
    np.testing.assert_array_equal(agent._buf["reward"][:2000, 0], relabelled)
    np.testing.assert_array_equal(agent._buf["state"][:2000], np.concatenate([ep["state"] for ep in episodes]))
    untrained = TaskExplorer("stand", 44, 10, TINY_TASK, seed=0)
    assert not torch.equal(agent.actor[0][0].weight, untrained.actor[0][0].weight), "the actor never updated"


def test_task_explorer_resumed_from_its_checkpoint_and_dataset_equals_an_uninterrupted_run(tmp_path, stickman_stand):
    """Stopping after episode 0 (what kill -9 leaves: committed episodes and their checkpoint) and rerunning
    refills the buffer with relabelled rewards; every later action then matches the uninterrupted run."""
    root, agent = stickman_stand
    out = tmp_path / "resumed"
    _collect_keeping_explorer("stickman", "task:stand", 1000, out, config=TINY_TASK, progress=False)
    resumed = _collect_keeping_explorer("stickman", "task:stand", 2000, out, config=TINY_TASK, progress=False)
    for key, value in Dataset.open(root).load(keys=("state", "action", "next_state", "physics")).items():
        np.testing.assert_array_equal(Dataset.open(out).load(keys=(key,))[key], value, err_msg=key)
    for key in agent._buf:
        np.testing.assert_array_equal(resumed._buf[key][:2000], agent._buf[key][:2000], err_msg=key)
    a, b = (torch.load(r / EXPLORER_CHECKPOINT, weights_only=True) for r in (root, out))
    assert (a["episodes"], a["steps"], a["config"]) == (b["episodes"], b["steps"], asdict(TINY_TASK))
    assert (a["episodes"], a["steps"]) == (2, 2000)
    for key, value in a["model"].items():
        assert torch.equal(value, b["model"][key]), key
    with pytest.raises(ValueError, match="explorer config .* differs"):
        collect("stickman", "task:stand", 3000, out, config=TaskConfig(seed_steps=300), progress=False)
    with pytest.raises(DatasetError, match="collected with explorer=task:stand .* explorer=task:run"):
        collect("stickman", "task:run", 3000, out, config=TINY_TASK, progress=False)


def test_unknown_or_contradictory_task_explorers_fail_before_writing(tmp_path):
    out = tmp_path / "x"
    with pytest.raises(ValueError, match=r"explorer 'task:fly': stickman has no task 'fly'; "
                                         r"choose one of: task:stand, task:walk, task:run"):
        collect("stickman", "task:fly", 1000, out, progress=False)
    with pytest.raises(ValueError, match="learns from the 'stand' reward; task='run' contradicts it"):
        collect("stickman", "task:stand", 1000, out, task="run", progress=False)
    with pytest.raises(ValueError, match="explorer 'task:stand' takes TaskConfig, got RNDConfig"):
        collect("stickman", "task:stand", 1000, out, config=RNDConfig(), progress=False)
    with pytest.raises(ValueError, match="unknown explorer 'ppo'; choose one of: rnd, random, task:<task>"):
        collect("stickman", "ppo", 1000, out, progress=False)
    assert not out.exists()


def test_collect_cli_configures_the_task_explorer(tmp_path):
    out = tmp_path / "stand"
    r = _run_cli("collect", "--domain", "stickman", "--explorer", "task:stand", "--steps", "1000", "--out", str(out),
                 "--quiet", "--set", "seed_steps=900", "--set", "hidden=16", "--set", "batch_size=16")
    assert r.returncode == 0, r.stderr
    assert Dataset.open(out).manifest.explorer == "task:stand" and Dataset.open(out).num_steps == 1000
    saved = torch.load(out / EXPLORER_CHECKPOINT, weights_only=True)
    assert saved["config"] == {**asdict(TaskConfig()), "seed_steps": 900, "hidden": 16, "batch_size": 16}
    assert saved["model"]["actor.0.0.weight"].shape == (16, 44)
