"""MediaPipe off upright: detection rate and keypoint error by posture, with and without turned retries.

Ground truth needs a body whose keypoints are known, so the bodies are the stickman's own (a humanoid
figure; no video of a person with true keypoints can be had here): frames of its grounding set, grouped
by posture from forward kinematics (torso up . world up: upright > 0.8, lying |.| < 0.3, upside down
< -0.5), rendered at dm_control's default quality at 256 px. For each posture, ``--frames`` frames spread
over the set are passed to ``PoseEncoder.detect`` with the quarter / half / three-quarter turn retries
(the product's default) and without. Detection: a confident frame (mean visibility >= 0.5). Keypoint
error: mean distance over the 15 keypoints, both sides centred on the mid-hip and scaled by the torso
(torso lengths), on the confident frames, the better of the two facings (the 2-D view cannot tell left
from right on a side view).

With ``--every N``, also consecutive clips (``--clips`` rollouts of seeded random z's, 64 steps at the
stickman's 40 Hz, the same rendering) read with MediaPipe on every frame and on every N-th frame, the frames
between interpolated: what skipping frames costs in error, on every frame of the clip. With ``--parallel``,
the same clips read in consecutive parts, one MediaPipe video per usable core in parallel threads (the
product's default), against one thread: what restarting the tracking at each part costs.

    python benchmarks/pose_estimation.py [--frames 48] [--every 2] [--parallel] [--clips 6]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from rlzero.artifacts import bfm_dir, grounding_dir
from rlzero.data.render import render_physics
from rlzero.encoders.pose import CONFIDENT, PoseEncoder, normalize_keypoints, stickman_keypoints, usable_cores
from rlzero.files import atomic_write_text
from rlzero.language.features import frames as body_frames
from rlzero.project.grounding import GroundingSet

RESULTS = Path(__file__).parent / "results"
POSTURES = {"upright": lambda up: up > 0.8, "lying": lambda up: np.abs(up) < 0.3, "upside down": lambda up: up < -0.5}
SWAP = np.array([0, 2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13])  # left <-> right


def keypoint_error(found: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Per frame, torso lengths, the better of the as-labelled and left-right-swapped reading."""
    a = normalize_keypoints(found).reshape(len(found), -1, 2)
    b = normalize_keypoints(truth).reshape(len(truth), -1, 2)
    direct = np.linalg.norm(a - b, axis=-1).mean(1)
    swapped = np.linalg.norm(a[:, SWAP] - b, axis=-1).mean(1)
    return np.minimum(direct, swapped)


def skipping(args: argparse.Namespace) -> dict:
    """Detection rate, median keypoint error and MediaPipe time over consecutive clips, per reading rate."""
    import time

    import torch

    from rlzero.bfm import FBModel
    from rlzero.evaluate.rollout import rollout

    model = FBModel.load(bfm_dir("stickman"), expected_domain="stickman")
    z = model.sample_z(args.clips, torch.Generator().manual_seed(0))
    runs = rollout("stickman", lambda s: model.act(s, z), episodes=args.clips, seed=11, steps=364)
    out = {}
    readings = [("every frame, one thread", 1, 1)]
    if args.parallel:
        readings.append((f"every frame, {usable_cores()} parts in parallel", 1, None))
    if args.every:
        readings.append((f"every {args.every}-th frame", args.every, 1))
    for name, every, workers in readings:
        oks, errs, seconds = [], [], []
        for physics in runs.physics[:, 300:364]:
            frames = render_physics("stickman", physics, args.size, False)
            start = time.perf_counter()
            points, confidence = PoseEncoder(every=every, workers=workers).detect(frames)
            seconds.append(time.perf_counter() - start)
            ok = confidence >= CONFIDENT
            oks.append(ok)
            errs.append(keypoint_error(points[ok], stickman_keypoints(physics)[ok]))
        out[name] = {"detection_rate": float(np.concatenate(oks).mean()),
                     "keypoint_error": float(np.median(np.concatenate(errs))), "seconds": float(np.median(seconds))}
        print(name, out[name], flush=True)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--every", type=int, help="also compare MediaPipe on every n-th frame of consecutive clips")
    p.add_argument("--parallel", action="store_true",
                   help="also compare MediaPipe over the clip's parts in parallel threads (the default) with one")
    p.add_argument("--clips", type=int, default=6)
    args = p.parse_args()
    grounding = GroundingSet.load(grounding_dir("stickman"))
    up = body_frames("stickman", grounding.qpos).up
    result = {"frames": args.frames, "size": args.size, "postures": {}}
    for posture, rule in POSTURES.items():
        rows = np.flatnonzero(rule(up))
        rows = rows[np.linspace(0, len(rows) - 1, min(args.frames, len(rows))).round().astype(int)]
        physics = grounding.physics(rows)
        frames = render_physics("stickman", physics, args.size, False)
        truth = stickman_keypoints(physics)
        row = {"available": int(rule(up).sum()), "frames": len(rows)}
        for name, rotations in (("upright only", False), ("turned retries", True)):
            # one thread: the frames are unrelated stills read as one video, and parts would change which of them
            # MediaPipe tracks from the last rather than detects afresh (consecutive clips test the parts)
            points, confidence = PoseEncoder(rotations=rotations, workers=1).detect(frames)
            ok = confidence >= CONFIDENT
            err = keypoint_error(points[ok], truth[ok]) if ok.any() else np.array([np.nan])
            row[name] = {"detection_rate": float(ok.mean()), "keypoint_error": float(np.median(err))}
            print(posture, name, row[name], flush=True)
        result["postures"][posture] = row
    consecutive = bool(args.every or args.parallel)
    if consecutive:
        result["skipping"] = skipping(args)
    result["command"] = (f"python benchmarks/pose_estimation.py --frames {args.frames}"
                         + (f" --every {args.every}" if args.every else "")
                         + (" --parallel" if args.parallel else "")
                         + (f" --clips {args.clips}" if consecutive else ""))
    atomic_write_text(RESULTS / "pose_estimation.json", json.dumps(result, indent=1))
    lines = ["# MediaPipe by posture: detection and keypoint error (the stickman's own renders, true keypoints)", "",
             f"`{result['command']}`: {args.size} px, dm_control's default quality. Error: median over confident "
             "frames of the mean keypoint distance in torso lengths (hip-centred, torso-scaled; the better of the "
             "two left-right readings).", "",
             "| posture | frames | upright only: detected | error | turned retries: detected | error |",
             "|---|---|---|---|---|---|"]
    for posture, r in result["postures"].items():
        a, b = r["upright only"], r["turned retries"]
        lines.append(f"| {posture} | {r['frames']} | {a['detection_rate']:.0%} | {a['keypoint_error']:.2f} | "
                     f"{b['detection_rate']:.0%} | {b['keypoint_error']:.2f} |")
    if consecutive:
        lines += ["", f"Consecutive clips ({args.clips} random-z rollouts, 64 steps at 40 Hz): MediaPipe on every "
                  "frame in one thread, against the other readings (n-th frame: the frames between interpolated; "
                  "parts: consecutive parts of the clip, each its own MediaPipe video); error over every "
                  "confident frame of the clip.", "",
                  "| read | detected | median error | MediaPipe s per clip |", "|---|---|---|---|"]
        for name, r in result["skipping"].items():
            lines.append(f"| {name} | {r['detection_rate']:.0%} | {r['keypoint_error']:.3f} | {r['seconds']:.2f} |")
    atomic_write_text(RESULTS / "pose_estimation.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
