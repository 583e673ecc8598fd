"""Warm latency of the pose path: a 64-frame clip -> a stickman policy, MediaPipe included, idle and busy.

``RLZero.load("stickman", encoder="pose")`` cold and warm, then ``from_video`` (picture frames skipped)
timed ``--repeats`` times on a 64-frame clip, first on idle cores, then while ``--hogs`` processes spin.
The clip is the stickman's own motion rendered at dm_control's default quality at 256 px (no video of a
person with a side view could be had here; MediaPipe's cost depends on the frame size, not on who is in
it). Target from the issue: <= 2 s warm.

    python benchmarks/pose_latency.py [--repeats 3] [--hogs 2]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import time
from pathlib import Path

import numpy as np

from request_latency import _spin
from rlzero.data.render import render_physics
from rlzero.files import atomic_write_text
from rlzero.pipeline import RLZero

RESULTS = Path(__file__).parent / "results"
TARGET_S = 2.0


def time_requests(rz: RLZero, frames: np.ndarray, repeats: int) -> dict:
    runs = []
    for _ in range(repeats):
        result = rz.from_video(frames, with_frames=False)
        runs.append({**result.timings, "total_s": sum(result.timings.values())})
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]} | {"info": result.projection.info}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--hogs", type=int, default=2)
    p.add_argument("--frames", type=int, default=64)
    p.add_argument("--size", type=int, default=256)
    args = p.parse_args()
    start = time.perf_counter()
    rz = RLZero.load("stickman", encoder="pose")
    cold = time.perf_counter() - start
    start = time.perf_counter()
    RLZero.load("stickman", encoder="pose")
    warm = time.perf_counter() - start
    rows = np.arange(2000, 2000 + args.frames)
    frames = render_physics("stickman", rz.projector.grounding.physics(rows), args.size, False)
    rz.from_video(frames[:8], with_frames=False)  # MediaPipe's graph starts on the first call
    result = {"load_cold_s": cold, "load_warm_s": warm, "frames": args.frames, "size": args.size, "conditions": {}}
    result["conditions"]["idle"] = time_requests(rz, frames, args.repeats)
    stop = mp.Event()
    hogs = [mp.Process(target=_spin, args=(stop,)) for _ in range(args.hogs)]
    for h in hogs:
        h.start()
    try:
        result["conditions"]["busy"] = time_requests(rz, frames, args.repeats)
    finally:
        stop.set()
        for h in hogs:
            h.join()
    result["command"] = f"python benchmarks/pose_latency.py --repeats {args.repeats} --hogs {args.hogs}"
    atomic_write_text(RESULTS / "pose_latency.json", json.dumps(result, indent=1))
    lines = ["# Pose path latency: a person's clip -> a stickman policy (MediaPipe included)", "",
             f"`{result['command']}`: {args.frames} frames at {args.size} px (the stickman rendered at dm_control's "
             f"default quality), median of {args.repeats} warm requests, torch on one thread; busy = {args.hogs} "
             f"processes spinning. `RLZero.load` cold {cold:.2f} s, warm {warm:.2f} s (the grounding states' keypoints "
             f"are computed at load). Target: <= {TARGET_S:.0f} s warm.", "",
             "| condition | project s (MediaPipe + search) | imitate s | **total s** | detection rate | target |",
             "|---|---|---|---|---|---|"]
    for name, c in result["conditions"].items():
        lines.append(f"| {name} | {c['project_s']:.2f} | {c['imitate_s']:.3f} | **{c['total_s']:.2f}** | "
                     f"{c['info'].get('detection_rate', 0):.0%} | {'met' if c['total_s'] <= TARGET_S else 'missed'} |")
    atomic_write_text(RESULTS / "pose_latency.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
