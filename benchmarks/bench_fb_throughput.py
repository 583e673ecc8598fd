"""Gradient steps per second of FBAgent.update for the `cpu` and `paper` presets, fp32 and bf16.

Random walker-sized data (obs 24, action 6). Each configuration: warm-up steps, then 3 timed repeats of
``--steps`` steps (a repeat stops early after ``--max-seconds``, so the slow ones finish); the median is
reported. The load average is recorded beside the numbers because the machine may be shared.

    python benchmarks/bench_fb_throughput.py [--threads 2] [--steps 30]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import torch

from rlzero.bfm.agent import FBAgent
from rlzero.bfm.config import preset
from rlzero.files import atomic_write_text

OBS_DIM, ACTION_DIM = 24, 6
RESULTS = Path(__file__).parent / "results"

CASES = [
    ("cpu", {}),
    ("cpu", {"batch_size": 512}),
    ("paper", {}),
]


def measure(name: str, overrides: dict, bf16: bool, steps: int, warmup: int, max_seconds: float) -> dict:
    cfg = preset(name, OBS_DIM, ACTION_DIM, bf16=bf16, **overrides)
    agent = FBAgent(cfg, seed=0)
    g = torch.Generator().manual_seed(0)
    n = cfg.batch_size
    batch = {
        "state": torch.randn(n, OBS_DIM, generator=g),
        "action": torch.rand(n, ACTION_DIM, generator=g) * 2 - 1,
        "next_state": torch.randn(n, OBS_DIM, generator=g),
    }
    for _ in range(warmup):
        agent.update(batch)
    rates = []
    for _ in range(3):
        done, start = 0, time.perf_counter()
        while done < steps and (done == 0 or time.perf_counter() - start < max_seconds):
            metrics = agent.update(batch)
            done += 1
        rates.append(done / (time.perf_counter() - start))
    return {
        "preset": name,
        "overrides": overrides,
        "bf16": bf16,
        "batch_size": cfg.batch_size,
        "z_dim": cfg.z_dim,
        "f_hidden": cfg.f_hidden,
        "actor_hidden": cfg.actor_hidden,
        "steps_per_s_median": statistics.median(rates),
        "steps_per_s_repeats": rates,
        "final_fb_loss": metrics["fb_loss"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--max-seconds", type=float, default=20.0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()
    rows = []
    for name, overrides in CASES:
        for bf16 in (False, True):
            row = measure(name, overrides, bf16, args.steps, 1 if name == "paper" else args.warmup, args.max_seconds)
            rows.append(row)
            print(f"{name:6s} {overrides!s:22s} bf16={bf16!s:5s} {row['steps_per_s_median']:8.2f} steps/s")
    result = {
        "threads": args.threads,
        "torch": torch.__version__,
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "machine": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "loadavg_before": load_before,
        "loadavg_after": os.getloadavg(),
        "results": rows,
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    atomic_write_text(RESULTS / "fb_throughput.json", json.dumps(result, indent=2))
    lines = [
        "# FB gradient steps per second (walker size: obs 24, action 6)",
        "",
        f"torch {result['torch']} ({result['cpu_capability']}), {args.threads} threads, "
        f"load average before/after {load_before[0]:.2f}/{result['loadavg_after'][0]:.2f} "
        f"on {result['cpu_count']} cores (a load above 0 before the run means other jobs shared them).",
        "",
        "| preset | overrides | bf16 | batch | z | F/actor width | steps/s (median of 3) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['preset']} | {r['overrides'] or '-'} | {r['bf16']} | {r['batch_size']} | {r['z_dim']} | "
            f"{r['f_hidden']}/{r['actor_hidden']} | {r['steps_per_s_median']:.2f} |"
        )
    atomic_write_text(RESULTS / "fb_throughput.md", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
