"""``make demo``: the main job on an embedded default, offline, in a few minutes on two CPU cores.

At this stage of the project the main job is the data foundation: collect a short reward-free walker
dataset with RND, render its frames from the stored physics, relabel it for every walker task, and write
a frame strip of all four domains and a video of the collected data.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import imageio.v2 as imageio  # noqa: E402
import numpy as np  # noqa: E402

from .data.collect import collect  # noqa: E402
from .data.render import render_dataset  # noqa: E402
from .envs import DOMAINS, make  # noqa: E402


def domain_strip(seed: int = 0, steps: int = 40) -> np.ndarray:
    """One frame of every domain after a few random actions, side by side."""
    frames = []
    rng = np.random.default_rng(seed)
    for name in DOMAINS:
        env = make(name, seed=seed)
        env.reset()
        for _ in range(steps):
            env.step(rng.uniform(-1, 1, env.spec.action_dim))
        frames.append(env.render())
    return np.concatenate(frames, axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("outputs/demo"))
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    out: Path = args.out
    dataset = out / "walker-rnd"
    if dataset.exists():
        shutil.rmtree(dataset)
    out.mkdir(parents=True, exist_ok=True)

    collect("walker", "rnd", args.steps, dataset, seed=0)
    ds = render_dataset(dataset, workers=2)
    physics = ds.load(keys=("physics",))["physics"]
    env = make("walker")
    returns = {task: float(env.reward(task, physics).sum() / ds.num_episodes) for task in env.spec.tasks}
    imageio.mimwrite(out / "walker_data.mp4", ds.frames(0, 1000)[::2], fps=20)
    imageio.imwrite(out / "domains.png", np.kron(domain_strip(), np.ones((2, 2, 1), np.uint8)))
    summary = {"dataset": str(dataset), "steps": ds.num_steps, "episodes": ds.num_episodes,
               "relabelled_return_per_episode": returns}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}/walker_data.mp4, {out}/domains.png, {out}/summary.json")


if __name__ == "__main__":
    main()
