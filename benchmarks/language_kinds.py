"""Which kinds of prompt the default route does from fresh starts: every benchmark prompt of a domain, grouped by
the kind of its success check (standing, walking, lying on the back, ...).

`language.py` scores a set of prompts once each; this reads the whole benchmark at once, from starts no decision
was scored on, and says which kinds of request a user can expect to work. Each prompt's behaviours-route z
(exactly as `rlzero prompt` gives it) is rolled out from ``--episodes`` resets and checked on steps 500-1000, as in
`language.py`. Every prompt in it has been run before (most decided a change), so read the rates as how the
committed code does on familiar wordings from unfamiliar starts, not as held-out numbers.

Starts: ``--starts shared`` resets every prompt from the same seeds (``--seed``, ``--seed`` + 1, ...), as
`language.py` does, and rolls each distinct z out once; ``--starts per-prompt`` (default) draws each prompt's seeds
from its words. Shared starts make every prompt's episodes one draw of three starts: the walker code passed its
stand prompts 95 of 201 times from 216100-216102 and 178 of 243 from 216600-216602 (session 44's code).

    python benchmarks/language_kinds.py [--domains walker stickman] [--seed 216600] [--episodes 3]
        [--starts per-prompt|shared] [--splits heldout35 ...]
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from _results import with_kept_domains, write_results
from language import RESULTS, SPLITS, Prompt, prompts, start_seed

from rlzero.envs import DOMAINS
from rlzero.evaluate.rollout import rollout
from rlzero.language.features import clip_of_physics
from rlzero.pipeline import RLZero


def kind(p: Prompt) -> str:
    """The check's name: ``standing(w)`` and ``standing(s)`` are one kind; the paper prompts' one-off checks
    (written inline, "Strut like a horse") are one kind, "other"."""
    name = p.check.__qualname__.split(".")[0]
    return "other" if name == "prompts" else name


def evaluate(domain: str, items: list[Prompt], seed: int, episodes: int, per_prompt: bool) -> dict:
    rz = RLZero.load(domain)
    runs: dict[tuple[bytes, int], list] = {}
    rows = []
    for p in items:
        z = rz.from_prompt(p.text, with_frames=False).z.astype(np.float32)
        first = start_seed(seed, p, per_prompt)
        if (z.tobytes(), first) not in runs:
            zs = np.repeat(z[None], episodes, 0)
            r = rollout(domain, lambda s, zs=zs: rz.model.act(s, zs), episodes=episodes, seed=first, steps=1000)
            runs[z.tobytes(), first] = [clip_of_physics(domain, r.physics[e, 500:]) for e in range(episodes)]
        passed = sum(bool(p.check(c)) for c in runs[z.tobytes(), first])
        rows.append({"split": p.split, "prompt": p.text, "kind": kind(p), "passed": passed})
        print(f"{domain} {p.split:9s} {kind(p):16s} {passed}/{episodes} {p.text!r}", flush=True)
    kinds: dict[str, dict] = defaultdict(lambda: {"prompts": 0, "passed": 0})
    for row in rows:
        kinds[row["kind"]]["prompts"] += 1
        kinds[row["kind"]]["passed"] += row["passed"]
    table = {k: {**v, "rate": v["passed"] / (episodes * v["prompts"])} for k, v in sorted(kinds.items())}
    return {"kinds": table, "rows": rows, "seed": seed, "episodes": episodes, "rollout_sets": len(runs),
            "starts": "per-prompt" if per_prompt else "shared",
            "rate": sum(r["passed"] for r in rows) / (episodes * len(rows))}


def markdown(results: dict, command: str, splits: list[str] | None) -> str:
    which = (f"the prompts of {', '.join(splits)}" if splits else
             "every benchmark prompt; they are not held out (most have decided a change)")
    out = ["# Which kinds of prompt work from fresh starts (behaviours route)", "",
           f"Each prompt's z rolled out from fresh starts and checked on steps 500-1000; this run read {which}.", ""]
    for domain, res in results.items():
        # a domain kept from an earlier run keeps the command that made it
        out += [f"## {domain}: {res['rate']:.0%} of {len(res['rows'])} prompts x {res['episodes']} episodes "
                f"(seed {res['seed']}, {res['starts']} starts, {res['rollout_sets']} rollout sets)", "",
                f"Command: `{res.get('command', command)}`.", "",
                "| kind of prompt | prompts | passed | rate |", "|---|---|---|---|"]
        ranked = sorted(res["kinds"].items(), key=lambda kv: (-kv[1]["prompts"], kv[0]))
        out += [f"| {k} | {v['prompts']} | {v['passed']}/{v['prompts'] * res['episodes']} | {v['rate']:.0%} |"
                for k, v in ranked]
        out.append("")
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--domains", nargs="+", default=list(DOMAINS), choices=list(DOMAINS))
    p.add_argument("--seed", type=int, default=216600, help="first reset seed (fresh starts: not 0-2)")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--starts", choices=("per-prompt", "shared"), default="per-prompt")
    p.add_argument("--splits", nargs="+", choices=SPLITS, help="only these sets (default: every prompt)")
    p.add_argument("--out", default=str(RESULTS))
    p.add_argument("--name", default="language_kinds")
    args = p.parse_args()
    if args.episodes < 1:
        raise SystemExit("--episodes must be at least 1")
    torch.set_num_threads(1)
    command = "python benchmarks/language_kinds.py " + " ".join(sys.argv[1:])
    fresh = {d: {**evaluate(d, [x for x in prompts() if x.domain == d and (not args.splits or x.split in args.splits)],
                            args.seed, args.episodes, args.starts == "per-prompt"), "command": command}
             for d in args.domains}
    path = Path(args.out) / f"{args.name}.json"
    results = with_kept_domains(path, "results", fresh, args.domains, DOMAINS)
    write_results(path.parent, args.name, {"results": results, "command": command},
                  markdown(results, command, args.splits))


if __name__ == "__main__":
    main()
