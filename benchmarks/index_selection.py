"""Which episodes should the small committed index hold? Reward-free coverage selections vs the first ones.

Usage: python benchmarks/index_selection.py [--dataset data/walker-rnd] [--episodes 10] [--tasks stand walk]
       [--selections frames states first]

The committed index (``rlzero publish-index``) ships only a few rendered episodes, and a projection can
only return states it holds. For each selection rule this cuts an index of ``--episodes`` episodes out of
the dataset's rendered ones and measures

* state coverage: the mean distance (standardised state space) from 4000 states of all rendered
  episodes to their nearest state in the index (lower is better), and the same to their nearest state
  among every 10th step of the index (what the selection optimises);
* the video path's return: for each task, one rollout of the committed FB model's zero-shot policy is the
  expert; ``--clips`` windows of it (32 frames, every 2 steps) are projected onto the index and imitated
  in closed form, and each z is rolled out ``--rollouts`` times on the true reward.

Writes benchmarks/results/index_selection_<domain>_<episodes>.json and .md.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.data import Dataset  # noqa: E402
from rlzero.data.render import render_physics  # noqa: E402
from rlzero.evaluate.rollout import rollout  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, zero_shot  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402
from rlzero.pipeline import RLZero  # noqa: E402
from rlzero.project.publish import (  # noqa: E402
    SELECTIONS,
    nearest_distances,
    publish_index,
    standardised_sample,
)

RESULTS = Path(__file__).parent / "results"
CLIP, STRIDE = 32, 2


def coverage(pool: np.ndarray, index_states: np.ndarray, refs: int = 4000) -> float:
    """Mean distance from ``refs`` pool states to their nearest index state, standardised by the pool."""
    ref, mean, std = standardised_sample(pool, refs, seed=1)
    return float(nearest_distances(ref, (index_states - mean) / std).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dataset", type=Path, default=Path("data/walker-rnd"))
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--tasks", nargs="+", default=["stand", "walk"])
    parser.add_argument("--clips", type=int, default=3, help="windows of each expert episode")
    parser.add_argument("--rollouts", type=int, default=5, help="rollouts per z")
    parser.add_argument("--seed", type=int, default=777, help="the expert episode's seed")
    parser.add_argument("--selections", nargs="+", choices=SELECTIONS, default=list(SELECTIONS))
    args = parser.parse_args()
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    ds = Dataset.open(args.dataset)
    domain, length = ds.domain, ds.manifest.episode_length
    pool = np.concatenate([ds.read("state", e * length, (e + 1) * length) for e in ds.rendered_episodes])
    data = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE)
    experts = {t: zero_shot(RLZero.load(domain).model, data, t, episodes=1, seed=args.seed) for t in args.tasks}
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for select in args.selections:
            folder = publish_index(args.dataset, Path(tmp) / select, episodes=args.episodes, select=select)
            index = Dataset.open(folder)
            states = index.load(keys=("state",))["state"]
            rz = RLZero.load(domain, index_dataset=folder)
            row: dict = {"episodes": index.manifest.explorer, "coverage_all_steps": coverage(pool, states),
                         "coverage_every_10th": coverage(pool, states[::10]), "tasks": {}}
            for task, expert in experts.items():
                physics = expert.physics[0]
                starts = np.linspace(100, len(physics) - (CLIP - 1) * STRIDE - 2, args.clips).round().astype(int)
                returns, cosines = [], []
                for s in starts:
                    result = rz.from_video(render_physics(domain, physics[s : s + (CLIP - 1) * STRIDE + 1 : STRIDE]))
                    cosines.append(float(result.projection.similarities.mean()))
                    returns.append(rollout(domain, lambda x, z=result.z: rz.model.act(x, z), task=task,
                                           episodes=args.rollouts, seed=0).mean)
                row["tasks"][task] = {"expert_return": expert.mean, "returns": returns,
                                      "mean_return": float(np.mean(returns)), "mean_cosine": float(np.mean(cosines))}
                print(select, task, json.dumps(row["tasks"][task]), flush=True)
            results[select] = row
    out = {"dataset": str(args.dataset), "rendered_episodes": len(ds.rendered_episodes), "episodes": args.episodes,
           "clips": args.clips, "rollouts": args.rollouts, "expert_seed": args.seed,
           "seconds": round(time.perf_counter() - t0, 1), "results": results}
    RESULTS.mkdir(parents=True, exist_ok=True)
    name = f"index_selection_{domain}_{args.episodes}"
    atomic_write_text(RESULTS / f"{name}.json", json.dumps(out, indent=2))
    lines = [f"# Index selection ({domain}): {args.episodes} of {len(ds.rendered_episodes)} rendered episodes", "",
             f"`python benchmarks/index_selection.py --dataset {args.dataset} --episodes {args.episodes} --tasks "
             f"{' '.join(args.tasks)} --clips {args.clips} --rollouts {args.rollouts} --selections "
             f"{' '.join(args.selections)}`. State coverage: mean standardised "
             "distance from 4000 dataset states to the nearest index state (lower is better). Return: a zero-shot "
             f"expert rollout's {args.clips} windows projected onto the index and imitated, {args.rollouts} rollouts "
             "each, true reward (the expert's own return in brackets).", "",
             "| selection | state coverage (all steps) | state coverage (every 10th) | "
             + " | ".join(f"{t} return | {t} cosine" for t in args.tasks) + " |",
             "|---|---|---|" + "---|---|" * len(args.tasks)]
    for select, row in results.items():
        cells = [f"{row['coverage_all_steps']:.3f}", f"{row['coverage_every_10th']:.3f}"]
        for task in args.tasks:
            r = row["tasks"][task]
            cells += [f"{r['mean_return']:.1f} ({r['expert_return']:.0f})", f"{r['mean_cosine']:.3f}"]
        lines.append(f"| {select} | " + " | ".join(cells) + " |")
    lines += [""] + [f"- {select}: {row['episodes']}" for select, row in results.items()]
    atomic_write_text(RESULTS / f"{name}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
