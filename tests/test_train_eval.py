"""The train/eval commands end to end on a tiny dataset and a tiny FB net."""

import json
import subprocess
import sys

import pytest

from rlzero.data.collect import collect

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
    assert out["task"] == "stand" and len(out["returns"]) == 2
    assert 0 <= out["return_mean"] <= 1000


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
