"""The FB training loop: uniform replay sampling, CSV logs, resumable checkpoints, the final model.

Resuming is exact: the checkpoint holds networks, targets, Adam state, both RNG states and the step,
and log/eval rows written after the last checkpoint (by a run that was killed) are dropped on resume,
so the CSV files read as one uninterrupted run.

A run can also start from a published inference model (``init``) when its checkpoint is gone, e.g. on a
fresh machine where only the committed model survives. That is a warm start, not a resume: networks and
observation normaliser are the model's, the targets are copies of them, and Adam and the RNGs start
fresh; the model's provenance says so. Because Adam starts fresh, a warm start may change the
optimiser's settings, and how training z's are drawn (``WARM_START_FREE_FIELDS``); every field that shapes
the networks or what F and B mean must match.
"""

from __future__ import annotations

import csv
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from rlzero.bfm.agent import FBAgent
from rlzero.bfm.config import FBConfig
from rlzero.bfm.model import FBModel
from rlzero.files import atomic_path

CHECKPOINT_FILE = "checkpoint.pt"
LOG_FILE = "log.csv"
EVAL_FILE = "eval.csv"
MODEL_DIR = "model"

EvalFn = Callable[[FBModel, int], dict[str, float]]


@dataclass
class Transitions:
    """Reward-free transitions (s, a, s') as float32 arrays with a shared first dimension.

    ``episode_length`` > 0 says the rows are whole episodes of that length back to back, which window z's
    (``FBConfig.z_window_ratio``) need; 0 says nothing is known of their order.
    """

    state: np.ndarray
    action: np.ndarray
    next_state: np.ndarray
    episode_length: int = 0

    def __post_init__(self) -> None:
        self.state = np.ascontiguousarray(self.state, dtype=np.float32)
        self.action = np.ascontiguousarray(self.action, dtype=np.float32)
        self.next_state = np.ascontiguousarray(self.next_state, dtype=np.float32)
        n = self.state.shape[0]
        if self.action.shape[0] != n or self.next_state.shape[0] != n:
            raise ValueError(
                f"state, action and next_state lengths differ: {n}, {self.action.shape[0]}, {self.next_state.shape[0]}"
            )
        if self.state.shape != self.next_state.shape:
            raise ValueError(f"state {self.state.shape} and next_state {self.next_state.shape} shapes differ")
        if self.episode_length < 0 or (self.episode_length and n % self.episode_length):
            raise ValueError(f"{n} transitions are not whole episodes of length {self.episode_length}")

    def __len__(self) -> int:
        return self.state.shape[0]


class UniformSampler:
    """Uniform minibatches with replacement; the tensors share memory with the numpy arrays (no copy).

    With ``windows`` > 0 each batch also holds ``window_next_state``: that many runs of ``window``
    consecutive next-states, each inside one episode, their starts uniform over the places they fit.
    """

    def __init__(self, transitions: Transitions, batch_size: int, seed: int = 0, *, windows: int = 0,
                 window: int = 1) -> None:
        if len(transitions) == 0:
            raise ValueError("no transitions to sample from")
        if windows and not transitions.episode_length:
            raise ValueError("window z's need transitions stored as whole episodes (episode_length)")
        if windows and window > transitions.episode_length:
            raise ValueError(f"a window of {window} steps does not fit an episode of {transitions.episode_length}")
        self.tensors = {
            "state": torch.from_numpy(transitions.state),
            "action": torch.from_numpy(transitions.action),
            "next_state": torch.from_numpy(transitions.next_state),
        }
        self.n = len(transitions)
        self.batch_size = batch_size
        self.windows, self.window = windows, window
        self.episode_length = transitions.episode_length
        self.generator = torch.Generator().manual_seed(seed)

    def sample(self) -> dict[str, torch.Tensor]:
        idx = torch.randint(self.n, (self.batch_size,), generator=self.generator)
        batch = {k: v.index_select(0, idx) for k, v in self.tensors.items()}
        if self.windows:
            episode = torch.randint(self.n // self.episode_length, (self.windows, 1), generator=self.generator)
            offset = torch.randint(self.episode_length - self.window + 1, (self.windows, 1), generator=self.generator)
            rows = episode * self.episode_length + offset + torch.arange(self.window)
            batch["window_next_state"] = self.tensors["next_state"][rows]
        return batch


def truncate_csv(path: Path, max_step: int) -> None:
    """Drop rows logged after ``max_step`` (work a killed run did past its last checkpoint)."""
    if not path.exists():
        return
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return
    kept = [rows[0]] + [r for r in rows[1:] if r and int(r[0]) <= max_step]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        csv.writer(f).writerows(kept)


def _append_csv(path: Path, row: dict[str, float | int]) -> None:
    """Append a row; the header comes from the first row written (and new columns are not allowed)."""
    new = not path.exists() or path.stat().st_size == 0
    with path.open("a", newline="") as f:
        writer = csv.writer(f)
        if new:
            writer.writerow(list(row))
        writer.writerow(list(row.values()))


def _save_checkpoint(path: Path, agent: FBAgent, sampler: UniformSampler, step: int, domain: str,
                     history: list[dict]) -> None:
    state = {
        "step": step,
        "domain": domain,
        "config": json.dumps(agent.cfg.to_dict(), sort_keys=True),
        "data_history": json.dumps(history),
        "agent": agent.state_dict(),
        "sampler_generator": sampler.generator.get_state(),
    }
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def _data_history(state: dict) -> list[dict]:
    """Which datasets trained which steps; checkpoints written before this was recorded say so."""
    if "data_history" in state:
        return json.loads(state["data_history"])
    return [{"from_step": 0, "datasets": "not recorded"}] if int(state["step"]) > 0 else []


def _config_diff(saved: dict, now: FBConfig, ignore: tuple[str, ...] = ()) -> dict:
    """Fields whose saved value differs from ``now``'s, as ``{field: (saved, now)}``."""
    return {k: (saved.get(k), v) for k, v in now.to_dict().items() if k not in ignore and saved.get(k) != v}


def _load_checkpoint(path: Path, agent: FBAgent, sampler: UniformSampler, domain: str) -> tuple[int, list[dict]]:
    state = torch.load(path, weights_only=True)
    diff = _config_diff(json.loads(state["config"]), agent.cfg)
    if diff:
        raise ValueError(f"{path}: checkpoint was trained with a different config (saved, now): {diff}")
    if state["domain"] != domain:
        raise ValueError(f"{path}: checkpoint is for domain {state['domain']!r}, not {domain!r}")
    agent.load_state_dict(state["agent"])
    sampler.generator.set_state(state["sampler_generator"])
    return int(state["step"]), _data_history(state)


WARM_START_FREE_FIELDS = ("num_steps", "lr_f_b", "lr_actor", "z_window_ratio", "z_window")


def check_warm_start(config: FBConfig, init: FBModel, domain: str, steps: int) -> int:
    """Why ``init`` cannot seed a run of ``config`` for ``steps`` steps (ValueError), else its step count."""
    if init.domain != domain:
        raise ValueError(f"init model is for domain {init.domain!r}, not {domain!r}")
    diff = _config_diff(init.cfg.to_dict(), config, ignore=WARM_START_FREE_FIELDS)
    if diff:
        raise ValueError(f"init model was trained with a different config (init, now): {diff}")
    if "steps" not in init.provenance:
        raise ValueError("init model records no training step count (config.json 'training.steps')")
    done = int(init.provenance["steps"])
    if done >= steps:
        raise ValueError(f"init model has trained {done} steps already; ask for more than that")
    return done


def train(
    config: FBConfig,
    transitions: Transitions,
    out_dir: str | os.PathLike,
    *,
    domain: str,
    seed: int = 0,
    steps: int | None = None,
    checkpoint_every: int = 10_000,
    log_every: int = 1_000,
    progress: bool = True,
    eval_fn: EvalFn | None = None,
    eval_every: int | None = None,
    datasets: list[dict] | None = None,
    init: FBModel | None = None,
) -> FBModel:
    """Train (or resume training) an FB agent up to ``steps`` gradient steps; return the final model.

    Writes ``log.csv`` (mean losses per ``log_every`` steps), ``eval.csv`` (``eval_fn`` results every
    ``eval_every`` steps), ``checkpoint.pt`` (every ``checkpoint_every`` steps and at the end) and the
    inference model in ``model/``. Rerunning with the same arguments after a crash continues from the
    last checkpoint; rerunning a finished run only rewrites ``model/``. ``datasets`` describes the data
    (see :meth:`rlzero.data.Dataset.describe`); the model's ``provenance`` (``training`` in config.json)
    lists it per stretch of steps, so a run resumed on other data says which steps saw which. ``init``
    warm-starts a run that has no checkpoint yet from a published model (see the module docstring);
    the step count goes on from the model's.
    """
    if transitions.state.shape[1] != config.obs_dim or transitions.action.shape[1] != config.action_dim:
        raise ValueError(
            f"transitions have obs/action dims {transitions.state.shape[1]}/{transitions.action.shape[1]}, "
            f"config expects {config.obs_dim}/{config.action_dim}"
        )
    total = config.num_steps if steps is None else steps
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ckpt = out / CHECKPOINT_FILE
    agent = FBAgent(config, domain=domain, seed=seed)
    sampler = UniformSampler(transitions, config.batch_size, seed=seed,
                             windows=round(config.z_window_ratio * config.batch_size), window=config.z_window)
    warm = False
    if ckpt.exists():
        start, history = _load_checkpoint(ckpt, agent, sampler, domain)
    elif init is not None:
        start = check_warm_start(config, init, domain, total)
        agent.load_model(init)
        history = list(init.provenance.get("data") or [{"from_step": 0, "datasets": "not recorded"}])
        warm = True
    else:
        start, history = 0, []
        if config.obs_norm:
            agent.fit_normalizer(sampler.tensors["state"])
    data = datasets if datasets is not None else "not recorded"
    if warm:
        history.append({"from_step": start, "datasets": data,
                        "warm_start": "networks and normaliser from a published model; targets copied, Adam fresh"})
        changed = _config_diff(init.cfg.to_dict(), config, ignore=("num_steps",))
        if changed:  # only WARM_START_FREE_FIELDS can differ here (check_warm_start)
            history[-1]["changed"] = {k: list(v) for k, v in changed.items()}
    elif start < total and (not history or history[-1]["datasets"] != data):
        history.append({"from_step": start, "datasets": data})
    truncate_csv(out / LOG_FILE, start)
    truncate_csv(out / EVAL_FILE, start)

    sums: dict[str, float] = {}
    count = 0
    t_last = time.perf_counter()
    bar = tqdm(total=total, initial=start, disable=not progress, desc="FB", unit="step", dynamic_ncols=True)
    for step in range(start + 1, total + 1):
        metrics = agent.update(sampler.sample())
        for k, v in metrics.items():
            sums[k] = sums.get(k, 0.0) + v
        count += 1
        bar.update(1)
        if step % log_every == 0 or step == total:
            now = time.perf_counter()
            row = {"step": step, "steps_per_s": count / max(now - t_last, 1e-9)}
            row.update({k: v / count for k, v in sums.items()})
            _append_csv(out / LOG_FILE, row)
            bar.set_postfix(fb=f"{row['fb_loss']:.3g}", q=f"{row['q']:.3g}")
            sums, count, t_last = {}, 0, now
        if eval_fn is not None and eval_every and (step % eval_every == 0 or step == total):
            _append_csv(out / EVAL_FILE, {"step": step, **eval_fn(agent.to_model(), step)})
        if step % checkpoint_every == 0 or step == total:
            _save_checkpoint(ckpt, agent, sampler, step, domain, history)
    bar.close()
    model = agent.to_model()
    model.provenance = {"steps": max(start, total), "data": history}
    model.save(out / MODEL_DIR)
    return model


def export_checkpoint(run_dir: str | os.PathLike, target: str | os.PathLike) -> tuple[FBModel, int]:
    """Write the inference model of a run's latest checkpoint (training may still be going on)."""
    path = Path(run_dir) / CHECKPOINT_FILE
    if not path.exists():
        raise FileNotFoundError(f"{path}: no checkpoint yet (one is written every checkpoint_every steps)")
    state = torch.load(path, weights_only=True)
    agent = FBAgent(FBConfig.from_dict(json.loads(state["config"])), domain=state["domain"])
    agent.load_state_dict(state["agent"])
    model = agent.to_model()
    model.provenance = {"steps": int(state["step"]), "data": _data_history(state)}
    model.save(target)
    return model, int(state["step"])
