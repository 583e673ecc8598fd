"""Reconstruction and generation quality of the video model on held-out clips, and its training curve.

Usage: python benchmarks/imagine_quality.py [--domain walker] [--dataset data/walker-rnd] [--clips 0]

The held-out episodes are those of the model's ``split.json`` (never trained on). For each of ``--clips``
clips spread evenly over them (all by default): the real 32 frames, the reconstruction (posterior pass over the real
frames) and the imagination (open loop from the clip's embedding alone, what a prompt gets). Per-frame
MSE (pixels in [0, 1]) against the real frames, compared with three baselines: the mean training frame
(predicting no motion and no pose at all), the imagination of *another* held-out clip (what the
embedding contributes beyond "a generic walker frame") and the training clip whose embedding is nearest
(how much the embedding pins down the pixels at all: where a real clip retrieved by it is further off than
the mean frame, an MSE-trained imagination can only blur towards the mean), over all clips and over the
quarter that moves most (where a generic pose cannot do well). Writes benchmarks/results/imagine_quality_<domain>
.json/.md/.png (rows: real, reconstructed, imagined, for four clips) and imagine_training_<domain>.png/.csv
from the model's logs.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from rlzero.artifacts import imagine_dir  # noqa: E402
from rlzero.data import Dataset  # noqa: E402
from rlzero.files import atomic_write_text  # noqa: E402
from rlzero.imagine.clips import build_clip_set  # noqa: E402
from rlzero.imagine.inference import frame_strip, load_model  # noqa: E402
from rlzero.imagine.video_encoders import clip_encoder_from_spec  # noqa: E402

RESULTS = Path(__file__).parent / "results"


def mse(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-frame MSE of uint8 frames [..., 64, 64, 3] in [0, 1] units."""
    diff = (a.astype(np.float32) - b.astype(np.float32)) / 255.0
    return (diff**2).mean(axis=(-3, -2, -1))


def quality(real: np.ndarray, recon: np.ndarray, gen: np.ndarray, mean: np.ndarray,
            nearest: np.ndarray) -> dict[str, float]:
    """Mean per-frame MSEs of a set of clips, with the baselines."""
    other = np.roll(gen, len(gen) // 2, axis=0) if len(gen) > 1 else gen  # each clip vs another's imagination
    gen_err, mean_err = mse(gen, real).mean(1), mse(mean[None, None], real).mean(1)
    return {"reconstruction": float(mse(recon, real).mean()), "imagination": float(gen_err.mean()),
            "mean_frame_baseline": float(mean_err.mean()), "other_clip_imagination": float(mse(other, real).mean()),
            "nearest_training_clip": float(mse(nearest, real).mean()),
            "imagination_beats_mean_frame": float((gen_err < mean_err).mean())}


def plot_curve(folder: Path, domain: str) -> dict:
    log, ev = folder / "train_log.csv", folder / "train_eval.csv"
    rows = list(csv.DictReader(log.open()))
    evals = list(csv.DictReader(ev.open())) if ev.exists() else []
    fig, ax = plt.subplots(figsize=(6.5, 4))
    steps = [int(r["step"]) for r in rows]
    ax.plot(steps, [float(r["recon_mse"]) for r in rows], label="train reconstruction", alpha=0.7)
    ax.plot(steps, [float(r["imagine_mse"]) for r in rows], label="train imagination", alpha=0.7)
    if evals:
        es = [int(r["step"]) for r in evals]
        ax.plot(es, [float(r["heldout_recon_mse"]) for r in evals], "o-", label="held-out reconstruction")
        ax.plot(es, [float(r["heldout_imagine_mse"]) for r in evals], "s-", label="held-out imagination")
    ax.set_xlabel("updates")
    ax.set_ylabel("per-frame MSE (pixels in [0, 1])")
    ax.set_yscale("log")
    ax.set_title(f"{domain} video model training")
    ax.legend()
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / f"imagine_training_{domain}.png", dpi=120)
    plt.close(fig)
    shutil.copy(log, RESULTS / f"imagine_training_{domain}.csv")
    if evals:
        shutil.copy(ev, RESULTS / f"imagine_training_eval_{domain}.csv")
    return {"updates": steps[-1], "steps_per_s_last": float(rows[-1]["steps_per_s"]),
            "final_train_recon_mse": float(rows[-1]["recon_mse"]), "final_train_imagine_mse": float(rows[-1]["imagine_mse"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--domain", default="walker")
    parser.add_argument("--dataset", type=Path, default=None, help="default: the dataset named in split.json")
    parser.add_argument("--model-dir", type=Path, default=None, help="default artifacts/<domain>/imagine")
    parser.add_argument("--clips", type=int, default=0, help="clips spread over the held-out episodes (0: all)")
    parser.add_argument("--mean-episodes", type=int, default=8, help="training episodes averaged for the mean frame")
    parser.add_argument("--name", default=None, help="file stem under results/ (default imagine_quality_<domain>; "
                        "the curve goes to imagine_training_<name's suffix>)")
    args = parser.parse_args()
    stem = args.name or f"imagine_quality_{args.domain}"
    tag = stem.removeprefix("imagine_quality_")
    torch.set_num_threads(1)
    folder = args.model_dir or imagine_dir(args.domain)
    model = load_model(args.domain, args.model_dir)
    split = json.loads((folder / "split.json").read_text())
    ds = Dataset.open(args.dataset or split["dataset"])
    encoder = clip_encoder_from_spec(model.encoder_spec)
    cfg = model.cfg
    t0 = time.perf_counter()
    held = build_clip_set(ds, encoder, split["heldout"], cfg)
    n = len(held) if args.clips <= 0 else min(args.clips, len(held))
    idx = np.linspace(0, len(held) - 1, n).round().astype(int)
    real = held.batch(idx)
    emb = held.embeddings[idx]
    recon = np.concatenate([model.reconstruct(real[i : i + 8], emb[i : i + 8]) for i in range(0, len(idx), 8)])
    gen = np.concatenate([model.imagine(emb[i : i + 8]) for i in range(0, len(idx), 8)])
    train_eps = split["train"][:: max(1, len(split["train"]) // args.mean_episodes)][: args.mean_episodes]
    train = build_clip_set(ds, encoder, split["train"], cfg)
    picked = [train.episodes.index(e) for e in train_eps]
    mean = train.frames[picked].mean(axis=(0, 1), dtype=np.float64).round().astype(np.uint8)
    nearest = train.batch(np.argmax(emb @ train.embeddings.T, axis=1))
    del train
    motion = mse(real[:, 1:], real[:, :-1]).mean(1)  # how much each real clip moves
    moving = np.argsort(motion)[-max(1, len(idx) // 4) :]
    res = {
        "domain": args.domain, "dataset": str(ds.root), "heldout_episodes": split["heldout"], "clips": len(idx),
        "frames_per_clip": cfg.clip_length, "frame_stride": cfg.frame_stride, "encoder": model.encoder_spec,
        "all_clips": quality(real, recon, gen, mean, nearest),
        "moving_quarter": quality(real[moving], recon[moving], gen[moving], mean, nearest[moving]),
        "imagination_mse_by_frame": [round(float(v), 6) for v in mse(gen, real).mean(0)],
        "seconds": round(time.perf_counter() - t0, 1),
    }
    res["training"] = plot_curve(folder, tag)
    show = list(np.linspace(0, len(idx) - 1, 2).round().astype(int)) + list(moving[-2:])
    rows = [clip[j] for j in show for clip in (real, recon, gen)]
    png = frame_strip(real[0], RESULTS / f"{stem}.png", every=4, rows=rows)
    atomic_write_text(RESULTS / f"{stem}.json", json.dumps(res, indent=2))
    per_t = res["imagination_mse_by_frame"]
    lines = [
        f"# Video model quality on held-out {args.domain} clips", "",
        f"`python benchmarks/imagine_quality.py --domain {args.domain} --clips {args.clips}"
        f"{f' --model-dir {args.model_dir}' if args.model_dir else ''}{f' --name {args.name}' if args.name else ''}`: "
        f"{len(idx)} clips of "
        f"{cfg.clip_length} frames (every {cfg.frame_stride} steps) from held-out episodes {split['heldout']} of "
        f"{ds.root}; model trained {res['training']['updates']} updates on {len(split['train'])} episodes with "
        f"{model.encoder_spec['encoder']} clip embeddings. 'Moving' is the quarter of the clips whose real frames "
        "change most from frame to frame.", "",
        "| per-frame MSE (pixels in [0, 1]) | all clips | moving quarter |", "|---|---|---|",
    ]
    names = {"reconstruction": "reconstruction (posterior over the real frames)",
             "imagination": "imagination (from the clip's embedding alone)",
             "mean_frame_baseline": "baseline: mean training frame",
             "other_clip_imagination": "baseline: imagination of another clip of the set",
             "nearest_training_clip": "baseline: the training clip with the nearest embedding",
             "imagination_beats_mean_frame": "share of clips where imagination beats the mean frame"}
    for key, name in names.items():
        a, b = res["all_clips"][key], res["moving_quarter"][key]
        lines.append(f"| {name} | {a:.2f} | {b:.2f} |" if key == "imagination_beats_mean_frame" else
                     f"| {name} | {a:.5f} | {b:.5f} |")
    lines += [
        "", f"Imagination MSE by frame (first, middle, last): {per_t[0]:.5f}, {per_t[len(per_t) // 2]:.5f}, "
        f"{per_t[-1]:.5f}.", "",
        f"![real / reconstructed / imagined]({png.name}) rows: real, reconstructed, imagined, for two evenly "
        "spaced and the two most moving clips (every 4th frame).", "",
        f"Training curve: [imagine_training_{tag}.png](imagine_training_{tag}.png).",
    ]
    atomic_write_text(RESULTS / f"{stem}.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
