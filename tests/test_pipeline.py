"""Video -> project -> imitate -> rollout, through the Python API and `rlzero imitate`, on tiny artefacts."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from rlzero.data.collect import collect
from rlzero.data.render import render_dataset
from rlzero.evaluate.video import write_video
from rlzero.pipeline import ArtefactError, RLZero
from rlzero.project.publish import publish_index

TINY = ["--set", "z_dim=8", "--set", "f_hidden=32", "--set", "b_hidden=32", "--set", "actor_hidden=32",
        "--set", "batch_size=64"]


def _cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rlzero.cli", *args], capture_output=True, text=True,
                          env={**os.environ, **(env or {})})


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory):
    root = tmp_path_factory.mktemp("art")
    collect("walker", "random", 2000, root / "data", progress=False)
    render_dataset(root / "data", workers=1, progress=False)
    publish_index(root / "data", root / "walker" / "index", episodes=2)
    r = _cli("train", "--domain", "walker", "--dataset", str(root / "data"), "--out", str(root / "run"),
             "--steps", "30", "--eval-every", "0", "--quiet", *TINY)
    assert r.returncode == 0, r.stderr
    os.replace(root / "run" / "model", root / "walker" / "bfm")
    for name in ("inference.safetensors", "inference.json"):
        os.replace(root / "run" / name, root / "walker" / "bfm" / name)
    from rlzero.data import Dataset

    frames = Dataset.open(root / "data").frames(1200, 1232)
    write_video(root / "clip.mp4", frames, fps=10, upscale=1)
    r = _cli("ground", "--domain", "walker", "--episodes", "2", "--segments", "6", "--segment-length", "40", "--steps", "20", "--run",
             str(root / "ground"), "--publish", env={"RLZERO_ARTIFACTS": str(root)})
    assert r.returncode == 0, r.stderr
    return root


def test_api_projects_in_domain_clip_onto_itself_and_returns_a_policy(artefacts):
    rz = RLZero.load("walker", model_dir=artefacts / "walker" / "bfm", index_dataset=artefacts / "walker" / "index")
    from rlzero.data import Dataset

    frames = Dataset.open(artefacts / "data").frames(1200, 1232)
    result = rz.from_video(frames)
    # the clip is in the index: every stack after the first k-1 frames finds itself
    np.testing.assert_array_equal(result.projection.indices[2:], np.arange(1202, 1232))
    assert result.projection.similarities[2:].min() > 0.999
    assert result.z.shape == (8,) and np.isclose(np.linalg.norm(result.z), np.sqrt(8), atol=1e-4)
    assert result.policy.act(np.zeros(24, np.float32)).shape == (6,)
    episode = result.policy.rollout(task="stand", steps=20)
    assert episode.states.shape == (1, 21, 24)
    z2 = rz.from_video(frames, method="closed_form").z
    assert np.isclose(np.linalg.norm(z2), np.sqrt(8), atol=1e-4)


def test_published_index_keeps_no_frames_and_renders_them_again_from_physics(artefacts):
    from rlzero.data import Dataset
    from rlzero.evaluate.experts import episodes_in

    source, index = Dataset.open(artefacts / "data"), Dataset.open(artefacts / "walker" / "index")
    assert not index.manifest.frames_stored and not (index.root / "arrays.zarr" / "frame").exists()
    assert index.rendered_episodes == [0, 1]
    chosen = episodes_in(source, index)
    assert len(chosen) == 2
    for i, e in enumerate(chosen):  # the renderer is deterministic: the frames that were embedded come back
        np.testing.assert_array_equal(index.frames(i * 1000, i * 1000 + 50), source.frames(e * 1000, e * 1000 + 50))
    rz = RLZero.load("walker", model_dir=artefacts / "walker" / "bfm", index_dataset=index.root)
    result = rz.from_video(source.frames(chosen[0] * 1000 + 200, chosen[0] * 1000 + 216))
    np.testing.assert_array_equal(result.projection.retrieved_frames[2:],
                                  source.frames(chosen[0] * 1000 + 202, chosen[0] * 1000 + 216))


def test_imitate_command_writes_every_output(artefacts, tmp_path):
    r = _cli("imitate", str(artefacts / "clip.mp4"), "--domain", "walker", "--task", "stand", "--out",
             str(tmp_path / "o"), "--json", env={"RLZERO_ARTIFACTS": str(artefacts)})
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    for path in summary["outputs"].values():
        assert os.path.getsize(path) > 0, path
    assert summary["frames"] == 32 and len(summary["similarity"]["per_frame"]) == 32
    assert set(summary["timings_s"]) == {"load_video", "project", "imitate", "frames", "rollout", "render"}
    assert "imagined.mp4" not in summary["outputs"]  # written for prompts only
    assert 0 <= summary["return"] <= 1000
    assert summary["distinct_states"] == len(set(summary["dataset_indices"]))
    assert "state-cnn" in summary["projected_onto"]  # the default: the grounding set, no frames needed
    assert summary["imitation"] == {"method": "matching", "starts": "clip"}  # the walker's measured default


def test_search_imitation_scores_every_candidate(artefacts, monkeypatch):
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(artefacts))
    rz = RLZero.load("walker")
    result = rz.from_video(artefacts / "clip.mp4", method="search")
    scores = result.imitation["scores"]
    assert "closed form" in scores and any(k.startswith("retrieved z") for k in scores)
    assert result.imitation["chosen"] == min(scores, key=scores.get)
    assert np.isclose(np.linalg.norm(result.z), np.sqrt(8), atol=1e-3)


def test_the_grounding_rollouts_z_s_are_refused_to_another_fb_model(artefacts, tmp_path, monkeypatch):
    import json
    import shutil

    monkeypatch.setenv("RLZERO_ARTIFACTS", str(artefacts))
    rz = RLZero.load("walker")
    assert rz.projector.grounding.meta["model_sha256"] == rz.model.sha256  # `rlzero ground` records its model
    shutil.copytree(artefacts / "walker", tmp_path / "walker")
    meta_path = tmp_path / "walker" / "grounding" / "grounding.json"
    meta = json.loads(meta_path.read_text())
    meta_path.write_text(json.dumps({**meta, "model_sha256": "0" * 64}))
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path))
    other = RLZero.load("walker")
    assert other.from_video(artefacts / "clip.mp4", method="closed_form", with_frames=False).z.shape == (8,)
    for use in (lambda: other.from_video(artefacts / "clip.mp4", method="search"), other.build_repertoire):
        with pytest.raises(ArtefactError, match="rolled out with another FB model .*rlzero ground --domain walker"):
            use()


def test_the_repertoire_is_built_by_the_cli_and_retrieved_from_by_a_request(artefacts, monkeypatch):
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(artefacts))
    with pytest.raises(ArtefactError, match="rlzero repertoire --domain walker --publish"):
        RLZero.load("walker").from_video(artefacts / "clip.mp4", method="repertoire")
    r = _cli("repertoire", "--domain", "walker", "--rewards", "4", "--windows", "2", "--episodes", "1", "--horizon",
             "12", "--skip", "4", "--publish", env={"RLZERO_ARTIFACTS": str(artefacts)})
    assert r.returncode == 0, r.stderr
    rz = RLZero.load("walker")
    assert f"{4 + 2 + len(rz.projector.grounding.z)} behaviours" in r.stdout  # rewards, windows, grounding z's
    result = rz.from_video(artefacts / "clip.mp4", method="repertoire", with_frames=False)
    rows, d = rz.repertoire().nearest(result.projection.states)
    assert result.imitation == {"method": "repertoire", "row": int(rows[0]), "distance": round(float(d[0]), 3)}
    np.testing.assert_array_equal(result.z, rz.repertoire().z[rows[0]])
    bad = _cli("repertoire", "--domain", "walker", "--horizon", "10", "--skip", "10")
    assert bad.returncode != 0 and "must exceed skip" in bad.stderr
    both = _cli("repertoire", "--domain", "walker", "--out", "x", "--publish")
    assert both.returncode != 0 and "not both" in both.stderr
    from rlzero.verify import verify

    checked = {folder.name: (what, error) for folder, what, error in verify(artefacts / "walker")}
    assert checked["repertoire"] == (f"repertoire of {len(rz.repertoire()):,} behaviours", "")


@pytest.mark.parametrize("method", ["kernel", "matching", "profile"])
def test_imitation_keeps_what_it_reads_of_rho_between_requests(artefacts, monkeypatch, method):
    from rlzero.imitate import infer_z

    monkeypatch.setenv("RLZERO_ARTIFACTS", str(artefacts))
    rz = RLZero.load("walker")
    kept = {"kernel": rz.kernel_sample, "matching": rz.matching_sample, "profile": rz.profile_sample}[method]
    first = rz.from_video(artefacts / "clip.mp4", method=method, with_frames=False)
    sample = kept()
    second = rz.from_video(artefacts / "clip.mp4", method=method, with_frames=False)
    assert kept() is sample
    if method == "kernel":  # the whole training sample, embedded once
        assert len(sample.embedded) == len(rz.dataset_states)
    if method == "profile":  # the whole training sample, normalised once
        assert len(sample.normalised) == len(rz.dataset_states)
    np.testing.assert_allclose(second.z, first.z)
    one_off = infer_z(rz.model, first.projection.states, method, rz.dataset_states, rz.projector.embed)
    np.testing.assert_allclose(first.z, one_off, rtol=1e-4, atol=1e-5)
    # the summary says how: matching also where its occupancy started
    expected = {"method": method, **({"starts": "clip"} if method == "matching" else {})}
    assert second.imitation == expected


def test_a_collapsed_projection_is_flagged_unless_the_clip_is_still():
    from rlzero.pipeline import projection_warnings

    moving = np.random.default_rng(0).integers(0, 255, (32, 8, 8, 3)).astype(np.uint8)
    still = np.repeat(moving[:1], 32, axis=0)
    (warning,) = projection_warnings(np.full(32, 7), moving)
    assert "all 32 frames of a moving clip to 1 state" in warning
    assert not projection_warnings(np.full(32, 7), still)  # a still clip rightly lands on one pose
    assert projection_warnings(np.array([3] * 16 + [9] * 16), moving)
    assert not projection_warnings(np.array([3] * 15 + [9] * 15 + [11, 12]), moving)  # 4 states for 32 frames
    assert not projection_warnings(np.full(8, 7), moving[:8])  # too short a clip to tell
    assert not projection_warnings(np.arange(32), moving)
    (low,) = projection_warnings(np.arange(32), moving, np.full(32, 0.1), low_similarity=0.3)
    assert "mean similarity 0.10 is low" in low
    assert not projection_warnings(np.arange(32), moving, np.full(32, 0.1), low_similarity=None)


def test_clear_errors(artefacts, tmp_path):
    empty = {"RLZERO_ARTIFACTS": str(tmp_path)}
    r = _cli("imitate", str(artefacts / "clip.mp4"), "--domain", "walker", env=empty)
    assert r.returncode == 2 and "no trained FB model for walker" in r.stderr and "rlzero train" in r.stderr
    broken = tmp_path / "broken.mp4"
    broken.write_bytes(b"not a video at all")
    r = _cli("imitate", str(broken), "--domain", "walker", env={"RLZERO_ARTIFACTS": str(artefacts)})
    assert r.returncode == 2 and "broken.mp4" in r.stderr
    r = _cli("imitate", str(artefacts / "clip.mp4"), "--domain", "humanoidx")
    assert r.returncode == 2 and "unknown domain" in r.stderr
    with pytest.raises(ArtefactError, match="rlzero publish-index"):
        RLZero.load("walker", model_dir=artefacts / "walker" / "bfm", index_dataset=tmp_path / "none")
    assert RLZero.load("walker", model_dir=artefacts / "walker" / "bfm",
                       index_dataset=artefacts / "walker" / "index").model.domain == "walker"
    with pytest.raises(ArtefactError, match="no video model for quadruped.*rlzero train-imagine"):
        RLZero.load("quadruped").from_prompt("do lunges", route="imagine")


def test_outputs_of_a_prompt_include_the_imagined_video(artefacts, tmp_path):
    """The imagination step's contract: it fills ``Result.imagined`` and write_outputs shows it."""
    import imageio.v3 as iio

    from rlzero.data import Dataset
    from rlzero.pipeline import write_outputs

    rz = RLZero.load("walker", model_dir=artefacts / "walker" / "bfm", index_dataset=artefacts / "walker" / "index")
    frames = Dataset.open(artefacts / "data").frames(1200, 1216)
    result = rz.from_video(frames, with_frames=False)
    assert result.projection.retrieved_frames is None and "frames_s" not in result.timings
    result.imagined = frames[::-1].copy()
    summary = write_outputs(result, tmp_path, task=None, seed=0)
    assert "imagined.mp4" in summary["outputs"] and "projected.mp4" not in summary["outputs"]
    assert iio.imread(tmp_path / "imagined.mp4").shape == (16, 128, 128, 3)
    assert summary["return"] is None
    assert json.loads((tmp_path / "summary.json").read_text())["outputs"] == summary["outputs"]


def test_wrong_arguments_fail_with_what_was_expected():
    from rlzero.imitate import Policy

    rz = RLZero.load("walker")
    with pytest.raises(TypeError, match="video must be a path or frames .* not int"):
        rz.from_video(42)
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        Policy(rz.model, rz.model.sample_z(1)[0]).rollout(episodes=0)


def test_a_grayscale_clip_is_projected_with_a_warning(tmp_path):
    from rlzero.artifacts import REPO_ARTIFACTS
    from rlzero.pipeline import write_outputs
    from rlzero.project import load_video

    rz = RLZero.load("walker")
    frames = np.stack(load_video(REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4")).mean(-1).astype(np.uint8)
    result = rz.from_video(frames, with_frames=False)
    summary = write_outputs(result, tmp_path / "o", task=None, seed=0)
    assert any("grayscale frames were repeated" in w for w in summary["warnings"])
