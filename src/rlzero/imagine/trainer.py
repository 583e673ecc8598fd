"""Training the video model: losses, the loop, CSV logs, exact resume, held-out evaluation.

One update on a batch of clips and their embeddings e:

* reconstruction: the posterior pass over the real frames (of the first ``posterior_clips`` clips),
  decoded, against the frames: squared error summed over a frame's pixels (Dreamer's image loss), not
  averaged. Averaged, the 12288 pixel errors of ~0.01 count as one number of ~0.01 against one free nat
  of KL, so the posterior carries almost no information and the decoder learns the mean frame; on
  diverse frames (a walker that falls, turns and rolls) training stalled there;
* KL between posterior and the dynamics ensemble's prior, DreamerV3-style balanced with free nats;
* imagination: the open-loop pass from e alone (what :meth:`ImagineModel.imagine` runs), decoded,
  against the same frames (the same per-frame sum), which is what makes the model generate from an
  embedding;
* aligner: denoise noisy copies of e (GenRL's text-free aligner training).

``decode_frames`` random time steps per batch are decoded (the GRU always runs the whole clip).
Resuming is exact, as in ``bfm/trainer.py``: the checkpoint holds the model, Adam, the sampling and
noise generators, and the step; CSV rows written after the last checkpoint are dropped on resume. The
episode split is fixed at the first start (``split.json``), so episodes rendered later never move a
held-out episode into training.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from ..bfm.trainer import _append_csv, truncate_csv
from ..data.balance import cluster_balanced_weights
from ..data.store import Dataset, DatasetError
from ..files import atomic_path, atomic_write_text
from .aligner import aligner_loss
from .clips import ClipSet, build_clip_set, clip_starts, split_episodes
from .config import ImagineConfig
from .model import ImagineModel, frames_to_tensor
from .video_encoders import ClipEncoder

CHECKPOINT_FILE = "checkpoint.pt"
LOG_FILE = "log.csv"
EVAL_FILE = "eval.csv"
SPLIT_FILE = "split.json"
MODEL_DIR = "model"


def gaussian_kl(m1: torch.Tensor, s1: torch.Tensor, m2: torch.Tensor, s2: torch.Tensor) -> torch.Tensor:
    """KL(N(m1, s1) || N(m2, s2)) summed over the last dimension."""
    return (torch.log(s2 / s1) + (s1**2 + (m1 - m2) ** 2) / (2 * s2**2) - 0.5).sum(-1)


def check_balance(balance: int, clips: int) -> None:
    if balance > clips:
        raise ValueError(f"balance={balance} clusters needs at least as many training clips, got {clips}")


class ImagineLearner:
    """The model, its optimiser and the random generators of training."""

    def __init__(self, cfg: ImagineConfig, *, domain: str, encoder_spec: dict, seed: int = 0) -> None:
        torch.manual_seed(seed)
        self.cfg = cfg
        self.model = ImagineModel(cfg, domain, encoder_spec)
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=cfg.lr)
        self.noise = torch.Generator().manual_seed(seed + 1)
        self.sampler = torch.Generator().manual_seed(seed + 2)
        self.weights: torch.Tensor | None = None

    def balance_over(self, clips: ClipSet) -> None:
        """Draw ``clips`` uniformly over ``cfg.balance`` clusters of their embeddings (no-op when 0)."""
        if not self.cfg.balance:
            return
        check_balance(self.cfg.balance, len(clips))
        self.weights = torch.from_numpy(cluster_balanced_weights(clips.embeddings, self.cfg.balance, seed=0))

    def losses(self, frames: torch.Tensor, e: torch.Tensor) -> dict[str, torch.Tensor]:
        cfg, m = self.cfg, self.model
        steps = frames.shape[1]
        k = cfg.decode_frames or steps
        idx = torch.randperm(steps, generator=self.noise)[:k].sort().values
        target = frames[:, idx]
        n = cfg.posterior_clips or frames.shape[0]
        post = m.observe(frames[:n], e[:n], self.noise)
        pixels = target[0, 0].numel()
        recon = ((m.decode(post["h"][:, idx], post["s"][:, idx]) - target[:n]) ** 2).mean()
        pm, ps = post["post_mean"][None], post["post_std"][None]
        dyn = gaussian_kl(pm.detach(), ps.detach(), post["prior_mean"], post["prior_std"]).mean()
        rep = gaussian_kl(pm, ps, post["prior_mean"].detach(), post["prior_std"].detach()).mean()
        kl = cfg.kl_dyn * dyn.clamp(min=cfg.kl_free) + cfg.kl_rep * rep.clamp(min=cfg.kl_free)
        h, s = m.imagine_latents(e, steps)
        imagined = ((m.decode(h[:, idx], s[:, idx]) - target) ** 2).mean()
        align = aligner_loss(m.aligner, e, cfg.aligner_noise, self.noise)
        total = pixels * (recon + cfg.imagine_weight * imagined) + kl + cfg.aligner_weight * align
        return {"loss": total, "recon_mse": recon, "imagine_mse": imagined, "kl": dyn, "aligner": align}

    def update(self, frames: torch.Tensor, e: torch.Tensor) -> dict[str, float]:
        self.model.train()
        out = self.losses(frames, e)
        self.optimizer.zero_grad(set_to_none=True)
        out["loss"].backward()
        norm = torch.nn.utils.clip_grad_norm_(self.model.parameters(), self.cfg.grad_clip)
        self.optimizer.step()
        return {**{k: float(v.detach()) for k, v in out.items()}, "grad_norm": float(norm)}

    def sample(self, clips: ClipSet) -> tuple[torch.Tensor, torch.Tensor]:
        if self.weights is None:
            idx = torch.randint(len(clips), (self.cfg.batch_size,), generator=self.sampler).numpy()
        else:
            idx = torch.multinomial(self.weights, self.cfg.batch_size, replacement=True, generator=self.sampler).numpy()
        return frames_to_tensor(clips.batch(idx)), torch.from_numpy(clips.embeddings[idx])

    def state_dict(self) -> dict:
        return {"model": self.model.state_dict(), "optimizer": self.optimizer.state_dict(),
                "noise": self.noise.get_state(), "sampler": self.sampler.get_state()}

    def load_state_dict(self, state: dict) -> None:
        self.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.noise.set_state(state["noise"])
        self.sampler.set_state(state["sampler"])


@torch.no_grad()
def evaluate(model: ImagineModel, clips: ClipSet, idx: np.ndarray, batch: int = 8) -> dict[str, float]:
    """Per-frame MSE (pixels in [0, 1]) of reconstruction and of imagination on clips ``idx``."""
    model.eval()
    rec, gen = [], []
    for a in range(0, len(idx), batch):
        part = idx[a : a + batch]
        frames = frames_to_tensor(clips.batch(part))
        e = torch.from_numpy(clips.embeddings[part])
        post = model.observe(frames, e, sample=False)
        rec.append(((model.decode(post["h"], post["s"]) - frames) ** 2).mean((2, 3, 4)))
        gen.append(((model.decode(*model.imagine_latents(e, frames.shape[1])) - frames) ** 2).mean((2, 3, 4)))
    return {"heldout_recon_mse": float(torch.cat(rec).mean()), "heldout_imagine_mse": float(torch.cat(gen).mean())}


def _config_json(cfg: ImagineConfig) -> str:
    return json.dumps(cfg.to_dict(), sort_keys=True)


def _save_checkpoint(path: Path, learner: ImagineLearner, step: int) -> None:
    state = {"step": step, "config": _config_json(learner.cfg), "domain": learner.model.domain,
             "encoder": json.dumps(learner.model.encoder_spec, sort_keys=True), "learner": learner.state_dict()}
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def _load_checkpoint(path: Path, learner: ImagineLearner) -> int:
    state = torch.load(path, weights_only=True)
    saved = type(learner.cfg).from_dict(json.loads(state["config"])).to_dict()  # fields added since: defaults
    if saved != learner.cfg.to_dict():
        diff = {k: (saved.get(k), v) for k, v in learner.cfg.to_dict().items() if saved.get(k) != v}
        raise ValueError(f"{path}: checkpoint was trained with a different config (saved, now): {diff}")
    if state["domain"] != learner.model.domain:
        raise ValueError(f"{path}: checkpoint is for domain {state['domain']!r}, not {learner.model.domain!r}")
    if json.loads(state["encoder"]) != learner.model.encoder_spec:
        raise ValueError(f"{path}: checkpoint was trained on {state['encoder']} embeddings, not "
                         f"{learner.model.encoder_spec}")
    learner.load_state_dict(state["learner"])
    return int(state["step"])


def episode_split(ds: Dataset, out: Path, holdout: int, limit: int | None = None) -> dict[str, list[int]]:
    """The run's train/held-out episodes (of the first ``limit`` rendered ones): made at the first start,
    read back on every resume."""
    path = out / SPLIT_FILE
    if path.exists():
        split = json.loads(path.read_text())
        lost = [e for e in split["train"] + split["heldout"] if str(e) not in ds.manifest.frame_checksums]
        if lost:
            raise DatasetError(f"{ds.root}: episodes {lost[:5]} of this run's split ({path}) have no frames any more")
        return split
    train, heldout = split_episodes(ds.rendered_episodes[:limit], holdout)
    split = {"dataset": str(ds.root), "train": train, "heldout": heldout}
    atomic_write_text(path, json.dumps(split))
    return split


def train(
    cfg: ImagineConfig,
    ds: Dataset,
    encoder: ClipEncoder,
    out_dir: str | os.PathLike,
    *,
    holdout: int = 2,
    episodes: int | None = None,
    seed: int = 0,
    steps: int | None = None,
    max_minutes: float | None = None,
    checkpoint_every: int = 200,
    log_every: int = 20,
    eval_every: int = 200,
    eval_clips: int = 32,
    progress: bool = True,
) -> ImagineModel:
    """Train (or resume) up to ``steps`` updates or ``max_minutes`` of wall time (embedding the clips
    included); return the model.

    Writes ``log.csv`` (mean losses per ``log_every`` steps), ``eval.csv`` (held-out MSEs every
    ``eval_every`` steps), ``checkpoint.pt`` and the inference model in ``model/``.
    """
    deadline = time.monotonic() + 60 * max_minutes if max_minutes else None
    total = cfg.num_steps if steps is None else steps
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    split = episode_split(ds, out, holdout, episodes)
    train_clip_count = len(split["train"]) * len(clip_starts(ds.manifest.episode_length, cfg))
    check_balance(cfg.balance, train_clip_count)  # before the clips are embedded (minutes on a real dataset)
    cache = out / "clip-embeddings" / f"{encoder.key}-T{cfg.clip_length}-s{cfg.frame_stride}-e{cfg.start_every}"
    train_clips = build_clip_set(ds, encoder, split["train"], cfg, cache=cache, progress=progress)
    held = build_clip_set(ds, encoder, split["heldout"], cfg, cache=cache, progress=progress) if split["heldout"] else None
    held_idx = np.linspace(0, len(held) - 1, min(eval_clips, len(held))).round().astype(int) if held else None

    learner = ImagineLearner(cfg, domain=ds.domain, encoder_spec=encoder.spec, seed=seed)
    learner.balance_over(train_clips)
    ckpt = out / CHECKPOINT_FILE
    start = _load_checkpoint(ckpt, learner) if ckpt.exists() else 0
    if not start and cfg.embed_norm:
        learner.model.fit_embedding_stats(train_clips.embeddings)
    truncate_csv(out / LOG_FILE, start)
    truncate_csv(out / EVAL_FILE, start)

    sums: dict[str, float] = {}
    count, step = 0, start
    t_last = time.perf_counter()
    bar = tqdm(total=total, initial=start, disable=not progress, desc="imagine", unit="step", dynamic_ncols=True)
    while step < total:
        step += 1
        for k, v in learner.update(*learner.sample(train_clips)).items():
            sums[k] = sums.get(k, 0.0) + v
        count += 1
        bar.update(1)
        stop = deadline is not None and time.monotonic() >= deadline
        if step % log_every == 0 or step == total or stop:
            now = time.perf_counter()
            row = {"step": step, "steps_per_s": count / max(now - t_last, 1e-9), **{k: v / count for k, v in sums.items()}}
            _append_csv(out / LOG_FILE, row)
            bar.set_postfix(rec=f"{row['recon_mse']:.4f}", img=f"{row['imagine_mse']:.4f}")
            sums, count, t_last = {}, 0, now
        if held is not None and (step % eval_every == 0 or step == total or stop):
            _append_csv(out / EVAL_FILE, {"step": step, **evaluate(learner.model, held, held_idx)})
        if step % checkpoint_every == 0 or step == total or stop:
            _save_checkpoint(ckpt, learner, step)
        if stop:
            break
    bar.close()
    learner.model.eval()
    learner.model.save(out / MODEL_DIR)
    return learner.model


def export_checkpoint(run_dir: str | os.PathLike, target: str | os.PathLike) -> tuple[ImagineModel, int]:
    """Write the inference model of a run's latest checkpoint (training may still be going on)."""
    path = Path(run_dir) / CHECKPOINT_FILE
    if not path.exists():
        raise FileNotFoundError(f"{path}: no checkpoint yet")
    state = torch.load(path, weights_only=True)
    model = ImagineModel(ImagineConfig.from_dict(json.loads(state["config"])), state["domain"],
                         json.loads(state["encoder"]))
    model.load_state_dict(state["learner"]["model"])
    model.eval().save(target)
    return model, int(state["step"])


def publish(run_dir: str | os.PathLike, target: str | os.PathLike) -> int:
    """Copy a run's latest checkpoint (as an inference model), its curves and its split to ``target``;
    returns the update count. A ``mapper/`` already in ``target`` is kept."""
    import shutil

    run = Path(run_dir)
    _, step = export_checkpoint(run, target)
    for name in (LOG_FILE, EVAL_FILE):
        if (run / name).exists():
            shutil.copy(run / name, Path(target) / f"train_{name}")
    shutil.copy(run / SPLIT_FILE, Path(target) / SPLIT_FILE)
    return step
