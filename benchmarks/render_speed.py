"""Frames/s of ``Env.render`` (one kept camera per size) against dm_control's ``physics.render`` (a new camera
and MuJoCo scene at every call), per domain, size and rendering quality.

Usage: python benchmarks/render_speed.py [--frames 200] [--repeats 3] [--domains walker ...]

Both render the same stored physics states in one process, alternately, after a warm-up frame each; every
cell is the median of ``--repeats`` passes. The frames are checked to be identical, so the only difference
is the scene allocation. Writes benchmarks/results/render_speed.json and .md.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from _results import write_results

RESULTS = Path(__file__).parent / "results"
SIZES = (64, 256)


def _states(env, n: int) -> list[np.ndarray]:
    env.reset()
    rng = np.random.default_rng(0)
    out = []
    for _ in range(n):
        env.step(rng.uniform(-1, 1, env.spec.action_dim))
        out.append(env.physics_state())
    return out


def _pass(env, states: list[np.ndarray], render) -> float:
    start = time.perf_counter()
    for ps in states:
        env.set_physics_state(ps)
        render()
    return len(states) / (time.perf_counter() - start)


def measure(domain: str, fast: bool, size: int, frames: int, repeats: int) -> dict:
    from rlzero.envs import make

    env = make(domain, seed=0, fast_rendering=fast)
    states = _states(env, frames)
    kept = lambda: env.render(size)  # noqa: E731
    per_call = lambda: env.physics.render(size, size, camera_id=env.spec.camera_id)  # noqa: E731
    kept(), per_call()
    rates: dict[str, list[float]] = {"kept": [], "per_call": []}
    for _ in range(repeats):
        for name, fn in (("per_call", per_call), ("kept", kept)):
            rates[name].append(_pass(env, states, fn))
        env.set_physics_state(states[-1])
        if not np.array_equal(kept(), per_call()):
            raise AssertionError(f"{domain} {size}px: the kept camera's frame differs from physics.render's")
    return {name: float(np.median(r)) for name, r in rates.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--domains", nargs="+", default=["walker", "cheetah", "quadruped", "stickman"])
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    rows = []
    for domain in args.domains:
        for fast in (True, False):
            for size in SIZES:
                frames = args.frames if fast else max(args.frames // 3, 10)
                r = measure(domain, fast, size, frames, args.repeats)
                rows.append({"domain": domain, "quality": "ours (fast)" if fast else "dm_control default",
                             "size": size, "frames": frames, "per_call_fps": r["per_call"], "kept_fps": r["kept"],
                             "speedup": r["kept"] / r["per_call"]})
                print(rows[-1])
    load = {"before": load_before, "after": os.getloadavg()[0], "cores": os.cpu_count()}
    lines = ["# Rendering: a kept camera against a new scene per frame (frames/s, median of "
             f"{args.repeats} passes)", "",
             f"`python benchmarks/render_speed.py --frames {args.frames} --repeats {args.repeats}`; 1-minute load "
             f"average {load['before']:.2f} before, {load['after']:.2f} after, on {load['cores']} cores. "
             "The frames of both are identical.", "",
             "| domain | quality | size | physics.render | Env.render (kept camera) | speed-up |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['domain']} | {r['quality']} | {r['size']} | {r['per_call_fps']:.0f} | {r['kept_fps']:.0f} | "
              f"{r['speedup']:.2f}x |" for r in rows]
    write_results(RESULTS, "render_speed", {"config": vars(args), "load_average_1min": load, "rows": rows},
                  "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
