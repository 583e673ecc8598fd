"""How well does the state encoder read forward speed from a video? True against predicted, on expert clips.

Session 34 found the walk floors' loss sitting in one state dimension: on expert walk clips the state encoder
predicted about half the true forward speed, in every rendering (docs/results.md). This benchmark makes that a
number anyone can rerun. For each domain's tasks, ``--clips`` expert clips are chosen as ``clip_spread.py``
chooses them (the best 64-step window of seeded reward-inference episodes, ``--min-clip-share``), rendered under
each ``--conditions`` and projected; the clip's mean true forward speed is set beside the mean of the
predictions. The dimension read is the domain's forward velocity (the root's for walker, cheetah and the
stickman, the torso's own x for the quadruped).

    python benchmarks/speed_reading.py [--domains ...] [--clips 4] [--seed 171000] [--min-clip-share 0.5]
        [--conditions dmc-240x320-h264 default-256 ours-64]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from _results import write_results
from rlzero.artifacts import bfm_dir
from rlzero.envs import DOMAINS
from rlzero.evaluate.experts import policy_clips
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData
from rlzero.imitate import Policy
from rlzero.pipeline import RLZero
from video_to_behaviour import CONDITIONS, TASKS, clip_frames

RESULTS = Path(__file__).parent / "results"
#: the state dimension that holds forward speed: qvel's rootx after the observation's positions, or the
#: quadruped's torso velocity (its own frame) after the 44 egocentric joint numbers
SPEED_DIM = {"walker": 16, "cheetah": 8, "quadruped": 44, "stickman": 32}


def task_speeds(rz: RLZero, inference: InferenceData, j: int, task: str, args: argparse.Namespace) -> dict:
    """Every clip's mean true and predicted forward speed under each condition."""
    domain, dim = rz.domain, SPEED_DIM[rz.domain]
    z_r = rz.model.reward_inference(inference.states, inference.rewards[task])
    reference = Policy(rz.model, z_r).rollout(task=task, episodes=args.episodes, seed=1000).mean
    clips = []
    for clip in policy_clips(domain, lambda s: rz.model.act(s, z_r), task, reference, count=args.clips,
                             seed=args.seed + j, min_share=args.min_clip_share, label="reward inference"):
        row = {"clip_seed": clip.episode, "true": float(clip.states[:, dim].mean()), "predicted": {}}
        for condition in args.conditions:
            states = rz.projector.project(clip_frames(domain, clip.physics, condition), with_frames=False).states
            row["predicted"][condition] = float(states[:, dim].mean())
        clips.append(row)
        print(f"{domain} {task} seed {clip.episode}: true {row['true']:.2f}, "
              + ", ".join(f"{c} {v:.2f}" for c, v in row["predicted"].items()), flush=True)
    return {"dim": dim, "clips": clips,
            "residual_of_spread": float(rz.projector.encoder.cfg.residual[dim]),
            "data_spread": float(inference.states[:, dim].std())}


def markdown(results: dict, args: argparse.Namespace, command: str) -> str:
    lines = ["# Forward speed: the clip's true mean against the state encoder's predictions", "", f"`{command}`", "",
             f"{args.clips} expert clips per task (the best 64-step window of each seeded reward-inference episode). "
             "Speeds are means over a clip's 64 steps, in the state's units (m/s); 'ratio' is the median over clips "
             "of predicted / true, for clips whose true mean speed exceeds 0.5. 'residual' is the encoder's held-out "
             "error on that dimension, as a share of the data's spread.", "",
             "| domain | task | residual | true | " + " | ".join(f"{c} (ratio)" for c in args.conditions) + " |",
             "|---|---|---|---|" + "---|" * len(args.conditions)]
    for (domain, task), row in results.items():
        true = np.array([c["true"] for c in row["clips"]])
        cells = []
        for condition in args.conditions:
            pred = np.array([c["predicted"][condition] for c in row["clips"]])
            moving = np.abs(true) > 0.5
            ratio = f"{np.median(pred[moving] / true[moving]):.2f}" if moving.any() else "-"
            cells.append(f"{pred.mean():.2f} ({ratio})")
        lines.append(f"| {domain} | {task} | {row['residual_of_spread']:.2f} | {true.mean():.2f} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", choices=DOMAINS, default=list(DOMAINS))
    p.add_argument("--clips", type=int, default=4)
    p.add_argument("--episodes", type=int, default=5, help="reward-inference episodes that set the clip floor")
    p.add_argument("--seed", type=int, default=171000, help="clip i of a domain's task j: episode seed + 100 i + j")
    p.add_argument("--min-clip-share", type=float, default=0.5)
    p.add_argument("--conditions", nargs="+", choices=list(CONDITIONS),
                   default=["dmc-240x320-h264", "default-256", "ours-64"])
    p.add_argument("--name", default="speed_reading")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    torch.set_num_threads(1)
    results = {}
    for domain in args.domains:
        rz = RLZero.load(domain)
        inference = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE, domain)
        for j, task in enumerate(TASKS[domain]):
            results[domain, task] = task_speeds(rz, inference, j, task, args)
    command = (f"python benchmarks/speed_reading.py --domains {' '.join(args.domains)} --clips {args.clips} "
               f"--seed {args.seed} --min-clip-share {args.min_clip_share:g} --conditions {' '.join(args.conditions)}")
    keyed = {f"{d} {t}": r for (d, t), r in results.items()}
    write_results(args.out, args.name, {"command": command, "results": keyed}, markdown(results, args, command))


if __name__ == "__main__":
    main()
