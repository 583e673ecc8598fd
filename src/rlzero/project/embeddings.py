"""Per-frame embeddings of a dataset, saved inside it, and the frame stacks derived from them.

Layout: ``<dataset>/embeddings/<encoder key>/`` holds ``frames.npy`` (float16, one row per embedded step,
memory-mappable), ``meta.json`` (encoder spec, embedded episodes, dataset fingerprint), and derived files
(``stacks-k3-mean.npy``, indexes) that are deleted whenever ``frames.npy`` is rebuilt. Every file is
written to a temporary name and renamed into place, and ``meta.json`` last, so a killed build leaves
either the old embeddings or none. float16 halves the size (1M x 1280 is 2.6 GB instead of 5.1); its
~1e-3 relative error is far below the gaps between neighbours that retrieval has to resolve.

Embeddings are computed in chunks of whole episodes: frames (or, for pose, physics) are read one chunk
at a time, so memory stays flat at any dataset size.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ..data.store import Dataset, DatasetError
from ..encoders import Encoder
from ..files import atomic_path, atomic_write_text
from .stacks import check_stack, episode_positions, stack_dim, stack_embeddings

EMBEDDINGS = "embeddings"
STORE_DTYPE = np.float16


class EmbeddingError(RuntimeError):
    """Embeddings or an index that are missing, stale, or made by another encoder or dataset."""


@dataclass
class EmbeddingMeta:
    spec: dict[str, Any]
    domain: str
    episodes: list[int]
    episode_length: int
    fingerprint: int
    uses_physics: bool = False
    dtype: str = np.dtype(STORE_DTYPE).name

    @property
    def num_rows(self) -> int:
        return len(self.episodes) * self.episode_length


def dataset_fingerprint(ds: Dataset, episodes: list[int], uses_physics: bool) -> int:
    """CRC of the checksums of the embedded episodes (their frames too, unless embedded from physics)."""
    parts = [[e, ds.manifest.checksums[e], None if uses_physics else ds.manifest.frame_checksums.get(str(e))]
             for e in episodes]
    return zlib.crc32(json.dumps([ds.manifest.domain, ds.manifest.episode_length, parts]).encode())


def _available_episodes(ds: Dataset, encoder: Encoder) -> list[int]:
    return list(range(ds.num_episodes)) if encoder.uses_physics else ds.rendered_episodes


def _atomic_npy(path: Path, shape: tuple[int, ...], dtype: Any, fill) -> None:
    """Create ``path`` through a memory-mapped temporary file that ``fill(array)`` writes."""
    with atomic_path(path) as tmp:
        arr = np.lib.format.open_memmap(tmp, mode="w+", dtype=dtype, shape=shape)
        fill(arr)
        arr.flush()
        del arr


class FrameEmbeddings:
    """The saved per-frame embeddings of one encoder for one dataset."""

    def __init__(self, ds: Dataset, folder: Path, meta: EmbeddingMeta) -> None:
        self.dataset = ds
        self.folder = folder
        self.meta = meta
        self.frames = np.load(folder / "frames.npy", mmap_mode="r")
        if self.frames.shape != (meta.num_rows, meta.spec["dim"]):
            raise EmbeddingError(f"{folder / 'frames.npy'} has shape {self.frames.shape}, its meta.json says "
                                 f"{(meta.num_rows, meta.spec['dim'])}; rebuild with `rlzero index`")
        self.positions = episode_positions(meta.num_rows, meta.episode_length)

    def steps(self, rows: np.ndarray) -> np.ndarray:
        """Dataset step index of embedding rows."""
        rows = np.asarray(rows)
        L = self.meta.episode_length
        return np.asarray(self.meta.episodes, dtype=np.int64)[rows // L] * L + rows % L

    def stacks_path(self, k: int, mode: str) -> Path:
        return self.folder / f"stacks-k{k}-{mode}.npy"

    def stacks(self, k: int, mode: str = "mean", chunk: int = 100_000) -> np.ndarray:
        """Frame-stack embeddings (memory-mapped), built from ``frames.npy`` on first use."""
        check_stack(k, mode)
        path = self.stacks_path(k, mode)
        if not path.exists():
            n = self.meta.num_rows

            def fill(arr: np.ndarray) -> None:
                for a in range(0, n, chunk):
                    b = min(n, a + chunk)
                    arr[a:b] = stack_embeddings(self.frames, self.positions, k, mode, a, b)

            _atomic_npy(path, (n, stack_dim(self.meta.spec["dim"], k, mode)), STORE_DTYPE, fill)
        return np.load(path, mmap_mode="r")


def embeddings_folder(dataset_root: str | Path, key: str) -> Path:
    return Path(dataset_root) / EMBEDDINGS / key


def open_embeddings(ds: Dataset, encoder: Encoder | str, spec: dict[str, Any] | None = None) -> FrameEmbeddings:
    """Saved embeddings of ``encoder`` (an Encoder, or its key with an expected ``spec``), checked to be
    of this encoder's configuration and of the dataset as it is now."""
    key = encoder if isinstance(encoder, str) else encoder.key
    spec = spec if isinstance(encoder, str) else encoder.spec
    folder = embeddings_folder(ds.root, key)
    meta_path = folder / "meta.json"
    if not meta_path.exists():
        raise EmbeddingError(f"{ds.root} has no {key} embeddings; build them with "
                             f"`rlzero index --dataset {ds.root} --encoder {key.split('-')[0]}`")
    meta = EmbeddingMeta(**json.loads(meta_path.read_text()))
    if spec is not None and meta.spec != spec:
        raise EmbeddingError(f"{folder} was built with encoder {meta.spec}, not {spec}; rebuild with `rlzero index`")
    if meta.domain != ds.domain or any(e >= ds.num_episodes for e in meta.episodes) or \
            meta.fingerprint != dataset_fingerprint(ds, meta.episodes, meta.uses_physics):
        raise EmbeddingError(f"{folder} was built from other data than {ds.root} now holds (another dataset, or "
                             "episodes re-collected or re-rendered); rebuild with `rlzero index`")
    return FrameEmbeddings(ds, folder, meta)


def embed_episodes(ds: Dataset, encoder: Encoder, episodes: list[int]) -> np.ndarray:
    """Per-step embeddings of whole ``episodes``: their frames, or their physics for a physics encoder."""
    L = ds.manifest.episode_length
    if encoder.uses_physics:
        return encoder.encode_physics(ds.domain, np.concatenate([ds.read("physics", e * L, (e + 1) * L) for e in episodes]))
    return encoder.encode_images(np.concatenate([ds.frames(e * L, (e + 1) * L) for e in episodes]))


ChunkMap = Callable[[list[list[int]]], Iterator[np.ndarray]]


def build_embeddings(ds: Dataset, encoder: Encoder, *, max_steps: int | None = None, chunk_episodes: int = 10,
                     progress: bool = False, rebuild: bool = False, chunk_map: ChunkMap | None = None) -> FrameEmbeddings:
    """Embed every rendered episode (all episodes for physics-based encoders) or those covering the first
    ``max_steps`` steps; reuses saved embeddings of the same encoder and episodes unless ``rebuild``.

    ``chunk_map`` embeds the chunks elsewhere (e.g. on Ray workers, :func:`rlzero.data.ray_jobs.embed_map`),
    yielding their embeddings in order; this process writes them.

    Embeddings of the same encoder with another configuration (e.g. 8x8 instead of 16x16 pixels) are not
    replaced without ``rebuild``: the dataset may be a committed index whose projection depends on them."""
    episodes = _available_episodes(ds, encoder)
    L = ds.manifest.episode_length
    if max_steps is not None:
        episodes = [e for e in episodes if e < -(-max_steps // L)]
    if not episodes:
        raise DatasetError(f"{ds.root} has no rendered episodes to embed; run `rlzero render --dataset {ds.root}`")
    folder = embeddings_folder(ds.root, encoder.key)
    meta_path = folder / "meta.json"
    if not rebuild and meta_path.exists():
        try:
            saved_spec = json.loads(meta_path.read_text()).get("spec")
        except json.JSONDecodeError:
            saved_spec = None
        if saved_spec is not None and saved_spec != encoder.spec:
            raise EmbeddingError(f"{folder} holds {encoder.key} embeddings built with {saved_spec}, not "
                                 f"{encoder.spec}; rebuild them on purpose (`rlzero index --rebuild`)")
    if not rebuild:
        try:
            found = open_embeddings(ds, encoder)
            if found.meta.episodes == episodes:
                return found
        except (EmbeddingError, json.JSONDecodeError, TypeError):
            pass
    folder.mkdir(parents=True, exist_ok=True)
    for old in [folder / "meta.json", *folder.glob("stacks-*"), *folder.glob("index-*")]:
        old.unlink(missing_ok=True)
    bar = tqdm(total=len(episodes) * L, disable=not progress, unit="frame", desc=f"embed {encoder.key}")

    groups = [episodes[i : i + chunk_episodes] for i in range(0, len(episodes), chunk_episodes)]

    def fill(arr: np.ndarray) -> None:
        results = chunk_map(groups) if chunk_map else (embed_episodes(ds, encoder, g) for g in groups)
        row = 0
        for group, emb in zip(groups, results):
            arr[row : row + len(group) * L] = emb
            row += len(group) * L
            bar.update(len(group) * L)

    _atomic_npy(folder / "frames.npy", (len(episodes) * L, encoder.dim), STORE_DTYPE, fill)
    bar.close()
    meta = EmbeddingMeta(encoder.spec, ds.domain, episodes, L,
                         dataset_fingerprint(ds, episodes, encoder.uses_physics), encoder.uses_physics)
    atomic_write_text(folder / "meta.json", json.dumps(asdict(meta)))
    return FrameEmbeddings(ds, folder, meta)
