"""Reward-free data collection that survives being killed: one committed episode at a time.

Episode ``i`` of a run with seed ``s`` always starts from the environment seeded by ``(s, i)`` and draws
its exploration noise from the same stream, so a resumed run continues the same sequence. The RND
explorer's nets are checkpointed after each committed episode; its replay buffer is refilled from the
dataset itself, so nothing but the nets needs saving.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..envs import get_domain
from .explorers import RNDConfig, RNDExplorer, make_explorer
from .store import Dataset, DatasetError

EXPLORER_CHECKPOINT = "explorer.pt"


def episode_seeds(seed: int, episode: int) -> tuple[int, np.random.Generator]:
    """The environment seed and the action-noise generator of one episode."""
    ss = np.random.SeedSequence([seed, episode])
    env_seed = int(ss.generate_state(1)[0])
    return env_seed, np.random.default_rng(ss.spawn(1)[0])


def collect(
    domain: str,
    explorer: str,
    steps: int,
    out: str | Path,
    *,
    seed: int = 0,
    task: str | None = None,
    rnd_config: RNDConfig | None = None,
    progress: bool = True,
) -> Dataset:
    """Collect until the dataset at ``out`` holds at least ``steps`` transitions (resuming if it exists).

    ``rnd_config`` is the RND explorer's settings (default ``RNDConfig()``); resuming with other settings
    than the run was started with is an error, as the explorer checkpoint records them.
    """
    if steps <= 0:
        raise ValueError(f"steps must be positive, got {steps}")
    dom = get_domain(domain)
    spec = dom.spec
    probe = dom.make(task, seed=seed)
    out = Path(out)
    ds = Dataset.create(
        out,
        domain=domain,
        state_dim=spec.state_dim,
        action_dim=spec.action_dim,
        physics_dim=probe.physics_state().shape[0],
        episode_length=spec.episode_length,
        explorer=explorer,
        seed=seed,
    )
    if ds.num_episodes and (ds.manifest.explorer, ds.manifest.seed) != (explorer, seed):
        raise DatasetError(
            f"{out} was collected with explorer={ds.manifest.explorer} seed={ds.manifest.seed}; "
            f"resuming it with explorer={explorer} seed={seed} would mix two runs"
        )
    agent = make_explorer(explorer, spec.state_dim, spec.action_dim, seed=seed, rnd_config=rnd_config)
    ckpt = out / EXPLORER_CHECKPOINT
    if isinstance(agent, RNDExplorer) and ds.num_episodes:
        if ckpt.exists():
            agent.load(ckpt)
        keep = min(agent.config.buffer_size, ds.num_steps)
        recent = {k: ds.read(k, ds.num_steps - keep, ds.num_steps) for k in ("state", "action", "next_state")}
        agent.add(recent["state"], recent["action"], recent["next_state"])
        agent.steps = max(agent.steps, ds.num_steps)

    episodes = -(-steps // spec.episode_length)
    bar = tqdm(total=episodes * spec.episode_length, initial=ds.num_steps, disable=not progress, unit="step",
               desc=f"collect {domain}/{explorer}")
    length = spec.episode_length
    while ds.num_episodes < episodes:
        env_seed, rng = episode_seeds(seed, ds.num_episodes)
        env = dom.make(task, seed=env_seed)
        buf = {
            "state": np.empty((length, spec.state_dim), np.float32),
            "action": np.empty((length, spec.action_dim), np.float32),
            "next_state": np.empty((length, spec.state_dim), np.float32),
            "physics": np.empty((length, ds.manifest.physics_dim), np.float64),
        }
        state = env.reset()
        for t in range(length):
            buf["physics"][t] = env.physics_state()
            action = agent.act(state, rng)
            nxt = env.step(action).state
            buf["state"][t], buf["action"][t], buf["next_state"][t] = state, action, nxt
            agent.observe(state, action, nxt)
            state = nxt
        buf["final_physics"] = env.physics_state()
        ds.append_episode(buf)
        agent.save(ckpt, ds.num_episodes)
        bar.update(length)
    bar.close()
    return ds
