"""Training the state encoder on frames rendered from the grounding rollouts, made to hold on user videos.

A user's clip is not rendered like our dataset: dm_control's default quality has shadows and
multisampling, and a clip may be 64 to 480 px, or re-encoded with other colours. So every training
segment is rendered with a setting drawn from ``RenderMix`` (fast or default quality, a size, then the
same centre-crop-and-resize every query goes through), and every stack gets the same random colour
and crop jitter on its k frames. The segments of 10% of the episodes are held out: they measure the
residual error per state dimension that scales the search space (:mod:`rlzero.encoders.state_cnn`).

They also calibrate chosen dimensions (:func:`calibrate`). A network trained on squared error shrinks what it
reads uncertainly toward the data's mean: the cheetah's encoder read its own held-out segments' forward speed
as 0.04 + 0.69 x the true speed, and expert clips at 0.65 of theirs, so a walk was imitated as a slower one.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import torch
import torch.nn.functional as F

from ..configs import Config
from ..data.balance import cluster_balanced_weights
from ..data.render import render_physics
from ..files import atomic_path, atomic_write_text
from .base import resize_batch
from .state_cnn import StateCNN, StateCNNConfig, StateEncoder, stack_frames, stack_indices


@dataclass(frozen=True)
class RenderMix(Config):
    """How training segments are rendered: quality and source size are drawn per segment."""

    default_quality: float = 0.3  # share of segments with dm_control's shadows and multisampling
    sizes: tuple[int, ...] = (64, 96, 128, 256)
    h264: float = 0.0  # share of segments written to an mp4 at their size (quality 2-8 of 10) and read back


@dataclass(frozen=True)
class TrainConfig(Config):
    """``segments`` short windows from random episodes: many behaviours for the same render budget (64
    windows of 250 steps overfitted: held-out error 5x the training loss on walker, no better than the
    mean on quadruped). ``holdout``: share of episodes kept out of training entirely."""

    segments: int = 400
    segment_length: int = 50
    holdout: float = 0.1
    batch: int = 128
    lr: float = 1e-3
    weight_decay: float = 1e-4
    steps: int = 4000
    max_minutes: float = 25.0
    seed: int = 0
    mix: RenderMix = RenderMix()
    stack_gap: int = 1  # the encoder's ``gap`` (:class:`~rlzero.encoders.state_cnn.StateCNNConfig`)
    size: int = 64  # the encoder's input side (px): segments are rendered, and queries resized, to it
    pool: int = 0  # the encoder's ``pool``
    crop: float = 1.0  # the encoder's ``crop``: segments are rendered, and queries resized, through it
    balance: int = 0  # >0: segments centred on steps drawn evenly over this many state clusters, not uniformly
    b_weight: float = 0.0  # >0: also fit the FB model's B of the predicted state (1 - cosine), with this weight

    @classmethod
    def from_dict(cls, d: dict) -> TrainConfig:
        """The config an encoder's training record stores (JSON: lists for tuples). Fields it lacks, from
        before they existed, take their defaults, which is what those encoders were trained with; a field
        this version does not know fails by name, as every config's does (:class:`rlzero.configs.Config`)."""
        mix = dict(d.get("mix", {}))
        if "sizes" in mix:
            mix["sizes"] = tuple(mix["sizes"])
        return super().from_dict({**d, "mix": RenderMix.from_dict(mix)})


def render_segments(domain: str, physics: np.ndarray, starts: np.ndarray, length: int, mix: RenderMix,
                    seed: int, progress: bool = False, size: int = 64,
                    crop: float = 1.0) -> tuple[np.ndarray, list[dict]]:
    """Frames (segments, length, size, size, 3) of ``physics[start:start+length]`` per start, one setting each
    (its source size drawn from ``mix``, then cropped and resized to ``size`` as every query is)."""
    from ..project.video import h264_round_trip, resize_frames

    rng = np.random.default_rng(seed)
    out = np.empty((len(starts), length, size, size, 3), np.uint8)
    settings = []
    for i, start in enumerate(starts):
        quality = "default" if rng.random() < mix.default_quality else "fast"
        source = int(rng.choice(mix.sizes))
        frames = render_physics(domain, physics[start : start + length], source, quality == "fast")
        setting = {"quality": quality, "size": source}
        if mix.h264 > 0 and rng.random() < mix.h264:  # drawn only when asked: the other settings stay as they were
            setting["h264"] = round(float(rng.uniform(2, 8)), 1)
            frames = h264_round_trip(frames, setting["h264"])
        out[i] = resize_frames(frames, size, crop)
        settings.append(setting)
        if progress and (i + 1) % 50 == 0:
            print(f"render {domain}: {i + 1}/{len(starts)} segments", flush=True)
    return out, settings


def augment(x: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    """Colour and crop jitter of stacks (B, 3k, H, W), the same for the k frames of a stack.

    The batch is zoomed by 6-19% (one factor per batch) and each stack cropped back at a random offset;
    brightness, channel gains, offset and saturation are drawn per stack. Cheap on purpose: per-stack
    grid_sample cost as much as the network's update on one core.
    """
    b, c, h, w = x.shape
    k = c // 3
    u = lambda *shape: torch.rand(*shape, generator=gen)  # noqa: E731
    zoom = h + int(h * (4 + 8 * float(u(1))) / 64)
    x = F.interpolate(x, size=(zoom, zoom), mode="bilinear", align_corners=False)
    top = torch.randint(0, zoom - h + 1, (b,), generator=gen)
    left = torch.randint(0, zoom - w + 1, (b,), generator=gen)
    x = torch.stack([x[i, :, top[i] : top[i] + h, left[i] : left[i] + w] for i in range(b)]).view(b, k, 3, h, w)
    gain = (0.75 + 0.5 * u(b, 1, 1, 1, 1)) * (0.9 + 0.2 * u(b, 1, 3, 1, 1))
    sat = 0.6 + 0.6 * u(b, 1, 1, 1, 1)
    offset = (u(b, 1, 3, 1, 1) - 0.5) * 0.16
    x = x * (gain * sat) + x.mean(2, keepdim=True) * (gain * (1 - sat)) + offset
    return x.clamp_(0, 1).view(b, c, h, w)


def held_out_episodes(episode: np.ndarray, holdout: float, rng: np.random.Generator) -> np.ndarray:
    """The episodes kept out of training (their segments measure the residuals): the first draw of ``rng``."""
    episodes = np.unique(episode)
    return rng.choice(episodes, size=max(1, int(round(holdout * len(episodes)))), replace=False)


def episode_rows(episode: np.ndarray, step: np.ndarray) -> tuple[np.ndarray, int]:
    """The row of each episode's first step, indexed by episode id, and the episode length.

    Rows need not be in id order (``roll_out`` stores its lockstep batches position by position), but each
    episode must be whole, its steps contiguous and in order, since segments are cut as runs of rows.
    """
    length = int(step.max()) + 1
    ids, first = np.unique(episode, return_index=True)
    rows = np.minimum(first[:, None] + np.arange(length), len(episode) - 1)  # a short last episode fails below
    if len(episode) != len(ids) * length or not (np.array_equal(episode[rows], np.repeat(ids[:, None], length, 1))
                                                 and np.array_equal(step[rows], np.broadcast_to(np.arange(length),
                                                                                                rows.shape))):
        raise ValueError(f"rollouts must hold whole episodes of {length} steps, each one's steps contiguous and "
                         "in order")
    out = np.full(int(ids.max()) + 1, -1, np.int64)
    out[ids] = first
    return out, length


def segment_starts(rollouts, cfg: TrainConfig, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(episode, first row) of each training segment, in row order: uniform over episodes and steps, or with
    ``cfg.balance`` a segment around each step drawn evenly over state clusters, kept inside its episode."""
    first_row, length = episode_rows(rollouts.episode, rollouts.step)
    if cfg.balance:
        centre = rng.choice(len(rollouts.states), cfg.segments, p=cluster_balanced_weights(rollouts.states, cfg.balance,
                                                                                          cfg.seed))
        chosen = rollouts.episode[centre].astype(np.int64)
        offset = np.clip(rollouts.step[centre] - cfg.segment_length // 2, 0, length - cfg.segment_length)
    else:
        episodes = np.unique(rollouts.episode)
        chosen = rng.choice(episodes, size=cfg.segments, replace=cfg.segments > len(episodes)).astype(np.int64)
        offset = rng.integers(0, length - cfg.segment_length + 1, size=len(chosen))
    starts = first_row[chosen] + offset
    order = np.lexsort((starts,))
    return chosen[order], starts[order]


def train_state_encoder(rollouts, cfg: TrainConfig, out: str | Path, progress: bool = True,
                        backward: Callable[[torch.Tensor], torch.Tensor] | None = None,
                        record: dict | None = None, calibrate_dims: np.ndarray | None = None) -> StateEncoder:
    """Render segments of ``rollouts`` (cached in ``out``), train the CNN, measure held-out residuals, save.

    ``backward``: the FB model's B on raw states, needed when ``cfg.b_weight`` > 0. Imitation uses a clip
    only through the mean of B over its predicted states, and standardised state error weighs every
    dimension alike (the quadruped's 24 force sensors, which no frame shows, as much as its height), so
    the B term asks the CNN for the state error that changes B. ``record``: more to keep in the encoder's
    training record (how extra episodes were made, for a resumed build to check). ``calibrate_dims``: dimensions
    to :func:`calibrate` on the held-out segments, after the residual is measured (the residual is the
    network's own, which the search it scales was tuned with).
    """
    if cfg.b_weight > 0 and backward is None:
        raise ValueError(f"b_weight {cfg.b_weight:g} needs the FB model's B (backward=)")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    domain = rollouts.domain
    rng = np.random.default_rng(cfg.seed)
    held_episodes = held_out_episodes(rollouts.episode, cfg.holdout, rng)
    chosen, starts = segment_starts(rollouts, cfg, rng)
    cache, cache_meta = out / "frames.npy", out / "frames.json"
    cached = json.loads(cache_meta.read_text()) if cache.exists() and cache_meta.exists() else {}
    key = json.loads(json.dumps({"starts": starts.tolist(), "length": cfg.segment_length, "size": cfg.size,
                                 "crop": cfg.crop, "mix": asdict(cfg.mix), "seed": cfg.seed}))  # as read back
    if all(cached.get(k) == v for k, v in key.items()):  # the frames these settings render, not another mix's
        frames = np.load(cache, allow_pickle=False)
        settings = cached["settings"]
    else:
        frames, settings = render_segments(domain, rollouts.physics, starts, cfg.segment_length, cfg.mix, cfg.seed,
                                           progress, cfg.size, cfg.crop)
        with atomic_path(cache) as tmp:
            np.save(tmp, frames)
        atomic_write_text(cache_meta, json.dumps({**key, "settings": settings}))
    idx = starts[:, None] + np.arange(cfg.segment_length)[None]
    targets = rollouts.states[idx]  # (segments, length, state_dim)
    mean, std = rollouts.states.mean(0), rollouts.states.std(0) + 1e-6
    net_cfg = StateCNNConfig(domain, rollouts.states.shape[1], gap=cfg.stack_gap, size=cfg.size, pool=cfg.pool,
                             crop=cfg.crop, state_mean=mean.tolist(), state_std=std.tolist())
    net = StateCNN(net_cfg)
    held = np.isin(chosen, held_episodes)
    hold, train = np.flatnonzero(held), np.flatnonzero(~held)
    if len(hold) == 0 or len(train) == 0:
        raise ValueError(f"{cfg.segments} segments leave no {'held-out' if len(hold) == 0 else 'training'} "
                         "segment; use more segments or another holdout share")
    y = torch.from_numpy((targets - mean) / std).float()
    if cfg.b_weight > 0:
        mean_t, std_t = torch.from_numpy(mean).float(), torch.from_numpy(std).float()
        with torch.no_grad():
            b_target = backward(torch.from_numpy(targets.reshape(-1, targets.shape[-1])).float()).view(
                *targets.shape[:2], -1)
    gen = torch.Generator().manual_seed(cfg.seed)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, cfg.steps)
    log = []
    begin = time.perf_counter()
    k, gap = net_cfg.k, net_cfg.gap
    for step in range(cfg.steps):
        seg = torch.from_numpy(train[rng.integers(len(train), size=cfg.batch)])
        t = torch.from_numpy(rng.integers(0, cfg.segment_length, size=cfg.batch))
        ts = stack_indices(t, k, gap)
        x = torch.from_numpy(frames[seg[:, None].numpy(), ts.numpy()]).permute(0, 1, 4, 2, 3).float().div_(255)
        x = augment(x.flatten(1, 2), gen)
        pred = net(x)
        loss = F.mse_loss(pred, y[seg, t])
        if cfg.b_weight > 0:
            b_loss = (1 - F.cosine_similarity(backward(pred * std_t + mean_t), b_target[seg, t], dim=-1)).mean()
            loss = loss + cfg.b_weight * b_loss
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        if step % 200 == 0 or step == cfg.steps - 1:
            log.append({"step": step, "loss": loss.item(), "minutes": (time.perf_counter() - begin) / 60,
                        **({"b_loss": b_loss.item()} if cfg.b_weight > 0 else {})})
            if progress:
                print(f"state encoder {domain}: step {step} loss {loss.item():.4f}", flush=True)
        if (time.perf_counter() - begin) / 60 > cfg.max_minutes:
            break
    net.eval()
    residual = held_out_residual(net, frames[hold], y[hold], k, gap)
    net_cfg.residual = residual.tolist()
    encoder = StateEncoder(net_cfg, net)
    encoder.training = {"config": asdict(cfg), "steps": step + 1,
                        "minutes": round((time.perf_counter() - begin) / 60, 1), "train_segments": len(train),
                        "held_out_segments": len(hold), "held_out_episodes": len(held_episodes),
                        "held_out_episode_ids": sorted(int(e) for e in held_episodes), "final_loss": log[-1]["loss"],
                        "held_out_mse": float((residual**2).mean()),
                        "render_settings": dict(Counter(f"{s['quality']}-{s['size']}" + ("-h264" if "h264" in s else "")
                                                        for s in settings)), **(record or {})}
    if calibrate_dims is not None:
        calibrate(encoder, frames[hold], targets[hold], calibrate_dims)
    encoder.save(out / "encoder")
    atomic_write_text(out / "train_log.json", json.dumps(log))
    return encoder


MIN_SLOPE = 0.3  # a dimension the network reads with less slope than this is left as it is: dividing by the
# slope would mostly amplify its noise


@torch.no_grad()
def calibrate(encoder: StateEncoder, frames: np.ndarray, states: np.ndarray, dims: np.ndarray) -> dict:
    """Calibrate ``dims`` of ``encoder`` in place on held-out segments (``frames`` (S, T, H, W, 3) and their true
    ``states`` (S, T, state_dim)): fit predicted = offset + slope x true by least squares, per dimension, and read
    (predicted - offset) / slope instead, folded into the head's last layer, so the artefact keeps its format.
    The inverse of the forward fit makes a clip's mean reading unbiased for its true mean, where regressing the
    truth on the prediction would shrink it further. Returns the record of what was changed."""
    per_segment = [encoder.predict(seg) for seg in frames]  # one row per frame stack: the segment's last steps
    pred = np.concatenate(per_segment)
    true = np.concatenate([st[-len(p):] for st, p in zip(states, per_segment)])
    mean, std = np.asarray(encoder.cfg.state_mean), np.asarray(encoder.cfg.state_std)
    last = encoder.net.head[-1]
    record: dict[str, list] = {"asked": [int(x) for x in dims], "dims": [], "offset": [], "slope": []}
    for d in record["asked"]:
        slope, offset = np.polyfit(true[:, d], pred[:, d], 1)
        if slope < MIN_SLOPE:
            continue
        # the net outputs standardised y, read as y std + mean; calibrated, it must output
        # ((y std + mean - offset) / slope - mean) / std, which is y / slope plus a constant
        last.weight[d] /= slope
        last.bias[d] = last.bias[d] / slope + float(((mean[d] - offset) / slope - mean[d]) / std[d])
        for key, value in (("dims", d), ("offset", float(offset)), ("slope", float(slope))):
            record[key].append(value)
    encoder.training["calibration"] = record
    return record


def held_out_segments(rollouts, encoder: StateEncoder, out: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The held-out segments of an encoder trained in ``out`` (its frame cache and held-out episodes): frames
    (S, T, H, W, 3) and true states (S, T, state_dim). Encoders trained before the held-out episodes were recorded
    get them drawn again, as training drew them (the first draw of its seeded generator)."""
    out = Path(out)
    meta = json.loads((out / "frames.json").read_text())
    starts, length = np.asarray(meta["starts"]), int(meta["length"])
    held = encoder.training.get("held_out_episode_ids")
    if held is None:
        cfg = TrainConfig.from_dict(encoder.training["config"])
        held = held_out_episodes(rollouts.episode, cfg.holdout, np.random.default_rng(cfg.seed))
    keep = np.flatnonzero(np.isin(rollouts.episode[starts], held))
    frames = np.load(out / "frames.npy", mmap_mode="r")
    return np.asarray(frames[keep]), rollouts.states[starts[keep, None] + np.arange(length)[None]]


@torch.inference_mode()
def held_out_residual(net: StateCNN, frames: np.ndarray, targets: torch.Tensor, k: int, gap: int = 1) -> np.ndarray:
    """RMS error per state dimension (standardised units) over held-out segments, unaugmented."""
    errs = []
    for seg, y in zip(frames, targets):
        errs.append((net(stack_frames(resize_batch(seg, seg.shape[1]), k, gap)) - y).pow(2))
    return torch.cat(errs).mean(0).sqrt().numpy()
