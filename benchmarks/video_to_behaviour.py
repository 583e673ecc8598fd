"""Video -> behaviour on ground truth: what a clip of a task earns, as a fraction of reward inference.

For each domain and task, the committed FB model's reward-inference policy (z_r = E[r B], the model's
own zero-shot best for the task's reward) is rolled out; its best-rewarded 64-step window after step 100,
in an episode seeded apart from every evaluation, is the expert clip. The clip is rendered (our 64x64
frames, or dm_control's default quality with ``--condition default-256``) and handed to the product
exactly as a user's video: ``RLZero.load(domain).from_video(frames, method=...)``. pi_z is scored on the
task's true reward over the same episode seeds as z_r. ``fraction`` = return / reward-inference return.

Caveat, plainly: by default the expert is the model's own reward-inference policy, not an independent task
agent, so the clip shows behaviour the model can produce. ``--agent-replay data/quadruped-stand
--agent-episode E`` cuts the clip instead from a task agent's replay (the 64-step window at ``--agent-start``,
not its best one), an agent independent of a model that did not train on that replay; the walker demo clip
(``make demo``) is another such clip.

Methods: the state encoder over the grounding set with each imitation method (closed form, matching,
discriminator, search), and, where a frame index is committed, the previous default (8x8 pixels over it,
discriminator).

    python benchmarks/video_to_behaviour.py [--domains ...] [--episodes 5] [--condition ours-64] [--ray]
        [--methods closed_form matching ...] [--matching-starts resets both] [--matching-variant steps=50 lr=0.1]
        [--tasks stand] [--hold] [--agent-replay data/quadruped-stand --agent-episode 450]

``--ray`` runs the (domain, task) cells as Ray tasks, one CPU each (``--ray-address`` or
``RLZERO_RAY_ADDRESS`` for a cluster).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

import numpy as np
import torch

from _results import with_kept_domains
from rlzero.artifacts import bfm_dir, index_dir
from rlzero.data import Dataset, DatasetError
from rlzero.data.render import render_physics, renderer
from rlzero.envs import DOMAINS
from rlzero.evaluate.experts import policy_clip, replay_clip
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData
from rlzero.files import atomic_write_text
from rlzero.imitate import Policy
from rlzero.imitate.matching import STARTS, MatchingConfig
from rlzero.pipeline import RLZero
from rlzero.project.video import h264_round_trip, to_rgb_frames

RESULTS = Path(__file__).parent / "results"
TASKS = {"walker": ["stand", "walk", "run"], "cheetah": ["run", "walk"], "quadruped": ["stand", "walk"],
         "stickman": ["stand", "walk"]}
FLOORS = {("walker", "stand"), ("walker", "walk"), ("quadruped", "stand"), ("quadruped", "walk"),
          ("stickman", "stand"), ("cheetah", "walk")}
#: how a clip is rendered: name -> (frame size, our fast rendering); "dmc-240x320" is dm_control's own
#: ``Physics.render`` at its default 240x320 through the domain's camera, not square; "-h264": then an mp4 round trip
CONDITIONS = {"ours-64": (64, True), "default-64": (64, False), "default-128": (128, False),
              "default-256": (256, False), "ours-64-h264": (64, True), "default-256-h264": (256, False),
              "dmc-240x320": (240, False), "dmc-240x320-h264": (240, False)}
DMC_WIDTH = 320
METHODS = ("closed_form", "discriminator", "kernel", "matching", "search", "tracking")


def clip_frames(domain: str, physics: np.ndarray, condition: str, hold: bool = False) -> np.ndarray:
    """A clip's frames as a user would bring them under ``condition``; ``hold``: its middle frame for the clip's
    length, a photo-like video of the expert's pose held still."""
    size, fast = CONDITIONS[condition]
    if condition.startswith("dmc-"):
        env = renderer(domain, fast_rendering=False)
        frames = np.stack(env.map_physics(physics, lambda: env.physics.render(size, DMC_WIDTH,
                                                                              camera_id=env.spec.camera_id)))
    else:
        frames = render_physics(domain, physics, size, fast)
    if hold:
        frames = np.repeat(frames[len(frames) // 2][None], len(frames), 0)
    if condition.endswith("-h264"):  # what a user's video is: an mp4 (H.264, imageio's default quality)
        frames = h264_round_trip(frames)
    return frames


def task_row(domain: str, j: int, task: str, args: argparse.Namespace) -> dict:
    """One task's row: reward inference, its expert clip, and every method given the clip (a Ray task
    with ``--ray``; the pipelines load in the worker)."""
    torch.set_num_threads(1)
    rz = RLZero.load(domain)
    old = RLZero.load(domain, encoder="pixels") if (index_dir(domain) / "manifest.json").exists() else None
    inference = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE)
    t0 = time.perf_counter()
    z_r = rz.model.reward_inference(inference.states, inference.rewards[task])
    reference = Policy(rz.model, z_r).rollout(task=task, episodes=args.episodes, seed=args.seed)
    if args.agent_replay:  # a clip of an agent independent of the model, e.g. the task agent of a top-up replay
        clip = replay_clip(Dataset.open(args.agent_replay), task, args.agent_episode, start=args.agent_start)
    else:
        clip = policy_clip(domain, lambda s, z=z_r: rz.model.act(s, z), task, seed=args.seed + 1000 + j,
                           label="reward inference")
    frames = clip_frames(domain, clip.physics, args.condition, hold=args.hold)
    row = {"reward_inference": reference.mean, "clip_mean_reward": clip.mean_reward, "clip_seed": clip.episode,
           "clip_start": clip.start, "floor": 0.9 if (domain, task) in FLOORS else None, "methods": {}}
    runs = [(f"state-cnn, {m}", rz, m) for m in args.methods]
    for change in [{"starts": s} for s in args.matching_starts] + args.matching_variant:
        variant = RLZero.load(domain)  # each variant in its own pipeline, since a pipeline keeps its sample
        variant.matching = dataclasses.replace(MatchingConfig.measured(domain), **change)
        label = ", ".join(f"{k}: {v}" for k, v in change.items())
        runs.append((f"state-cnn, matching ({label})", variant, "matching"))
    if old is not None:
        runs.append(("pixels frame index, discriminator (previous default)", old, "discriminator"))
    for name, pipeline, method in runs:
        start = time.perf_counter()
        result = pipeline.from_video(frames, method=method, with_frames=False)
        request_s = time.perf_counter() - start
        ret = result.policy.rollout(task=task, episodes=args.episodes, seed=args.seed)
        row["methods"][name] = {"return": ret.mean, "std": ret.std, "fraction": ret.mean / reference.mean,
                                "distinct_states": int(len(np.unique(result.projection.indices))),
                                "request_s": request_s, "imitation": result.imitation}
        print(f"{domain} {task}: {name}: {ret.mean:.0f} of {reference.mean:.0f} "
              f"({ret.mean / reference.mean:.2f})", flush=True)

    def imitated(name: str, states: np.ndarray) -> None:
        """A row for ``states`` imitated in closed form, outside the product's projection."""
        ret = Policy(rz.model, rz.model.imitation_inference(states)).rollout(
            task=task, episodes=args.episodes, seed=args.seed)
        row["methods"][name] = {"return": ret.mean, "std": ret.std, "fraction": ret.mean / reference.mean,
                                "distinct_states": int(len(states)), "request_s": 0.0,
                                "imitation": {"method": "closed_form"}}
        print(f"{domain} {task}: {name}: {ret.mean:.0f} of {reference.mean:.0f} "
              f"({ret.mean / reference.mean:.2f})", flush=True)

    if args.predicted:  # the state encoder's predictions imitated as they are, not snapped to the grounding set
        encoder = rz.projector.encoder
        imitated("state-cnn predicted states (not snapped), closed_form",
                 encoder.predict(encoder.prepare(to_rgb_frames(frames))))
    if args.oracle:  # the clip's true states imitated: what a perfect projection would give
        imitated("true states, closed_form (oracle projection)", clip.states)
    row["minutes"] = (time.perf_counter() - t0) / 60
    return row


def task_cells(args: argparse.Namespace) -> list[tuple[str, int, str]]:
    """(domain, task index, task) of every task asked for: ``--tasks`` of each of ``--domains`` (all by default)."""
    return [(d, j, task) for d in args.domains for j, task in enumerate(TASKS[d])
            if not args.tasks or task in args.tasks]


def run_cells(fn, cells: list[tuple[str, int, str]], args: argparse.Namespace) -> list[dict]:
    """``fn(domain, j, task, args)`` of every cell, as Ray tasks of one CPU each with ``--ray`` or ``--ray-address``
    (the pipelines load in the workers)."""
    if not (args.ray or args.ray_address):
        return [fn(d, j, task, args) for d, j, task in cells]
    from rlzero.data.ray_jobs import init_ray

    ray = init_ray(args.ray_address, args.workers)
    remote = ray.remote(num_cpus=1)(fn)
    return ray.get([remote.remote(d, j, task, args) for d, j, task in cells])


def matching_change(text: str) -> dict:
    """'steps=50,lr=0.1' -> {'steps': 50, 'lr': 0.1}: fields of MatchingConfig, each of its own type."""
    types = {f.name: type(getattr(MatchingConfig(), f.name)) for f in dataclasses.fields(MatchingConfig)}
    change = {}
    for item in text.split(","):
        key, _, value = item.partition("=")
        if key not in types or not value:
            raise argparse.ArgumentTypeError(f"{item!r}: expected field=value, field one of {', '.join(types)}")
        change[key] = types[key](value)
    try:
        dataclasses.replace(MatchingConfig(), **change)  # its own checks, before any work
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc
    return change


def command(domain: str, args: argparse.Namespace) -> str:
    variants = [",".join(f"{k}={v}" for k, v in change.items()) for change in args.matching_variant]
    return (f"python benchmarks/video_to_behaviour.py --domains {domain} --episodes {args.episodes} --condition "
            f"{args.condition} --seed {args.seed} --methods {' '.join(args.methods)}"
            f"{'' if args.name == 'video_to_behaviour' else ' --name ' + args.name}"
            f"{' --matching-starts ' + ' '.join(args.matching_starts) if args.matching_starts else ''}"
            f"{' --matching-variant ' + ' '.join(variants) if variants else ''}"
            f"{' --oracle' if args.oracle else ''}{' --predicted' if args.predicted else ''}"
            f"{' --tasks ' + ' '.join(args.tasks) if args.tasks else ''}{' --hold' if args.hold else ''}"
            + (f" --agent-replay {args.agent_replay} --agent-episode {args.agent_episode} --agent-start "
               f"{args.agent_start}" if args.agent_replay else ""))


def markdown(results: dict, condition: str, hold: bool = False, agent: Path | None = None) -> str:
    source = (f"a 64-step window of the task agent's replay `{agent}` (see the command), an agent independent of "
              "the model unless the model trained on that replay" if agent else
              "the best 64-step window of the model's own reward-inference policy (an episode seeded apart)")
    lines = [f"# Video -> behaviour on ground truth ({condition} clips{', held still' if hold else ''})", "",
             f"Expert clip: {source}, rendered as stated and given to `RLZero.from_video`. Return: mean over the same "
             "episode seeds as reward inference; fraction = return / reward-inference return; floor where the issue "
             "sets one." + ("" if agent else " The expert is not an independent agent (see the script's docstring).")
             + (" Held still: each clip is its middle frame repeated, a motionless video of the expert's pose."
                if hold else ""), ""]
    for domain, r in results.items():
        lines += [f"## {domain}", "", f"`{r['command']}`", "",
                  "| task | reward inference | method | return | fraction | floor | distinct states | request s |",
                  "|---|---|---|---|---|---|---|---|"]
        for task, row in r["tasks"].items():
            for name, m in row["methods"].items():
                floor = f"{row['floor']:.1f}" if row["floor"] else "-"
                lines.append(f"| {task} | {row['reward_inference']:.0f} | {name} | {m['return']:.0f} ± {m['std']:.0f} "
                             f"| {m['fraction']:.2f} | {floor} | {m['distinct_states']} | {m['request_s']:.2f} |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", default=list(DOMAINS))
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--condition", choices=list(CONDITIONS), default="ours-64")
    p.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--name", default="video_to_behaviour", help="result file stem (a held-out rerun: its own)")
    p.add_argument("--matching-starts", nargs="*", choices=STARTS, default=[],
                   help="also matching with its occupancy starting here (the product's: clip)")
    p.add_argument("--matching-variant", nargs="*", type=matching_change, default=[],
                   help="also matching with these settings changed from the domain's, e.g. steps=50 lr=0.1,steps=200")
    p.add_argument("--oracle", action="store_true", help="add the clip's true states imitated in closed form")
    p.add_argument("--predicted", action="store_true", help="add the encoder's predicted states imitated unsnapped")
    p.add_argument("--tasks", nargs="*", default=[], help="only these tasks (of each domain's; default all)")
    p.add_argument("--hold", action="store_true", help="each clip's middle frame held for its length (a still pose)")
    p.add_argument("--agent-replay", type=Path, help="cut the clip from this task agent's replay (one domain and "
                   "task) instead of the model's own reward-inference policy")
    p.add_argument("--agent-episode", type=int, default=0, help="with --agent-replay: the replay's episode")
    p.add_argument("--agent-start", type=int, default=300, help="with --agent-replay: the window's first step")
    p.add_argument("--ray", action="store_true", help="run the (domain, task) cells as Ray tasks")
    p.add_argument("--ray-address", default=os.environ.get("RLZERO_RAY_ADDRESS"), help="a running Ray cluster")
    p.add_argument("--workers", type=int, default=2, help="with a local Ray: its CPUs")
    args = p.parse_args()
    torch.set_num_threads(1)
    unknown = set(args.tasks) - {t for d in args.domains for t in TASKS[d]}
    if unknown:
        p.error(f"--tasks {' '.join(sorted(unknown))}: not a task of {', '.join(args.domains)}")
    if args.agent_replay:  # the replay and its window checked before any model is loaded or rolled out
        if len(args.domains) != 1 or len(args.tasks) != 1:
            p.error("--agent-replay holds one agent's replay: give one --domains and one --tasks")
        try:
            replay = Dataset.open(args.agent_replay)
            if replay.domain != args.domains[0]:
                p.error(f"--agent-replay {args.agent_replay} is a {replay.domain} replay, not {args.domains[0]}")
            replay_clip(replay, args.tasks[0], args.agent_episode, start=args.agent_start)
        except (DatasetError, ValueError, OSError) as exc:
            p.error(f"--agent-replay: {exc}")
    cells = task_cells(args)
    rows = run_cells(task_row, cells, args)
    fresh = {d: {"tasks": {task: row for (d2, _, task), row in zip(cells, rows) if d2 == d},
                 "command": command(d, args)} for d in args.domains}
    stem = args.name + ("" if args.condition == "ours-64" else f"_{args.condition}")
    path = args.out / f"{stem}.json"
    results = with_kept_domains(path, "results", fresh, args.domains, DOMAINS)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"results": results}, indent=1))
    atomic_write_text(args.out / f"{stem}.md", markdown(results, args.condition, args.hold, args.agent_replay))
    print(markdown(results, args.condition, args.hold, args.agent_replay))


if __name__ == "__main__":
    main()
