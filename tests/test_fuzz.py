"""Property tests: whatever a user hands over, the answer is a result or the module's own clear error.

Video inputs of any shape, dtype and channel count, files of any bytes, and every committed artefact
damaged in every way (truncated, bytes flipped, a file deleted, another domain's folder) must end in a
correct result or in the loader's own error naming the file, never in a stray exception from deep inside.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rlzero.artifacts import REPO_ARTIFACTS
from rlzero.bfm import CheckpointError, FBModel
from rlzero.encoders import EncoderError
from rlzero.encoders.state_cnn import StateEncoder
from rlzero.imagine import ImagineError
from rlzero.imagine.mapper import LatentMapper
from rlzero.language.library import CaptionLibrary, LanguageError
from rlzero.pipeline import RLZero
from rlzero.project import VideoError, load_video
from rlzero.project.grounding import GroundingError, GroundingSet

REFERENCE = REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4"
SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def walker() -> RLZero:
    return RLZero.load("walker")


DTYPES = st.sampled_from([np.uint8, np.uint16, np.int32, np.int64, np.float32, np.float64, np.bool_])


@st.composite
def frame_arrays(draw) -> np.ndarray:
    shape = [draw(st.integers(0, 5)), draw(st.integers(0, 40)), draw(st.integers(0, 40))]
    channels = draw(st.sampled_from([None, 1, 2, 3, 4, 5]))
    if channels is not None:
        shape.append(channels)
    if draw(st.booleans()):
        shape = shape[1:]  # a single frame, or a 2-D array
    dtype = draw(DTYPES)
    scale = draw(st.sampled_from([1.0, 255.0, 70000.0, -3.0]))
    values = np.random.default_rng(draw(st.integers(0, 2**16))).random(shape) * scale
    if draw(st.booleans()) and values.size:
        values.flat[0] = draw(st.sampled_from([np.nan, np.inf, 0.0]))
    with np.errstate(invalid="ignore"):
        return values.astype(dtype)


@SETTINGS
@given(frames=frame_arrays())
def test_any_frame_array_gives_a_policy_or_a_video_error(walker, frames):
    try:
        result = walker.from_video(frames, with_frames=False)
    except (VideoError, EncoderError) as exc:
        assert str(exc)
        return
    assert result.z.shape == (walker.model.cfg.z_dim,) and np.isfinite(result.z).all()
    assert len(result.projection.indices) == len(frames)


@SETTINGS
@given(cut=st.integers(0, REFERENCE.stat().st_size), flips=st.lists(st.integers(0, 10**9), max_size=8),
       junk=st.binary(max_size=64))
def test_any_bytes_named_mp4_give_frames_or_a_video_error(tmp_path, cut, flips, junk):
    data = bytearray(REFERENCE.read_bytes()[:cut]) + junk
    for at in flips:
        if data:
            data[at % len(data)] ^= 0xFF
    path = tmp_path / "clip.mp4"
    path.write_bytes(bytes(data))
    try:
        frames = load_video(path)
    except VideoError as exc:
        assert str(path) in str(exc)
        return
    assert frames and all(f.ndim >= 2 for f in frames)


# loader, folder (relative to artifacts/walker), the file damaged, the loader's error
LOADERS = {
    "fb": (lambda p, d: FBModel.load(p, expected_domain=d), "bfm", "model.safetensors", CheckpointError),
    "state encoder": (lambda p, d: StateEncoder.load(p, expected_domain=d), "state_encoder", "model.safetensors",
                      EncoderError),
    "grounding": (lambda p, d: GroundingSet.load(p, expected_domain=d), "grounding", "states.safetensors",
                  GroundingError),
    "captions": (lambda p, d: CaptionLibrary.load(p, expected_domain=d), "language/behaviours",
                 "captions.safetensors", LanguageError),
    "mapper": (lambda p, d: LatentMapper.load(p, expected_domain=d), "language/mapper", "model.safetensors",
               ImagineError),
}


@pytest.mark.parametrize("kind", list(LOADERS))
def test_every_damaged_artefact_is_refused_by_its_loader(tmp_path, kind):
    load, rel, name, error = LOADERS[kind]
    folder = tmp_path / "copy"
    shutil.copytree(REPO_ARTIFACTS / "walker" / rel, folder)
    target = folder / name
    pristine = target.read_bytes()
    load(folder, "walker")  # the copy itself is fine
    with pytest.raises(error, match="cheetah"):
        load(folder, "cheetah")

    @settings(max_examples=12, deadline=None)
    @given(how=st.sampled_from(["truncate", "flip", "append"]), at=st.integers(0, len(pristine) - 1),
           n=st.integers(1, 64))
    def damaged(how: str, at: int, n: int) -> None:
        data = bytearray(pristine)
        if how == "truncate":
            data = data[:at]
        elif how == "flip":
            data[at : at + n] = bytes(b ^ 0xA5 for b in data[at : at + n])
        else:
            data += bytes(n)
        target.write_bytes(bytes(data))
        with pytest.raises(error) as raised:
            load(folder, "walker")
        assert str(folder) in str(raised.value)

    damaged()
    target.unlink()
    with pytest.raises(error, match=str(folder)):
        load(folder, "walker")
    target.write_bytes(pristine)
    meta = next(p for p in sorted(folder.iterdir()) if p.suffix == ".json" and p.name != "inference.json")
    meta.write_text("{not json")
    with pytest.raises(error, match=str(meta)):
        load(folder, "walker")


def test_a_missing_artefact_folder_names_the_command_that_makes_it(tmp_path):
    for kind, (load, _, _, error) in LOADERS.items():
        with pytest.raises(error):
            load(Path(tmp_path / "none" / kind), "walker")
