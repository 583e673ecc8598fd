import json
import shutil

import imageio.v3 as iio
import numpy as np
import pytest
from typer.testing import CliRunner

from _tiny import tiny_dataset
from rlzero.cli import app
from rlzero.data import Dataset
from rlzero.encoders import make_encoder
from rlzero.encoders.pixels import PixelEncoder
from rlzero.project import (EmbeddingError, IndexMismatchError, ProjectionIndex, VideoError, build_index,
                            chunked_search, load_video, project_video, stack_embeddings, to_rgb_frames)
from rlzero.project.index import fill_faiss_index, new_faiss_index
from rlzero.project.video import resize_frames

L = 40  # steps per tiny episode


@pytest.fixture(scope="module")
def walker(tmp_path_factory):
    return tiny_dataset(tmp_path_factory.mktemp("proj") / "walker", "walker", episodes=3, length=L)


@pytest.fixture(scope="module")
def walker_index(walker):
    build_index(walker, PixelEncoder(), k=3, kind="exact")
    return ProjectionIndex.load(walker, PixelEncoder(), k=3, kind="exact")


def _unit(x):
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def test_stacks_repeat_the_first_frame_and_never_cross_episodes():
    emb = np.eye(8, dtype=np.float32)  # row i is frame i
    pos = np.array([0, 1, 2, 3, 0, 1, 2, 3])  # two episodes of four
    s = stack_embeddings(emb, pos, k=3, mode="concat")
    frames = s.reshape(8, 3, 8).argmax(-1)  # which frame fills each slot, oldest first
    np.testing.assert_array_equal(frames, [[0, 0, 0], [0, 0, 1], [0, 1, 2], [1, 2, 3],
                                           [4, 4, 4], [4, 4, 5], [4, 5, 6], [5, 6, 7]])
    mean = stack_embeddings(emb, pos, k=3, mode="mean")
    np.testing.assert_allclose(mean[5], _unit(np.eye(8)[[4]] * 2 + np.eye(8)[[5]])[0], atol=1e-6)
    # chunked stacking (as from a memory map) equals stacking all at once
    np.testing.assert_allclose(np.concatenate([stack_embeddings(emb, pos, 3, "mean", a, a + 3) for a in (0, 3, 6)]),
                               mean, atol=1e-7)
    np.testing.assert_allclose(stack_embeddings(emb, pos, 1), emb)
    with pytest.raises(ValueError):
        stack_embeddings(emb, pos, 0)


def test_chunked_exact_search_equals_faiss_exact():
    rng = np.random.default_rng(0)
    data = _unit(rng.normal(size=(5000, 32)).astype(np.float32))
    queries = _unit(rng.normal(size=(50, 32)).astype(np.float32))
    sims, rows = chunked_search(queries, data, topk=5, chunk=777)
    index = new_faiss_index("exact", 32, len(data))
    fill_faiss_index(index, data, chunk=1000)
    fsims, frows = index.search(queries, 5)
    np.testing.assert_array_equal(rows, frows)
    np.testing.assert_allclose(sims, fsims, atol=1e-5)
    brute = queries @ data.T
    np.testing.assert_array_equal(rows[:, 0], brute.argmax(1))


@pytest.mark.parametrize("kind", ["hnsw", "ivf"])
def test_approximate_indexes_recall_the_exact_neighbour(kind):
    rng = np.random.default_rng(1)
    centres = rng.normal(size=(50, 64))
    data = _unit((centres[rng.integers(0, 50, 20000)] + 0.3 * rng.normal(size=(20000, 64))).astype(np.float32))
    queries = _unit(data[rng.integers(0, 20000, 200)] + 0.05 * rng.normal(size=(200, 64)).astype(np.float32))
    truth = chunked_search(queries, data)[1][:, 0]
    index = new_faiss_index(kind, 64, len(data))
    fill_faiss_index(index, data)
    assert (index.search(queries, 1)[1][:, 0] == truth).mean() >= 0.95


@pytest.mark.parametrize("k", [1, 3])
def test_a_dataset_clip_projects_onto_itself(walker, k):
    start = L  # the start of episode 1: the query's short history matches the dataset's exactly
    build_index(walker, PixelEncoder(), k=k, kind="exact")
    index = ProjectionIndex.load(walker, PixelEncoder(), k=k, kind="exact")
    proj = project_video(walker.frames(start, start + 12), index)
    np.testing.assert_array_equal(proj.indices, np.arange(start, start + 12))
    np.testing.assert_allclose(proj.similarities, 1, atol=2e-3)
    data = walker.load(keys=("state", "physics"))
    np.testing.assert_array_equal(proj.states, data["state"][start : start + 12])
    np.testing.assert_array_equal(proj.physics, data["physics"][start : start + 12])
    np.testing.assert_array_equal(proj.retrieved_frames, walker.frames(start, start + 12))


def test_every_index_kind_gives_the_exact_answer_on_a_tiny_dataset(walker, walker_index):
    query = walker.frames(2 * L + 5, 2 * L + 20)
    exact = project_video(query, walker_index).indices
    for kind in ("chunked", "hnsw", "ivf"):
        build_index(walker, PixelEncoder(), k=3, kind=kind)
        got = project_video(query, ProjectionIndex.load(walker, PixelEncoder(), k=3, kind=kind)).indices
        assert (got == exact).mean() >= 0.9, kind


def test_odd_frames_are_converted_or_refused(walker, walker_index):
    frame = walker.frames(L, L + 1)[0]
    gray = frame.mean(-1).astype(np.uint8)
    rgba = np.concatenate([frame, np.full((64, 64, 1), 255, np.uint8)], -1)
    assert all(f.shape == (64, 64, 3) for f in to_rgb_frames([gray, rgba, frame[..., :1], frame / 255.0]))
    np.testing.assert_array_equal(to_rgb_frames([rgba])[0], frame)
    big = np.repeat(np.repeat(frame, 3, 0), 3, 1)  # 192x192 of the same picture
    proj = project_video([big], walker_index)
    assert proj.indices[0] == L and proj.similarities[0] > 0.99
    assert resize_frames([np.zeros((30, 50, 3), np.uint8)]).shape == (1, 64, 64, 3)
    boxed = np.zeros((100, 140, 3), np.uint8)
    boxed[25:75, 45:95] = 255  # a white square of half the frame's height, centred
    assert resize_frames([boxed], 32, crop=0.5).min() == 255 and resize_frames([boxed], 32).min() == 0
    with pytest.raises(VideoError, match="crop"):
        resize_frames([boxed], 32, crop=0.0)
    for bad, match in ((np.zeros((2, 8, 8, 2)), "shape"), (np.full((1, 8, 8, 3), 300.0), "float values"),
                       ([], "no frames"), (np.zeros((8, 8)), "sequence of frames"),
                       (np.full((1, 8, 8, 3), np.nan), "NaN")):
        with pytest.raises(VideoError, match=match):
            project_video(bad, walker_index)


def test_a_video_shorter_than_k_repeats_its_first_frame(walker, walker_index):
    frame = walker.frames(L, L + 1)
    proj = project_video(frame, walker_index)  # k = 3, one frame: the stack is that frame three times
    assert proj.indices.tolist() == [L] and proj.similarities[0] > 0.99


def test_unreadable_and_empty_videos_are_refused(tmp_path):
    (tmp_path / "broken.mp4").write_text("not a video")
    (tmp_path / "empty").mkdir()
    for path, match in ((tmp_path / "broken.mp4", "is a text file"), (tmp_path / "empty", "holds no images"),
                        (tmp_path / "missing.gif", "does not exist")):
        with pytest.raises(VideoError, match=match):
            load_video(path)


def test_large_frames_are_scaled_down_as_they_are_read(tmp_path):
    import imageio.v3 as iio

    rng = np.random.default_rng(0)
    folder = tmp_path / "frames"
    folder.mkdir()
    iio.imwrite(folder / "0.png", rng.integers(0, 256, (500, 1000, 3), dtype=np.uint8))
    iio.imwrite(folder / "1.png", rng.integers(0, 256, (500, 1000), dtype=np.uint8))  # grayscale
    iio.imwrite(folder / "2.png", rng.integers(0, 256, (100, 80, 3), dtype=np.uint8))  # small: as it is
    frames = load_video(folder)
    assert [f.shape for f in frames] == [(320, 640, 3), (320, 640), (100, 80, 3)]
    assert abs(float(frames[0].mean()) - 127.5) < 2  # scaled, not cropped or blanked
    assert [f.shape for f in load_video(folder, max_side=None)][:2] == [(500, 1000, 3), (500, 1000)]


def test_an_index_of_another_encoder_or_dataset_is_refused(tmp_path, walker, walker_index):
    with pytest.raises(IndexMismatchError, match="built with encoder"):
        project_video(walker.frames(0, 3), walker_index, encoder=PixelEncoder(size=8))
    with pytest.raises(EmbeddingError, match="was built with encoder"):
        ProjectionIndex.load(walker, PixelEncoder(size=8), k=3, kind="exact")
    with pytest.raises(EmbeddingError, match="no hnsw index for k=5"):
        ProjectionIndex.load(walker, PixelEncoder(), k=5, kind="hnsw")
    other = tiny_dataset(tmp_path / "other", "walker", episodes=3, length=L, seed=1)
    shutil.copytree(walker.root / "embeddings", other.root / "embeddings")
    with pytest.raises(EmbeddingError, match="other data"):
        ProjectionIndex.load(other, PixelEncoder(), k=3, kind="exact")


def test_pose_index_is_built_from_physics_and_projects_rendered_frames(tmp_path):
    stick = tiny_dataset(tmp_path / "stick", "stickman", episodes=2, length=L, render=False)
    enc = make_encoder("pose")
    build_index(stick, enc, k=1, kind="exact")
    index = ProjectionIndex.load(stick, enc, k=1, kind="exact")
    from rlzero.data.render import render_physics

    query = render_physics("stickman", stick.read("physics", 10, 16))
    proj = project_video(query, index)
    assert proj.indices.shape == (6,) and proj.valid.any() and proj.retrieved_frames is None
    assert np.all(proj.indices < 2 * L)


def test_embeddings_of_another_configuration_are_replaced_only_on_purpose(tmp_path):
    ds = tiny_dataset(tmp_path / "ds", "walker", episodes=2, length=L)
    build_index(ds, PixelEncoder(size=8), k=3, kind="chunked")
    with pytest.raises(EmbeddingError, match="rlzero index --rebuild"):
        build_index(ds, PixelEncoder(size=16), k=3, kind="chunked")
    assert ProjectionIndex.load(ds, PixelEncoder(size=8), k=3, kind="chunked").spec["config"] == {"size": 8}
    res = CliRunner().invoke(app, ["index", "--dataset", str(ds.root), "--kind", "chunked", "--quiet"])
    assert res.exit_code == 2 and "rebuild them on purpose" in res.output
    res = CliRunner().invoke(app, ["index", "--dataset", str(ds.root), "--kind", "chunked", "--rebuild", "--quiet"])
    assert res.exit_code == 0, res.output
    assert ProjectionIndex.load(ds, PixelEncoder(size=16), k=3, kind="chunked").spec["config"] == {"size": 16}


def test_cli_index_then_project_writes_states_and_a_picture(tmp_path, walker):
    runner = CliRunner()
    res = runner.invoke(app, ["index", "--dataset", str(walker.root), "--encoder", "pixels", "--kind", "exact", "--quiet"])
    assert res.exit_code == 0, res.output
    gif = tmp_path / "clip.gif"
    iio.imwrite(gif, walker.frames(L, L + 10), loop=0)
    out = tmp_path / "out"
    res = runner.invoke(app, ["project", str(gif), "--domain", "walker", "--dataset", str(walker.root),
                              "--kind", "exact", "--out", str(out)])
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "projection.json").read_text())
    assert summary["indices"] == list(range(L, L + 10)) and summary["k"] == 3
    npz = np.load(out / "projection.npz")
    assert npz["states"].shape == (10, 24) and npz["physics"].shape[0] == 10
    assert iio.imread(out / "side_by_side.png").shape[0] == 2 * 64 + 6
    res = runner.invoke(app, ["project", str(gif), "--domain", "cheetah", "--dataset", str(walker.root)])
    assert res.exit_code == 2 and "holds walker data" in res.output
    res = runner.invoke(app, ["project", str(tmp_path / "nope.mp4"), "--domain", "walker", "--dataset",
                              str(walker.root), "--kind", "exact"])
    assert res.exit_code == 2 and "does not exist" in res.output


def test_coverage_selection_prefers_new_regions_over_repeats():
    from rlzero.project.publish import select_covering

    rng = np.random.default_rng(0)
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    # five near-copies of the first region, then one episode in each of the other two
    episodes = [centres[0] + rng.normal(0, 0.1, (50, 2)) for _ in range(5)]
    episodes += [c + rng.normal(0, 0.1, (50, 2)) for c in centres[1:]]
    chosen = select_covering(episodes, 3)
    assert len(set(chosen)) == 3 and {5, 6} <= set(chosen)
    with pytest.raises(ValueError, match="cannot choose 8 of 7"):
        select_covering(episodes, 8)


def test_a_damaged_state_chunk_a_projection_reads_is_refused(tmp_path):
    import shutil

    from rlzero.data.store import DatasetError

    root = tmp_path / "copy"
    shutil.copytree(tiny_dataset(tmp_path / "walker", "walker", episodes=2, length=L).root, root)
    ds = Dataset.open(root)
    build_index(ds, PixelEncoder(), k=1, kind="exact")
    index = ProjectionIndex.load(ds, PixelEncoder(), k=1, kind="exact")
    clip = ds.frames(L, L + 4)  # episode 1
    project_video(clip, index)
    chunk = ds.chunk_path("state", 1)
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match="episode 1 .* corrupted|unreadable"):
        project_video(clip, index)


def test_converted_frames_are_named_for_the_user():
    from rlzero.project.video import conversion_note

    rgb = np.zeros((2, 8, 8, 3), np.uint8)
    assert conversion_note(rgb) is None
    assert "grayscale" in conversion_note(np.zeros((2, 8, 8), np.uint8))
    assert "composited over white" in conversion_note(np.zeros((2, 8, 8, 4), np.uint8))
    assert "float32 values" in conversion_note(rgb.astype(np.float32))
