"""Zero-shot returns of the committed FB models: reward inference from relabelled data, ground-truth score.

Usage: python benchmarks/zero_shot.py [--domains walker stickman ...] [--episodes 10] [--ray [--workers N]]

For every task of every domain with a model in artifacts/<domain>/bfm: z = normalise(E[r(s) B(s)]) over the
shipped relabelled subsample (the paper's z), and the same from mean-centred rewards (``reward_inference``'s
``center``), pi_z rolled out for ``--episodes`` seeded episodes, mean +- std of the true return. The floors
are those of the BFM issue. Writes benchmarks/results/zero_shot.json and .md; rows of domains not named in
``--domains`` are kept from the last run. ``--ray`` (``--ray-address``, or ``RLZERO_RAY_ADDRESS``) runs every
(domain, task) cell as a Ray task on ``--workers`` CPUs: the same seeds, so the same numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.bfm import FBModel  # noqa: E402
from rlzero.envs import DOMAINS, get_domain  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, zero_shot  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402

from _results import with_kept_domains  # noqa: E402

RESULTS = Path(__file__).parent / "results"
FLOORS = {
    ("walker", "stand"): 600, ("walker", "walk"): 300, ("walker", "run"): 150, ("cheetah", "run"): 200,
    ("quadruped", "stand"): 500, ("quadruped", "walk"): 300, ("stickman", "stand"): 400,
}


def train_facts(folder: Path, model: FBModel) -> dict[str, float | str]:
    """Gradient steps and wall time from the published training log, and the explorers of the datasets the
    model trained on last (``rnd``, or e.g. ``rnd + task:run`` where task replay topped it up), from its
    provenance (``not recorded`` for models older than that record)."""
    parts = model.provenance.get("data", [])
    facts: dict[str, float | str] = {}
    if parts:
        last = parts[-1]["datasets"]
        facts["data"] = " + ".join(d["explorer"] for d in last) if isinstance(last, list) else str(last)
    log = folder / "train_log.csv"
    if not log.exists():
        return facts
    rows = [line.split(",") for line in log.read_text().splitlines()]
    head = rows[0]
    steps = [int(float(r[head.index("step")])) for r in rows[1:]]
    rates = [float(r[head.index("steps_per_s")]) for r in rows[1:]]
    seconds = sum((b - a) / rate for a, b, rate in zip([0, *steps[:-1]], steps, rates))
    return {**facts, "gradient_steps": steps[-1], "train_minutes": seconds / 60}


def cell(domain: str, task: str, episodes: int) -> dict:
    """One task's reward-inference returns, plain and centred (a Ray task with ``--ray``)."""
    folder = bfm_dir(domain)
    model = FBModel.load(folder, expected_domain=domain)
    data = InferenceData.load(folder / INFERENCE_FILE, domain)
    start = time.perf_counter()
    r = zero_shot(model, data, task, episodes=episodes, seed=0)
    c = zero_shot(model, data, task, episodes=episodes, seed=0, center=True)
    return {"mean": r.mean, "std": r.std, "centred_mean": c.mean, "centred_std": c.std,
            "floor": FLOORS.get((domain, task)), "seconds": time.perf_counter() - start}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domains", nargs="+", default=list(DOMAINS))
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--ray", action="store_true", help="run the cells as Ray tasks")
    parser.add_argument("--ray-address", default=os.environ.get("RLZERO_RAY_ADDRESS"))
    parser.add_argument("--workers", type=int, default=2, help="with a local Ray: its CPUs")
    args = parser.parse_args()
    path = RESULTS / "zero_shot.json"
    results: dict[str, dict] = {}
    cells = []
    for domain in args.domains:
        folder = bfm_dir(domain)
        if not (folder / "config.json").exists():
            print(f"{domain}: no model at {folder}, skipped")
            continue
        model = FBModel.load(folder, expected_domain=domain)
        results[domain] = {"train": train_facts(folder, model), "episodes": args.episodes, "tasks": {},
                           "command": f"python benchmarks/zero_shot.py --domains {domain} --episodes {args.episodes}"}
        cells += [(domain, task) for task in get_domain(domain).spec.tasks]
    if args.ray or args.ray_address:
        from rlzero.data.ray_jobs import init_ray

        ray = init_ray(args.ray_address, args.workers)
        remote = ray.remote(num_cpus=1)(cell)
        answers = ray.get([remote.remote(d, t, args.episodes) for d, t in cells])
    else:
        answers = [cell(d, t, args.episodes) for d, t in cells]
    for (domain, task), r in zip(cells, answers):
        results[domain]["tasks"][task] = r
        print(domain, task, f"{r['mean']:.1f} +- {r['std']:.1f}, centred {r['centred_mean']:.1f} +- {r['centred_std']:.1f}")
    results = with_kept_domains(path, "results", results, args.domains, DOMAINS)
    RESULTS.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"results": results}, indent=2))
    lines = ["# Zero-shot returns of the committed FB models (reward inference, ground-truth return)", "",
             "Mean +- std over each row's episodes (seeds 0..n-1). `return`: the paper's z = normalise(E[r B]); "
             "`centred`: the same from r - E[r], which changes no policy's ranking in DMC's episodes but drops "
             "the E[r] E[B] pull toward the data's average state. `met` compares each with the floor. "
             "`train min` is the wall time of the training log's steps on this machine's shared cores. `data`: the "
             "explorers of the datasets trained on (`task:T` is the replay of an agent trained on task T's reward, "
             "topping up the RND data as the paper did for stickman).", "",
             "| domain | task | return | centred | floor | met (return / centred) | data | gradient steps | "
             "train min | command |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for domain, d in results.items():
        for task, r in d["tasks"].items():
            floor = r["floor"]
            met = "" if floor is None else " / ".join("yes" if m >= floor else "**no**"
                                                      for m in (r["mean"], r["centred_mean"]))
            minutes = d["train"].get("train_minutes")
            lines.append(f"| {domain} | {task} | {r['mean']:.1f} +- {r['std']:.1f} | "
                         f"{r['centred_mean']:.1f} +- {r['centred_std']:.1f} | {floor or ''} | {met} | "
                         f"{d['train'].get('data', '')} | "
                         f"{d['train'].get('gradient_steps', '')} | {'' if minutes is None else round(minutes)} | "
                         f"`{d.get('command', '')}` |")
    atomic_write_text(RESULTS / "zero_shot.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
