"""Warm request latency of the default path, on idle cores and with both cores kept busy, side by side.

Per domain: ``RLZero.load`` cold (first in the process) and warm (again), then a clip -> policy request
(``from_video``, picture frames skipped, as the policy needs none) timed ``--repeats`` times per
imitation method, first with the machine as it is ("idle"), then while ``--hogs`` processes spin on the
CPU ("busy": two processes keep both cores of this machine saturated). Medians per stage.

    python benchmarks/request_latency.py [--domains walker ...] [--repeats 5] [--hogs 2]

The clip: the walker demo clip for walker; for the other domains 32 frames of a random-z rollout.
Writes benchmarks/results/<--name>.{json,md} (request_latency by default).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import torch

from _load import busy_cores
from rlzero.artifacts import REPO_ARTIFACTS
from rlzero.data.render import render_physics
from rlzero.envs import DOMAINS
from rlzero.evaluate.rollout import rollout
from rlzero.files import atomic_write_text
from rlzero.imitate import METHODS, default_method
from rlzero.pipeline import RLZero
from rlzero.project import load_video
from rlzero.project.state_index import ENCODER_NAME as STATE_CNN

RESULTS = Path(__file__).parent / "results"
TARGETS = {"idle": 1.0, "busy": 2.0}


def clip(domain: str, rz: RLZero):
    if domain == "walker":
        return load_video(REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4")
    z = rz.model.sample_z(1, torch.Generator().manual_seed(0))
    runs = rollout(domain, lambda s: rz.model.act(s, z), episodes=1, seed=7, steps=332)
    return render_physics(domain, runs.physics[0, 300:332])


def time_requests(rz: RLZero, frames, methods, repeats: int) -> dict:
    out = {}
    for method in methods:
        rz.from_video(frames, method=method, with_frames=False)  # warm-up
        runs = []
        for _ in range(repeats):
            start = time.perf_counter()
            result = rz.from_video(frames, method=method, with_frames=False)
            runs.append({**result.timings, "total_s": time.perf_counter() - start})
        out[method] = {k.removesuffix("_s"): statistics.median(r[k] for r in runs) for k in runs[0]}
    return out


def evaluate(domain: str, args: argparse.Namespace) -> dict:
    start = time.perf_counter()
    rz = RLZero.load(domain)
    cold = time.perf_counter() - start
    start = time.perf_counter()
    rz = RLZero.load(domain)
    warm = time.perf_counter() - start
    frames = clip(domain, rz)
    row = {"load_cold_s": cold, "load_warm_s": warm, "frames": len(frames), "conditions": {}}
    for condition in ("idle", "busy"):
        with busy_cores(args.hogs if condition == "busy" else 0):
            row["conditions"][condition] = {"load_average_1min": os.getloadavg()[0],
                                            **time_requests(rz, frames, args.methods, args.repeats)}
        print(domain, condition, {m: round(v["total"], 3) for m, v in row["conditions"][condition].items()
                                  if isinstance(v, dict)}, flush=True)
    return row


def markdown(results: dict, args: argparse.Namespace) -> str:
    lines = ["# Request latency of the default path: idle and busy cores, side by side", "",
             f"`python benchmarks/request_latency.py --domains {' '.join(results)} --methods {' '.join(args.methods)} "
             f"--repeats {args.repeats} --hogs {args.hogs} --name {args.name}`: median of {args.repeats} warm "
             "`from_video` requests (no picture frames), "
             f"torch on one thread; busy = {args.hogs} processes spinning on the CPU during the requests. "
             f"Targets: <= {TARGETS['idle']:.0f} s idle, <= {TARGETS['busy']:.0f} s busy, for each domain's "
             f"default method ({', '.join(f'{d}: {default_method(d, STATE_CNN)}' for d in results)}).", "",
             "| domain | frames | load cold / warm s | condition | method | project s | imitate s | **total s** | target |",
             "|---|---|---|---|---|---|---|---|---|"]
    for domain, r in results.items():
        default = default_method(domain, STATE_CNN)
        for condition, c in r["conditions"].items():
            for method in args.methods:
                m = c[method]
                target = ("met" if m["total"] <= TARGETS[condition] else "missed") if method == default else "-"
                lines.append(f"| {domain} | {r['frames']} | {r['load_cold_s']:.2f} / {r['load_warm_s']:.2f} | "
                             f"{condition} | {method} | {m['project']:.3f} | {m['imitate']:.3f} | "
                             f"**{m['total']:.3f}** | {target} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", default=list(DOMAINS))
    p.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--hogs", type=int, default=2)
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--name", default="request_latency", help="result file stem")
    args = p.parse_args()
    results = {d: evaluate(d, args) for d in args.domains}
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / f"{args.name}.json", json.dumps({"results": results}, indent=1))
    atomic_write_text(args.out / f"{args.name}.md", markdown(results, args))
    print(markdown(results, args))


if __name__ == "__main__":
    main()
