"""The reward-free dataset on disk: chunked zarr arrays, one chunk per episode, committed by a manifest.

Layout of a dataset folder::

    manifest.json   what is committed: domain, dims, episode count, per-episode checksums, rendered episodes
    arrays.zarr/    per step: state, action, next_state, physics (of state), episode (int32),
                    frame (uint8, N x 64 x 64 x 3); per episode: final_physics (of the last next_state)

Why this shape: every episode fills exactly one chunk of every array, so a committed chunk is never
rewritten, and the manifest (replaced atomically after the chunks are on disk) is the only source of
truth for what exists. A collection killed at any point reopens at its last committed episode; anything
written after it is cut away. Checksums per episode catch truncated or corrupted chunk files.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import zarr

from ..envs import FRAME_SIZE
from ..files import atomic_write_text

FORMAT_VERSION = 1
MANIFEST = "manifest.json"
ARRAYS = "arrays.zarr"
STEP_KEYS = ("state", "action", "next_state", "physics")
EPISODE_KEYS = ("final_physics",)


class DatasetError(RuntimeError):
    """A dataset that is missing, truncated, corrupted or not what the caller asked for."""


@dataclass
class Manifest:
    domain: str
    state_dim: int
    action_dim: int
    physics_dim: int
    episode_length: int
    explorer: str = "unknown"
    seed: int = 0
    num_episodes: int = 0
    checksums: list[int] = field(default_factory=list)
    frame_checksums: dict[str, int] = field(default_factory=dict)
    format_version: int = FORMAT_VERSION
    # False: the frames of the rendered episodes are not kept on disk but rendered again from the stored
    # physics when read (a committed index ships its embeddings and states, not its 64x64 frames)
    frames_stored: bool = True
    # workers of a Ray collection (rlzero.data.ray_jobs): a learning explorer's run resumes on as many
    workers: int = 1

    @property
    def num_steps(self) -> int:
        return self.num_episodes * self.episode_length


def episode_checksum(arrays: dict[str, np.ndarray]) -> int:
    crc = 0
    for key in (*STEP_KEYS, *EPISODE_KEYS):
        crc = zlib.crc32(np.ascontiguousarray(arrays[key]).tobytes(), crc)
    return crc


class Dataset:
    """Append whole episodes, read any slice, render frames into it later.

    Use :meth:`create` for a new dataset (or to reopen one of the same domain) and :meth:`open` to read.
    """

    def __init__(self, root: Path, manifest: Manifest, group: zarr.Group) -> None:
        self.root = root
        self.manifest = manifest
        self._group = group
        self._ndim: dict[str, int] = {}

    # -- opening ------------------------------------------------------------------------------------
    @classmethod
    def create(
        cls,
        root: str | Path,
        *,
        domain: str,
        state_dim: int,
        action_dim: int,
        physics_dim: int,
        episode_length: int,
        explorer: str = "unknown",
        seed: int = 0,
    ) -> Dataset:
        """Create ``root``, or reopen it for appending if it already holds a dataset of the same kind."""
        root = Path(root)
        if (root / MANIFEST).exists():
            ds = cls.open(root)
            m = ds.manifest
            wanted = (domain, state_dim, action_dim, physics_dim, episode_length)
            have = (m.domain, m.state_dim, m.action_dim, m.physics_dim, m.episode_length)
            if wanted != have:
                raise DatasetError(
                    f"{root} already holds a {m.domain} dataset (dims {have[1:]}); refusing to append "
                    f"{domain} data (dims {wanted[1:]}). Choose another --out."
                )
            ds.truncate_uncommitted()
            return ds
        if root.exists() and any(root.iterdir()):
            raise DatasetError(f"{root} exists, is not empty and holds no {MANIFEST}; choose another --out")
        root.mkdir(parents=True, exist_ok=True)
        manifest = Manifest(domain, state_dim, action_dim, physics_dim, episode_length, explorer, seed)
        group = zarr.open_group(root / ARRAYS, mode="w")
        shapes = {
            "state": (state_dim, np.float32),
            "action": (action_dim, np.float32),
            "next_state": (state_dim, np.float32),
            "physics": (physics_dim, np.float64),
        }
        for key, (dim, dtype) in shapes.items():
            group.create_array(key, shape=(0, dim), chunks=(episode_length, dim), dtype=dtype, fill_value=np.nan)
        group.create_array("episode", shape=(0,), chunks=(episode_length,), dtype=np.int32, fill_value=-1)
        group.create_array(
            "final_physics", shape=(0, physics_dim), chunks=(1, physics_dim), dtype=np.float64, fill_value=np.nan
        )
        ds = cls(root, manifest, group)
        ds.commit()
        return ds

    @classmethod
    def open(cls, root: str | Path) -> Dataset:
        root = Path(root)
        path = root / MANIFEST
        if not path.exists():
            raise DatasetError(f"{root} is not an rlzero dataset: {MANIFEST} is missing (make one with `rlzero collect`)")
        try:
            raw = json.loads(path.read_text())
            manifest = Manifest(**raw)
        except (json.JSONDecodeError, TypeError) as exc:
            raise DatasetError(f"{path} is corrupted: {exc}") from exc
        if manifest.format_version != FORMAT_VERSION:
            raise DatasetError(f"{path}: format version {manifest.format_version}, expected {FORMAT_VERSION}")
        if len(manifest.checksums) != manifest.num_episodes:
            raise DatasetError(f"{path}: {manifest.num_episodes} episodes but {len(manifest.checksums)} checksums")
        try:
            group = zarr.open_group(root / ARRAYS, mode="r+")
        except Exception as exc:  # zarr raises several types for a broken store
            raise DatasetError(f"{root / ARRAYS} cannot be opened: {exc}") from exc
        ds = cls(root, manifest, group)
        ds._check_lengths()
        return ds

    def _check_lengths(self) -> None:
        for key in (*STEP_KEYS, "episode", *EPISODE_KEYS):
            if key not in self._group:
                raise DatasetError(f"{self.root / ARRAYS / key} is missing")
            n = self.manifest.num_episodes if key in EPISODE_KEYS else self.manifest.num_steps
            have = self._group[key].shape[0]
            if have < n:
                raise DatasetError(
                    f"{self.root / ARRAYS / key} is truncated: {have} rows on disk, the manifest commits {n}"
                )
        for key in (*STEP_KEYS, "episode", *EPISODE_KEYS):
            for e in range(self.manifest.num_episodes):
                chunk = self.chunk_path(key, e)
                if not chunk.exists():
                    raise DatasetError(f"chunk file {chunk} of episode {e} is missing")

    def chunk_path(self, key: str, episode: int) -> Path:
        """The file holding ``episode`` of array ``key`` (zarr v3 default chunk keys: c/i/0/...)."""
        if key not in self._ndim:  # a zarr array lookup costs ~1 ms: once per key, not per episode
            self._ndim[key] = len(self._group[key].shape)
        return self.root / ARRAYS / key / "c" / str(episode) / Path(*(["0"] * (self._ndim[key] - 1)))

    def truncate_uncommitted(self) -> None:
        """Cut every array back to the committed length (after a crash mid-append)."""
        for key in (*STEP_KEYS, "episode", *EPISODE_KEYS):
            n = self.manifest.num_episodes if key in EPISODE_KEYS else self.manifest.num_steps
            arr = self._group[key]
            if arr.shape[0] != n:
                arr.resize((n, *arr.shape[1:]))
        n = self.manifest.num_steps
        if "frame" in self._group and self._group["frame"].shape[0] > n:
            self._group["frame"].resize((n, FRAME_SIZE, FRAME_SIZE, 3))

    def commit(self) -> None:
        """Atomically replace the manifest: the moment new data becomes part of the dataset."""
        atomic_write_text(self.root / MANIFEST, json.dumps(asdict(self.manifest)))

    # -- facts --------------------------------------------------------------------------------------
    @property
    def domain(self) -> str:
        return self.manifest.domain

    @property
    def num_episodes(self) -> int:
        return self.manifest.num_episodes

    @property
    def num_steps(self) -> int:
        return self.manifest.num_steps

    def __len__(self) -> int:
        return self.num_steps

    def describe(self) -> dict:
        """What a model trained on this dataset should record of it: name, origin, size and a CRC of the
        episode checksums (equal CRC: the same transitions)."""
        m = self.manifest
        return {"name": self.root.name, "explorer": m.explorer, "seed": m.seed, "episodes": self.num_episodes,
                "steps": self.num_steps, "crc": zlib.crc32(json.dumps(m.checksums).encode())}

    @property
    def rendered_episodes(self) -> list[int]:
        return sorted(int(e) for e in self.manifest.frame_checksums)

    # -- writing ------------------------------------------------------------------------------------
    def append_episode(self, episode: dict[str, np.ndarray]) -> None:
        """Append one whole episode: ``state, action, next_state, physics`` of ``episode_length`` rows and
        ``final_physics``, the physics of the last ``next_state``."""
        m = self.manifest
        length = m.episode_length
        shapes = {
            "state": (length, m.state_dim),
            "action": (length, m.action_dim),
            "next_state": (length, m.state_dim),
            "physics": (length, m.physics_dim),
            "final_physics": (m.physics_dim,),
        }
        for key, shape in shapes.items():
            got = None if key not in episode else np.shape(episode[key])
            if got != shape:
                raise ValueError(f"episode[{key!r}] must have shape {shape}, got {got}")
        arrays = {k: np.asarray(episode[k], dtype=self._group[k].dtype) for k in shapes}
        arrays["final_physics"] = arrays["final_physics"][None]
        arrays["episode"] = np.full(length, m.num_episodes, dtype=np.int32)
        for key, value in arrays.items():
            arr = self._group[key]
            start = m.num_episodes if key in EPISODE_KEYS else m.num_steps
            arr.resize((start + len(value), *arr.shape[1:]))
            arr[start : start + len(value)] = value
        m.checksums.append(episode_checksum(arrays))
        m.num_episodes += 1
        self.commit()

    def write_frames(self, episode: int, frames: np.ndarray) -> None:
        """Store the rendered frames of one episode (each episode is one chunk, so writers never collide)."""
        m = self.manifest
        expected = (m.episode_length, FRAME_SIZE, FRAME_SIZE, 3)
        if frames.shape != expected or frames.dtype != np.uint8:
            raise ValueError(f"frames must be uint8 of shape {expected}, got {frames.dtype} {frames.shape}")
        arr = self.ensure_frame_array()
        arr[episode * m.episode_length : (episode + 1) * m.episode_length] = frames

    def ensure_frame_array(self) -> zarr.Array:
        n = self.num_steps
        if "frame" not in self._group:
            return self._group.create_array(
                "frame",
                shape=(n, FRAME_SIZE, FRAME_SIZE, 3),
                chunks=(self.manifest.episode_length, FRAME_SIZE, FRAME_SIZE, 3),
                dtype=np.uint8,
            )
        arr = self._group["frame"]
        if arr.shape[0] < n:
            arr.resize((n, FRAME_SIZE, FRAME_SIZE, 3))
        return arr

    # -- reading ------------------------------------------------------------------------------------
    def read(self, key: str, start: int, stop: int) -> np.ndarray:
        """Rows [start, stop) of one array; an unreadable chunk is reported by its file."""
        arr = self._group[key]
        try:
            return arr[start:stop]
        except Exception as exc:  # zarr/codecs raise many types for a damaged chunk
            rows = arr.chunks[0]
            for chunk in range(start // rows, max(stop - 1, start) // rows + 1):
                try:
                    arr[chunk * rows : (chunk + 1) * rows]
                except Exception as inner:
                    raise DatasetError(
                        f"chunk file {self.chunk_path(key, chunk)} is unreadable "
                        f"(truncated or corrupted): {type(inner).__name__}: {inner}"
                    ) from inner
            raise DatasetError(f"cannot read {self.root / ARRAYS / key}: {type(exc).__name__}: {exc}") from exc

    def episode(self, index: int) -> dict[str, np.ndarray]:
        if not 0 <= index < self.num_episodes:
            raise IndexError(f"episode {index} out of range (dataset has {self.num_episodes})")
        length = self.manifest.episode_length
        out = {k: self.read(k, index * length, (index + 1) * length) for k in STEP_KEYS}
        out["final_physics"] = self.read("final_physics", index, index + 1)[0]
        self._verify_episode(index, out)
        return out

    def load(self, keys: tuple[str, ...] = ("state", "action", "next_state"), verify: bool = True) -> dict[str, np.ndarray]:
        """Read whole arrays into memory; ``verify`` checks every episode's checksum on the way."""
        n = self.num_steps
        unknown = set(keys) - {*STEP_KEYS, "episode"}
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)}; known: {', '.join((*STEP_KEYS, 'episode'))}")
        data = {k: self.read(k, 0, n) for k in set(keys) | (set(STEP_KEYS) if verify else set())}
        if verify:
            final = self.read("final_physics", 0, self.num_episodes)
            length = self.manifest.episode_length
            for e in range(self.num_episodes):
                sl = slice(e * length, (e + 1) * length)
                self._verify_episode(e, {**{k: data[k][sl] for k in STEP_KEYS}, "final_physics": final[e]})
        return {k: data[k] for k in keys}

    def _verify_episode(self, index: int, arrays: dict[str, np.ndarray]) -> None:
        if episode_checksum(arrays) != self.manifest.checksums[index]:
            raise DatasetError(
                f"episode {index} of {self.root} is corrupted: checksum mismatch in "
                + ", ".join(str(self.chunk_path(k, index)) for k in (*STEP_KEYS, *EPISODE_KEYS))
            )

    def frames(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Frames of steps [start, stop); every episode touched must have been rendered (for a dataset
        that does not store its frames, they are rendered again from the physics states)."""
        stop = self.num_steps if stop is None else stop
        length = self.manifest.episode_length
        eps = range(start // length, (stop - 1) // length + 1) if stop > start else range(0)
        missing = [e for e in eps if str(e) not in self.manifest.frame_checksums]
        if missing:
            raise DatasetError(
                f"{self.root}: episodes {missing[:5]}{'...' if len(missing) > 5 else ''} have no frames; "
                f"run `rlzero render --dataset {self.root}`"
            )
        if not self.manifest.frames_stored:
            from .render import render_physics

            return render_physics(self.domain, self.read("physics", start, stop))
        frames = self.read("frame", start, stop)
        for e in eps:
            lo, hi = e * length - start, (e + 1) * length - start
            if lo >= 0 and hi <= len(frames):
                if zlib.crc32(np.ascontiguousarray(frames[lo:hi]).tobytes()) != self.manifest.frame_checksums[str(e)]:
                    raise DatasetError(f"frames of episode {e} are corrupted: {self.chunk_path('frame', e)}")
        return frames
