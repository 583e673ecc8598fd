"""Zero-shot return against gradient steps, from the evaluations logged while training.

Usage: python benchmarks/learning_curve.py [--domain walker]

Reads artifacts/<domain>/bfm/train_eval.csv (written by `rlzero train --eval-every N`, copied by
`rlzero publish-model`): every N steps, z inferred from the relabelled sample for each task and pi_z
rolled out (2 episodes by default). Writes benchmarks/results/learning_curve_<domain>.png and .md.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import numpy as np  # noqa: E402

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.bfm import FBModel  # noqa: E402
from rlzero.files import atomic_path, atomic_write_text  # noqa: E402

RESULTS = Path(__file__).parent / "results"


def trailing_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Mean of each value and the ``window - 1`` before it (fewer at the start): a few episodes per
    evaluation make single points noisy, the trend is what the curve is for."""
    sums = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(idx - window, 0)
    return (sums[idx] - sums[lo]) / (idx - lo)


def data_switches(domain: str) -> list[int]:
    """Gradient steps where the model's training record starts a new stretch (other data, or a warm start)."""
    record = FBModel.load(bfm_dir(domain), expected_domain=domain).provenance
    return [int(part["from_step"]) for part in record.get("data", []) if part.get("from_step")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domain", default="walker")
    parser.add_argument("--window", type=int, default=3, help="evaluations averaged by the plotted line")
    args = parser.parse_args()
    path = bfm_dir(args.domain) / "train_eval.csv"
    if not path.exists():
        raise SystemExit(f"{path} is missing: train with --eval-every and publish the run")
    with path.open() as f:
        rows = list(csv.DictReader(f))
    tasks = [k for k in rows[0] if k != "step"]
    steps = [int(r["step"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    for task in tasks:
        values = np.array([float(r[task]) for r in rows])
        (line,) = ax.plot(steps, values, marker="o", linestyle="none", alpha=0.35)
        ax.plot(steps, trailing_mean(values, args.window), color=line.get_color(), label=task)
    switches = data_switches(args.domain)
    for i, step in enumerate(switches):
        ax.axvline(step, color="grey", linestyle="--", linewidth=1, label="warm start / new data" if i == 0 else None)
    ax.set_xlabel("gradient steps")
    ax.set_ylabel("zero-shot return (ground truth)")
    ax.set_title(f"{args.domain}: FB cpu preset, reward inference during training\n"
                 f"(dots: one evaluation; lines: mean of the last {args.window})", fontsize=10)
    ax.legend()
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    with atomic_path(RESULTS / f"learning_curve_{args.domain}.png") as tmp:
        fig.savefig(tmp, dpi=100)
    lines = [f"# Learning curve, {args.domain}", "", f"`python benchmarks/learning_curve.py --domain {args.domain}`", ""]
    if switches:
        lines += [f"The training record starts a new stretch (warm start or other data) at step(s) "
                  f"{', '.join(map(str, switches))}; see the model's config.json.", ""]
    lines += ["| step | " + " | ".join(tasks) + " |", "|---|" + "---|" * len(tasks)]
    lines += [f"| {s} | " + " | ".join(f"{float(r[t]):.1f}" for t in tasks) + " |" for s, r in zip(steps, rows)]
    atomic_write_text(RESULTS / f"learning_curve_{args.domain}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
