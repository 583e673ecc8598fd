"""Nearest frame stacks: the paper's chunked brute force, and FAISS exact / approximate indexes.

``chunked`` is the reference: every length-k stack of the dataset, scanned in chunks of 100k rows (the
paper precomputes embeddings in chunks of at most 100k), cosine by matrix product, running argmax.
``exact`` is FAISS ``IndexFlatIP`` (the same answer, faster kernels); ``ivf`` (``IndexIVFFlat``, sqrt(N)
lists, 32 probed; the default) and ``hnsw`` (``IndexHNSWFlat``, inner product) are approximate. In
benchmarks/retrieval_speed.py at 1M stacks IVF kept recall@1 = 1.0 at over 100x the chunked search's
speed, while HNSW (M 32) stayed below 0.99 up to efSearch 256, so IVF is the default. Indexes are built once per dataset, encoder, k
and stack mode, saved beside the embeddings with a meta json, and memory-mapped when loaded.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..data.store import Dataset
from ..encoders import Encoder
from ..files import atomic_path, atomic_write_text
from .embeddings import (
    ChunkMap,
    EmbeddingError,
    FrameEmbeddings,
    build_embeddings,
    open_embeddings,
)
from .stacks import check_stack

INDEX_KINDS = ("chunked", "exact", "hnsw", "ivf")
CHUNK = 100_000
HNSW_M, HNSW_EF_CONSTRUCTION, HNSW_EF_SEARCH = 32, 80, 128
IVF_NPROBE = 32


class IndexMismatchError(EmbeddingError):
    """A query whose encoder, k or stack mode is not the one the index was built with."""


def chunked_search(queries: np.ndarray, stacks: np.ndarray, topk: int = 1, chunk: int = CHUNK) -> tuple[np.ndarray, np.ndarray]:
    """Exact top-k cosine over ``stacks`` (N, D), any dtype, read ``chunk`` rows at a time."""
    q = torch.from_numpy(np.ascontiguousarray(queries, dtype=np.float32))
    best_s = torch.full((len(q), topk), -np.inf)
    best_i = torch.zeros((len(q), topk), dtype=torch.int64)
    for a in range(0, len(stacks), chunk):
        block = torch.from_numpy(np.asarray(stacks[a : a + chunk], dtype=np.float32))
        s, i = (q @ block.T).topk(min(topk, len(block)), dim=1)
        s, j = torch.cat([best_s, s], 1).topk(topk, dim=1)
        best_s, best_i = s, torch.cat([best_i, i + a], 1).gather(1, j)
    return best_s.numpy(), best_i.numpy()


def new_faiss_index(kind: str, dim: int, num_rows: int, **params: Any):
    """An empty FAISS index of ``kind`` for unit vectors compared by inner product."""
    import faiss

    if kind == "exact":
        return faiss.IndexFlatIP(dim)
    if kind == "hnsw":
        index = faiss.IndexHNSWFlat(dim, params.get("M", HNSW_M), faiss.METRIC_INNER_PRODUCT)
        index.hnsw.efConstruction = params.get("ef_construction", HNSW_EF_CONSTRUCTION)
        index.hnsw.efSearch = params.get("ef_search", HNSW_EF_SEARCH)
        return index
    if kind == "ivf":
        nlist = params.get("nlist") or int(max(1, min(np.sqrt(num_rows), num_rows // 39)))
        index = faiss.IndexIVFFlat(faiss.IndexFlatIP(dim), dim, nlist, faiss.METRIC_INNER_PRODUCT)
        index.cp.niter = 10
        index.nprobe = min(nlist, params.get("nprobe", IVF_NPROBE))
        return index
    raise ValueError(f"unknown index kind {kind!r}; choose one of: {', '.join(INDEX_KINDS)}")


def search_params(index, kind: str) -> dict[str, int]:
    """The settings that trade speed for recall at query time (saved in the meta, restored on load)."""
    if kind == "hnsw":
        return {"ef_search": int(index.hnsw.efSearch)}
    if kind == "ivf":
        return {"nlist": int(index.nlist), "nprobe": int(index.nprobe)}
    return {}


def set_search_params(index, kind: str, params: dict[str, int]) -> None:
    if kind == "hnsw" and "ef_search" in params:
        index.hnsw.efSearch = int(params["ef_search"])
    if kind == "ivf" and "nprobe" in params:
        index.nprobe = int(params["nprobe"])


def fill_faiss_index(index, vectors: np.ndarray, chunk: int = CHUNK) -> None:
    """Train (IVF: on 50 rows per list, at most 100k, drawn evenly) and add ``vectors`` chunk by chunk."""
    if not index.is_trained:
        size = min(len(vectors), CHUNK, 50 * getattr(index, "nlist", CHUNK))
        sample = np.linspace(0, len(vectors) - 1, size).astype(np.int64)
        index.train(np.ascontiguousarray(vectors[sample], dtype=np.float32))
    for a in range(0, len(vectors), chunk):
        index.add(np.ascontiguousarray(vectors[a : a + chunk], dtype=np.float32))


def read_faiss_index(path: Path):
    """Memory-map the index file (vectors stay on disk until touched); plain read where unsupported."""
    import faiss

    flag = getattr(faiss, "IO_FLAG_MMAP_IFC", getattr(faiss, "IO_FLAG_MMAP", 0)) | faiss.IO_FLAG_READ_ONLY
    try:
        return faiss.read_index(str(path), flag)
    except RuntimeError:
        return faiss.read_index(str(path))


@dataclass
class IndexMeta:
    spec: dict[str, Any]
    k: int
    stack: str
    kind: str
    num_rows: int
    fingerprint: int
    params: dict[str, Any] = field(default_factory=dict)


def index_path(emb: FrameEmbeddings, k: int, stack: str, kind: str) -> Path:
    return emb.folder / f"index-k{k}-{stack}-{kind}.faiss"


def build_index(ds: Dataset, encoder: Encoder, *, k: int = 3, stack: str = "mean", kind: str = "ivf",
                max_steps: int | None = None, progress: bool = False, rebuild: bool = False,
                chunk_map: ChunkMap | None = None, **params: Any) -> Path:
    """Embed the dataset if needed (``rebuild``: embed again, replacing what is saved), build its stacks,
    and (for FAISS kinds) write the index; returns the file that :meth:`ProjectionIndex.load` reads (the
    stack file for ``chunked``)."""
    check_stack(k, stack)
    if kind not in INDEX_KINDS:
        raise ValueError(f"unknown index kind {kind!r}; choose one of: {', '.join(INDEX_KINDS)}")
    emb = build_embeddings(ds, encoder, max_steps=max_steps, progress=progress, rebuild=rebuild, chunk_map=chunk_map)
    stacks = emb.stacks(k, stack)
    if kind == "chunked":
        return emb.stacks_path(k, stack)
    import faiss

    index = new_faiss_index(kind, stacks.shape[1], len(stacks), **params)
    fill_faiss_index(index, stacks)
    path = index_path(emb, k, stack, kind)
    with atomic_path(path) as tmp:
        faiss.write_index(index, str(tmp))
    meta = IndexMeta(encoder.spec, k, stack, kind, len(stacks), emb.meta.fingerprint, search_params(index, kind))
    atomic_write_text(path.with_suffix(".json"), json.dumps(asdict(meta)))
    return path


class ProjectionIndex:
    """Search frame stacks of one dataset and encoder; answers dataset step indices."""

    def __init__(self, emb: FrameEmbeddings, k: int, stack: str, kind: str, faiss_index=None) -> None:
        self.embeddings = emb
        self.k, self.stack, self.kind = k, stack, kind
        self._faiss = faiss_index
        self._stacks = emb.stacks(k, stack) if faiss_index is None else None

    @property
    def dataset(self) -> Dataset:
        return self.embeddings.dataset

    @property
    def spec(self) -> dict[str, Any]:
        return self.embeddings.meta.spec

    @classmethod
    def load(cls, ds: Dataset, encoder: Encoder | str, *, k: int = 3, stack: str = "mean", kind: str = "ivf",
             spec: dict[str, Any] | None = None) -> ProjectionIndex:
        """Open the saved index; refuses one built from other data or by another encoder configuration."""
        check_stack(k, stack)
        if kind not in INDEX_KINDS:
            raise ValueError(f"unknown index kind {kind!r}; choose one of: {', '.join(INDEX_KINDS)}")
        emb = open_embeddings(ds, encoder, spec)
        hint = f"`rlzero index --dataset {ds.root} --encoder {emb.meta.spec['encoder']} --k {k} --stack {stack} --kind {kind}`"
        if kind == "chunked":
            if not emb.stacks_path(k, stack).exists():
                raise EmbeddingError(f"no k={k} {stack} stacks in {emb.folder}; build them with {hint}")
            return cls(emb, k, stack, kind)
        path = index_path(emb, k, stack, kind)
        meta_path = path.with_suffix(".json")
        if not path.exists() or not meta_path.exists():
            raise EmbeddingError(f"no {kind} index for k={k} {stack} stacks in {emb.folder}; build it with {hint}")
        meta = IndexMeta(**json.loads(meta_path.read_text()))
        if meta.spec != emb.meta.spec or meta.fingerprint != emb.meta.fingerprint or meta.num_rows != emb.meta.num_rows:
            raise IndexMismatchError(f"{path} was built from other embeddings than {emb.folder} now holds; rebuild with {hint}")
        index = read_faiss_index(path)
        set_search_params(index, kind, meta.params)
        if index.ntotal != meta.num_rows:
            raise IndexMismatchError(f"{path} holds {index.ntotal} vectors, its meta says {meta.num_rows}; rebuild with {hint}")
        return cls(emb, k, stack, kind, index)

    def check_encoder(self, encoder: Encoder) -> None:
        if encoder.spec != self.spec:
            raise IndexMismatchError(
                f"the index of {self.embeddings.folder} was built with encoder {self.spec}; the query encoder is "
                f"{encoder.spec}. Query with the same encoder, or build an index for this one with `rlzero index`."
            )

    def search_rows(self, stacks: np.ndarray, topk: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Cosine similarities and embedding rows of the ``topk`` nearest stacks of each query stack."""
        stacks = np.ascontiguousarray(stacks, dtype=np.float32)
        dim = self._faiss.d if self._faiss is not None else self._stacks.shape[1]
        if stacks.ndim != 2 or stacks.shape[1] != dim:
            raise IndexMismatchError(f"query stacks have shape {stacks.shape}; this index holds {dim}-d stacks")
        if self._faiss is None:
            return chunked_search(stacks, self._stacks, topk)
        sims, rows = self._faiss.search(stacks, topk)
        if (rows < 0).any():
            raise EmbeddingError(f"the {self.kind} index found fewer than {topk} neighbours; use a smaller topk")
        return sims, rows

    def search(self, stacks: np.ndarray, topk: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`search_rows`, answering dataset step indices."""
        sims, rows = self.search_rows(stacks, topk)
        return sims, self.embeddings.steps(rows)
