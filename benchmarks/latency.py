"""Warm latency of RLZero's request path: a 32-frame video (or a prompt) -> a policy, per stage.

The index is built (or reused) over every rendered frame of ``--dataset`` with ``--encoder`` and each
``--kind``; artefacts are loaded once (the cold load is reported apart), one request warms the caches,
then ``--repeats`` requests are timed and the median of each stage is reported:

* ``load_video``: decoding the mp4; ``project``: encoding the frames, frame-stack search, reading the
  retrieved states; ``imitate``: z from the projected states by the pipeline's default method (the
  discriminator, ~0.7 s of classifier training; ``closed_form``, normalised mean B, takes ~1 ms). Their sum is the
  video -> policy latency the issue bounds (<= 1 s with an index of >= 100k frames);
* ``frames``: reading the retrieved dataset frames for the side-by-side picture (not needed by the
  policy, so outside the latency);
* video prompt -> policy: ``RLZero.from_video_prompt`` (embed the clip, imagine the domain's version,
  project and imitate the imagined frames), the same median over ``--repeats``;
* text prompt -> policy: timed once ``RLZero.from_prompt`` works (it needs a text-video encoder); until
  then the reason it does not is recorded.

    python benchmarks/latency.py --dataset data/walker-rnd --encoder pixels --kind exact --kind ivf

Writes benchmarks/results/latency.json and latency.md. Torch runs on one thread (the machine's two cores
are shared); FAISS uses ``--threads``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import faiss  # noqa: E402
import torch  # noqa: E402

from rlzero.artifacts import REPO_ARTIFACTS  # noqa: E402
from rlzero.data.store import Dataset
from rlzero.encoders import encoder_from_spec, make_encoder  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402
from rlzero.pipeline import ArtefactError, RLZero  # noqa: E402
from rlzero.project import build_index, load_video  # noqa: E402
from rlzero.project.embeddings import embeddings_folder  # noqa: E402

RESULTS = Path(__file__).parent / "results"
REPO = Path(__file__).resolve().parents[1]
TARGET_S = 1.0
TARGET_ROWS = 100_000
POLICY_STAGES = ("load_video", "project", "imitate")


def median_stages(runs: list[dict[str, float]]) -> dict[str, dict[str, float]]:
    return {k.removesuffix("_s"): {"median": statistics.median(r[k] for r in runs), "min": min(r[k] for r in runs),
                                   "max": max(r[k] for r in runs)} for k in runs[0]}


def dataset_encoder(ds: Dataset, name: str):
    """The encoder as the dataset's saved embeddings were built (a committed index: 8x8 pixels), else the default."""
    encoder = make_encoder(name)
    meta = embeddings_folder(ds.root, encoder.key) / "meta.json"
    if meta.exists():
        return encoder_from_spec(json.loads(meta.read_text())["spec"])
    return encoder


def bench_kind(ds: Dataset, encoder_name: str, kind: str, video: Path, repeats: int, prompt: str) -> dict:
    encoder = dataset_encoder(ds, encoder_name)
    start = time.perf_counter()
    build_index(ds, encoder, k=3, kind=kind, progress=True)
    build_s = time.perf_counter() - start
    start = time.perf_counter()
    rz = RLZero.load(ds.domain, index_dataset=ds.root, encoder=encoder.key, kind=kind)
    load_s = time.perf_counter() - start
    rows = rz.projector.index.embeddings.meta.num_rows
    print(f"{kind}: index of {rows:,} frames ({len(rz.projector.index.embeddings.meta.episodes)} episodes), "
          f"built/reused in {build_s:.1f} s, artefacts loaded in {load_s:.2f} s")
    first = rz.from_video(video).timings
    runs = []
    for _ in range(repeats):
        t = rz.from_video(video).timings
        t["policy_s"] = sum(t[f"{s}_s"] for s in POLICY_STAGES)
        runs.append(t)
    stages = median_stages(runs)
    for name, s in stages.items():
        print(f"  {name:>10}: median {1000 * s['median']:8.1f} ms  "
              f"(min {1000 * s['min']:.1f}, max {1000 * s['max']:.1f})")
    try:
        rz.from_video_prompt(video)
        vp_runs = []
        for _ in range(repeats):
            t = rz.from_video_prompt(video).timings
            t["policy_s"] = sum(t[f"{s}_s"] for s in ("imagine", *POLICY_STAGES))
            vp_runs.append(t)
        vp = median_stages(vp_runs)
        video_prompt = {"status": "ok", "stages_s": {k: {m: round(v, 4) for m, v in s.items()} for k, s in vp.items()}}
        print(f"  video prompt -> policy: median {1000 * vp['policy']['median']:.1f} ms "
              f"(imagine {1000 * vp['imagine']['median']:.1f} ms)")
    except ArtefactError as exc:
        video_prompt = {"status": "pending", "reason": str(exc)}
    try:
        start = time.perf_counter()
        rz.from_prompt(prompt)
        prompt_result = {"status": "ok", "seconds": time.perf_counter() - start}
    except ArtefactError as exc:
        prompt_result = {"status": "pending", "reason": str(exc)}
    return {"kind": kind, "encoder_spec": encoder.spec, "index_rows": rows, "episodes": len(rz.projector.index.embeddings.meta.episodes),
            "index_build_or_reuse_s": round(build_s, 2), "cold_load_s": round(load_s, 3),
            "first_request_s": {k.removesuffix("_s"): round(v, 4) for k, v in first.items()},
            "stages_s": {k: {m: round(v, 4) for m, v in s.items()} for k, s in stages.items()},
            "policy_latency_median_s": round(stages["policy"]["median"], 4),
            "meets_target": stages["policy"]["median"] <= TARGET_S and rows >= TARGET_ROWS,
            "video_prompt": video_prompt, "prompt": prompt_result}


def write_markdown(report: dict, path: Path) -> None:
    lines = [
        "# Warm latency: a 32-frame video to a policy",
        "",
        f"`{report['command']}`",
        "",
        f"Dataset `{report['dataset']}` ({report['dataset_id']['steps']:,} steps, explorer "
        f"{report['dataset_id']['explorer']}, seed {report['dataset_id']['seed']}, episode CRC "
        f"{report['dataset_id']['crc']}), encoder `{report['encoder']}` (k = 3 mean stacks), query "
        f"`{report['video']}` ({report['frames']} frames); median of {report['repeats']} warm requests after one "
        f"warm-up; torch 1 thread, FAISS {report['faiss_threads']} thread(s), on a shared 2-core machine "
        f"({report['machine']}; 1-minute load average {report['load_average_1min']['start']} at the start, "
        f"{report['load_average_1min']['end']} at the end: other jobs were running, so these are upper bounds). "
        f"Target: video -> policy (load video + project + imitate) <= {TARGET_S:.0f} s with "
        f"an index of >= {TARGET_ROWS:,} frames.",
        "",
        f"Encoder configuration: {report['results'][0]['encoder_spec']['config']} "
        f"({report['results'][0]['encoder_spec']['dim']}-d).",
        "",
        "| index | frames indexed | load video ms | project ms | imitate ms | **video -> policy ms** | "
        "frames for the picture ms | cold load s | target met |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in report["results"]:
        s = r["stages_s"]
        ms = {k: f"{1000 * v['median']:.1f}" for k, v in s.items()}
        met = "yes" if r["meets_target"] else ("no" if r["index_rows"] >= TARGET_ROWS else "index < 100k: pending")
        lines.append(f"| {r['kind']} | {r['index_rows']:,} | {ms['load_video']} | {ms['project']} | {ms['imitate']} | "
                     f"**{ms['policy']}** | {ms.get('frames', '-')} | {r['cold_load_s']} | {met} |")
    for r in report["results"]:
        vp = r["video_prompt"]
        lines += ["", f"Video prompt -> policy ({r['kind']}): " + (
            f"**{1000 * vp['stages_s']['policy']['median']:.1f} ms** median, of which imagine "
            f"{1000 * vp['stages_s']['imagine']['median']:.1f} ms" if vp["status"] == "ok" else f"pending ({vp['reason']})")]
    prompt = report["results"][0]["prompt"]
    lines += ["", "Text prompt -> policy: " + (f"{prompt['seconds']:.2f} s" if prompt["status"] == "ok"
                                          else f"pending ({prompt['reason']})")]
    atomic_write_text(path, "\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dataset", type=Path, default=Path("data/walker-rnd"))
    parser.add_argument("--encoder", default="pixels")
    parser.add_argument("--kind", action="append", choices=("exact", "ivf", "hnsw", "chunked"))
    parser.add_argument("--video", type=Path, default=REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4")
    parser.add_argument("--prompt", default="do lunges")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1, help="FAISS threads")
    parser.add_argument("--out", type=Path, default=RESULTS / "latency")
    args = parser.parse_args()
    torch.set_num_threads(1)
    faiss.omp_set_num_threads(args.threads)
    load_before = os.getloadavg()
    ds = Dataset.open(args.dataset)
    frames = len(load_video(args.video))
    results = [bench_kind(ds, args.encoder, kind, args.video, args.repeats, args.prompt)
               for kind in args.kind or ["exact", "ivf"]]
    video = args.video.resolve()
    video = video.relative_to(REPO) if video.is_relative_to(REPO) else video
    report = {"command": shlex.join(["python", *sys.argv]), "dataset": str(args.dataset),
              "dataset_id": ds.describe(), "encoder": args.encoder, "video": str(video), "frames": frames,
              "repeats": args.repeats, "faiss_threads": args.threads,
              "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs",
              "load_average_1min": {"start": round(load_before[0], 2), "end": round(os.getloadavg()[0], 2)},
              "results": results}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out.with_suffix(".json"), json.dumps(report, indent=2))
    write_markdown(report, args.out.with_suffix(".md"))
    print(f"wrote {args.out.with_suffix('.json')} and {args.out.with_suffix('.md')}")


if __name__ == "__main__":
    main()
