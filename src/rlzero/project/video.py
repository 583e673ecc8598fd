"""Reading query videos (mp4, gif, a folder of images, arrays) into uint8 RGB frames.

Anything that is not plainly a sequence of images is refused with a message naming what was found:
a silent reinterpretation (a single frame read as a sequence, 16-bit values truncated) would give a
wrong projection that nobody notices.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

#: Query frames are scaled down to this longer side as they are read: enough for MediaPipe (which resizes
#: to 256) and the 64-pixel encoders, and it keeps a 1080p phone video from filling the memory.
READ_MAX_SIDE = 640
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".webp", ".tif", ".tiff")


class VideoError(ValueError):
    """A query video that cannot be read or is not a sequence of images."""


# the first bytes of the containers and images imageio reads here: (offset, signature)
SIGNATURES = ((4, b"ftyp"), (4, b"moov"), (4, b"mdat"), (4, b"free"), (4, b"wide"), (4, b"skip"),
              (0, b"\x1aE\xdf\xa3"), (0, b"RIFF"), (0, b"GIF8"), (0, b"\x89PNG"), (0, b"\xff\xd8\xff"),
              (0, b"OggS"), (0, b"FLV"), (0, b"\x00\x00\x01\xba"))
TS_PACKET = 188  # MPEG transport streams: a 0x47 sync byte every 188 bytes


def _check_container(path: Path) -> None:
    """An empty or plainly non-video file gets its own message, not the decoder's guess (an mp4 of text
    read as "interrupted before its index was written, e.g. the camera lost power")."""
    size = path.stat().st_size
    if size == 0:
        raise VideoError(f"{path} is empty (0 bytes)")
    with path.open("rb") as f:
        head = f.read(2 * TS_PACKET + 1)
    if any(head[at : at + len(sig)] == sig for at, sig in SIGNATURES):
        return
    if len(head) > TS_PACKET and head[0] == head[TS_PACKET] == 0x47:
        return
    printable = sum(32 <= b < 127 or b in (9, 10, 13) for b in head[:64])
    if printable == len(head[:64]):
        raise VideoError(f"{path} is a text file ({size} bytes), not a video")
    raise VideoError(f"{path} is not a video this reader knows (mp4/mov, webm/mkv, avi, gif, ogg, flv, mpeg, "
                     f"mpeg-ts, png, jpeg): its first bytes are {head[:8].hex(' ')}")


def shrink(frame: np.ndarray, max_side: int | None) -> np.ndarray:
    """A uint8 frame whose longer side exceeds ``max_side``, scaled down to it (antialiased); others as they are.

    Frames are shrunk as they are read: a 20 s phone video at 1080p is 3.3 GB of frames in memory, and no
    encoder here reads more than a few hundred pixels (MediaPipe resizes to 256, the state encoder to 64).
    """
    from PIL import Image

    image_like = frame.ndim == 2 or (frame.ndim == 3 and frame.shape[-1] in (1, 3, 4))
    if max_side is None or frame.dtype != np.uint8 or not image_like:
        return frame  # what to_rgb_frames cannot read is refused there, with its own message
    h, w = frame.shape[:2]
    if max(h, w) <= max_side:
        return frame
    scale = max_side / max(h, w)
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    squeeze = frame.ndim == 3 and frame.shape[-1] == 1
    image = Image.fromarray(frame[..., 0] if squeeze else frame)
    out = np.asarray(image.resize(size, Image.Resampling.BILINEAR, reducing_gap=2.0))
    return out[..., None] if squeeze else out


def load_video(path: str | Path, max_side: int | None = READ_MAX_SIDE) -> list[np.ndarray]:
    """Frames of an mp4/gif/... file or of a folder of images (sorted by name), as read, unconverted except
    that uint8 frames larger than ``max_side`` are scaled down as they are read (:func:`shrink`; None keeps
    them whole)."""
    import imageio.v3 as iio

    path = Path(path)
    if not path.exists():
        raise VideoError(f"{path} does not exist")
    if path.is_dir():
        files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not files:
            raise VideoError(f"{path} holds no images ({', '.join(IMAGE_SUFFIXES)})")
        frames = []
        for f in files:
            try:
                frames.append(shrink(np.asarray(iio.imread(f)), max_side))
            except Exception as exc:  # imageio raises per-plugin types
                raise VideoError(f"cannot read image {f}: {exc}") from exc
        return frames
    _check_container(path)
    try:
        frames = [shrink(np.asarray(f), max_side) for f in iio.imiter(path)]
    except Exception as exc:  # imageio raises per-plugin types
        detail = str(exc).split("\n=== stderr")[0].strip()  # the reason, without ffmpeg's whole log
        raise VideoError(f"cannot read {path} as a video or image sequence: {type(exc).__name__}: {detail}") from exc
    if not frames:
        raise VideoError(f"{path} holds no frames")
    return frames


def _to_uint8(frame: np.ndarray, i: int) -> np.ndarray:
    if frame.dtype == np.uint8:
        return frame
    if frame.dtype == np.uint16:
        return (frame.astype(np.float32) / 257.0).round().astype(np.uint8)
    if np.issubdtype(frame.dtype, np.floating):
        if not np.isfinite(frame).all():
            raise VideoError(f"frame {i} has NaN or infinite values")
        lo, hi = float(frame.min()), float(frame.max())
        if lo < 0 or hi > 255:
            raise VideoError(f"frame {i}: float values must lie in [0, 1] or [0, 255], got [{lo:g}, {hi:g}]")
        scale = 255.0 if hi <= 1.0 else 1.0
        return (frame.astype(np.float32) * scale).round().astype(np.uint8)
    if np.issubdtype(frame.dtype, np.integer) and frame.size and 0 <= frame.min() and frame.max() <= 255:
        return frame.astype(np.uint8)
    raise VideoError(f"frame {i}: cannot read dtype {frame.dtype} as image values")


def conversion_note(frames: Sequence[np.ndarray] | np.ndarray) -> str | None:
    """What :func:`to_rgb_frames` changed about these frames, for the user, or None for plain uint8 RGB:
    the encoders were trained on colour frames, so a grayscale or composited clip projects less surely."""
    first = np.asarray(frames[0]) if len(frames) else None
    if first is None:
        return None
    changes = []
    if first.ndim == 2 or first.shape[-1] == 1:
        changes.append("grayscale frames were repeated to RGB (the encoders know colour frames only)")
    elif first.shape[-1] == 4:
        changes.append("RGBA frames were composited over white")
    if first.dtype != np.uint8:
        changes.append(f"{first.dtype} values were read as 0-255 image values")
    return "; ".join(changes) + "; the projection may be less certain than for a colour video" if changes else None


def to_rgb_frames(frames: Sequence[np.ndarray] | np.ndarray) -> list[np.ndarray]:
    """Each frame as uint8 (H, W, 3): grayscale is repeated, alpha is composited over white.

    A 4-D array is (N, H, W, C); a 3-D array is a sequence of grayscale frames (N, H, W).
    """
    if isinstance(frames, np.ndarray) and frames.ndim not in (3, 4):
        raise VideoError(f"expected a sequence of frames (N, H, W[, C]), got an array of shape {frames.shape}")
    out = []
    for i, frame in enumerate(frames):
        frame = np.asarray(frame)
        if frame.ndim == 2:
            frame = frame[..., None]
        if frame.ndim != 3 or frame.shape[-1] not in (1, 3, 4) or min(frame.shape[:2]) < 1:
            raise VideoError(f"frame {i} has shape {frame.shape}; expected (H, W), (H, W, 1), (H, W, 3) or (H, W, 4)")
        frame = _to_uint8(frame, i)
        if frame.shape[-1] == 1:
            frame = np.repeat(frame, 3, axis=-1)
        elif frame.shape[-1] == 4:
            alpha = frame[..., 3:].astype(np.float32) / 255.0
            frame = (frame[..., :3] * alpha + 255.0 * (1.0 - alpha)).round().astype(np.uint8)
        out.append(np.ascontiguousarray(frame))
    if not out:
        raise VideoError("the video has no frames")
    return out


def resize_frames(frames: Sequence[np.ndarray], size: int = 64, crop: float = 1.0) -> np.ndarray:
    """uint8 RGB frames of any size -> (N, size, size, 3): centre-cropped to a square, then resized
    (antialiased), so a query frame looks like a dataset frame before any encoder sees it. ``crop`` < 1
    keeps only the square's central share: an encoder that zooms on a small, centred body."""
    if not 0 < crop <= 1:
        raise VideoError(f"crop must be in (0, 1], got {crop:g}")
    out = np.empty((len(frames), size, size, 3), np.uint8)
    for i, frame in enumerate(frames):
        h, w = frame.shape[:2]
        s = max(1, round(min(h, w) * crop))
        top, left = (h - s) // 2, (w - s) // 2
        frame = frame[top : top + s, left : left + s]
        if s != size:
            x = torch.from_numpy(np.ascontiguousarray(frame)).permute(2, 0, 1)[None].float()
            x = F.interpolate(x, size=(size, size), mode="bilinear", antialias=True, align_corners=False)
            frame = x[0].permute(1, 2, 0).round().clamp(0, 255).byte().numpy()
        out[i] = frame
    return out


def same_size(frames: Sequence[np.ndarray]) -> np.ndarray:
    """Frames stacked into one array; refuses a sequence whose frames differ in size."""
    shapes = {f.shape for f in frames}
    if len(shapes) != 1:
        raise VideoError(f"frames differ in size ({sorted(shapes)[:3]}...); a video needs one frame size")
    return np.stack(frames)


def h264_round_trip(frames: np.ndarray, quality: float = 5.0, fps: int = 40) -> np.ndarray:
    """uint8 frames (T, H, W, 3) written to an H.264 mp4 and read back: the blocking and smearing every
    user's recording carries. ``quality`` is imageio's 0-10 scale (5 by default, lower is coarser)."""
    import tempfile

    import imageio.v2 as imageio

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "clip.mp4"
        imageio.mimwrite(path, np.asarray(frames), format="FFMPEG", fps=fps, quality=quality, macro_block_size=1)
        return np.stack(load_video(path, max_side=None))
