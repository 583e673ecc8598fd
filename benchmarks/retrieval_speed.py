"""Retrieval speed: a 32-frame query against 100k and 1M frame stacks.

Compares the paper's chunked exact search (torch matmul over chunks of 100k float16 rows) with FAISS
exact (IndexFlatIP) and approximate (HNSW, IVF-Flat) indexes, and reports recall@1 of the approximate
ones against the exact answer, build times, index sizes and memory.

Synthetic embeddings (no encoder runs): dim 768 (SigLIP ViT-B's width). They are built to look like
frame embeddings of episodes, which lie on a low-dimensional manifold: each 1000-step "episode" is a
random walk in an 8-d latent space (about the walker's 9 joint and root coordinates), wrapped by a sine
so that episodes revisit the same "poses", mapped to 768-d by a fixed random matrix plus isotropic noise,
then normalised. Queries are 32 consecutive frames of new episodes drawn the same way (held-out, like an
imagined video), so no query is a copy of a dataset row. Pure Gaussian vectors (no structure, the worst
case for any approximate index) are reported too, at the smaller size.

    python benchmarks/retrieval_speed.py [--sizes 100000 1000000] [--threads 2]
"""

from __future__ import annotations

import argparse
import gc
import json
import resource
import tempfile
import time
from pathlib import Path

import faiss
import numpy as np
import torch

from rlzero.files import atomic_write_text
from rlzero.project.index import (
    chunked_search,
    fill_faiss_index,
    new_faiss_index,
    read_faiss_index,
)

DIM, LATENT, EPISODE, QUERY_LEN, QUERIES = 768, 8, 1000, 32, 8
RESULTS = Path(__file__).parent / "results"


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def episodes(rng: np.random.Generator, n: int, proj: np.ndarray, structured: bool) -> np.ndarray:
    """``n`` rows (a whole number of episodes unless n < EPISODE) of unit float32 vectors."""
    if not structured:
        x = rng.standard_normal((n, DIM), dtype=np.float32)
    else:
        steps = rng.standard_normal((n, LATENT), dtype=np.float32) * 0.05
        starts = np.arange(0, n, EPISODE)
        steps[starts] = rng.uniform(-np.pi, np.pi, (len(starts), LATENT)).astype(np.float32)
        z = np.sin(np.concatenate([np.cumsum(steps[a : a + EPISODE], axis=0) for a in starts]))
        x = z @ proj + 0.15 * rng.standard_normal((n, DIM), dtype=np.float32)
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def make_data(n: int, structured: bool, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    proj = rng.standard_normal((LATENT, DIM), dtype=np.float32) / np.sqrt(LATENT)
    data = np.empty((n, DIM), np.float16)
    for a in range(0, n, 100 * EPISODE):
        data[a : a + 100 * EPISODE] = episodes(rng, min(100 * EPISODE, n - a), proj, structured)
    queries = np.concatenate([episodes(rng, EPISODE, proj, structured)[:QUERY_LEN] for _ in range(QUERIES)])
    return data, queries


def timed(fn, repeats: int) -> tuple[float, np.ndarray]:
    """Median seconds of one 32-frame query (each of the QUERIES videos searched alone, ``repeats`` times)
    and the retrieved rows."""
    times, answer = [], []
    for r in range(repeats):
        for q in np.split(QUERY_ALL, QUERIES):
            t = time.perf_counter()
            found = fn(q)[1].reshape(-1)
            times.append(time.perf_counter() - t)
            if r == 0:
                answer.append(found)
    return float(np.median(times)), np.concatenate(answer)


def measure_faiss(kind: str, data: np.ndarray, truth: np.ndarray, chunked_s: float, sweep: list[int],
                  tmp: Path, **params) -> dict:
    t = time.perf_counter()
    index = new_faiss_index(kind, DIM, len(data), **params)
    fill_faiss_index(index, data)
    build_s = time.perf_counter() - t
    path = tmp / f"{kind}.faiss"
    faiss.write_index(index, str(path))
    del index
    gc.collect()
    before = rss_mb()
    index = read_faiss_index(path)
    loaded = rss_mb() - before
    rows = []
    for value in sweep or [None]:
        if kind == "hnsw":
            index.hnsw.efSearch = value
        elif kind == "ivf":
            index.nprobe = value
        seconds, found = timed(lambda q: index.search(q, 1), 3)
        rows.append({"param": value, "seconds_per_query": seconds, "recall_at_1": float((found == truth).mean()),
                     "speedup_vs_chunked": chunked_s / seconds})
    touched = rss_mb() - before
    out = {"build_s": build_s, "index_mb": path.stat().st_size / 2**20, "rss_after_mmap_load_mb": loaded,
           "rss_after_searches_mb": touched, "search": rows}
    if kind == "hnsw":
        out["M"], out["ef_construction"] = index.hnsw.nb_neighbors(1), index.hnsw.efConstruction
    if kind == "ivf":
        out["nlist"] = index.nlist
    index = None  # unmap before deleting the file
    path.unlink()
    gc.collect()
    return out


def run_size(n: int, structured: bool, kinds: list[str]) -> dict:
    global QUERY_ALL
    data, QUERY_ALL = make_data(n, structured)
    res: dict = {"n": n, "dim": DIM, "data": "episodic" if structured else "gaussian",
                 "storage_mb_float16": data.nbytes / 2**20}
    chunked_s, truth = timed(lambda q: chunked_search(q, data, 1), 3 if n <= 100_000 else 1)
    res["chunked_exact"] = {"seconds_per_query": chunked_s}
    print(f"[{res['data']} n={n}] chunked exact {chunked_s * 1e3:.1f} ms", flush=True)
    with tempfile.TemporaryDirectory() as d:
        for kind in kinds:
            sweep = {"exact": [], "hnsw": [16, 32, 64, 128, 256], "ivf": [4, 8, 16, 32, 64]}[kind]
            res[kind] = measure_faiss(kind, data, truth, chunked_s, sweep, Path(d))
            best = [r for r in res[kind]["search"] if r["recall_at_1"] >= 0.99]
            print(f"[{res['data']} n={n}] {kind}: build {res[kind]['build_s']:.1f} s, "
                  + ", ".join(f"{r['param']}: {r['seconds_per_query'] * 1e3:.2f} ms r@1 {r['recall_at_1']:.3f}"
                              for r in res[kind]["search"]), flush=True)
            if kind != "exact" and best:
                res[kind]["fastest_at_recall_0.99"] = best[0]
    res["peak_rss_mb"] = peak_rss_mb()
    return res


def markdown(results: list[dict], threads: int) -> str:
    lines = [
        "# Retrieval speed: one 32-frame query (32 frame stacks) against the dataset's stacks",
        "",
        f"Synthetic unit vectors, dim {DIM} (SigLIP ViT-B); 'episodic' = 1000-step random walks in an 8-d latent "
        "(sine-wrapped, so episodes revisit poses) mapped to 768-d plus noise (like frame embeddings of episodes), queries = 32 consecutive frames of "
        "held-out episodes; 'gaussian' = i.i.d. normal vectors (worst case for approximate search). "
        f"Times are the median of one 32-frame query (8 queries x 3 repeats; chunked exact above 100k: 1 repeat), {threads} CPU threads on a shared "
        "2-core machine. Recall@1 is over the 256 query frames, against the chunked exact answer. "
        "Chunked exact = the paper's method: matmul over chunks of 100k float16 rows.",
        "",
        "| data | N | method | setting | build s | ms / query | recall@1 | speed-up vs chunked | index MB | RSS after mmap load MB |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(f"| {r['data']} | {r['n']:,} | chunked exact | chunk 100k | - | "
                     f"{r['chunked_exact']['seconds_per_query'] * 1e3:.1f} | 1 | 1 | {r['storage_mb_float16']:.0f} (float16) | - |")
        for kind in ("exact", "hnsw", "ivf"):
            if kind not in r:
                continue
            m = r[kind]
            label = {"exact": "FAISS IndexFlatIP", "hnsw": f"FAISS HNSW (M {m.get('M')})",
                     "ivf": f"FAISS IVF-Flat (nlist {m.get('nlist')})"}[kind]
            pname = {"exact": "", "hnsw": "efSearch ", "ivf": "nprobe "}[kind]
            for s in m["search"]:
                lines.append(f"| {r['data']} | {r['n']:,} | {label} | {pname}{s['param'] if s['param'] else ''} | "
                             f"{m['build_s']:.1f} | {s['seconds_per_query'] * 1e3:.2f} | {s['recall_at_1']:.3f} | "
                             f"{s['speedup_vs_chunked']:.0f}x | {m['index_mb']:.0f} | {m['rss_after_mmap_load_mb']:.0f} |")
        lines.append(f"| {r['data']} | {r['n']:,} | (peak RSS of the run so far: {r['peak_rss_mb']:.0f} MB) | | | | | | | |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    p.add_argument("--gaussian-size", type=int, default=100_000, help="size of the unstructured case (0: skip)")
    p.add_argument("--kinds", nargs="+", default=["exact", "hnsw", "ivf"])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    faiss.omp_set_num_threads(args.threads)
    results = [run_size(n, True, args.kinds) for n in args.sizes]
    if args.gaussian_size:
        results.append(run_size(args.gaussian_size, False, args.kinds))
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "retrieval_speed.json",
                      json.dumps({"threads": args.threads, "results": results}, indent=1))
    atomic_write_text(args.out / "retrieval_speed.md", markdown(results, args.threads))
    print(markdown(results, args.threads))


QUERY_ALL = np.empty((0, DIM), np.float32)

if __name__ == "__main__":
    main()
