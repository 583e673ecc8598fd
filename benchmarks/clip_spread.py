"""Video -> behaviour over many expert clips of each task, not one.

``video_to_behaviour.py`` and ``ground_truth.py`` judge a task on one expert clip. On the quadruped, eight clips
of stand and walk ranged from 0.39 to 1.48 of reward inference with the same product (session 30), so one clip
says little about whether a floor is met, and a comparison on a handful of clips says little about which of two
candidates is better. Here each task gets ``--clips`` clips, each the best 64-step window (after step 100) of
its own seeded episode of the model's reward-inference policy (an episode whose best window earns less a step
than ``--min-clip-share`` of reward inference's mean never did the task; the next seed is drawn), rendered
under ``--condition`` and handed to ``RLZero.load(domain).from_video`` with the domain's default method (or each
of ``--methods``). Beside it: the clip's true states imitated in closed form, what a perfect projection would give.

Reported per task: the mean fraction of reward inference with a bootstrap 90% interval, the median, the range,
and how many clips reach the floor where the issue sets one. The expert is the model's own reward-inference
policy, as in ``video_to_behaviour.py`` (see its docstring for what that means).

    python benchmarks/clip_spread.py [--domains ...] [--tasks stand walk] [--clips 10] [--episodes 5]
        [--seed 131000] [--condition default-256] [--min-clip-share 0.5] [--encoder pixels]
        [--methods closed_form matching ...] [--ray]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import torch

from _results import write_results
from rlzero.artifacts import bfm_dir
from rlzero.envs import DOMAINS
from rlzero.evaluate.experts import policy_clips
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData
from rlzero.imitate import METHODS, Policy
from rlzero.pipeline import RLZero
from video_to_behaviour import CONDITIONS, FLOORS, TASKS, clip_frames, run_cells, task_cells

RESULTS = Path(__file__).parent / "results"
BOOTSTRAP = 10_000


def task_clips(domain: str, j: int, task: str, args: argparse.Namespace) -> dict:
    """Every clip of one task: the product's and the true states' fraction of reward inference (a Ray task
    with ``--ray``)."""
    torch.set_num_threads(1)
    rz = RLZero.load(domain, encoder=args.encoder)
    inference = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE)
    t0 = time.perf_counter()
    z_r = rz.model.reward_inference(inference.states, inference.rewards[task])
    reference = Policy(rz.model, z_r).rollout(task=task, episodes=args.episodes, seed=1000).mean
    methods = args.methods or [rz.default_method]
    clips, skipped = [], []
    for i, clip in enumerate(policy_clips(domain, lambda s, z=z_r: rz.model.act(s, z), task, reference,
                                          count=args.clips, seed=args.seed + j, min_share=args.min_clip_share,
                                          skipped=skipped, label="reward inference")):
        frames = clip_frames(domain, clip.physics, args.condition)
        row = {"clip_seed": clip.episode, "clip_start": clip.start, "clip_mean_reward": clip.mean_reward,
               "methods": {}, "request_s": {}}
        for method in methods:
            start = time.perf_counter()
            result = rz.from_video(frames, method=method, with_frames=False)
            row["request_s"][method] = time.perf_counter() - start
            ret = result.policy.rollout(task=task, episodes=args.episodes, seed=1000).mean
            row["methods"][method] = ret / reference
        row["true_states"] = Policy(rz.model, rz.model.imitation_inference(clip.states)).rollout(
            task=task, episodes=args.episodes, seed=1000).mean / reference
        clips.append(row)
        print(f"{domain} {task} clip {i}: " + ", ".join(f"{m} {f:.2f}" for m, f in row["methods"].items())
              + f", true states {row['true_states']:.2f}", flush=True)
    return {"reward_inference": reference, "default": rz.default_method, "methods": methods, "clips": clips,
            "skipped": skipped,
            "floor": 0.9 if (domain, task) in FLOORS else None, "minutes": (time.perf_counter() - t0) / 60}


def summary(fractions: list[float], floor: float | None) -> dict:
    """Mean with a bootstrap 90% interval (seeded), median, range and the count at or above ``floor``."""
    x = np.asarray(fractions)
    means = np.random.default_rng(0).choice(x, (BOOTSTRAP, len(x))).mean(1)
    return {"mean": float(x.mean()), "low": float(np.quantile(means, 0.05)), "high": float(np.quantile(means, 0.95)),
            "median": float(np.median(x)), "min": float(x.min()), "max": float(x.max()),
            "at_floor": None if floor is None else int((x >= floor).sum())}


def markdown(results: dict, args: argparse.Namespace, command: str) -> str:
    projector = f", {args.encoder} encoder" if args.encoder else ""
    lines = [f"# Video -> behaviour over {args.clips} expert clips per task ({args.condition}{projector})", "",
             f"`{command}`", "",
             "Each clip is the best 64-step window of its own seeded episode of the model's reward-inference policy; "
             "fraction = the return of the product's policy (each method; * the domain's default) over the "
             "reward-inference return, "
             f"both over {args.episodes} episodes of seed 1000. 'true states' imitates the clip's own states in "
             "closed form (a perfect projection). Mean [bootstrap 90% interval], median, range; at floor = clips "
             "reaching the issue's floor. Episodes whose best window earned less a step than "
             f"{args.min_clip_share:g} of reward inference's mean never did the task and were replaced by the next "
             "seed (skipped: "
             + (", ".join(f"{d} {t} {len(r['skipped'])}" for (d, t), r in results.items() if r["skipped"]) or "none")
             + ").", "",
             "| domain | task | reward inference | floor | method | mean [90%] | median | range | at floor "
             "| request s (median) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (domain, task), row in results.items():
        floor = "-" if row["floor"] is None else f"{row['floor']:.1f}"
        for name, s in row["summary"].items():
            at = "-" if s["at_floor"] is None else f"{s['at_floor']} of {len(row['clips'])}"
            request = "-" if name == "true states" else f"{np.median([c['request_s'][name] for c in row['clips']]):.2f}"
            label = name + (" *" if name == row["default"] else "")
            lines.append(f"| {domain} | {task} | {row['reward_inference']:.0f} | {floor} | {label} "
                         f"| {s['mean']:.2f} [{s['low']:.2f}, {s['high']:.2f}] | {s['median']:.2f} "
                         f"| {s['min']:.2f}-{s['max']:.2f} | {at} | {request} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", choices=DOMAINS, default=list(DOMAINS))
    p.add_argument("--tasks", nargs="*", default=[], help="only these tasks (of each domain's; default all)")
    p.add_argument("--clips", type=int, default=10)
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=131000, help="clip i of a domain's task j: episode seed + 100 i + j")
    p.add_argument("--min-clip-share", type=float, default=0.0, help="an episode whose best window earns less a step "
                   "than this share of reward inference's mean never did the task: the next seed is drawn (0: every "
                   "episode; session 30's results)")
    p.add_argument("--condition", choices=list(CONDITIONS), default="default-256")
    p.add_argument("--encoder", help="project with this encoder instead of the default state encoder (e.g. pixels: "
                   "the paper's frame-stack retrieval over the committed frame index)")
    p.add_argument("--methods", nargs="*", choices=METHODS, default=[], help="imitation methods (default: each "
                   "domain's own)")
    p.add_argument("--name", default="clip_spread")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--ray", action="store_true", help="run the (domain, task) cells as Ray tasks")
    p.add_argument("--ray-address", default=os.environ.get("RLZERO_RAY_ADDRESS"), help="a running Ray cluster")
    p.add_argument("--workers", type=int, default=2, help="with a local Ray: its CPUs")
    args = p.parse_args()
    if args.clips < 2:
        p.error(f"--clips {args.clips}: a spread needs at least 2 clips")
    unknown = set(args.tasks) - {t for d in args.domains for t in TASKS[d]}
    if unknown:
        p.error(f"--tasks {' '.join(sorted(unknown))}: not a task of {', '.join(args.domains)}")
    cells = task_cells(args)
    rows = run_cells(task_clips, cells, args)
    results = {}
    for (domain, _, task), row in zip(cells, rows):
        row["summary"] = {m: summary([c["methods"][m] for c in row["clips"]], row["floor"]) for m in row["methods"]}
        row["summary"]["true states"] = summary([c["true_states"] for c in row["clips"]], row["floor"])
        results[domain, task] = row
    command = (f"python benchmarks/clip_spread.py --domains {' '.join(args.domains)}"
               f"{' --tasks ' + ' '.join(args.tasks) if args.tasks else ''} --clips {args.clips} --episodes "
               f"{args.episodes} --seed {args.seed} --condition {args.condition}"
               f"{f' --min-clip-share {args.min_clip_share:g}' if args.min_clip_share else ''}"
               f"{f' --encoder {args.encoder}' if args.encoder else ''}"
               f"{' --methods ' + ' '.join(args.methods) if args.methods else ''}"
               f"{'' if args.name == 'clip_spread' else ' --name ' + args.name}")
    keyed = {f"{d} {t}": r for (d, t), r in results.items()}
    write_results(args.out, args.name, {"command": command, "results": keyed}, markdown(results, args, command))


if __name__ == "__main__":
    main()
