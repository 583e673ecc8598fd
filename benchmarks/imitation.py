"""Imitation from expert states with the committed FB models: closed form vs the discriminator variant.

Usage: python benchmarks/imitation.py [--domains walker ...] [--episodes 5]

The demonstration for a task is one rollout of the best policy at hand for it: pi_z of the zero-shot
reward-inferred z (no other expert exists in this project yet, so the ratio measures how well imitation
recovers that behaviour from its states alone). From the demonstration's states only, z is inferred
(a) in closed form, z = normalise(mean B(s)) (RLZero), and (b) with the Theorem 1 discriminator,
z = normalise(E_rho[nu(s) B(s)]); pi_z is rolled out and its true return reported as a fraction of the
demonstration's. Writes benchmarks/results/imitation.json and .md.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.bfm import FBModel  # noqa: E402
from rlzero.bfm.discriminator import discriminator_imitation_inference  # noqa: E402
from rlzero.envs import DOMAINS, get_domain  # noqa: E402
from rlzero.evaluate.rollout import rollout  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, zero_shot  # noqa: E402

RESULTS = Path(__file__).parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domains", nargs="+", default=list(DOMAINS))
    parser.add_argument("--episodes", type=int, default=5)
    args = parser.parse_args()
    results: dict[str, dict] = {}
    for domain in args.domains:
        folder = bfm_dir(domain)
        if not (folder / "config.json").exists():
            print(f"{domain}: no model at {folder}, skipped")
            continue
        model = FBModel.load(folder, expected_domain=domain)
        data = InferenceData.load(folder / INFERENCE_FILE)
        results[domain] = {}
        for task in get_domain(domain).spec.tasks:
            demo = zero_shot(model, data, task, episodes=1, seed=777)
            expert_states = demo.states[0]
            zs = {
                "closed_form": model.imitation_inference(expert_states),
                "discriminator": discriminator_imitation_inference(model, expert_states, data.states),
            }
            row = {"demo_return": demo.mean}
            for name, z in zs.items():
                r = rollout(domain, lambda s, z=z: model.act(s, z), task=task, episodes=args.episodes, seed=0)
                row[name] = {"mean": r.mean, "std": r.std,
                             "fraction": r.mean / demo.mean if demo.mean > 0 else float("nan")}
            results[domain][task] = row
            print(domain, task, json.dumps(row))
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "imitation.json").write_text(json.dumps({"episodes": args.episodes, "results": results}, indent=2))
    lines = ["# Imitation from expert states (fraction of the demonstration's return)", "",
             f"`python benchmarks/imitation.py --episodes {args.episodes}`; the demonstration is one rollout of "
             "the zero-shot reward-inferred policy.", "",
             "| domain | task | demo return | closed form | fraction | discriminator | fraction |",
             "|---|---|---|---|---|---|---|"]
    for domain, tasks in results.items():
        for task, r in tasks.items():
            cf, dc = r["closed_form"], r["discriminator"]
            lines.append(f"| {domain} | {task} | {r['demo_return']:.1f} | {cf['mean']:.1f} +- {cf['std']:.1f} | "
                         f"{cf['fraction']:.2f} | {dc['mean']:.1f} +- {dc['std']:.1f} | {dc['fraction']:.2f} |")
    (RESULTS / "imitation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
