"""Ground-truth benchmark: RLZero vs offline TD3+BC, IQL and SMODICE, all given one expert reference clip.

Usage:
    python benchmarks/ground_truth.py --domains walker stickman --seeds 3 [--tasks stand walk] [--episodes 10]
        [--ray [--ray-address HOST:6379] [--workers N]]

The baselines' data: ``rlzero collect --domain D --steps 50000 --out data/D-rnd``, then ``rlzero render``
and ``rlzero index --encoder efficientnet-lite0`` on it. ``--ray`` runs each task's cells (method x seed)
as Ray tasks, one CPU each, RLZero loaded once per worker.

For every task of the grounding issue (walker stand/walk/run, cheetah run/walk, quadruped stand/walk,
stickman stand/walk) every method gets the same reference clip: the ``--clip-length``-step window with the
highest mean true reward (after the reset transient; rlzero.evaluate.experts), rendered from its physics.
``--expert policy`` (the default) cuts it from an episode of the committed FB model's own reward-inference
policy, seeded apart (no task agent's replay survives on a fresh machine); ``--expert task-agent`` from the
replay of an actor-critic trained online on the task's own reward, a policy that shares nothing with
RLZero or the baselines: ``rlzero collect --domain D --explorer task:T --out data/D-T`` (``--expert-root``
keeps such replays apart from the FB training data); ``--expert dataset`` from held-out episodes of the
reward-free data.

* RLZero: ``RLZero.load(domain).from_video(frames)``, the product's default: the state encoder's
  predictions over the grounding set, imitated with the domain's default method (``rlzero``; the closed
  form, or the kernel for the stickman, see :mod:`rlzero.imitate`). Where a frame index is
  committed, also the previous default: 8x8 pixels over it with the Theorem 1 discriminator
  (``rlzero_pixels``).
* Reward inference: the same FB model given the task's true reward (z_r = E[r B]), the ceiling the
  fractions are taken against; not a competitor (it sees the reward).
* TD3 (TD3+BC) and IQL: trained on the dataset steps with stored embeddings of ``--reward-encoder``; each
  step is rewarded by the cosine of its next frame stack with the clip's mean stack embedding, standardised.
* SMODICE: the same steps, with the clip's projected states (RLZero's default projection) as expert states.

The clip's episode is in neither RLZero's grounding set nor the baselines' training episodes. Per (method,
task, seed): the true return of ``--episodes`` rollouts (the same initial states for every method), the
distribution-matching return of those rollouts (one DMReward per task: projected states vs 100k states
of the dataset), and the request-time seconds (RLZero: project + imitate; TD3/IQL: similarity
rewards + training; SMODICE: projection + discriminator + training). RLZero has no training seed: its
seeds differ only in the rollouts' initial states. Mann-Whitney U (two-sided) compares RLZero's default
with each other method over the pooled episode returns.

Every finished cell is cached in <results>/ground_truth_cells.json: a rerun skips it unless its
setup (dataset, preset, encoder, clip; for RLZero also the FB model) changed, so a new FB model reruns
only the RLZero cells. Writes ground_truth.json and .md; domains not asked for keep the results (and the
command and setup that made them) of the run that last benchmarked them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
import zlib
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402
from scipy.stats import mannwhitneyu  # noqa: E402

from rlzero.artifacts import bfm_dir, grounding_dir, index_dir, state_encoder_dir  # noqa: E402
from rlzero.data import Dataset  # noqa: E402
from rlzero.evaluate.baselines import (  # noqa: E402
    embedded_transitions,
    iql_config,
    similarity_rewards,
    smodice_config,
    standardise,
    td3_config,
    train_iql,
    train_smodice,
    train_td3,
    video_query,
)
from rlzero.evaluate.baselines.rewards import embedding_encoder  # noqa: E402
from rlzero.evaluate.distribution_matching import DMReward  # noqa: E402
from rlzero.evaluate.experts import ExpertClip, find_expert_clip, policy_clip  # noqa: E402
from rlzero.evaluate.rollout import rollout  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402
from rlzero.imitate import default_method  # noqa: E402
from rlzero.pipeline import RLZero  # noqa: E402
from rlzero.project import EmbeddingError, open_embeddings  # noqa: E402

from _results import with_kept_domains  # noqa: E402

RESULTS = Path(__file__).parent / "results"
GT_TASKS = {"walker": ("stand", "walk", "run"), "cheetah": ("run", "walk"), "quadruped": ("stand", "walk"),
            "stickman": ("stand", "walk")}
# rlzero: the default path (state encoder over the grounding set, the domain's default method); rlzero_pixels:
# the previous default, 8x8 pixels over the committed frame index imitated with the Theorem 1 discriminator
# (z = E_rho[nu B], nu = log rho_E / rho; a small classifier trained at request time)
RLZERO = {"rlzero": "state-cnn", "rlzero_pixels": "pixels"}
REFERENCE = "reward_inference"
BASELINES = ("td3", "iql", "smodice")
LABELS = {"rlzero": "rlzero (default: state encoder, {method})",
          "rlzero_pixels": "rlzero (previous default: pixels frame index, {method})",
          REFERENCE: "reward inference (sees the reward; the ceiling)"}


def rlzero_method(domain: str, method: str) -> str:
    """The imitation method of an RLZero row: the product's default for the state encoder."""
    return default_method(domain, RLZERO[method]) if method == "rlzero" else "discriminator"
METHODS = (*RLZERO, REFERENCE, *BASELINES)
EVAL_SEED = 10_000  # rollouts of seed s start from env seeds EVAL_SEED + 100 s + i, shared by all methods
EXPERT_SEED = 20_000  # --expert policy: task j's clip comes from the episode seeded EXPERT_SEED + j
K = 3  # frames per stack for the similarity reward, as in the paper
DM_STATES = 100_000  # dataset states (rho) the distribution-matching discriminator sees, drawn with seed 0


def crc(obj) -> int:
    return zlib.crc32(json.dumps(obj, sort_keys=True, default=str).encode())


def file_crc(path: Path) -> int:
    return zlib.crc32(path.read_bytes()) if path.exists() else 0


def expert_dataset(args, domain: str, task: str) -> Path:
    """Where ``--expert task-agent`` expects the replay of an agent trained on ``task``."""
    return (args.expert_root or args.data_root) / f"{domain}-{task}"


def blocker(domain: str, data_root: Path, encoder: str) -> str | None:
    """Why ``domain`` cannot be benchmarked here, or None."""
    if not (bfm_dir(domain) / "config.json").exists():
        return f"no trained FB model at {bfm_dir(domain)} (RLZero cannot run)"
    source = data_root / f"{domain}-rnd"
    if not (source / "manifest.json").exists():
        return (f"no dataset at {source}; make the baselines' data with `rlzero collect --domain {domain} --steps "
                f"50000 --out {source} --seed 0`, `rlzero render --dataset {source}` and `rlzero index --dataset "
                f"{source} --encoder {encoder}`")
    try:
        open_embeddings(Dataset.open(source), encoder)
    except EmbeddingError as exc:
        return f"no usable {encoder} embeddings for the baselines: {exc}"
    return None


class Cache:
    """Cells and clips in one json, rewritten atomically after every finished cell."""

    def __init__(self, path: Path, fresh: bool) -> None:
        self.path = path
        self.data = {"clips": {}, "cells": {}}
        if path.exists() and not fresh:
            self.data = json.loads(path.read_text())

    def get(self, kind: str, key: str, fingerprint: int) -> dict | None:
        entry = self.data[kind].get(key)
        return entry if entry is not None and entry["fingerprint"] == fingerprint else None

    def put(self, kind: str, key: str, fingerprint: int, value: dict) -> None:
        self.data[kind][key] = {"fingerprint": fingerprint, **value}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.path, json.dumps(self.data))


def evaluate(domain: str, task: str, policy, dm: DMReward, seed: int, episodes: int) -> dict:
    r = rollout(domain, policy, task=task, episodes=episodes, seed=EVAL_SEED + 100 * seed)
    dm_returns = dm(r.states[:, 1:]).sum(1)
    return {"returns": r.returns.tolist(), "dm_returns": dm_returns.tolist()}


def expert_clip(args, domain: str, task: str, rz: RLZero, source: Dataset, exclude: list[int],
                cache: Cache) -> tuple[ExpertClip, str, str]:
    """The task's reference clip, where it came from, and the explorer or policy that made it."""
    if args.expert == "policy":
        j = GT_TASKS[domain].index(task)
        z_r = reward_z(domain, task)
        clip = policy_clip(domain, lambda s: rz.model.act(s, z_r), task, seed=EXPERT_SEED + j,
                           length=args.clip_length, skip=args.expert_skip, label="reward inference")
        return clip, f"reward-inference policy, episode seed {EXPERT_SEED + j}", "FB reward inference"
    expert_data = source if args.expert == "dataset" else Dataset.open(expert_dataset(args, domain, task))
    exclude = exclude if expert_data is source else []
    clip_key = crc([expert_data.manifest.checksums, exclude, args.expert_pool, args.expert_skip, args.clip_length,
                    task])
    cached = cache.get("clips", f"{domain}/{task}", clip_key)
    if cached is None:
        t = time.perf_counter()
        clip = find_expert_clip(expert_data, task, exclude, length=args.clip_length, pool=args.expert_pool,
                                skip=args.expert_skip)
        cache.put("clips", f"{domain}/{task}", clip_key, {"clip": clip.summary()})
        print(f"{domain}/{task}: expert clip from {clip.candidates} episodes of {expert_data.root} in "
              f"{time.perf_counter() - t:.0f} s")
    else:
        clip = ExpertClip.from_summary(expert_data, cached["clip"])
    return clip, os.path.relpath(expert_data.root), expert_data.manifest.explorer


# per process (the driver's, or a Ray worker's; plain dicts pickle): pipelines by (domain, method), z_r by
# (domain, task), so neither is loaded again for every seed's cell
LOADED: dict[tuple[str, str], RLZero] = {}
REWARD_Z: dict[tuple[str, str], np.ndarray] = {}


def pipeline(domain: str, method: str) -> RLZero:
    """RLZero as ``method`` projects, loaded once per process."""
    if (domain, method) not in LOADED:
        LOADED[domain, method] = RLZero.load(domain, encoder=RLZERO[method])
    return LOADED[domain, method]


def reward_z(domain: str, task: str) -> np.ndarray:
    """z_r of the committed model for the task's true reward (the reward-inference row and the policy expert)."""
    if (domain, task) not in REWARD_Z:
        inference = InferenceData.load(bfm_dir(domain) / INFERENCE_FILE, domain)
        REWARD_Z[domain, task] = pipeline(domain, "rlzero").model.reward_inference(inference.states,
                                                                                   inference.rewards[task])
    return REWARD_Z[domain, task]


def run_domain(domain: str, tasks: list[str], args, cache: Cache, ray=None) -> dict:
    rz = pipeline(domain, "rlzero")
    methods = [m for m in METHODS if m != "rlzero_pixels" or (index_dir(domain) / "manifest.json").exists()]
    source = Dataset.open(args.data_root / f"{domain}-rnd")
    emb = open_embeddings(source, args.reward_encoder)
    encoder = embedding_encoder(emb)
    data = embedded_transitions(emb)
    train_episodes = list(emb.meta.episodes)
    configs = {"td3": td3_config(args.preset), "iql": iql_config(args.preset), "smodice": smodice_config(args.preset)}
    if args.steps:
        configs = {m: dataclasses.replace(c, steps=args.steps) for m, c in configs.items()}
    artefacts_crc = crc([file_crc(f) for f in (bfm_dir(domain) / "model.safetensors",
                                               state_encoder_dir(domain) / "model.safetensors",
                                               grounding_dir(domain) / "states.safetensors")])
    states = source.load(keys=("state",))["state"]
    dm_states = states[np.random.default_rng(0).choice(len(states), min(len(states), DM_STATES), replace=False)]
    print(f"{domain}: RLZero projects onto {rz.projector.describe()}; baselines train on {len(data)} steps "
          f"({len(train_episodes)} episodes of {source.root} with {emb.meta.spec} embeddings)")
    fb_training = rz.model.provenance
    fb_data = sorted({f"{d['name']} ({d['explorer']})" for stretch in fb_training.get("data", [])
                      if isinstance(stretch["datasets"], list) for d in stretch["datasets"]})
    out = {"projected_onto": rz.projector.describe(), "fb_steps": fb_training.get("steps"),
           "fb_data": fb_data or ["not recorded"], "train_episodes": train_episodes, "train_steps": len(data),
           "reward_encoder": emb.meta.spec, "configs": {m: dataclasses.asdict(c) for m, c in configs.items()},
           "methods": methods, "tasks": {}}
    shared = ray.put(data) if ray else data
    for task in tasks:
        clip, clip_source, explorer = expert_clip(args, domain, task, rz, source, train_episodes, cache)
        frames = clip.frames()
        print(f"{domain}/{task}: clip = {clip_source}, steps {clip.start}..{clip.start + clip.length - 1}, "
              f"mean reward {clip.mean_reward:.3f}")
        t, c = time.perf_counter(), time.process_time()
        projection = rz.projector.project(frames, with_frames=False)
        projection_s = (time.perf_counter() - t, time.process_time() - c)
        dm = DMReward.fit(projection.states, dm_states, seed=0)
        common = [clip.summary(), args.episodes, crc(projection.states.round(4).tolist()), source.manifest.checksums]
        fingerprints = {
            **{m: crc([common, m, [RLZERO[m], rlzero_method(domain, m)], artefacts_crc]) for m in RLZERO},
            REFERENCE: crc([common, REFERENCE, artefacts_crc]),
            **{m: crc([common, m, dataclasses.asdict(configs[m]), emb.meta.spec, emb.meta.fingerprint])
               for m in BASELINES},
        }
        keys = [(f"{domain}/{task}/{m}/{seed}", m, seed) for seed in range(args.seeds) for m in methods]
        pending = [(key, m, seed) for key, m, seed in keys if cache.get("cells", key, fingerprints[m]) is None]
        rewards, reward_s = None, (0.0, 0.0)
        if any(m in ("td3", "iql") for _, m, _ in pending):
            t, c = time.perf_counter(), time.process_time()
            rewards = standardise(similarity_rewards(emb, video_query(frames, encoder, K), k=K))
            reward_s = (time.perf_counter() - t, time.process_time() - c)
        inputs = (frames, rewards, reward_s, projection.states, projection_s, configs, dm, args.episodes)
        if ray:
            remote = ray.remote(num_cpus=1)(run_cell)
            refs = [remote.remote(domain, task, m, seed, shared, *inputs) for _, m, seed in pending]
            answers = ray.get(refs)
        else:
            answers = (run_cell(domain, task, m, seed, data, *inputs) for _, m, seed in pending)
        for (key, m, _), cell in zip(pending, answers):
            cache.put("cells", key, fingerprints[m], cell)
        rows = []
        for key, method, seed in keys:
            cell = cache.get("cells", key, fingerprints[method])
            print(f"{key}: return {np.mean(cell['returns']):.1f}, DM return {np.mean(cell['dm_returns']):.1f}, "
                  f"request {cell['request_s']:.1f} s ({cell['request_cpu_s']:.1f} s CPU)", flush=True)
            rows.append({"method": method, "seed": seed, **{k: v for k, v in cell.items() if k != "fingerprint"}})
        out["tasks"][task] = {"clip": {**clip.summary(), "dataset": clip_source, "explorer": explorer},
                              "projection_similarity": float(projection.similarities.mean()),
                              "summary": summarise(rows, methods), "cells": rows}
    return out


def run_cell(domain: str, task: str, method: str, seed: int, data, frames: np.ndarray, rewards,
             reward_s: tuple[float, float], projected: np.ndarray, projection_s: tuple[float, float], configs: dict,
             dm: DMReward, episodes: int) -> dict:
    """One method's policy from the clip (trained or inferred), timed in wall and CPU seconds (the machine's
    cores are shared, so wall time depends on the other jobs; CPU time much less), then rolled out.
    A Ray task with ``--ray``: every input is plain data, and RLZero is loaded in the worker."""
    torch.set_num_threads(1)
    t, c = time.perf_counter(), time.process_time()
    if method in RLZERO:  # the retrieved frames are for pictures only
        result = pipeline(domain, method).from_video(frames, method=rlzero_method(domain, method), with_frames=False)
        policy, before = result.policy.act, (0.0, 0.0)
        wall = result.timings["project_s"] + result.timings["imitate_s"]  # without reading the video
    elif method == REFERENCE:
        model, z_r = pipeline(domain, "rlzero").model, reward_z(domain, task)
        policy, before, wall = (lambda s: model.act(s, z_r)), (0.0, 0.0), time.perf_counter() - t
    elif method == "smodice":
        policy, before = train_smodice(data, projected, configs["smodice"], seed=seed), projection_s
        wall = time.perf_counter() - t
    else:
        train = train_td3 if method == "td3" else train_iql
        policy, before = train(dataclasses.replace(data, rewards=rewards), configs[method], seed=seed), reward_s
        wall = time.perf_counter() - t
    cell = {"request_s": before[0] + wall, "request_cpu_s": before[1] + time.process_time() - c}
    return {**cell, **evaluate(domain, task, policy, dm, seed, episodes)}


def summarise(rows: list[dict], methods: list[str]) -> dict:
    """Mean ± population std over seeds of the per-seed means, the fraction of reward inference's mean, and
    Mann-Whitney U of RLZero's default against every other method."""
    by = {m: [r for r in rows if r["method"] == m] for m in methods}
    reference = "rlzero"
    ceiling = np.mean([np.mean(c["returns"]) for c in by[REFERENCE]])
    out = {}
    for method, cells in by.items():
        seed_means = np.array([np.mean(c["returns"]) for c in cells])
        seed_dm = np.array([np.mean(c["dm_returns"]) for c in cells])
        entry = {"seeds": len(cells), "return_mean": float(seed_means.mean()), "return_std": float(seed_means.std()),
                 "dm_mean": float(seed_dm.mean()), "dm_std": float(seed_dm.std()),
                 "fraction": float(seed_means.mean() / ceiling),
                 "request_s": float(np.mean([c["request_s"] for c in cells])),
                 "request_cpu_s": float(np.mean([c["request_cpu_s"] for c in cells]))}
        if method != reference:
            entry["mwu_reference"] = reference
            for metric in ("returns", "dm_returns"):
                ours = np.concatenate([c[metric] for c in by[reference]])
                theirs = np.concatenate([c[metric] for c in cells])
                test = mannwhitneyu(ours, theirs, alternative="two-sided")
                entry[f"mwu_{metric}"] = {"U_rlzero": float(test.statistic), "p": float(test.pvalue),
                                          "n": [len(ours), len(theirs)]}
        out[method] = entry
    return out


def mwu_cells(test: dict | None) -> str:
    """'p | U / (n1 n2)' table cells of one Mann-Whitney test ('– | –' for RLZero's own row)."""
    if test is None:
        return "– | –"
    return f"{test['p']:.3g} | {test['U_rlzero'] / (test['n'][0] * test['n'][1]):.2f}"


def markdown(results: dict) -> str:
    cells = [c for d in results["domains"].values() for t in d["tasks"].values() for c in t["cells"]]
    request_wall = sum(c["request_s"] for c in cells) / 60
    request_cpu = sum(c["request_cpu_s"] for c in cells) / 60
    lines = ["# Ground-truth benchmark: RLZero vs TD3+BC, IQL and SMODICE from one expert clip", "",
             "Each domain's section names the command, seeds, episodes and baseline preset that made it. Request "
             f"time summed over all cells: {request_wall:.1f} min wall, {request_cpu:.1f} min CPU, on this "
             "machine's 2 cores shared with other jobs.", "",
             "The expert clip is the best window of the task's true reward (its length and source per domain "
             "below): by default (`policy`) from an episode of the FB model's own reward-inference policy, seeded "
             "apart, so it shows behaviour the model can produce; or from the replay of an actor-critic trained "
             "online on the reward (`task-agent`), or from held-out episodes of the reward-free data (`dataset`). "
             "Windows start after the reset transient; every method gets the same clip; `mean reward` is the clip's "
             "per-step mean (x1000 = the return of holding it a whole episode). rlzero (default): "
             "`RLZero.load(domain).from_video(clip)`, the state encoder's predictions over the grounding set, "
             "imitated with the domain's default method, named in its row (`rlzero.imitate.default_method`); "
             "rlzero (previous default): 8x8 pixels over the committed frame index with the "
             "Theorem 1 discriminator, where a frame index is committed. Reward inference is the same FB model given "
             "the task's true reward: the ceiling, not a competitor; `fraction` is each row's return over its. "
             "TD3 = TD3+BC and IQL on frame-stack similarity rewards to the clip; SMODICE on the clip's projected "
             "states. Returns: mean ± std over seeds of each seed's mean over its episodes; DM return: "
             "distribution-matching return (projected states vs dataset states) of the same rollouts. p: two-sided "
             "Mann-Whitney U, RLZero's default vs the row's method, over the pooled episodes; P(RLZero >) = "
             "U / (n1 n2), the chance that an RLZero episode beats one of the row's method (0.5: no difference). "
             "Request time: RLZero project + imitate; TD3/IQL rewards + training; SMODICE projection + "
             "discriminator + training.", "",
             "Read with care: RLZero's FB model was trained reward-free on its whole dataset, the baselines on the "
             "steps with stored embeddings (below) for a preset's gradient steps; the DM return scores closeness "
             "to the projected states, the very states RLZero imitates.", ""]
    for domain, reason in results["skipped"].items():
        lines.append(f"- **{domain} skipped**: {reason}")
    for domain, d in results["domains"].items():
        s = d["setup"]
        lines += ["", f"## {domain}", "",
                  f"`{d['command']}`: {s['seeds']} seeds x {s['episodes']} episodes, baseline preset `{s['preset']}`, "
                  f"expert `{s['expert']}` ({s['clip_length']}-step clips, skip {s['expert_skip']}); "
                  f"{d['wall_minutes']:.1f} min wall for this "
                  "domain (cached cells are not rerun).", "",
                  f"Baselines train on {d['train_steps']} steps ({len(d['train_episodes'])} rendered episodes) with "
                  f"{d['reward_encoder']['encoder']} embeddings; RLZero projects onto {d['projected_onto']} and its "
                  f"FB model has trained "
                  f"{d['fb_steps']} gradient steps on {', '.join(d['fb_data'])}; training steps per baseline: "
                  + ", ".join(f"{m} {c['steps']}" for m, c in d["configs"].items()) + ".", "",
                  "| task | clip (source, start) | clip mean reward | mean similarity of projection |",
                  "|---|---|---|---|"]
        for task, t in d["tasks"].items():
            c = t["clip"]
            lines.append(f"| {task} | {c['dataset']}, {c['start']} | {c['mean_reward']:.3f} "
                         f"(x1000 = {1000 * c['mean_reward']:.0f}) | {t['projection_similarity']:.3f} |")
        lines += ["", "| task | method | true return | fraction | DM return | request s (wall / CPU) | p (return) | "
                  "P(RLZero >) return | p (DM return) | P(RLZero >) DM |", "|---|---|---|---|---|---|---|---|---|---|"]
        for task, t in d["tasks"].items():
            for method, e in t["summary"].items():
                label = LABELS.get(method, method)
                if method in RLZERO:
                    label = label.format(method=rlzero_method(domain, method).replace("_", " "))
                method = label
                tests = [mwu_cells(e.get(f"mwu_{m}")) for m in ("returns", "dm_returns")]
                lines.append(f"| {task} | {method} | {e['return_mean']:.1f} ± {e['return_std']:.1f} | "
                             f"{e['fraction']:.2f} | "
                             f"{e['dm_mean']:.1f} ± {e['dm_std']:.1f} | "
                             f"{e['request_s']:.2f} / {e['request_cpu_s']:.2f} | {tests[0]} | {tests[1]} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domains", nargs="+", default=list(GT_TASKS))
    parser.add_argument("--tasks", nargs="+", default=None, help="only these tasks (of every domain that has them)")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=10, help="rollouts per seed")
    parser.add_argument("--preset", default="cpu", help="baseline preset: cpu or paper")
    parser.add_argument("--steps", type=int, default=None, help="override every baseline's gradient steps")
    parser.add_argument("--reward-encoder", default="efficientnet-lite0",
                        help="stored embeddings the baselines train on (and score similarity with)")
    parser.add_argument("--expert", choices=("policy", "task-agent", "dataset"), default="policy",
                        help="cut the clip from an episode of the FB model's reward-inference policy, from "
                             "<data-root>/<domain>-<task> (a task agent's replay) or from held-out episodes of the "
                             "reward-free dataset")
    parser.add_argument("--clip-length", type=int, default=64, help="steps of the expert clip")
    parser.add_argument("--expert-pool", type=int, default=100, help="episodes searched for the clip")
    parser.add_argument("--expert-skip", type=int, default=100,
                        help="clip windows start after this many steps of an episode (the reset transient)")
    parser.add_argument("--data-root", type=Path, default=Path("data"), help="holds <domain>-rnd datasets")
    parser.add_argument("--expert-root", type=Path, default=None,
                        help="holds the <domain>-<task> expert replays (default: --data-root); keep them apart when "
                             "the FB model trained on a task agent's replay of the same name (stickman's top-ups)")
    parser.add_argument("--results", type=Path, default=RESULTS, help="folder for the tables and the cell cache")
    parser.add_argument("--fresh", action="store_true", help="ignore the cell cache")
    parser.add_argument("--ray", action="store_true", help="run each task's cells (method x seed) as Ray tasks")
    parser.add_argument("--ray-address", default=os.environ.get("RLZERO_RAY_ADDRESS"),
                        help="a running Ray cluster (implies --ray)")
    parser.add_argument("--workers", type=int, default=2, help="with a local Ray: its CPUs")
    args = parser.parse_args()
    unknown = [d for d in args.domains if d not in GT_TASKS]
    if unknown:
        sys.exit(f"error: no ground-truth tasks for {unknown}; choose from {', '.join(GT_TASKS)}")
    torch.set_num_threads(1)
    ray = None
    if args.ray or args.ray_address:
        from rlzero.data.ray_jobs import init_ray

        ray = init_ray(args.ray_address, args.workers)
    command = " ".join(["python benchmarks/ground_truth.py", *sys.argv[1:]])
    start, cpu = time.perf_counter(), time.process_time()
    cache = Cache(args.results / "ground_truth_cells.json", args.fresh)
    results = {"setup": {"seeds": args.seeds, "episodes": args.episodes, "preset": args.preset, "steps": args.steps,
                         "reward_encoder": args.reward_encoder, "expert": args.expert, "clip_length": args.clip_length,
                         "expert_pool": args.expert_pool,
                         "expert_skip": args.expert_skip, "k": K},
               "skipped": {}, "domains": {}}
    for domain in args.domains:
        reason = blocker(domain, args.data_root, args.reward_encoder)
        tasks = [t for t in GT_TASKS[domain] if args.tasks is None or t in args.tasks]
        if reason is None and not tasks:
            reason = f"none of --tasks {args.tasks} is a ground-truth task of {domain} ({', '.join(GT_TASKS[domain])})"
        if reason is None and args.expert == "task-agent":
            missing = [t for t in tasks if not (expert_dataset(args, domain, t) / "manifest.json").exists()]
            for t in missing:
                path = expert_dataset(args, domain, t)
                note = (f"no task-agent replay at {path} (`rlzero collect --domain {domain} --explorer task:{t} "
                        f"--steps 200000 --out {path}`)")
                print(f"NOTE: {domain}/{t} skipped: {note}")
                results["skipped"][f"{domain}/{t}"] = note
            tasks = [t for t in tasks if t not in missing]
            if not tasks:
                continue
        if reason:
            print(f"NOTE: {domain} skipped: {reason}")
            results["skipped"][domain] = reason
            continue
        t = time.perf_counter()
        results["domains"][domain] = run_domain(domain, tasks, args, cache, ray)
        results["domains"][domain].update(command=command, setup=dict(results["setup"]),
                                          wall_minutes=(time.perf_counter() - t) / 60)
    results["domains"] = with_kept_domains(args.results / "ground_truth.json", "domains", results["domains"],
                                           args.domains, GT_TASKS)
    results["setup"]["wall_minutes"] = (time.perf_counter() - start) / 60
    results["setup"]["cpu_minutes"] = (time.process_time() - cpu) / 60
    args.results.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.results / "ground_truth.json", json.dumps(results, indent=1))
    text = markdown(results)
    atomic_write_text(args.results / "ground_truth.md", text)
    print(text)


if __name__ == "__main__":
    main()
