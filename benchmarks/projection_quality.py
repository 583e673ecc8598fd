"""Projection quality on held-out in-domain rollouts: does the retrieved frame stack carry the true state?

For each dataset (walker, stickman), fresh episodes are collected with the dataset's explorer and another
seed (so they are not in the dataset) and rendered; the first ``--query-frames`` frames of each are
projected onto the dataset, and the retrieved states are compared with the true ones:

* ``state_err``: mean L2 distance between retrieved and true state, in state space standardised by the
  dataset's per-dimension mean and std;
* ``qpos_err``: mean L2 distance of the physics qpos, root x excluded (the camera tracks the body, so x
  is invisible in a frame), root pitch wrapped to [-pi, pi]; angles in radians, root z in metres;
* ``nn_hit``: share of frames whose retrieved step is the dataset's nearest state (standardised L2) to
  the true state; ``rank``: median rank of the retrieved state among all dataset states by that distance.

Rows ``oracle`` (the nearest dataset state itself: the floor any retrieval can reach) and ``random``
(a uniformly drawn dataset step) frame the numbers. Encoders: raw pixels, EfficientNet-Lite0 and, for
the stickman, pose (MediaPipe on the rendered frames vs keypoints from the dataset's physics); stacks of
k = 1, 3, 5 (mean of frame embeddings), exact search. Embeddings are saved inside each dataset and
reused on the next run.

    python benchmarks/projection_quality.py --dataset data/walker-rnd --dataset data/stickman-rnd \
        [--max-frames 100000] [--query-frames 200] [--heldout-episodes 2]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from rlzero.data.collect import collect
from rlzero.data.render import render_dataset
from rlzero.data.store import Dataset
from rlzero.encoders import make_encoder
from rlzero.envs import make
from rlzero.files import atomic_write_text
from rlzero.project.embeddings import build_embeddings
from rlzero.project.index import chunked_search
from rlzero.project.stacks import stack_embeddings

RESULTS = Path(__file__).parent / "results"


def heldout(ds: Dataset, episodes: int, seed: int, workdir: Path) -> Dataset:
    """Fresh rendered episodes of the dataset's domain and explorer, with another seed."""
    root = workdir / f"{ds.domain}-{ds.manifest.explorer}-seed{seed}"
    collect(ds.domain, ds.manifest.explorer, episodes * ds.manifest.episode_length, root, seed=seed, progress=False)
    return render_dataset(root, workers=1, progress=False)


def sq_dists(a: np.ndarray, b: np.ndarray) -> torch.Tensor:
    a, b = torch.from_numpy(a), torch.from_numpy(b)
    return (a.square().sum(1, keepdim=True) + b.square().sum(1)[None] - 2 * a @ b.T).clamp_min(0)


def nearest_states(queries: np.ndarray, states: np.ndarray, chunk: int = 100_000) -> tuple[np.ndarray, np.ndarray]:
    """Index and squared distance of the nearest dataset state (standardised L2) of each query state."""
    best_d = np.full(len(queries), np.inf)
    best_i = np.zeros(len(queries), np.int64)
    for a in range(0, len(states), chunk):
        d, i = sq_dists(queries, states[a : a + chunk]).min(1)
        better = d.numpy() < best_d
        best_d[better], best_i[better] = d.numpy()[better], i.numpy()[better] + a
    return best_i, best_d


def ranks(queries: np.ndarray, states: np.ndarray, retrieved: np.ndarray, chunk: int = 100_000) -> np.ndarray:
    """Rank (0 = nearest) of each retrieved state among all dataset states, by distance to the query."""
    target = torch.from_numpy(((queries - states[retrieved]) ** 2).sum(1))
    count = torch.zeros(len(queries), dtype=torch.int64)
    for a in range(0, len(states), chunk):
        count += (sq_dists(queries, states[a : a + chunk]) < target[:, None] - 1e-9).sum(1)
    return count.numpy()


def score(rows: np.ndarray, q_states: np.ndarray, q_qpos: np.ndarray, states: np.ndarray, qpos: np.ndarray,
          nn: np.ndarray, pitch: int) -> dict:
    dq = qpos[rows] - q_qpos
    dq[:, pitch] = (dq[:, pitch] + np.pi) % (2 * np.pi) - np.pi  # the root pitch is unlimited: wrap it
    return {
        "state_err": float(np.linalg.norm(states[rows] - q_states, axis=1).mean()),
        "qpos_err": float(np.linalg.norm(dq, axis=1).mean()),
        "nn_hit": float((rows == nn).mean()),
        "rank": float(np.median(ranks(q_states, states, rows))),
    }


def evaluate(path: Path, args: argparse.Namespace) -> dict:
    ds = Dataset.open(path)
    L = ds.manifest.episode_length
    env = make(ds.domain)
    model = env.physics.model
    rootx = model.jnt_qposadr[model.name2id("rootx", "joint")]
    keep = np.setdiff1d(np.arange(model.nq), [rootx])
    pitch = int(np.flatnonzero(keep == model.jnt_qposadr[model.name2id("rooty", "joint")])[0])

    held = heldout(ds, args.heldout_episodes, args.heldout_seed, args.workdir)
    q_eps = range(held.num_episodes)
    q_steps = np.concatenate([np.arange(e * L, e * L + args.query_frames) for e in q_eps])
    q_frames = [held.frames(e * L, e * L + args.query_frames) for e in q_eps]
    q_data = held.load(keys=("state", "physics"))
    q_pos = np.concatenate([np.arange(args.query_frames)] * len(q_eps))

    encoders = [e for e in args.encoders if e != "pose" or ds.domain == "stickman"]
    result: dict = {"dataset": str(path), "domain": ds.domain, "heldout": str(held.root),
                    "query_frames": len(q_steps), "encoders": {}}
    data = None
    for name in encoders:
        enc = make_encoder(name)
        t = time.perf_counter()
        emb = build_embeddings(ds, enc, max_steps=args.max_frames, progress=args.progress)
        embed_s = time.perf_counter() - t
        if data is None:  # the states of the embedded rows (every encoder embeds the same rendered episodes)
            steps = emb.steps(np.arange(emb.meta.num_rows))
            raw = ds.load(keys=("state", "physics"))
            mean, std = raw["state"][steps].mean(0), raw["state"][steps].std(0) + 1e-6
            states = ((raw["state"][steps] - mean) / std).astype(np.float32)
            qpos = raw["physics"][steps][:, keep]
            q_states = ((q_data["state"][q_steps] - mean) / std).astype(np.float32)
            q_qpos = q_data["physics"][q_steps][:, keep]
            nn, _ = nearest_states(q_states, states)
            rng = np.random.default_rng(0)
            result.update(dataset_frames=int(len(steps)), oracle=score(nn, q_states, q_qpos, states, qpos, nn, pitch),
                          random=score(rng.integers(0, len(steps), len(nn)), q_states, q_qpos, states, qpos, nn,
                                       pitch))
            data = steps
        elif not np.array_equal(emb.steps(np.arange(emb.meta.num_rows)), data):
            raise RuntimeError(f"{name} embedded other episodes than the first encoder; use --max-frames")
        t = time.perf_counter()
        encoded = [enc.encode_query(f) for f in q_frames]
        q_emb = np.concatenate([e for e, _ in encoded])
        found = np.concatenate([v for _, v in encoded])
        query_s = (time.perf_counter() - t) / len(q_steps)
        rows = {"embed_dataset_s": embed_s, "encode_query_s_per_frame": query_s,
                "frames_read": float(found.mean()), "k": {}}
        for k in args.ks:
            stacks = emb.stacks(k, "mean")
            q_stacks = np.concatenate([stack_embeddings(q_emb[i * args.query_frames:(i + 1) * args.query_frames],
                                                        q_pos[: args.query_frames], k) for i in q_eps])
            sims, hit = chunked_search(q_stacks, stacks)
            rows["k"][str(k)] = {**score(hit[:, 0], q_states, q_qpos, states, qpos, nn, pitch),
                                 "similarity": float(sims.mean())}
            print(f"{ds.domain} {name} k={k}: {rows['k'][str(k)]}", flush=True)
        result["encoders"][name] = rows
    return result


def markdown(results: list[dict]) -> str:
    lines = ["# Projection quality on held-out rollouts", "",
             "Retrieved vs true state of held-out frames (fresh episodes, another seed, not in the dataset). "
             "state_err: mean L2 in standardised state space; qpos_err: mean L2 of physics qpos without root x; "
             "nn_hit: share retrieving the dataset's nearest state; rank: median rank of the retrieved state by "
             "state distance (0 = nearest). Stacks: mean of k frame embeddings, exact search. "
             "oracle = the nearest dataset state, random = a random dataset step.", ""]
    for r in results:
        lines += [f"## {r['domain']} ({r['dataset']}: {r['dataset_frames']:,} dataset frames, "
                  f"{r['query_frames']} query frames)", "",
                  "| encoder | k | state_err | qpos_err | nn_hit | rank | mean cosine | frames read | encode s/frame |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name in ("oracle", "random"):
            m = r[name]
            lines.append(f"| {name} | - | {m['state_err']:.3f} | {m['qpos_err']:.3f} | {m['nn_hit']:.3f} | "
                         f"{m['rank']:.0f} | - | - | - |")
        for enc, rows in r["encoders"].items():
            for k, m in rows["k"].items():
                lines.append(f"| {enc} | {k} | {m['state_err']:.3f} | {m['qpos_err']:.3f} | {m['nn_hit']:.3f} | "
                             f"{m['rank']:.0f} | {m['similarity']:.3f} | {rows['frames_read']:.2f} | "
                             f"{rows['encode_query_s_per_frame']:.4f} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dataset", type=Path, action="append", required=True, help="rendered dataset (repeatable)")
    p.add_argument("--max-frames", type=int, default=None, help="use the episodes covering the first N steps")
    p.add_argument("--encoders", nargs="+", default=["pixels", "efficientnet-lite0", "pose"])
    p.add_argument("--ks", type=int, nargs="+", default=[1, 3, 5])
    p.add_argument("--heldout-episodes", type=int, default=2)
    p.add_argument("--heldout-seed", type=int, default=10_007)
    p.add_argument("--query-frames", type=int, default=200, help="first N frames of each held-out episode")
    p.add_argument("--workdir", type=Path, default=Path("/tmp/rlzero-heldout"))
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--progress", action="store_true")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    results = [evaluate(path, args) for path in args.dataset]
    args.out.mkdir(parents=True, exist_ok=True)
    run_args = {k: str(v) for k, v in vars(args).items()}
    atomic_write_text(args.out / "projection_quality.json", json.dumps({"args": run_args, "results": results}, indent=1))
    atomic_write_text(args.out / "projection_quality.md", markdown(results))
    print(markdown(results))


if __name__ == "__main__":
    main()
