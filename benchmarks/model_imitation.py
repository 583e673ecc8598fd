"""Do other FB models of a domain execute a clip's z better? Closed-form imitation of the same true states.

``clip_spread.py`` judges the product (projection + imitation) with each model's own expert clips, so two models
are compared on different clips. To judge a change to the model itself (say, training on z's of windows of B,
``FBConfig.z_window_ratio``), this benchmark fixes the clips: the best 64-step windows of the *committed* model's
reward-inference episodes (seeds and the ``--min-clip-share`` rule as in ``clip_spread.py``), and has every model
imitate each clip's true states in closed form. It reports absolute returns (the models' reward-inference returns
beside them, since a fraction of a model's own would reward a model that lost its skill) and, per model, on how many
clips it beats the first model named. Each model's reward inference reads the relabelled sample it was trained
beside (``inference.safetensors`` in its folder, or in the run folder above it): a model fine-tuned on other data
infers poorly from the committed sample (session 33: walk 439 against 773 from its own).

    python benchmarks/model_imitation.py --domain walker --models artifacts/walker/bfm runs/x/model ...
        [--tasks walk stand] [--clips 10] [--episodes 5] [--seed 171000] [--min-clip-share 0.5] [--name ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from _results import write_results
from rlzero.artifacts import bfm_dir
from rlzero.bfm import FBModel
from rlzero.envs import DOMAINS
from rlzero.evaluate.experts import policy_clips
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, inference_beside
from rlzero.imitate import Policy
from video_to_behaviour import TASKS

RESULTS = Path(__file__).parent / "results"


def run_task(domain: str, j: int, task: str, committed: FBModel, inference: InferenceData,
             models: dict[str, tuple[FBModel, InferenceData]], args: argparse.Namespace) -> dict:
    """Every model's closed-form return on the committed model's clips of one task (the expert's reward
    inference reads the committed ``inference`` sample), and each model's own reward inference."""
    z_expert = committed.reward_inference(inference.states, inference.rewards[task])
    expert = Policy(committed, z_expert).rollout(task=task, episodes=args.episodes, seed=1000).mean
    ri = {name: Policy(m, m.reward_inference(sample.states, sample.rewards[task])).rollout(
        task=task, episodes=args.episodes, seed=1000).mean for name, (m, sample) in models.items()}
    clips: list[dict] = []
    for i, clip in enumerate(policy_clips(domain, lambda s: committed.act(s, z_expert), task, expert,
                                          count=args.clips, seed=args.seed + j, min_share=args.min_clip_share)):
        returns = {name: Policy(m, m.imitation_inference(clip.states)).rollout(
            task=task, episodes=args.episodes, seed=1000).mean for name, (m, _) in models.items()}
        clips.append({"clip_seed": clip.episode, "clip_start": clip.start, "returns": returns})
        print(f"{domain} {task} clip {i}: " + ", ".join(f"{n} {r:.0f}" for n, r in returns.items()), flush=True)
    first = next(iter(models))
    return {"expert_reward_inference": expert, "reward_inference": ri, "clips": clips,
            "mean": {n: float(np.mean([c["returns"][n] for c in clips])) for n in models},
            "beats_first": {n: int(sum(c["returns"][n] > c["returns"][first] for c in clips)) for n in models}}


def markdown(results: dict, args: argparse.Namespace, command: str) -> str:
    names = list(next(iter(results.values()))["mean"])
    lines = [f"# Closed-form imitation of the committed {args.domain} model's expert clips, by other models", "",
             f"`{command}`", "",
             f"{args.clips} clips per task (the best 64-step window of each seeded reward-inference episode of the "
             f"committed model; episodes whose window earned under {args.min_clip_share:g} of its reward-inference "
             f"return a step were replaced); every model imitates each clip's true states in closed form; mean "
             f"return over {args.episodes} episodes of seed 1000. 'own RI' = the model's reward-inference return "
             f"from the sample it was trained beside; "
             f"'beats' = clips on which it earns more than {names[0]}.", "",
             "| task | model | own RI | closed form of the true states | beats |", "|---|---|---|---|---|"]
    for task, row in results.items():
        for n in names:
            lines.append(f"| {task} | {n} | {row['reward_inference'][n]:.0f} | {row['mean'][n]:.0f} "
                         f"| {row['beats_first'][n]} of {len(row['clips'])} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domain", choices=DOMAINS, required=True)
    p.add_argument("--models", nargs="+", type=Path, required=True, help="FB model folders; the first is the "
                   "reference every other is counted against")
    p.add_argument("--tasks", nargs="*", default=[], help="only these tasks (default: the domain's)")
    p.add_argument("--clips", type=int, default=10)
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=171000, help="clip i of task j: episode seed + 100 i + j")
    p.add_argument("--min-clip-share", type=float, default=0.5)
    p.add_argument("--name", default="model_imitation")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    tasks = TASKS[args.domain]
    unknown = set(args.tasks) - set(tasks)
    if unknown:
        p.error(f"{args.domain} has no task {sorted(unknown)}; it has {tasks}")
    torch.set_num_threads(1)
    models = {str(path): (FBModel.load(path, expected_domain=args.domain),
                          InferenceData.load(inference_beside(path), args.domain)) for path in args.models}
    committed = FBModel.load(bfm_dir(args.domain), expected_domain=args.domain)
    inference = InferenceData.load(bfm_dir(args.domain) / INFERENCE_FILE, args.domain)
    start = time.perf_counter()
    results = {task: run_task(args.domain, j, task, committed, inference, models, args)
               for j, task in enumerate(tasks) if not args.tasks or task in args.tasks}
    command = (f"python benchmarks/model_imitation.py --domain {args.domain} --models {' '.join(map(str, args.models))}"
               + (f" --tasks {' '.join(args.tasks)}" if args.tasks else "")
               + f" --clips {args.clips} --episodes {args.episodes} --seed {args.seed}"
               f" --min-clip-share {args.min_clip_share:g} --name {args.name}")
    write_results(args.out, args.name, {"command": command, "minutes": (time.perf_counter() - start) / 60,
                                        "results": results}, markdown(results, args, command))


if __name__ == "__main__":
    main()
