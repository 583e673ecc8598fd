"""What building an environment costs: MuJoCo compiling the domain's XML against a copy of a model compiled once.

Every rollout builds one environment per episode (``rlzero.evaluate.rollout``), so a benchmark that rolls out
64 short episodes spent most of its time compiling XML. ``Domain.physics`` now compiles once per process and
hands each environment a copy of the compiled model. Both ways are timed here side by side, interleaved, and a
whole rollout of ``--episodes`` episodes of ``--steps`` steps (zero actions) is timed on the current path.

    python benchmarks/env_build.py [--domains ...] [--repeats 20] [--episodes 64] [--steps 100]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from _results import write_results
from rlzero.envs import DOMAINS, get_domain
from rlzero.evaluate.rollout import rollout

RESULTS = Path(__file__).parent / "results"


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", choices=DOMAINS, default=list(DOMAINS))
    p.add_argument("--repeats", type=int, default=20)
    p.add_argument("--episodes", type=int, default=64)
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    rows = {}
    for domain in args.domains:
        d = get_domain(domain)
        d.physics()  # the one compilation, outside the timings
        xml, copy = [], []
        for _ in range(args.repeats):  # interleaved, so load on the machine falls on both alike
            xml.append(timed(d.make_physics))
            copy.append(timed(d.physics))
        zeros = np.zeros(d.spec.action_dim)
        run = timed(lambda: rollout(domain, lambda s: np.broadcast_to(zeros, (len(s), len(zeros))),
                                    episodes=args.episodes, steps=args.steps, seed=0))
        rows[domain] = {"compile_ms": 1e3 * float(np.median(xml)), "copy_ms": 1e3 * float(np.median(copy)),
                        "rollout_s": run, "builds_before_s": args.episodes * float(np.median(xml)),
                        "builds_now_s": args.episodes * float(np.median(copy))}
    command = (f"python benchmarks/env_build.py --domains {' '.join(args.domains)} --repeats {args.repeats} "
               f"--episodes {args.episodes} --steps {args.steps}")
    lines = ["# Building an environment: compiling the XML against copying a compiled model", "", f"`{command}`", "",
             f"Median of {args.repeats} interleaved builds each way. The rollout ({args.episodes} episodes of "
             f"{args.steps} steps, zero actions) uses the current path; 'builds' is what its {args.episodes} "
             "environments cost to build each way.", "",
             "| domain | compile XML (ms) | copy model (ms) | ratio | rollout (s) | its builds before / now (s) |",
             "|---|---|---|---|---|---|"]
    for domain, r in rows.items():
        lines.append(f"| {domain} | {r['compile_ms']:.1f} | {r['copy_ms']:.1f} | {r['compile_ms'] / r['copy_ms']:.1f}x "
                     f"| {r['rollout_s']:.2f} | {r['builds_before_s']:.2f} / {r['builds_now_s']:.2f} |")
    write_results(args.out, "env_build", {"command": command, "results": rows}, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
