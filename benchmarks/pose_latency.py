"""Warm latency of the pose path: a 64-frame clip -> a stickman policy, MediaPipe included, idle and busy.

``RLZero.load("stickman", encoder="pose")`` cold and warm, then ``from_video`` (picture frames skipped)
timed ``--repeats`` times on a 64-frame clip, first on idle cores, then while ``--hogs`` processes spin;
in each condition with MediaPipe over the clip's parts in parallel (the default) and in one thread.
The clip is the stickman's own motion rendered at dm_control's default quality at 256 px (no video of a
person with a side view could be had here; MediaPipe's cost depends on the frame size, not on who is in
it). ``--video PATH`` times the first ``--frames`` frames of a real video instead, read as the product reads
it (shrunk to 640 px), into ``pose_latency_<video stem>.md``. Target from the issue: <= 2 s warm.

    python benchmarks/pose_latency.py [--repeats 3] [--hogs 2] [--video data/human/videos/situps.mp4]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from _load import busy_cores
from rlzero.data.render import render_physics
from rlzero.encoders.pose import usable_cores
from rlzero.files import atomic_write_text
from rlzero.pipeline import RLZero
from rlzero.project.video import load_video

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
    p.add_argument("--video", type=Path, help="a real video's first frames instead of the rendered stickman")
    p.add_argument("--detect-every", type=int, help="MediaPipe on every n-th frame (default: the encoder's)")
    args = p.parse_args()
    start = time.perf_counter()
    rz = RLZero.load("stickman", encoder="pose")
    cold = time.perf_counter() - start
    if args.detect_every:
        rz.projector.encoder.every = args.detect_every
    start = time.perf_counter()
    RLZero.load("stickman", encoder="pose")
    warm = time.perf_counter() - start
    if args.video:
        frames = np.stack(load_video(args.video)[: args.frames])
        source = f"the first frames of {args.video.name} ({frames.shape[2]}x{frames.shape[1]} as read)"
    else:
        rows = np.arange(2000, 2000 + args.frames)
        frames = render_physics("stickman", rz.projector.grounding.physics(rows), args.size, False)
        source = f"{args.size} px (the stickman rendered at dm_control's default quality)"
    rz.from_video(frames[:8], with_frames=False)  # MediaPipe's graph starts on the first call
    result = {"load_cold_s": cold, "load_warm_s": warm, "frames": len(frames), "source": source, "conditions": {}}
    encoder = rz.projector.encoder
    readings = {f"{usable_cores()} parts in parallel (default)": None, "one thread": 1}

    def time_readings(condition: str) -> None:
        for reading, workers in readings.items():
            encoder.workers = workers
            result["conditions"][f"{condition}, {reading}"] = time_requests(rz, frames, args.repeats)
        encoder.workers = None

    time_readings("idle")
    with busy_cores(args.hogs):
        time_readings("busy")
    result["command"] = (f"python benchmarks/pose_latency.py --repeats {args.repeats} --hogs {args.hogs}"
                         + (f" --video {args.video}" if args.video else "")
                         + (f" --detect-every {args.detect_every}" if args.detect_every else ""))
    stem = ("pose_latency" + (f"_{args.video.stem}" if args.video else "")
            + (f"_every{args.detect_every}" if args.detect_every else ""))
    atomic_write_text(RESULTS / f"{stem}.json", json.dumps(result, indent=1))
    lines = ["# Pose path latency: a person's clip -> a stickman policy (MediaPipe included)", "",
             f"`{result['command']}`: {len(frames)} frames, {source}, median of {args.repeats} warm requests, "
             f"torch on one thread; busy = {args.hogs} processes spinning. MediaPipe reads the clip in consecutive "
             "parts, one per usable core, in parallel threads (the default), or in one thread, side by side in "
             f"one run. `RLZero.load` cold {cold:.2f} s, warm {warm:.2f} s (the grounding states' keypoints "
             f"are computed at load). Target: <= {TARGET_S:.0f} s warm.", "",
             "| condition, MediaPipe | project s (MediaPipe + search) | imitate s | **total s** | detection rate "
             "| target |",
             "|---|---|---|---|---|---|"]
    for name, c in result["conditions"].items():
        lines.append(f"| {name} | {c['project_s']:.2f} | {c['imitate_s']:.3f} | **{c['total_s']:.2f}** | "
                     f"{c['info'].get('detection_rate', 0):.0%} | {'met' if c['total_s'] <= TARGET_S else 'missed'} |")
    atomic_write_text(RESULTS / f"{stem}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
