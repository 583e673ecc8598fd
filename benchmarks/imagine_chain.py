"""The chain that works offline: expert clip -> embedding -> imagined clip -> project -> imitate -> return.

Usage: python benchmarks/imagine_chain.py [--domain walker] [--tasks stand walk] [--experts 2] [--clips 6]
       [--episodes 5] [--methods discriminator closed_form] [--video-model DIR]

The experts of a task are ``--experts`` rollouts (seeds 777, 778, ...) of the best policy at hand for it,
pi_z of the zero-shot reward-inferred z (as in benchmarks/imitation.py); their frames are rendered, so they
are held out from every model's training data. From each of ``--clips`` windows of each expert episode:

* projected expert: the window's 32 frames (every ``frame_stride`` steps) projected onto the committed
  frame index and imitated, the reference: what the video prompt itself gives;
* imagined: the window's clip embedding -> the video model imagines 32 frames -> project -> imitate;
* mapper (imagination-free): 8 frames every 8 steps from the window start -> embedding -> latent
  mapper -> z, no video, no projection;
* random z: a z from the sphere, the floor any method must clear for the fraction to mean something.

The projected expert and the imagined clip are imitated with each of ``--methods`` (the default
discriminator first, then the paper's closed form). Each z's policy is rolled out for ``--episodes``
episodes and scored with the task's true reward. The fraction is a column's mean return over the projected
expert's, for the same method, over all windows. One window's imitation either walks or does not (returns
of ~100 or ~700 on walk, for the projected expert as for the imagined clip), so three windows of one
episode left the walk fraction anywhere between 0.2 and 0.9; the defaults take twelve. Writes
benchmarks/results/imagine_chain_<domain>.json, .md and .png (expert clip, its projection, the imagined
clip, its projection), with ``_<run folder>`` and ``_seed<N>`` appended for another video model or other
expert episodes.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from rlzero.artifacts import bfm_dir  # noqa: E402
from rlzero.data.render import render_physics  # noqa: E402
from rlzero.evaluate.rollout import rollout  # noqa: E402
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, zero_shot  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402
from rlzero.imagine.inference import Imaginer, frame_strip, load_mapper  # noqa: E402
from rlzero.imagine.model import ImagineError  # noqa: E402
from rlzero.imagine.video_encoders import clip_encoder_from_spec  # noqa: E402
from rlzero.imitate import DEFAULT_METHOD, METHODS, infer_z  # noqa: E402
from rlzero.pipeline import RLZero  # noqa: E402

RESULTS = Path(__file__).parent / "results"
SEED = 777


def score(rz: RLZero, z: np.ndarray, task: str, episodes: int) -> float:
    return rollout(rz.domain, lambda s: rz.model.act(s, z), task=task, episodes=episodes, seed=0).mean


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domain", default="walker")
    parser.add_argument("--tasks", nargs="+", default=["stand", "walk"])
    parser.add_argument("--experts", type=int, default=2, help="expert episodes per task")
    parser.add_argument("--clips", type=int, default=6, help="windows of each expert episode")
    parser.add_argument("--episodes", type=int, default=5, help="rollouts per z")
    parser.add_argument("--seed", type=int, default=SEED, help="the first expert episode's seed")
    others = sorted(set(METHODS) - {DEFAULT_METHOD})
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=[DEFAULT_METHOD, *others],
                        help="how projected states are imitated; each gets its own rows, the first its picture")
    parser.add_argument("--video-model", type=Path, default=None,
                        help="a video model folder to measure instead of the committed one (e.g. runs/X/model)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    rz = RLZero.load(args.domain)
    data = InferenceData.load(bfm_dir(args.domain) / INFERENCE_FILE)
    imaginer = Imaginer.load(args.domain, model_dir=args.video_model)
    try:
        mapper = load_mapper(args.domain, rz.model)
    except ImagineError as exc:
        print(f"no mapper ({exc}); its rows are skipped")
        mapper = None
    cfg = imaginer.model.cfg
    mcfg = mapper.cfg if mapper else None
    mapper_encoder = clip_encoder_from_spec(mapper.encoder_spec) if mapper else None  # the video model's may differ
    span = max(cfg.span, mcfg.clip_frames * mcfg.subsample if mcfg else 0)
    rng = np.random.default_rng(0)
    results: dict[str, dict] = {}
    pictures: list[np.ndarray] = []
    for task in args.tasks:
        expert = zero_shot(rz.model, data, task, episodes=args.experts, seed=args.seed)
        rows = []
        for e, physics in enumerate(expert.physics):
            starts = np.linspace(100, len(physics) - span - 1, args.clips).round().astype(int)
            for s in starts:
                frames = render_physics(args.domain, physics[s : s + cfg.span : cfg.frame_stride])
                emb = imaginer.encoder.encode_clips([frames])[0]
                imagined = imaginer.model.imagine(emb)
                z = {"random_z": rz.model.sample_z(1, torch.Generator().manual_seed(int(rng.integers(1 << 30))))[0]}
                # each clip is projected once; the other methods imitate the same projected states
                first = e == 0 and s == starts[0]
                projected = {k: rz.from_video(clip, method=args.methods[0], with_frames=first)
                             for k, clip in (("projected_expert", frames), ("imagined", imagined))}
                if first:
                    pictures += [frames, projected["projected_expert"].projection.retrieved_frames, imagined,
                                 projected["imagined"].projection.retrieved_frames]
                for method in args.methods:
                    for k, result in projected.items():
                        z[f"{k}/{method}"] = result.z if method == args.methods[0] else infer_z(
                            rz.model, result.projection.states, method, rz.dataset_states)
                if mapper is not None:
                    window = physics[s : s + mcfg.clip_frames * mcfg.subsample : mcfg.subsample]
                    mframes = render_physics(args.domain, window)
                    z["mapper"] = mapper.infer(mapper_encoder.encode_clips([mframes])[0])
                rows.append({"expert": e, "start": int(s),
                             **{k: score(rz, v, task, args.episodes) for k, v in z.items()}})
                print(task, json.dumps(rows[-1]))
        summary = {"expert_return": expert.mean, "windows": rows, "methods": {}}
        for method in args.methods:
            ref = float(np.mean([r[f"projected_expert/{method}"] for r in rows]))
            part = {"projected_expert": ref}
            for k in (f"imagined/{method}", "mapper", "random_z"):
                if k in rows[0]:
                    mean = float(np.mean([r[k] for r in rows]))
                    part[k.split("/")[0]] = {"mean_return": mean,
                                             "fraction_of_projected_expert": mean / ref if ref > 0 else float("nan")}
            summary["methods"][method] = part
        results[task] = summary
    fb_steps = rz.model.provenance.get("steps")
    out = {"domain": args.domain, "methods": args.methods, "episodes": args.episodes, "clips": args.clips,
           "experts": args.experts, "expert_seeds": list(range(args.seed, args.seed + args.experts)),
           "video_model": str(args.video_model or "committed"), "fb_steps": fb_steps,
           "seconds": round(time.perf_counter() - t0, 1),
           "results": results}
    # a video model other than the committed one gets its own files, named after its run folder, and so do
    # other expert episodes
    tag = "" if args.video_model is None else "_" + (
        args.video_model.parent.name if args.video_model.name == "model" else args.video_model.name)
    stem = f"imagine_chain_{args.domain}{tag}" + (f"_seed{args.seed}" if args.seed != SEED else "")
    RESULTS.mkdir(parents=True, exist_ok=True)
    atomic_write_text(RESULTS / f"{stem}.json", json.dumps(out, indent=2))
    command = (f"python benchmarks/imagine_chain.py --domain {args.domain} --tasks {' '.join(args.tasks)} "
               f"--experts {args.experts} --clips {args.clips} --episodes {args.episodes} "
               f"--methods {' '.join(args.methods)}" + (f" --seed {args.seed}" if args.seed != SEED else "")
               + (f" --video-model {args.video_model}" if tag else ""))
    video = "the committed video model" if not tag else f"the video model in {args.video_model}"
    lines = [f"# Imagine -> project -> imitate on held-out expert clips ({args.domain})", "",
             f"`{command}`: mean return over {args.experts} expert episodes x {args.clips} windows x "
             f"{args.episodes} rollouts with {video}, the committed FB model ({fb_steps} gradient steps) and its "
             "latent mapper; the projections are imitated with each method (`method`), the mapper and a random z "
             "need no imitation. fraction = column / that method's projected expert clip.", "",
             "| task | method | expert | projected expert | imagined | fraction | mapper | fraction | random z | "
             "fraction |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for task, r in results.items():
        for method, m in r["methods"].items():
            cells = [method.replace("_", " "), f"{r['expert_return']:.1f}", f"{m['projected_expert']:.1f}"]
            for k in ("imagined", "mapper", "random_z"):
                cells += ([f"{m[k]['mean_return']:.1f}", f"{m[k]['fraction_of_projected_expert']:.2f}"] if k in m
                          else ["-", "-"])
            lines.append(f"| {task} | " + " | ".join(cells) + " |")
    png = frame_strip(pictures[0], RESULTS / f"{stem}.png", every=4, rows=pictures)
    lines += ["", f"![chain]({png.name}) per task ({', '.join(args.tasks)}), the first expert's first window, every "
              f"4th frame, imitated with the {args.methods[0].replace('_', ' ')}: the expert clip, its projection, "
              "the imagined clip, its projection."]
    atomic_write_text(RESULTS / f"{stem}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
