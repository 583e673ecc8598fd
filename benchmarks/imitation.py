"""Imitation from expert states with the committed FB models: closed form vs the discriminator variant.

Usage: python benchmarks/imitation.py [--domains walker ...] [--episodes 5] [--demo zero-shot|task-agent]

The demonstration of a task is one episode of a high-return policy, by ``--demo``:

* ``zero-shot``: one rollout of pi_z for the zero-shot reward-inferred z (the ratio measures how well
  imitation recovers the model's own behaviour from its states alone);
* ``task-agent``: the highest-return episode (of 100 spread over the replay) of an actor-critic trained
  online on the task's reward, ``<data-root>/<domain>-<task>`` (``rlzero collect --explorer task:<task>``);
  tasks without such a replay are skipped.

From the demonstration's states only, z is inferred (a) in closed form, z = normalise(mean B(s)) (RLZero),
and (b) with the Theorem 1 discriminator, z = normalise(E_rho[nu(s) B(s)]); pi_z is rolled out and its
true return reported as a fraction of the demonstration's. Writes benchmarks/results/imitation.json and
.md; domains not asked for keep the rows (and command) of the run that last measured them.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.bfm import FBModel  # noqa: E402
from rlzero.bfm.discriminator import discriminator_imitation_inference  # noqa: E402
from rlzero.data import Dataset  # noqa: E402
from rlzero.envs import DOMAINS, get_domain  # noqa: E402
from rlzero.evaluate.experts import find_expert_episode  # noqa: E402
from rlzero.evaluate.rollout import rollout  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, zero_shot  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402

from _results import with_kept_domains  # noqa: E402

RESULTS = Path(__file__).parent / "results"
DEMOS = ("zero-shot", "task-agent")


def demonstration(args, model: FBModel, data: InferenceData, domain: str, task: str) -> dict | None:
    """The demonstration's states, return and source, or None where ``--demo task-agent`` has no replay."""
    if args.demo == "zero-shot":
        demo = zero_shot(model, data, task, episodes=1, seed=777)
        return {"states": demo.states[0], "return": demo.mean, "source": "zero-shot rollout (seed 777)"}
    folder = args.data_root / f"{domain}-{task}"
    if not (folder / "manifest.json").exists():
        print(f"{domain}/{task}: no task-agent replay at {folder}, skipped")
        return None
    episode, states, ret = find_expert_episode(Dataset.open(folder), task)
    return {"states": states, "return": ret, "source": f"task agent: {folder.name} episode {episode}"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domains", nargs="+", default=list(DOMAINS))
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--demo", choices=DEMOS, default="zero-shot")
    parser.add_argument("--data-root", type=Path, default=Path("data"), help="holds the <domain>-<task> replays")
    args = parser.parse_args()
    command = " ".join(["python benchmarks/imitation.py", *sys.argv[1:]])
    results: dict[str, dict] = {}
    for domain in args.domains:
        folder = bfm_dir(domain)
        if not (folder / "config.json").exists():
            print(f"{domain}: no model at {folder}, skipped")
            continue
        model = FBModel.load(folder, expected_domain=domain)
        data = InferenceData.load(folder / INFERENCE_FILE)
        tasks = {}
        for task in get_domain(domain).spec.tasks:
            demo = demonstration(args, model, data, domain, task)
            if demo is None:
                continue
            zs = {
                "closed_form": model.imitation_inference(demo["states"]),
                "discriminator": discriminator_imitation_inference(model, demo["states"], data.states),
            }
            row = {"demo_return": demo["return"], "demo_source": demo["source"]}
            for name, z in zs.items():
                r = rollout(domain, lambda s, z=z: model.act(s, z), task=task, episodes=args.episodes, seed=0)
                row[name] = {"mean": r.mean, "std": r.std,
                             "fraction": r.mean / demo["return"] if demo["return"] > 0 else float("nan")}
            tasks[task] = row
            print(domain, task, json.dumps(row))
        results[domain] = {"command": command, "demo": args.demo, "episodes": args.episodes,
                           "model_steps": model.provenance.get("steps"), "tasks": tasks}
    previous = RESULTS / "imitation.json"
    results = with_kept_domains(previous, "domains", results, args.domains, DOMAINS)
    RESULTS.mkdir(parents=True, exist_ok=True)
    atomic_write_text(previous, json.dumps({"domains": results}, indent=2))
    lines = ["# Imitation from expert states (fraction of the demonstration's return)", "",
             "From the demonstration's states only, z is inferred in closed form (RLZero) or with the Theorem 1 "
             "discriminator; pi_z's true return over the command's episodes is divided by the demonstration's.",
             "", "| domain | task | demonstration | demo return | closed form | fraction | discriminator | fraction "
             "| model steps | command |", "|---|---|---|---|---|---|---|---|---|---|"]
    for domain, d in results.items():
        for task, r in d["tasks"].items():
            cf, dc = r["closed_form"], r["discriminator"]
            lines.append(f"| {domain} | {task} | {r['demo_source']} | {r['demo_return']:.1f} "
                         f"| {cf['mean']:.1f} +- {cf['std']:.1f} | {cf['fraction']:.2f} | {dc['mean']:.1f} +- "
                         f"{dc['std']:.1f} | {dc['fraction']:.2f} | {d['model_steps']} | `{d['command']}` |")
    atomic_write_text(RESULTS / "imitation.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
