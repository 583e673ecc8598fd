"""Projection quality on held-out clips of every domain: does the projected state carry the true one?

Clips (64 consecutive steps, none of them in the grounding set) are cut from two kinds of episodes of the
committed FB model, with seeds the grounding set never used:

* ``random-z``: pi_z for a z drawn like the grounding set's (uniform on the sphere or B of a training
  state), switched never;
* ``task``: pi_z of reward inference for each of the domain's tasks, the best-rewarded 64-step window
  after step 100 (the model's own expert behaviour).

Each clip is rendered four ways: our fast 64x64 frames, and dm_control's default quality (shadows,
multisampling) at 64, 128 and 256 px, which the query path resizes to 64. Per method and condition:

* ``err``: mean over frames of the L2 distance between projected and true state, in state space
  standardised by the grounding set (per-dimension mean and std); ``oracle`` is the nearest grounding
  state to the true one (the floor for any projection onto the set) and ``random`` a random grounding
  state;
* ``distinct``: distinct projected states per 64-frame clip (the clip itself has 64).

Methods: the default (``state-cnn`` over the grounding set) and, where a frame index is committed
(walker, stickman), the paper's frame-stack retrieval with 8x8 pixels over it.

    python benchmarks/grounding_quality.py [--domains walker cheetah quadruped stickman] [--clips 4]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from _results import with_kept_domains
from rlzero.artifacts import bfm_dir, index_dir
from rlzero.bfm import FBModel
from rlzero.data import Dataset
from rlzero.data.render import render_physics
from rlzero.envs import DOMAINS, get_domain
from rlzero.evaluate.experts import policy_clip
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData
from rlzero.files import atomic_write_text
from rlzero.project.index import ProjectionIndex
from rlzero.project.projection import FrameIndexProjector
from rlzero.project.state_index import StateIndex

RESULTS = Path(__file__).parent / "results"
CONDITIONS = {"ours-64": (64, True), "default-64": (64, False), "default-128": (128, False),
              "default-256": (256, False)}


def held_out_clips(domain: str, model: FBModel, inference: InferenceData, n_random: int, seed: int) -> list:
    """``n_random`` random-z clips and one reward-inference clip per task, seeds from ``seed`` on."""
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    clips = []
    for i in range(n_random):
        if i % 2 == 0:
            z = model.sample_z(1, gen)[0]
        else:
            z = model.project_z(model.backward(inference.states[rng.integers(len(inference.states))]))
        clips.append(("random-z", policy_clip(domain, lambda s, z=z: model.act(s, z), get_domain(domain).spec.tasks[0],
                                              seed=seed + i, label="random z")))
    for j, task in enumerate(get_domain(domain).spec.tasks):
        z = model.reward_inference(inference.states, inference.rewards[task])
        clips.append(("task", policy_clip(domain, lambda s, z=z: model.act(s, z), task, seed=seed + 100 + j,
                                          label="reward inference")))
    return clips


def evaluate(domain: str, args: argparse.Namespace) -> dict:
    model = FBModel.load(bfm_dir(domain), expected_domain=domain)
    inference = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE)
    state_index = StateIndex.load(domain)
    grounding = state_index.grounding.states
    mean, std = grounding.mean(0), grounding.std(0) + 1e-6
    standard = lambda s: (np.asarray(s, np.float32) - mean) / std  # noqa: E731
    g_std = torch.from_numpy(standard(grounding))
    methods = {"state-cnn": state_index}
    if (index_dir(domain) / "manifest.json").exists():
        methods["pixels (frame index)"] = FrameIndexProjector(
            ProjectionIndex.load(Dataset.open(index_dir(domain)), "pixels", kind="chunked"))
    t0 = time.perf_counter()
    clips = held_out_clips(domain, model, inference, args.clips, args.seed)
    rows: dict[str, dict] = {}
    per_clip = []
    rng = np.random.default_rng(args.seed)
    for kind, clip in clips:
        true = standard(clip.states)
        d = torch.cdist(torch.from_numpy(true), g_std)
        oracle = float(d.min(1).values.mean())
        rand = float(np.linalg.norm(standard(grounding[rng.integers(len(grounding), size=len(true))]) - true, axis=1).mean())
        entry = {"kind": kind, "task": clip.task, "seed": clip.episode, "start": clip.start,
                 "mean_reward": clip.mean_reward, "oracle": oracle, "random": rand, "methods": {}}
        for cond, (size, fast) in CONDITIONS.items():
            frames = render_physics(domain, clip.physics, size, fast)
            for name, projector in methods.items():
                proj = projector.project(frames, with_frames=False)
                err = float(np.linalg.norm(standard(proj.states) - true, axis=1).mean())
                entry["methods"][f"{name} | {cond}"] = {"err": err, "distinct": int(len(np.unique(proj.indices))),
                                                       "similarity": float(proj.similarities.mean())}
        per_clip.append(entry)
        print(f"{domain} {clip.task} seed {clip.episode}: oracle {oracle:.2f} random {rand:.2f} " +
              " ".join(f"{k.split(' | ')[0][:5]}/{k.split(' | ')[1]} {v['err']:.2f}" for k, v in entry["methods"].items()),
              flush=True)
    for kind in ("random-z", "task", "all"):
        mine = [c for c in per_clip if kind == "all" or c["kind"] == kind]
        row = {"clips": len(mine), "oracle": float(np.mean([c["oracle"] for c in mine])),
               "random": float(np.mean([c["random"] for c in mine]))}
        for key in mine[0]["methods"]:
            row[key] = {m: float(np.mean([c["methods"][key][m] for c in mine])) for m in ("err", "distinct", "similarity")}
        rows[kind] = row
    return {"domain": domain, "grounding_states": len(grounding), "minutes": (time.perf_counter() - t0) / 60,
            "encoder_training": state_index.encoder.training, "summary": rows, "clips": per_clip,
            "command": f"python benchmarks/grounding_quality.py --domains {domain} --clips {args.clips} --seed {args.seed}"}


def markdown(results: dict) -> str:
    lines = ["# Projection quality on held-out clips (grounding set + state encoder vs frame retrieval)", "",
             "64-step clips of the committed FB models (random z, and reward inference per task: the best "
             "64-step window), with seeds the grounding set never used, rendered ours (fast, 64 px) and at "
             "dm_control's default quality at 64/128/256 px. err: mean L2 between projected and true state in "
             "state space standardised by the grounding set (lower is better); oracle: nearest grounding state "
             "to the true state; random: a random grounding state. distinct: distinct projected states per 64-frame "
             "clip (the clip has 64). Pixels (frame index): the paper's retrieval, 8x8 pixels, k = 3, over the "
             "committed frame index of RND episodes.", ""]
    for domain, r in results.items():
        lines += [f"## {domain}", "", f"`{r['command']}`; {r['grounding_states']:,} grounding states; "
                  f"{r['summary']['all']['clips']} clips.", "",
                  "| clips | method | condition | err | distinct | mean similarity |", "|---|---|---|---|---|---|"]
        for kind in ("random-z", "task", "all"):
            row = r["summary"][kind]
            lines.append(f"| {kind} ({row['clips']}) | oracle | - | {row['oracle']:.2f} | - | - |")
            lines.append(f"| {kind} ({row['clips']}) | random state | - | {row['random']:.2f} | - | - |")
            for key, m in row.items():
                if isinstance(m, dict):
                    name, cond = key.split(" | ")
                    lines.append(f"| {kind} ({row['clips']}) | {name} | {cond} | {m['err']:.2f} | "
                                 f"{m['distinct']:.1f} | {m['similarity']:.3f} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", default=list(DOMAINS))
    p.add_argument("--clips", type=int, default=4, help="random-z clips per domain (plus one per task)")
    p.add_argument("--seed", type=int, default=50_000)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    torch.set_num_threads(1)
    fresh = {d: evaluate(d, args) for d in args.domains}
    path = args.out / "grounding_quality.json"
    results = with_kept_domains(path, "results", fresh, args.domains, DOMAINS)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"results": results}, indent=1))
    atomic_write_text(args.out / "grounding_quality.md", markdown(results))
    print(markdown(results))


if __name__ == "__main__":
    main()
