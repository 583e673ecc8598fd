"""Collection steps/s and rendering frames/s per domain, with 1 and 2 processes.

Usage: python benchmarks/throughput.py [--steps 3000] [--frames 600] [--domains walker ...]

Collection is timed for both explorers; RND is timed after its random warm-up, with its online updates
(one every ``RNDConfig.update_every`` steps). Rendering is 64x64 at rlzero's fast settings (shadows and
multisampling off) next to dm_control's default quality. "2 processes" is the total rate of two processes running at once. The machine
is noisy: each figure is the median of three repeats. Writes benchmarks/results/throughput.json and .md.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from rlzero.files import atomic_write_text  # noqa: E402

RESULTS = Path(__file__).parent / "results"


def _collect_rate(args: tuple[str, str, int]) -> float:
    import torch

    from rlzero.data.explorers import make_explorer
    from rlzero.envs import make

    torch.set_num_threads(1)
    domain, explorer, steps = args
    env = make(domain, seed=0)
    agent = make_explorer(explorer, env.spec.state_dim, env.spec.action_dim)
    rng = np.random.default_rng(0)
    if explorer == "rnd":  # fill the buffer and skip the random warm-up before timing
        state = env.reset()
        for _ in range(agent.config.seed_steps):
            a = rng.uniform(-1, 1, env.spec.action_dim).astype(np.float32)
            step = env.step(a)
            agent.add(state[None], a[None], step.state[None])
            state = env.reset() if step.done else step.state
        agent.steps = agent.config.seed_steps
    state = env.reset()
    start = time.perf_counter()
    for t in range(steps):
        env.physics_state()
        action = agent.act(state, rng)
        step = env.step(action)
        agent.observe(state, action, step.state)
        state = env.reset() if step.done else step.state
    return steps / (time.perf_counter() - start)


def _render_rate(args: tuple[str, int, bool]) -> float:
    from rlzero.envs import make

    domain, frames, fast = args
    env = make(domain, seed=0)
    if not fast:
        q = env.physics.model.vis.quality
        q.shadowsize, q.offsamples = 4096, 4
        env.physics.model.light_castshadow[:] = 1
    env.reset()
    states = []
    for _ in range(frames):
        env.step(np.random.uniform(-1, 1, env.spec.action_dim))
        states.append(env.physics_state())
    env.render()
    start = time.perf_counter()
    for ps in states:
        env.set_physics_state(ps)
        env.render()
    return frames / (time.perf_counter() - start)


def _rate(fn, args, processes: int, repeats: int = 3) -> float:
    totals = []
    ctx = mp.get_context("spawn")
    for _ in range(repeats):
        with ctx.Pool(processes) as pool:
            totals.append(sum(pool.map(fn, [args] * processes)))
    return float(np.median(totals))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--domains", nargs="+", default=["walker", "cheetah", "quadruped", "stickman"])
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    rows = {}
    for domain in args.domains:
        row = {}
        for p in (1, 2):
            row[f"random_steps_per_s_{p}p"] = _rate(_collect_rate, (domain, "random", args.steps), p)
            row[f"rnd_steps_per_s_{p}p"] = _rate(_collect_rate, (domain, "rnd", args.steps), p)
            row[f"render_fast_fps_{p}p"] = _rate(_render_rate, (domain, args.frames, True), p)
        row["render_default_quality_fps_1p"] = _rate(_render_rate, (domain, args.frames // 3, False), 1)
        rows[domain] = row
        print(domain, json.dumps(row))
    load = {"before": load_before, "after": os.getloadavg()[0], "cores": os.cpu_count()}
    RESULTS.mkdir(parents=True, exist_ok=True)
    atomic_write_text(RESULTS / "throughput.json", json.dumps({"config": vars(args), "load_average_1min": load,
                                                               "domains": rows}, indent=2))
    cols = list(next(iter(rows.values())))
    lines = ["# Collection and rendering throughput (median of 3; 2p = two processes together)", "",
             f"`python benchmarks/throughput.py --steps {args.steps} --frames {args.frames}`; 1-minute load average "
             f"{load['before']:.2f} before, {load['after']:.2f} after, on {load['cores']} cores.", "",
             "| domain | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    lines += [f"| {d} | " + " | ".join(f"{r[c]:.0f}" for c in cols) + " |" for d, r in rows.items()]
    atomic_write_text(RESULTS / "throughput.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
