"""Coverage of RND against uniform random actions on the same step budget, per domain.

Usage: python benchmarks/coverage.py --rnd data/walker-rnd --random data/walker-random [--steps 200000]

``--labels A B --name STEM`` compares any two datasets under other names (e.g. an RND run on N Ray workers
against one on 1).

Both datasets are cut to the same number of steps (the first ``--steps``). Reported per explorer: the share
of steps in a rare, task-relevant state (torso upright and high; for cheetah, moving fast), the mean of every task's
reward relabelled from physics, and the number of occupied cells of a 2-D PCA projection fitted on both
datasets together (a 40x40 grid over the joint range). Writes benchmarks/results/coverage_<domain>.json,
.md and .png.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rlzero.data import Dataset  # noqa: E402
from rlzero.envs import make  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402

RESULTS = Path(__file__).parent / "results"
GRID = 40


RARE_POSE = {
    "walker": "torso upright and high",
    "stickman": "torso upright and high",
    "quadruped": "torso upright and high",
    "cheetah": "moving faster than 1 m/s",
}


def rare_pose(domain: str, env, physics: np.ndarray) -> np.ndarray:
    """Per step: the body in a state its tasks need and random actions seldom reach (``RARE_POSE``).

    Walker, stickman and quadruped: torso upright (cos > 0.9) and in the top band of a standing body's
    height. Cheetah cannot fall, so its rare states are fast ones (the run tasks pay for speed).
    """
    p = env.physics

    def check() -> bool:
        if domain == "quadruped":
            return bool(p.torso_upright() > 0.9 and p.named.data.xpos["torso", "z"] > 0.45)
        if domain == "cheetah":
            return bool(abs(float(p.named.data.qvel["rootx"][0])) > 1.0)
        return bool(p.torso_upright() > 0.9 and p.torso_height() > 1.0)  # walker and stickman

    return np.asarray(env.map_physics(physics, check), bool)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rnd", type=Path, required=True)
    parser.add_argument("--random", type=Path, required=True)
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--sample", type=int, default=20_000, help="steps sampled for the physics-based metrics")
    parser.add_argument("--labels", nargs=2, default=["rnd", "random"], help="names of the two datasets")
    parser.add_argument("--name", default=None, help="result file stem (default coverage_<domain>)")
    args = parser.parse_args()

    sets = {args.labels[0]: Dataset.open(args.rnd), args.labels[1]: Dataset.open(args.random)}
    domains = {ds.domain for ds in sets.values()}
    if len(domains) != 1:
        raise SystemExit(f"datasets are of different domains: {domains}")
    domain = domains.pop()
    steps = min(args.steps, *(ds.num_steps for ds in sets.values()))
    env = make(domain)
    rng = np.random.default_rng(0)
    idx = np.sort(rng.choice(steps, min(args.sample, steps), replace=False))
    data = {k: ds.load(keys=("state", "physics")) for k, ds in sets.items()}
    states = {k: d["state"][:steps] for k, d in data.items()}

    both = np.concatenate(list(states.values()))
    mean, std = both.mean(0), both.std(0) + 1e-6
    _, _, vt = np.linalg.svd((both[::10] - mean) / std, full_matrices=False)
    proj = {k: ((s - mean) / std) @ vt[:2].T for k, s in states.items()}
    lo, hi = np.percentile(np.concatenate(list(proj.values())), [0.5, 99.5], axis=0)

    result = {"domain": domain, "steps": steps, "sample": len(idx), "rare_pose": RARE_POSE[domain], "explorers": {}}
    for name in sets:
        phys = data[name]["physics"][:steps][idx]
        cells = np.floor((proj[name] - lo) / (hi - lo) * GRID).clip(0, GRID - 1).astype(int)
        result["explorers"][name] = {
            "rare_pose_share": float(rare_pose(domain, env, phys).mean()),
            "pca_cells_occupied": int(len({(a, b) for a, b in cells})),
            "state_std_mean": float(states[name].std(0).mean()),
            "mean_reward": {t: float(env.reward(t, phys).mean()) for t in env.spec.tasks},
        }

    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharex=True, sharey=True)
    for ax, name in zip(axes, sets):
        ax.hist2d(proj[name][:, 0], proj[name][:, 1], bins=GRID, range=[[lo[0], hi[0]], [lo[1], hi[1]]],
                  cmap="viridis", cmin=1)
        r = result["explorers"][name]
        ax.set_title(f"{name}: {r['pca_cells_occupied']} cells, {RARE_POSE[domain]} {r['rare_pose_share']:.1%}")
        ax.set_xlabel("PC 1")
    axes[0].set_ylabel("PC 2")
    fig.suptitle(f"{domain}: visited states, first {steps} steps (PCA of standardised states)")
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    stem = args.name or f"coverage_{domain}"
    fig.savefig(RESULTS / f"{stem}.png", dpi=100)

    atomic_write_text(RESULTS / f"{stem}.json", json.dumps(result, indent=2))
    tasks = env.spec.tasks
    lines = [
        f"# Coverage, {domain}, first {steps} steps per explorer",
        "",
        f"`python benchmarks/coverage.py --rnd {args.rnd} --random {args.random} --steps {args.steps}"
        + (f" --labels {' '.join(repr(x) for x in args.labels)} --name {stem}`" if args.name else "`"),
        "",
        f"| explorer | {RARE_POSE[domain]} | PCA cells (of 1600) | " + " | ".join(f"mean r {t}" for t in tasks) + " |",
        "|---|---|---|" + "---|" * len(tasks),
    ]
    for name, r in result["explorers"].items():
        lines.append(f"| {name} | {r['rare_pose_share']:.2%} | {r['pca_cells_occupied']} | "
                     + " | ".join(f"{r['mean_reward'][t]:.3f}" for t in tasks) + " |")
    atomic_write_text(RESULTS / f"{stem}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
