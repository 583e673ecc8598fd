import numpy as np
import pytest

from rlzero.encoders import EncoderError, make_encoder
from rlzero.encoders.pose import KEYPOINTS, MIN_PART, PoseEncoder, normalize_keypoints, stickman_keypoints
from rlzero.envs import make


@pytest.fixture(scope="module")
def frames() -> np.ndarray:
    env = make("walker", seed=0)
    env.reset()
    rng = np.random.default_rng(0)
    out = []
    for _ in range(6):
        env.step(rng.uniform(-1, 1, 6))
        out.append(env.render())
    return np.stack(out)


def _unit_rows(x: np.ndarray, dim: int) -> None:
    assert x.dtype == np.float32 and x.shape[1] == dim
    np.testing.assert_allclose(np.linalg.norm(x, axis=1), 1, atol=1e-5)


def test_pixels_are_standardised_unit_vectors(frames):
    enc = make_encoder("pixels", size=16)
    emb = enc.encode_images(frames)
    _unit_rows(emb, 768)
    assert abs(emb.mean(axis=1)).max() < 1e-6  # zero mean per image: cosine is the correlation
    brighter = np.clip(frames.astype(int) + 20, 0, 255).astype(np.uint8)
    assert (emb * enc.encode_images(brighter)).sum(1).min() > 0.97
    assert enc.spec == {"encoder": "pixels", "config": {"size": 16}, "dim": 768}


def test_encoders_refuse_frames_that_are_not_uint8_rgb(frames):
    enc = make_encoder("pixels")
    for bad in (frames[..., 0], frames.astype(np.float32), frames[:0], np.concatenate([frames, frames[..., :1]], -1)):
        with pytest.raises(EncoderError):
            enc.encode_images(bad)
    with pytest.raises(EncoderError, match="unknown encoder"):
        make_encoder("clip")


def test_efficientnet_lite0_ships_imagenet_weights_and_gives_1280d(frames):
    enc = make_encoder("efficientnet", image_size=64)
    emb = enc.encode_images(frames)
    _unit_rows(emb, 1280)
    np.testing.assert_allclose(emb, enc.encode_images(frames), atol=1e-5)
    # trained features: two frames of one episode are closer than a frame and noise
    noise = np.random.default_rng(0).integers(0, 256, frames[:1].shape, dtype=np.uint8)
    assert emb[0] @ emb[1] > emb[0] @ enc.encode_images(noise)[0]


@pytest.fixture(scope="module")
def tiny_siglip(tmp_path_factory):
    from transformers import SiglipConfig, SiglipModel

    config = SiglipConfig(
        text_config=dict(vocab_size=50, hidden_size=32, intermediate_size=64, num_hidden_layers=1,
                         num_attention_heads=2, max_position_embeddings=16, pad_token_id=0, bos_token_id=1,
                         eos_token_id=2),
        vision_config=dict(image_size=32, patch_size=8, hidden_size=32, intermediate_size=64, num_hidden_layers=1,
                           num_attention_heads=2),
    )
    path = tmp_path_factory.mktemp("siglip") / "tiny"
    SiglipModel(config).save_pretrained(path)
    return path


def _word_tokenizer():
    from tokenizers import Tokenizer, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast

    vocab = {"<pad>": 0, "<s>": 1, "</s>": 2, "<unk>": 3, "a": 4, "walker": 5, "lying": 6, "down": 7, "run": 8}
    tok = Tokenizer(models.WordLevel(vocab, unk_token="<unk>"))
    tok.pre_tokenizer = pre_tokenizers.Whitespace()
    return PreTrainedTokenizerFast(tokenizer_object=tok, pad_token="<pad>", unk_token="<unk>")


def test_siglip_loads_a_local_checkpoint_and_encodes_images_and_text(tiny_siglip, frames):
    enc = make_encoder("siglip", model=str(tiny_siglip))
    enc._tokenizer = _word_tokenizer()
    _unit_rows(enc.encode_images(frames), 32)
    text = enc.encode_text(["a walker lying down", "run"])
    _unit_rows(text, 32)
    assert enc.key == "siglip-tiny" and enc.spec["config"] == {"model": str(tiny_siglip)}


def test_siglip_without_weights_says_to_pass_a_local_path(tmp_path):
    with pytest.raises(EncoderError, match="cannot download from the hub.*local folder"):
        make_encoder("siglip", model="google/siglip-not-cached-here")
    (tmp_path / "empty").mkdir()
    with pytest.raises(EncoderError, match="config.json is missing"):
        make_encoder("siglip", model=str(tmp_path / "empty"))


def test_image_only_encoders_have_no_text_tower():
    with pytest.raises(EncoderError, match="no text tower"):
        make_encoder("pixels").encode_text(["walk"])


def test_keypoints_are_normalised_for_position_and_scale():
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(4, len(KEYPOINTS), 2))
    moved = pts * 3.5 + np.array([10.0, -4.0])
    np.testing.assert_allclose(normalize_keypoints(pts), normalize_keypoints(moved), atol=1e-5)


def test_stickman_keypoints_keep_left_and_right_apart():
    env = make("stickman", seed=0)
    env.reset()
    states = [env.physics_state()]
    for _ in range(20):
        env.step(np.r_[np.ones(2), -np.ones(2), np.zeros(6)])  # right arm forward, left arm back
    states.append(env.physics_state())
    kp = stickman_keypoints(np.stack(states))
    assert kp.shape == (2, 15, 2)
    right_wrist, left_wrist = KEYPOINTS.index("right_wrist"), KEYPOINTS.index("left_wrist")
    assert kp[1, right_wrist, 0] - kp[1, 7:9, 0].mean() > kp[1, left_wrist, 0] - kp[1, 7:9, 0].mean()
    emb = PoseEncoder().encode_physics("stickman", np.stack(states))
    _unit_rows(emb, 30)
    with pytest.raises(EncoderError, match="stickman only"):
        PoseEncoder().encode_physics("walker", np.stack(states))


def _stickman_frames(n: int) -> np.ndarray:
    """``n`` consecutive renders of the stickman falling from a seeded reset with no action."""
    env = make("stickman", seed=3)
    env.reset()
    frames = []
    for _ in range(n):
        env.step(np.zeros(10))
        frames.append(env.render())
    return np.stack(frames)


def test_mediapipe_finds_the_rendered_stickman_and_refuses_empty_frames():
    enc = PoseEncoder()
    emb, found = enc.encode_query(_stickman_frames(8))
    _unit_rows(emb, 30)
    assert found.sum() >= 4
    with pytest.raises(EncoderError, match="no person"):
        enc.encode_query(np.zeros((2, 64, 64, 3), np.uint8))


def test_mediapipe_on_every_second_frame_interpolates_the_frames_between():
    frames = _stickman_frames(7)
    points, confidence = PoseEncoder(every=2).detect(frames)
    read, read_confidence = PoseEncoder().detect(frames[::2])  # the frames it reads, as one video
    np.testing.assert_allclose(points[::2], read, atol=1e-9)
    np.testing.assert_allclose(points[1::2], (read[:-1] + read[1:]) / 2, atol=1e-9)  # halfway between
    np.testing.assert_allclose(confidence[1::2], np.minimum(read_confidence[:-1], read_confidence[1:]))
    with pytest.raises(ValueError, match="every"):
        PoseEncoder(every=0)


def test_mediapipe_in_parallel_parts_reads_each_part_as_its_own_video():
    frames = _stickman_frames(2 * MIN_PART)
    points, confidence = PoseEncoder(workers=2).detect(frames)
    halves = [PoseEncoder(workers=1).detect(part) for part in (frames[:MIN_PART], frames[MIN_PART:])]
    np.testing.assert_allclose(points, np.concatenate([h[0] for h in halves]), atol=1e-9)
    np.testing.assert_allclose(confidence, np.concatenate([h[1] for h in halves]))
    short = frames[: 2 * MIN_PART - 1]  # too short for two parts: one video, as with one thread
    np.testing.assert_allclose(PoseEncoder(workers=2).detect(short)[0], PoseEncoder(workers=1).detect(short)[0])
    with pytest.raises(ValueError, match="workers"):
        PoseEncoder(workers=0)
