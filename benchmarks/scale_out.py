"""Scale-out: collection and rendering on 1 and 2 local Ray workers, and what 8 and 64 would give on paper.

Collection: the RND explorer (the reward-free datasets' own) for ``--episodes`` episodes of walker, once in
one process without Ray and on 1 and 2 Ray workers. Rendering: the same episodes' 64x64 frames, on 1 and 2
Ray workers. For each run: wall time, steps (frames) per second, the driver's time outside the workers
(committing episodes to the store; for collection also everything but the workers' own episode time).

On paper, N workers make an episode every max(w / N, c) seconds, w being one worker's time per episode and
c the driver's per committed episode, both as measured here with 2 workers; assumed: one worker per core,
no slower per core than here, storage keeping up, and workers never idle (Ray schedules the next episode as
one finishes). RND workers learn from their own episodes only, so 64 workers explore as 64 small runs.

    python benchmarks/scale_out.py [--episodes 10]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import ray

from rlzero.data.collect import collect
from rlzero.data.ray_jobs import collect_ray, render_ray
from rlzero.files import atomic_write_text

RESULTS = Path(__file__).parent / "results"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    steps = args.episodes * 1000
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        start = time.perf_counter()
        collect("walker", "rnd", steps, tmp / "one", seed=0, progress=False)
        wall = time.perf_counter() - start
        rows["collect, one process (no Ray)"] = {"workers": 1, "wall_s": wall, "per_s": steps / wall, "outside_s": 0.0}
        for workers in (1, 2):
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
            run = collect_ray("walker", "rnd", steps, tmp / f"ray{workers}", seed=0, workers=workers, progress=False)
            rows[f"collect, {workers} Ray worker(s)"] = {
                "workers": workers, "wall_s": run.wall_s, "per_s": steps / run.wall_s, "outside_s": run.commit_s,
                "worker_s_per_episode": run.worker_s / run.episodes, "commit_s_per_episode": run.commit_s / run.episodes}
            start = time.perf_counter()
            render_ray(tmp / f"ray{workers}", workers=workers, progress=False)
            wall = time.perf_counter() - start
            rows[f"render, {workers} Ray worker(s)"] = {"workers": workers, "wall_s": wall, "per_s": steps / wall}
            ray.shutdown()
    two = rows["collect, 2 Ray worker(s)"]
    w, c = two["worker_s_per_episode"], two["commit_s_per_episode"]
    projected = {n: 1000 / max(w / n, c) for n in (8, 64)}
    result = {"rows": rows, "projected_steps_per_s": projected, "episodes": args.episodes,
              "command": f"python benchmarks/scale_out.py --episodes {args.episodes}"}
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "scale_out.json", json.dumps(result, indent=1))
    lines = ["# Scale-out on Ray", "", f"`{result['command']}`", "",
             f"walker, {args.episodes} episodes of 1000 steps, on this machine's 2 cores (shared with whatever else "
             "ran). Outside: the driver's time committing episodes to the store. RND acts at random (cheap) for its "
             "first 4,000 steps and learns after; each of N workers has its own 4,000, so on a short run N workers do "
             "more of the cheap steps and the speed-up reads above N.", "",
             "| job | workers | wall s | steps (frames) / s | outside the workers s | share outside |",
             "|---|---|---|---|---|---|"]
    for name, r in rows.items():
        outside = r.get("outside_s")
        share = f"{outside / r['wall_s']:.1%}" if outside is not None else "-"
        lines.append(f"| {name} | {r['workers']} | {r['wall_s']:.1f} | {r['per_s']:.0f} | "
                     f"{'-' if outside is None else f'{outside:.2f}'} | {share} |")
    lines += ["", f"Measured with 2 workers: {w:.2f} s of worker time per episode, {c * 1000:.0f} ms of committing. "
              f"On paper (see the script's docstring for the assumptions): 8 workers {projected[8]:.0f} steps/s, "
              f"64 workers {projected[64]:.0f} steps/s" + (" (the single committer is the limit)."
                                                          if w / 64 < c else ".")]
    atomic_write_text(args.out / "scale_out.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
