"""The train/eval commands end to end on a tiny dataset and a tiny FB net."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch
from _tiny import tiny_dataset

from rlzero.bfm import FBModel
from rlzero.data.collect import collect
from rlzero.data.store import Dataset
from rlzero.envs import make
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData

TINY = ["--set", "z_dim=8", "--set", "f_hidden=32", "--set", "b_hidden=32", "--set", "actor_hidden=32",
        "--set", "batch_size=64"]


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rlzero.cli", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("tr")
    collect("walker", "random", 2000, root / "data", progress=False)
    r = _cli("train", "--domain", "walker", "--dataset", str(root / "data"), "--out", str(root / "run"),
             "--steps", "40", "--eval-every", "20", "--eval-episodes", "1", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    return root


def test_train_writes_model_logs_and_learning_curve(run_dir):
    run = run_dir / "run"
    assert (run / "model" / "config.json").exists() and (run / "model" / "model.safetensors").exists()
    evals = (run / "eval.csv").read_text().splitlines()
    assert set(evals[0].split(",")) == {"step", "stand", "walk", "run", "flip"}
    assert [row.split(",")[0] for row in evals[1:]] == ["20", "40"]
    # rerunning a finished run resumes at its last checkpoint and trains nothing more
    r = _cli("train", "--domain", "walker", "--dataset", str(run_dir / "data"), "--out", str(run),
             "--steps", "40", "--eval-every", "0", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    assert len((run / "eval.csv").read_text().splitlines()) == 3


def test_eval_json_reports_ground_truth_returns(run_dir):
    r = _cli("eval", "--domain", "walker", "--task", "stand", "--episodes", "2", "--model",
             str(run_dir / "run" / "model"), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["task"] == "stand" and len(out["returns"]) == 2 and out["centred_rewards"] is False
    assert 0 <= out["return_mean"] <= 1000
    r = _cli("eval", "--domain", "walker", "--task", "stand", "--episodes", "1", "--model",
             str(run_dir / "run" / "model"), "--center-rewards", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["centred_rewards"] is True


def test_train_and_eval_errors(run_dir, tmp_path):
    r = _cli("eval", "--domain", "cheetah", "--task", "run", "--model", str(run_dir / "run" / "model"))
    assert r.returncode == 2 and "checkpoint is for domain 'walker', not 'cheetah'" in r.stderr
    r = _cli("eval", "--domain", "walker", "--task", "fly", "--model", str(run_dir / "run" / "model"))
    assert r.returncode == 2 and "unknown task 'fly'" in r.stderr
    r = _cli("train", "--domain", "cheetah", "--dataset", str(run_dir / "data"), "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "holds walker data, not cheetah" in r.stderr
    r = _cli("train", "--domain", "walker", "--dataset", str(run_dir / "data"), "--out", str(tmp_path / "x"),
             "--set", "f_width=3")
    assert r.returncode == 2 and "--set 'f_width=3'" in r.stderr
    r = _cli("eval", "--domain", "walker", "--task", "stand", "--model", str(tmp_path))
    assert r.returncode == 2 and "config.json: missing" in r.stderr


def test_train_on_two_datasets_of_one_domain(run_dir, tmp_path):
    collect("walker", "random", 1000, tmp_path / "more", seed=1, progress=False)
    run = tmp_path / "run"
    r = _cli("train", "--domain", "walker", "--dataset", str(run_dir / "data"), "--dataset", str(tmp_path / "more"),
             "--out", str(run), "--steps", "10", "--eval-every", "0", "--threads", "1", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    assert (run / "model" / "model.safetensors").exists()
    record = json.loads((run / "model" / "config.json").read_text())["training"]
    assert record["steps"] == 10 and [d["name"] for d in record["data"][0]["datasets"]] == ["data", "more"]
    assert [d["steps"] for d in record["data"][0]["datasets"]] == [2000, 1000]
    first, second = (Dataset.open(d).load(keys=("state", "next_state", "physics"))
                     for d in (run_dir / "data", tmp_path / "more"))
    # the trainer saw both: its observation normaliser is fitted on all 3000 states
    mean = torch.load(run / "checkpoint.pt", weights_only=True)["agent"]["model"]["obs_normalizer.mean"].numpy()
    both = np.concatenate([first["state"], second["state"]]).astype(np.float64).mean(0)
    np.testing.assert_allclose(mean, both, rtol=1e-5, atol=1e-6)
    assert not np.allclose(mean, first["state"].mean(0), rtol=1e-3, atol=1e-4)
    # the reward-inference sample is drawn from both (all 3000 steps but the 3 episode ends, which have no
    # next physics), each relabelled from its own dataset's physics
    inference = InferenceData.load(run / INFERENCE_FILE)
    expected = np.concatenate([first["next_state"], second["next_state"]]).reshape(3, 1000, 24)[:, :-1]
    np.testing.assert_array_equal(inference.states, expected.reshape(-1, 24))
    env = make("walker")
    np.testing.assert_array_equal(inference.rewards["walk"][-999:], env.reward("walk", second["physics"][1:]))


def test_train_refuses_mixed_or_repeated_datasets(run_dir, tmp_path):
    tiny_dataset(tmp_path / "cheetah", "cheetah", episodes=1, render=False)
    r = _cli("train", "--domain", "walker", "--dataset", str(run_dir / "data"), "--dataset", str(tmp_path / "cheetah"),
             "--out", str(tmp_path / "x"))
    assert r.returncode == 2, r.stderr
    assert f"{tmp_path / 'cheetah'} holds cheetah data, not walker; every --dataset must hold walker data" in r.stderr
    r = _cli("train", "--domain", "walker", "--dataset", str(run_dir / "data"), "--dataset", str(run_dir / "data"),
             "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "a --dataset is given twice" in r.stderr
    assert not (tmp_path / "x").exists()
    with pytest.raises(ValueError, match="datasets of one domain are needed, got cheetah, walker"):
        InferenceData.from_dataset([Dataset.open(run_dir / "data"), Dataset.open(tmp_path / "cheetah")])


def test_train_warm_starts_from_a_published_model(run_dir, tmp_path):
    """A run without a checkpoint goes on from a published model: same networks and normaliser, steps and
    learning curve continued, and the provenance says it was a warm start."""
    published = tmp_path / "published"
    shutil.copytree(run_dir / "run" / "model", published)
    shutil.copy(run_dir / "run" / "eval.csv", published / "train_eval.csv")
    collect("walker", "random", 1000, tmp_path / "other", seed=2, progress=False)
    run = tmp_path / "warm"
    r = _cli("train", "--domain", "walker", "--dataset", str(tmp_path / "other"), "--out", str(run), "--init",
             str(published), "--steps", "41", "--eval-every", "41", "--eval-episodes", "1", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    before = FBModel.load(published).state_dict()
    after = torch.load(run / "checkpoint.pt", weights_only=True)["agent"]["model"]
    # the normaliser is the published one, not refitted on the new dataset
    torch.testing.assert_close(after["obs_normalizer.mean"], before["obs_normalizer.mean"])
    # one Adam step (lr 3e-4) moves each weight by about lr; a fresh initialisation would be far away
    gaps = [(after[k] - v).abs().max().item() for k, v in before.items() if v.is_floating_point()]
    assert 0 < max(gaps) < 1e-3
    record = json.loads((run / "model" / "config.json").read_text())["training"]
    assert record["steps"] == 41 and record["data"][0]["from_step"] == 0
    assert record["data"][-1]["from_step"] == 40 and "warm_start" in record["data"][-1]
    assert [d["name"] for d in record["data"][-1]["datasets"]] == ["other"]
    assert [row.split(",")[0] for row in (run / "eval.csv").read_text().splitlines()[1:]] == ["20", "40", "41"]
    for args, message in [
        (["--steps", "40"], "init model has trained 40 steps already"),
        (["--steps", "50", "--set", "z_dim=4"], "init model was trained with a different config"),
    ]:
        r = _cli("train", "--domain", "walker", "--dataset", str(tmp_path / "other"), "--out", str(tmp_path / "x"),
                 "--init", str(published), "--quiet", *TINY, *args)
        assert r.returncode == 2 and message in r.stderr, r.stderr
        assert not (tmp_path / "x").exists()
    tiny_dataset(tmp_path / "cheetah", "cheetah", episodes=1, render=False)
    r = _cli("train", "--domain", "cheetah", "--dataset", str(tmp_path / "cheetah"), "--out", str(tmp_path / "x"),
             "--init", str(published))
    assert r.returncode == 2 and "checkpoint is for domain 'walker', not 'cheetah'" in r.stderr, r.stderr
    assert not (tmp_path / "x").exists()


def test_publish_model_keeps_only_the_log_rows_its_checkpoint_holds(run_dir, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(run_dir / "run", run)
    header, *rows = (run / "log.csv").read_text().splitlines()
    with (run / "log.csv").open("a") as f:  # a killed run logged steps past its last checkpoint
        f.write(rows[-1].replace("40,", "41,", 1) + "\n")
    r = subprocess.run([sys.executable, "-m", "rlzero.cli", "publish-model", "--run", str(run), "--domain", "walker"],
                       capture_output=True, text=True, env={**os.environ, "RLZERO_ARTIFACTS": str(tmp_path / "art")})
    assert r.returncode == 0, r.stderr
    published = tmp_path / "art" / "walker" / "bfm"
    assert (published / "train_log.csv").read_text().splitlines() == [header, *rows]
    assert json.loads((published / "config.json").read_text())["training"]["steps"] == 40


def test_the_reward_inference_sample_is_checked_against_its_domain_and_checksum(run_dir, tmp_path):
    import shutil

    from rlzero.bfm import CheckpointError

    shutil.copy(run_dir / "run" / INFERENCE_FILE, tmp_path / INFERENCE_FILE)
    shutil.copy(run_dir / "run" / "inference.json", tmp_path / "inference.json")
    sample = InferenceData.load(tmp_path / INFERENCE_FILE, "walker")
    assert sample.domain == "walker"
    with pytest.raises(CheckpointError, match="a walker sample, not cheetah"):
        InferenceData.load(tmp_path / INFERENCE_FILE, "cheetah")
    data = bytearray((tmp_path / INFERENCE_FILE).read_bytes())
    data[-10] ^= 0xFF  # inside a tensor: the file still reads
    (tmp_path / INFERENCE_FILE).write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="damaged or was replaced"):
        InferenceData.load(tmp_path / INFERENCE_FILE)
    (tmp_path / "inference.json").unlink()
    with pytest.raises(CheckpointError, match="no inference.json beside it"):
        InferenceData.load(tmp_path / INFERENCE_FILE)
