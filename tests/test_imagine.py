"""The imagine step on tiny models: clip encoders, the video model, its trainer, the latent mapper, the CLI."""

import importlib.util
import json
import shutil
import textwrap

import imageio.v3 as iio
import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from _tiny import tiny_dataset
from rlzero.cli import app
from rlzero.data.store import DatasetError
from rlzero.encoders import EncoderError
from rlzero.imagine import ImagineConfig, ImagineError, ImagineModel, make_clip_encoder, preset
from rlzero.imagine.clips import ClipSet, build_clip_set, clip_starts, split_episodes
from rlzero.imagine.inference import Imaginer, video_clip
from rlzero.imagine.mapper import LatentMapper, MapperConfig, clips_of_episode, rollout_groups, train_mapper
from rlzero.imagine.model import time_onehot
from rlzero.imagine.trainer import CHECKPOINT_FILE, ImagineLearner, train
from rlzero.imagine.video_encoders import InternVideo2Encoder, PooledFrameEncoder, clip_encoder_from_spec

torch.set_num_threads(1)  # tiny models: one thread is fastest, and the machine is shared

L = 40  # steps per tiny episode
TINY = dict(clip_length=8, frame_stride=2, start_every=2, deter=16, stoch=4, hidden=16, ensemble=2, cond_dim=8,
            depth=4, top_mult=2, aligner_hidden=8, batch_size=2, decode_frames=4, lr=3e-3)


def tiny_cfg(dim: int, **kw) -> ImagineConfig:
    return preset("cpu", dim, **{**TINY, **kw})


@pytest.fixture(scope="module")
def walker(tmp_path_factory):
    return tiny_dataset(tmp_path_factory.mktemp("imagine") / "walker", "walker", episodes=3, length=L)


@pytest.fixture(scope="module")
def pixels():
    return make_clip_encoder("pixels", size=4)


@pytest.fixture(scope="module")
def trained(walker, pixels, tmp_path_factory):
    """A tiny model trained a few steps by the real trainer, saved in its run folder."""
    run = tmp_path_factory.mktemp("run")
    model = train(tiny_cfg(pixels.dim), walker, pixels, run, holdout=1, steps=4, checkpoint_every=2, log_every=2,
                  eval_every=2, progress=False)
    return run, model


def _synthetic_clips(n: int = 4, t: int = 8) -> ClipSet:
    """Squares moving left to right on a plain background, one colour per clip."""
    frames = np.zeros((n, t, 64, 64, 3), np.uint8)
    for i in range(n):
        for j in range(t):
            frames[i, j, 20:40, 4 + 6 * j : 24 + 6 * j] = [60 * i + 40, 200 - 40 * i, 120]
    emb = np.eye(n, 16, dtype=np.float32)
    return ClipSet(list(range(n)), frames, np.arange(n), np.zeros(n, int), emb, t, 1)


def test_presets_build_and_check_their_fields():
    assert sum(p.numel() for p in ImagineModel(preset("paper", 768)).parameters()) > 40e6  # the paper's ~43M
    assert ImagineConfig(embed_dim=8).span == 63
    with pytest.raises(ValueError, match="clip_length"):
        ImagineConfig(embed_dim=8, clip_length=1)
    with pytest.raises(ValueError, match="multiple of frame_stride"):
        ImagineConfig(embed_dim=8, frame_stride=2, start_every=3)
    with pytest.raises(ValueError, match="unknown ImagineConfig"):
        ImagineConfig.from_dict({"embed_dim": 8, "clip_len": 32})
    with pytest.raises(ValueError, match="unknown imagine preset"):
        preset("gpu", 8)


def test_training_steps_lower_the_loss_on_synthetic_clips():
    clips = _synthetic_clips()
    learner = ImagineLearner(tiny_cfg(16, batch_size=4, decode_frames=0), domain="walker", encoder_spec={})
    losses = [learner.update(*learner.sample(clips)) for _ in range(40)]
    first = np.mean([m["imagine_mse"] for m in losses[:5]])
    last = np.mean([m["imagine_mse"] for m in losses[-5:]])
    assert last < 0.6 * first
    assert np.mean([m["loss"] for m in losses[-5:]]) < np.mean([m["loss"] for m in losses[:5]])


def test_balance_draws_a_rare_kind_of_clip_as_often_as_a_common_one():
    """90 clips of one kind and 10 of another: drawn alike the rare kind is a tenth of a batch; over two
    clusters of the embeddings, about half."""
    rng = np.random.default_rng(0)
    emb = np.zeros((100, 16), np.float32)
    emb[:90, 0], emb[90:, 1] = 1.0, 1.0
    emb[:, :2] += 0.01 * rng.standard_normal((100, 2)).astype(np.float32)
    clips = ClipSet([0], np.zeros((1, 8, 64, 64, 3), np.uint8), np.zeros(100, int), np.zeros(100, int), emb, 8, 1)

    def rare_share(balance: int) -> float:
        learner = ImagineLearner(tiny_cfg(16, batch_size=8, balance=balance), domain="walker", encoder_spec={})
        learner.balance_over(clips)
        drawn = np.concatenate([learner.sample(clips)[1].numpy() for _ in range(100)])
        return float((drawn[:, 1] > 0.5).mean())

    assert 0.05 < rare_share(0) < 0.16
    assert 0.4 < rare_share(2) < 0.6
    with pytest.raises(ValueError, match="balance"):
        ImagineLearner(tiny_cfg(16, balance=101), domain="walker", encoder_spec={}).balance_over(clips)
    with pytest.raises(ValueError, match="balance"):
        tiny_cfg(16, balance=-1)


def test_the_posterior_carries_what_the_embedding_cannot():
    """Squares at random places under one shared embedding: only the posterior can know where they are, so
    reconstruction must beat imagination. With the pixel loss averaged instead of summed over a frame, the
    KL term won and both stayed at the same blurry mean (0.062 each here)."""
    rng = np.random.default_rng(0)
    n, t = 16, 8
    frames = np.zeros((n, t, 64, 64, 3), np.uint8)
    for i in range(n):
        for j in range(t):
            x, y = rng.integers(0, 44, 2)
            frames[i, j, y : y + 20, x : x + 20] = 220
    same = np.tile(np.eye(1, 16, dtype=np.float32), (n, 1))
    clips = ClipSet(list(range(n)), frames, np.arange(n), np.zeros(n, int), same, t, 1)
    learner = ImagineLearner(tiny_cfg(16, batch_size=4, decode_frames=0), domain="walker", encoder_spec={})
    losses = [learner.update(*learner.sample(clips)) for _ in range(120)]
    recon = np.mean([m["recon_mse"] for m in losses[-10:]])
    imagined = np.mean([m["imagine_mse"] for m in losses[-10:]])
    assert recon < 0.5 * imagined


def test_embed_norm_spreads_near_parallel_embeddings_and_is_saved(trained, tmp_path):
    rng = np.random.default_rng(0)
    base = rng.normal(size=16)
    emb = base + 0.02 * np.linalg.norm(base) * rng.normal(size=(200, 16))
    emb /= np.linalg.norm(emb, axis=1, keepdims=True)
    assert (emb @ emb.T).mean() > 0.99
    model = ImagineModel(tiny_cfg(16))
    model.fit_embedding_stats(emb)
    z = (torch.from_numpy(emb).float() - model.embed_mean) / model.embed_scale
    assert torch.allclose(z.mean(0), torch.zeros(16), atol=1e-5) and (z.std(0) > 0.9).all()
    model.save(tmp_path / "m")
    assert torch.equal(ImagineModel.load(tmp_path / "m").embed_scale, model.embed_scale)
    # a model saved without the option (as before it existed) loads, with no statistics to fit
    cfg = json.loads((tmp_path / "m" / "config.json").read_text())
    del cfg["config"]["embed_norm"]
    plain = ImagineModel(ImagineConfig.from_dict(cfg["config"]))
    assert not hasattr(plain, "embed_mean")
    with pytest.raises(ImagineError, match="embed_norm off"):
        plain.fit_embedding_stats(emb)
    # the trainer fits them on the training clips before the first update
    run, trained_model = trained
    assert trained_model.cfg.embed_norm and trained_model.embed_mean.abs().sum() > 0


def test_imagine_gives_uint8_clips_and_the_clock_wraps_at_the_clip_length(trained, pixels, walker):
    _, model = trained
    e = pixels.encode_clips([walker.frames(0, 16)[::2]])[0]
    clip = model.imagine(e)
    assert clip.shape == (8, 64, 64, 3) and clip.dtype == np.uint8
    assert model.imagine(np.stack([e, e])).shape == (2, 8, 64, 64, 3)
    assert model.imagine(e, steps=20).shape == (20, 64, 64, 3)
    hot = time_onehot(20, 8)
    assert torch.equal(hot[3], hot[11]) and hot[:8].argmax(1).tolist() == list(range(8))
    with pytest.raises(ImagineError, match="48-d embeddings"):
        model.imagine(np.ones(5, np.float32))
    with pytest.raises(ImagineError, match="NaN"):
        model.imagine(np.full(48, np.nan, np.float32))


def test_save_load_round_trip_gives_identical_outputs(trained, pixels, walker, tmp_path):
    _, model = trained
    model.save(tmp_path / "m")
    loaded = ImagineModel.load(tmp_path / "m", expected_domain="walker")
    clip = walker.frames(0, 16)[::2]
    e = pixels.encode_clips([clip])[0]
    np.testing.assert_array_equal(model.imagine(e), loaded.imagine(e))
    np.testing.assert_array_equal(model.imagine(e, text=True), loaded.imagine(e, text=True))
    np.testing.assert_array_equal(model.reconstruct(clip, e), loaded.reconstruct(clip, e))
    assert loaded.encoder_spec == pixels.spec
    with pytest.raises(ImagineError, match="for domain 'walker', not 'cheetah'"):
        ImagineModel.load(tmp_path / "m", expected_domain="cheetah")
    (tmp_path / "m" / "model.safetensors").write_bytes(b"broken")
    with pytest.raises(ImagineError, match="model.safetensors is damaged or was replaced"):
        ImagineModel.load(tmp_path / "m")
    with pytest.raises(ImagineError, match="config.json: missing"):
        ImagineModel.load(tmp_path / "nothing")


def test_resume_after_an_interrupted_run_reaches_the_same_state(walker, pixels, tmp_path):
    cfg = tiny_cfg(pixels.dim)
    kw = dict(holdout=1, checkpoint_every=2, log_every=1, eval_every=2, progress=False)
    straight = train(cfg, walker, pixels, tmp_path / "a", steps=4, **kw)
    train(cfg, walker, pixels, tmp_path / "b", steps=2, **kw)
    with open(tmp_path / "b" / "log.csv", "a") as f:  # a row a killed run wrote after its last checkpoint
        f.write("3,1,1,1,1,1,1,1\n")
    resumed = train(cfg, walker, pixels, tmp_path / "b", steps=4, **kw)
    for (k, a), b in zip(straight.state_dict().items(), resumed.state_dict().values()):
        assert torch.equal(a, b), k
    assert (tmp_path / "a" / "log.csv").read_text() .count("\n") == (tmp_path / "b" / "log.csv").read_text().count("\n")
    a = torch.load(tmp_path / "a" / CHECKPOINT_FILE, weights_only=True)["learner"]["optimizer"]["state"]
    b = torch.load(tmp_path / "b" / CHECKPOINT_FILE, weights_only=True)["learner"]["optimizer"]["state"]
    assert all(torch.equal(a[i]["exp_avg"], b[i]["exp_avg"]) for i in a)
    with pytest.raises(ValueError, match="different config"):
        train(tiny_cfg(pixels.dim, lr=1e-2), walker, pixels, tmp_path / "b", steps=5, **kw)


def test_a_balanced_run_resumes_exactly_and_an_older_checkpoint_takes_new_fields_defaults(walker, pixels, tmp_path):
    cfg = tiny_cfg(pixels.dim, balance=2)
    kw = dict(holdout=1, checkpoint_every=2, log_every=1, eval_every=2, progress=False)
    straight = train(cfg, walker, pixels, tmp_path / "a", steps=4, **kw)
    train(cfg, walker, pixels, tmp_path / "b", steps=2, **kw)
    resumed = train(cfg, walker, pixels, tmp_path / "b", steps=4, **kw)
    for (k, a), b in zip(straight.state_dict().items(), resumed.state_dict().values()):
        assert torch.equal(a, b), k
    path = tmp_path / "b" / CHECKPOINT_FILE  # as written before ImagineConfig had ``balance``
    state = torch.load(path, weights_only=True)
    saved = json.loads(state["config"])
    del saved["balance"]
    state["config"] = json.dumps(saved)
    torch.save(state, path)
    with pytest.raises(ValueError, match="different config"):
        train(cfg, walker, pixels, tmp_path / "b", steps=5, **kw)
    train(tiny_cfg(pixels.dim), walker, pixels, tmp_path / "b", steps=5, **kw)
    with pytest.raises(ValueError, match="balance=1000 clusters"):  # refused before any clip is embedded
        train(tiny_cfg(pixels.dim, balance=1000), walker, pixels, tmp_path / "c", steps=1, **kw)
    assert not (tmp_path / "c" / "clip-embeddings").exists()


def test_clips_never_cross_episodes_and_reuse_nothing_stale(walker, pixels, tmp_path):
    cfg = tiny_cfg(pixels.dim, clip_length=6, frame_stride=3, start_every=3)
    clips = build_clip_set(walker, pixels, [0, 2], cfg, cache=tmp_path)
    assert clip_starts(L, cfg).tolist() == list(range(0, L - cfg.span + 1, 3))
    assert len(clips) == 2 * len(clip_starts(L, cfg))
    for i in range(len(clips)):
        ep = clips.episodes[clips.clip_episode[i]]
        steps = clips.steps(i)
        assert steps.max() < L and np.all(np.diff(steps) == 3)
        np.testing.assert_array_equal(clips.clip(i), walker.frames(ep * L, (ep + 1) * L)[steps])
    direct = pixels.encode_clips([clips.clip(i) for i in range(len(clips))])
    np.testing.assert_allclose(clips.embeddings, direct, atol=1e-5)
    assert len(list(tmp_path.glob("ep*.npy"))) == 2  # cached per episode, reused on the next build
    np.testing.assert_array_equal(build_clip_set(walker, pixels, [0, 2], cfg, cache=tmp_path).embeddings,
                                  clips.embeddings)
    with pytest.raises(DatasetError, match="shorter than one clip"):
        build_clip_set(walker, pixels, [0], tiny_cfg(pixels.dim, clip_length=32), cache=None)
    assert split_episodes([0, 1, 2, 5], 2) == ([0, 1], [2, 5])
    with pytest.raises(DatasetError, match="render more"):
        split_episodes([0, 1], 2)


def test_pooled_embeddings_from_the_datasets_saved_frames_match_fresh_ones(walker, tmp_path):
    from rlzero.project.embeddings import build_embeddings

    enc = make_clip_encoder("pixels", size=8)
    copy = tmp_path / "ds"
    shutil.copytree(walker.root, copy)
    from rlzero.data.store import Dataset

    ds = Dataset.open(copy)
    build_embeddings(ds, enc.frame_encoder)
    cfg = tiny_cfg(enc.dim)
    saved = build_clip_set(ds, enc, [1], cfg)
    fresh = enc.encode_clips([saved.clip(i) for i in range(len(saved))])
    np.testing.assert_allclose(saved.embeddings, fresh, atol=2e-3)  # float16 storage


def test_pooling_is_the_mean_of_unit_frame_embeddings():
    rng = np.random.default_rng(0)
    emb = rng.normal(size=(10, 4)).astype(np.float32)
    pooled = PooledFrameEncoder.pool(emb, np.array([0, 3, 6]), 4)
    expected = emb[3:7].mean(0) / np.linalg.norm(emb[3:7].mean(0))
    np.testing.assert_allclose(pooled[1], expected, atol=1e-6)
    with pytest.raises(ValueError, match="do not fit"):
        PooledFrameEncoder.pool(emb, np.array([8]), 4)


@pytest.fixture
def state_artifacts(walker, tmp_path, monkeypatch):
    """An untrained walker state encoder, with the dataset's statistics, as the committed one."""
    from rlzero.artifacts import state_encoder_dir
    from rlzero.encoders.state_cnn import StateCNNConfig, StateEncoder

    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path / "artifacts"))
    states = walker.read("state", 0, 3 * L)
    torch.manual_seed(0)
    StateEncoder(StateCNNConfig("walker", 24, channels=(8, 8), hidden=16, state_mean=states.mean(0).tolist(),
                                state_std=(states.std(0) + 1e-6).tolist(), residual=[0.5] * 24)
                 ).save(state_encoder_dir("walker"))
    return state_encoder_dir("walker")


def test_the_state_clip_encoder_reads_where_the_body_is_and_where_it_goes(walker, state_artifacts):
    enc = make_clip_encoder("state-cnn", domain="walker")
    assert enc.dim == 2 * 24 + 1 and enc.config["sha256"] == enc.encoder.sha256
    frames = walker.frames(0, L)
    emb = enc.encode_clips([frames[:8], frames[8:16], np.repeat(frames[:1], 8, axis=0)])
    np.testing.assert_allclose(np.linalg.norm(emb, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(emb[2, 24:48], 0.0, atol=1e-6)  # a still clip goes nowhere
    assert np.abs(emb[0, 24:48]).max() > 1e-4  # a moving one does (a random-action episode)
    # an episode read in one pass gives the clip read alone where no stack reaches back past the clip
    np.testing.assert_allclose(enc.embed_episode(frames, np.array([0, 8]), 8)[0], emb[0], atol=1e-5)
    assert clip_encoder_from_spec(enc.spec).config == enc.config
    moved = clip_encoder_from_spec(enc.spec, model=str(state_artifacts))  # the same weights, named by folder
    assert moved.encoder.sha256 == enc.encoder.sha256 and moved.config["model"] == str(state_artifacts)


def test_a_video_model_is_refused_another_state_encoder(walker, state_artifacts):
    spec = make_clip_encoder("state-cnn", domain="walker").spec
    with pytest.raises(EncoderError, match="retrain the video model"):
        clip_encoder_from_spec({**spec, "config": {**spec["config"], "sha256": "0" * 64}})
    with pytest.raises(EncoderError, match="name the domain"):
        make_clip_encoder("state-cnn")


def test_cli_trains_on_the_domains_state_encoder(walker, state_artifacts, tmp_path):
    sets = [x for k, v in TINY.items() for x in ("--set", f"{k}={v}")]
    res = CliRunner().invoke(app, ["train-imagine", "--dataset", str(walker.root), "--encoder", "state-cnn",
                                   "--out", str(tmp_path / "run"), "--steps", "2", "--holdout", "1", "--quiet", *sets])
    assert res.exit_code == 0, res.output
    model = ImagineModel.load(tmp_path / "run" / "model", expected_domain="walker")
    assert model.cfg.embed_dim == 49 and model.encoder_spec["encoder"] == "state-cnn"


def test_encoders_fail_clearly_without_weights(tmp_path):
    with pytest.raises(EncoderError, match="cannot download from the hub.*local folder"):
        make_clip_encoder("siglip", model="google/siglip-not-cached-here")
    with pytest.raises(EncoderError, match="not a local model folder"):
        make_clip_encoder("internvideo2", model=str(tmp_path / "missing"))
    with pytest.raises(EncoderError, match="needs the local folder"):
        make_clip_encoder("internvideo2")
    with pytest.raises(EncoderError, match="unknown clip encoder"):
        make_clip_encoder("viclap")
    with pytest.raises(EncoderError, match="no text tower"):
        make_clip_encoder("pixels").encode_text(["walk"])


_TINY_IV2 = textwrap.dedent('''
    import torch
    from transformers import PretrainedConfig, PreTrainedModel

    class TinyIV2Config(PretrainedConfig):
        model_type = "tiny_iv2"

        def __init__(self, dim=6, vocab=32, **kw):
            super().__init__(**kw)
            self.dim, self.vocab = dim, vocab

    class TinyIV2(PreTrainedModel):
        config_class = TinyIV2Config

        def __init__(self, config):
            super().__init__(config)
            self.vision = torch.nn.Linear(3, config.dim)
            self.text = torch.nn.Embedding(config.vocab, config.dim)
            self.post_init()

        def get_vid_feat(self, frames):
            assert frames.dim() == 5 and frames.shape[2] == 3
            return self.vision(frames.mean(dim=(1, 3, 4)))

        def get_txt_feat(self, text):
            ids = torch.tensor([ord(c) % self.config.vocab for c in text])
            return self.text(ids).mean(0, keepdim=True)
''')


@pytest.fixture(scope="module")
def tiny_internvideo2(tmp_path_factory):
    folder = tmp_path_factory.mktemp("iv2") / "tiny-iv2"
    folder.mkdir()
    (folder / "modeling_tiny_iv2.py").write_text(_TINY_IV2)
    spec = importlib.util.spec_from_file_location("modeling_tiny_iv2", folder / "modeling_tiny_iv2.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cfg = mod.TinyIV2Config(auto_map={"AutoConfig": "modeling_tiny_iv2.TinyIV2Config",
                                      "AutoModel": "modeling_tiny_iv2.TinyIV2"})
    mod.TinyIV2(cfg).save_pretrained(folder)
    return folder


def test_internvideo2_loader_runs_remote_code_from_a_local_folder(tiny_internvideo2, walker):
    enc = make_clip_encoder("internvideo2", model=str(tiny_internvideo2), num_frames=4, image_size=16)
    assert isinstance(enc, InternVideo2Encoder) and enc.dim == 6 and enc.has_text
    clips = [walker.frames(0, 10), walker.frames(10, 13)]  # a short clip repeats frames to num_frames
    emb = enc.encode_clips(clips)
    np.testing.assert_allclose(np.linalg.norm(emb, axis=1), 1, atol=1e-5)
    text = enc.encode_text(["walk", "lie down"])
    assert text.shape == (2, 6) and not np.allclose(text[0], text[1])
    assert enc.spec["config"] == {"model": str(tiny_internvideo2), "num_frames": 4, "image_size": 16}


def test_text_prompts_go_through_the_aligner_with_a_text_encoder(walker, tmp_path, tiny_internvideo2):
    enc = make_clip_encoder("internvideo2", model=str(tiny_internvideo2), num_frames=4, image_size=16)
    model = ImagineModel(tiny_cfg(enc.dim), "walker", enc.spec).eval()
    imaginer = Imaginer(model, enc)
    text = imaginer.embed_text("walk")
    np.testing.assert_array_equal(imaginer.from_text("walk"), model.imagine(text, text=True))
    assert not np.array_equal(model.imagine(text, text=True), model.imagine(text))
    np.testing.assert_allclose(np.linalg.norm(imaginer.aligned_text("walk")), 1, atol=1e-5)
    with pytest.raises(ImagineError, match="empty"):
        imaginer.embed_text("  ")


def test_video_prompts_are_cut_like_training_clips(walker):
    frames = walker.frames(0, 30)
    clip = video_clip(list(frames), clip_length=8, frame_stride=2)
    np.testing.assert_array_equal(clip, frames[:16:2])
    assert video_clip(frames[:5], 8, 2).shape == (3, 64, 64, 3)
    big = np.repeat(np.repeat(frames[:4], 2, axis=1), 2, axis=2)  # 128x128 is resized to 64x64
    assert video_clip(big, 8, 1).shape == (4, 64, 64, 3)


def test_cli_imagines_from_a_video_and_explains_what_it_cannot_do(trained, walker, tmp_path):
    run, _ = trained
    ref = tmp_path / "ref.mp4"
    iio.imwrite(ref, walker.frames(40, 60), fps=20)
    runner = CliRunner()
    res = runner.invoke(app, ["imagine", "--video", str(ref), "--domain", "walker", "--model-dir", str(run / "model"),
                              "--out", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
    assert len(iio.imread(tmp_path / "out" / "imagined.mp4")) == 8
    assert iio.imread(tmp_path / "out" / "strip.png").shape[0] == 64
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["frames"] == 8
    res = runner.invoke(app, ["imagine", "walk like a human", "--domain", "walker", "--model-dir", str(run / "model")])
    assert res.exit_code == 2 and "no text tower" in res.output
    res = runner.invoke(app, ["imagine", "--video", str(ref), "--domain", "cheetah", "--model-dir", str(run / "model")])
    assert res.exit_code == 2 and "not 'cheetah'" in res.output
    res = runner.invoke(app, ["imagine", "--domain", "walker", "--model-dir", str(run / "model")])
    assert res.exit_code == 2 and "either a text PROMPT or --video" in res.output


def test_missing_artefact_names_the_command(monkeypatch, tmp_path):
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path))
    with pytest.raises(ImagineError, match="rlzero train-imagine --dataset data/walker-rnd"):
        Imaginer.load("walker")
    from rlzero.bfm import FBConfig, FBModel
    from rlzero.imagine.inference import load_mapper

    fb = FBModel(FBConfig(obs_dim=24, action_dim=6, z_dim=4, f_hidden=8, b_hidden=8, actor_hidden=8), "walker")
    with pytest.raises(ImagineError, match="rlzero train-mapper --domain walker"):
        load_mapper("walker", fb)


def test_cli_trains_and_publishes(walker, tmp_path, monkeypatch):
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path / "artifacts"))
    sets = [x for k, v in TINY.items() for x in ("--set", f"{k}={v}")]
    res = CliRunner().invoke(app, ["train-imagine", "--dataset", str(walker.root), "--encoder", "pixels",
                                   "--out", str(tmp_path / "run"), "--steps", "2", "--holdout", "1", "--publish",
                                   "--quiet", *sets])
    assert res.exit_code == 0, res.output
    target = tmp_path / "artifacts" / "walker" / "imagine"
    assert ImagineModel.load(target, expected_domain="walker").cfg.clip_length == 8
    assert (target / "train_log.csv").exists() and json.loads((target / "split.json").read_text())["heldout"] == [2]
    res = CliRunner().invoke(app, ["train-imagine", "--dataset", str(walker.root), "--set", "clip_len=3"])
    assert res.exit_code == 2 and "expected key=value" in res.output


def test_mapper_learns_a_toy_map_and_round_trips(tmp_path):
    rng = np.random.default_rng(0)
    e = rng.normal(size=(600, 12)).astype(np.float32)
    z = np.tanh(e @ rng.normal(size=(12, 5))).astype(np.float32)
    cfg = MapperConfig(embed_dim=12, z_dim=5, hidden=32, num_steps=300, batch_size=64, lr=3e-3)
    mapper, stats = train_mapper(cfg, e, z, domain="walker")
    assert stats["train_loss_last"] < stats["train_loss_first"] - 0.2
    assert stats["val_cos_end"] > max(stats["val_cos_start"], stats["val_cos_mean_z"]) + 0.2
    out = mapper.infer(e[:3])
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), np.sqrt(5), rtol=1e-5)
    mapper.save(tmp_path / "m")
    np.testing.assert_array_equal(LatentMapper.load(tmp_path / "m", expected_domain="walker").infer(e[:3]), out)
    with pytest.raises(ImagineError, match="12-d embeddings"):
        mapper.infer(np.ones(3))
    z_rollout = np.repeat(rng.normal(size=(20, 5)), 30, axis=0)  # 20 rollouts of 30 clips each
    groups = rollout_groups(z_rollout)
    assert sorted(np.bincount(groups).tolist()) == [30] * 20
    _, by_rollout = train_mapper(MapperConfig(**{**cfg.to_dict(), "num_steps": 2}), e, z, groups=groups)
    assert by_rollout["val_split"] == "rollouts" and by_rollout["val_pairs"] == 2 * 30
    with pytest.raises(ValueError, match="two groups"):
        train_mapper(cfg, e, z, groups=np.zeros(600))
    with pytest.raises(ValueError, match="holds no clip"):
        MapperConfig(embed_dim=1, z_dim=1, episode_steps=40, subsample=8, clip_frames=8)
    frames, states = np.arange(20), np.arange(20) * 10
    f, s = clips_of_episode(frames, states, 8)
    assert len(f) == 2 and f[1].tolist() == list(range(8, 16)) and s[1].tolist() == [10 * i for i in range(8, 16)]


def test_mapper_data_come_from_random_z_rollouts_and_the_cli_publishes(tmp_path, monkeypatch):
    from rlzero.bfm import FBConfig, FBModel
    from rlzero.imagine.mapper import generate_data

    fb = FBModel(FBConfig(obs_dim=24, action_dim=6, z_dim=4, f_hidden=8, b_hidden=8, actor_hidden=8), "walker").eval()
    fb.save(tmp_path / "bfm")
    enc = make_clip_encoder("pixels", size=2)
    cfg = MapperConfig(embed_dim=enc.dim, z_dim=4, episodes=3, episode_steps=16, subsample=2, clip_frames=4,
                       chunk_episodes=2)
    data = generate_data(fb, enc, cfg, tmp_path / "data", progress=False)
    assert data["embedding"].shape == (3 * 2, enc.dim) and data["z_imit"].shape == (6, 4)  # 9 kept frames -> 2 clips
    np.testing.assert_allclose(np.linalg.norm(data["z_imit"], axis=1), 2.0, rtol=1e-5)
    assert len(list((tmp_path / "data").glob("chunk-*.safetensors"))) == 2
    again = generate_data(fb, enc, cfg, tmp_path / "data", progress=False)  # reused, not regenerated
    np.testing.assert_array_equal(again["z_imit"], data["z_imit"])
    with pytest.raises(ValueError, match="another setting"):
        generate_data(fb, enc, MapperConfig(**{**cfg.to_dict(), "episodes": 4}), tmp_path / "data", progress=False)
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path / "artifacts"))
    res = CliRunner().invoke(app, ["train-mapper", "--domain", "walker", "--encoder", "pixels", "--bfm",
                                   str(tmp_path / "bfm"), "--episodes", "2", "--episode-steps", "64", "--steps", "5",
                                   "--out", str(tmp_path / "run"), "--publish", "--quiet"])
    assert res.exit_code == 0, res.output
    published = tmp_path / "artifacts" / "walker" / "imagine" / "mapper"
    mapper = LatentMapper.load(published, expected_domain="walker", bfm=fb)
    assert mapper.cfg.clip_frames == 8 and mapper.cfg.subsample == 8 and mapper.cfg.hidden == 512
    other = FBModel(FBConfig(obs_dim=24, action_dim=6, z_dim=4, f_hidden=8, b_hidden=8, actor_hidden=8), "walker")
    with pytest.raises(ImagineError, match="another FB model"):
        LatentMapper.load(published, expected_domain="walker", bfm=other.eval())


def test_the_pipeline_imagines_from_a_video_prompt_with_the_committed_walker_models():
    from rlzero.artifacts import artifacts_root
    from rlzero.pipeline import RLZero

    rz = RLZero.load("walker")
    result = rz.from_video_prompt(artifacts_root() / "walker" / "demo" / "reference.mp4")
    assert result.imagined.shape == (32, 64, 64, 3) and result.imagined.dtype == np.uint8
    assert list(result.timings)[:2] == ["imagine_s", "load_video_s"]
    assert result.projection.states.shape == (32, 24)
    assert result.policy.act(result.projection.states[0]).shape == (6,)
    # imagined clips are imitated in closed form unless asked otherwise (rlzero.imitate says why)
    np.testing.assert_allclose(result.z, rz.model.imitation_inference(result.projection.states), rtol=1e-6)
    # EfficientNet-Lite0 has no text tower: a text prompt reaches the video model through the text bridge
    text = rz.from_prompt("walk like a human", route="imagine")
    assert text.imagined.shape == (32, 64, 64, 3) and text.projection.states.shape == (32, 24)


def test_committed_mapper_belongs_to_the_committed_fb_model():
    """A retrained FB model must come with a retrained mapper: the mapper's targets are that model's z."""
    from rlzero.artifacts import REPO_ARTIFACTS, bfm_dir, imagine_dir
    from rlzero.bfm import FBModel
    from rlzero.imagine.inference import load_mapper

    assert bfm_dir("walker").is_relative_to(REPO_ARTIFACTS) and imagine_dir("walker").is_relative_to(REPO_ARTIFACTS)
    mapper = load_mapper("walker", FBModel.load(bfm_dir("walker")))
    z = mapper.infer(np.ones(mapper.cfg.embed_dim, np.float32))
    assert z.shape == (mapper.cfg.z_dim,) and np.isclose(np.linalg.norm(z), mapper.cfg.z_dim**0.5, rtol=1e-4)
