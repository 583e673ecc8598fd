"""Data collection that survives being killed: one committed episode at a time.

Episode ``i`` of a run with seed ``s`` always starts from the environment seeded by ``(s, i)`` and draws
its exploration noise from the same stream, so a resumed run continues the same sequence. An actor-critic
explorer's nets are checkpointed after each committed episode; its replay buffer is refilled from the
dataset itself (a task explorer's rewards relabelled from the stored physics, which gives the online
rewards bit for bit), so nothing but the nets needs saving.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..envs import get_domain
from .explorer_config import ActorCriticConfig, explorer_task
from .explorers import ActorCriticExplorer, Explorer, TaskExplorer, make_explorer
from .store import Dataset, DatasetError

EXPLORER_CHECKPOINT = "explorer.pt"


def episode_seeds(seed: int, episode: int) -> tuple[int, np.random.Generator]:
    """The environment seed and the action-noise generator of one episode."""
    ss = np.random.SeedSequence([seed, episode])
    env_seed = int(ss.generate_state(1)[0])
    return env_seed, np.random.default_rng(ss.spawn(1)[0])


def next_physics(ds: Dataset, start: int, stop: int) -> np.ndarray:
    """Physics of ``next_state`` for steps [start, stop): the next step's physics inside an episode, the
    episode's ``final_physics`` at its end. ``stop`` must end an episode."""
    length = ds.manifest.episode_length
    if stop % length or not 0 <= start <= stop <= ds.num_steps:
        raise ValueError(f"steps [{start}, {stop}) of {ds.root} do not end on an episode of {length} steps")
    physics = ds.read("physics", start, stop)
    final = ds.read("final_physics", start // length, stop // length)
    out = np.roll(physics, -1, axis=0)
    ends = np.flatnonzero((np.arange(start, stop) + 1) % length == 0)
    out[ends] = final[(start + ends) // length - start // length]
    return out


def open_run(domain: str, explorer: str, out: str | Path, seed: int, task: str | None) -> tuple[Dataset, str | None]:
    """The dataset at ``out`` (created, or reopened to resume the same run) and the task whose reward the
    episodes record (a task explorer's own)."""
    spec = get_domain(domain).spec
    learnt = explorer_task(explorer, domain)
    if learnt is not None and task not in (None, learnt):
        raise ValueError(f"explorer {explorer} learns from the {learnt!r} reward; task={task!r} contradicts it")
    task = learnt or task
    probe = get_domain(domain).make(task, seed=seed)
    out = Path(out)
    ds = Dataset.create(out, domain=domain, state_dim=spec.state_dim, action_dim=spec.action_dim,
                        physics_dim=probe.physics_state().shape[0], episode_length=spec.episode_length,
                        explorer=explorer, seed=seed)
    if ds.num_episodes and (ds.manifest.explorer, ds.manifest.seed) != (explorer, seed):
        raise DatasetError(
            f"{out} was collected with explorer={ds.manifest.explorer} seed={ds.manifest.seed}; "
            f"resuming it with explorer={explorer} seed={seed} would mix two runs"
        )
    return ds, task


def refill(agent: Explorer, ds: Dataset, task: str | None, episodes: list[int] | None = None) -> None:
    """Refill an actor-critic explorer's replay buffer from committed ``episodes`` (default: all), the most
    recent first up to its buffer size; a task explorer's rewards are relabelled from the stored physics,
    which gives the online rewards bit for bit in float32."""
    if not isinstance(agent, ActorCriticExplorer) or not ds.num_episodes:
        return
    length = ds.manifest.episode_length
    episodes = list(range(ds.num_episodes)) if episodes is None else episodes
    keep = episodes[-max(1, -(-agent.config.buffer_size // length)):]
    probe = get_domain(ds.domain).make(task)
    parts = {k: [] for k in ("state", "action", "next_state")}
    rewards = []
    for e in keep:
        for k in parts:
            parts[k].append(ds.read(k, e * length, (e + 1) * length))
        if isinstance(agent, TaskExplorer):
            rewards.append(probe.reward(task, next_physics(ds, e * length, (e + 1) * length)))
    recent = {k: np.concatenate(v)[-agent.config.buffer_size:] for k, v in parts.items()}
    reward = np.concatenate(rewards)[-agent.config.buffer_size:] if rewards else None
    agent.add(recent["state"], recent["action"], recent["next_state"], reward)
    agent.steps = max(agent.steps, len(episodes) * length)


def run_episode(ds: Dataset, task: str | None, agent: Explorer, seed: int, index: int) -> dict[str, np.ndarray]:
    """Episode ``index`` of the run: the environment seeded by ``(seed, index)``, ``agent`` acting (and
    learning online, for an actor-critic explorer)."""
    dom = get_domain(ds.domain)
    spec, length = dom.spec, ds.manifest.episode_length
    env_seed, rng = episode_seeds(seed, index)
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
        step = env.step(action)
        nxt = step.state
        buf["state"][t], buf["action"][t], buf["next_state"][t] = state, action, nxt
        agent.observe(state, action, nxt, step.reward)
        state = nxt
    buf["final_physics"] = env.physics_state()
    return buf


def collect(
    domain: str,
    explorer: str,
    steps: int,
    out: str | Path,
    *,
    seed: int = 0,
    task: str | None = None,
    config: ActorCriticConfig | None = None,
    progress: bool = True,
) -> Dataset:
    """Collect until the dataset at ``out`` holds at least ``steps`` transitions (resuming if it exists).

    ``explorer`` is ``rnd``, ``random`` or ``task:<task>`` (an actor-critic on that task's reward; the
    episodes' online reward is then that task's, and ``task`` must be None or the same). ``config`` is the
    explorer's settings (default ``RNDConfig()`` / ``TaskConfig()``); resuming with other settings than the
    run was started with is an error, as the explorer checkpoint records them.
    """
    if steps <= 0:
        raise ValueError(f"steps must be positive, got {steps}")
    spec = get_domain(domain).spec
    agent = make_explorer(explorer, spec.state_dim, spec.action_dim, seed=seed, config=config, domain=domain)
    ds, task = open_run(domain, explorer, out, seed, task)
    ckpt = Path(out) / EXPLORER_CHECKPOINT
    if isinstance(agent, ActorCriticExplorer) and ds.num_episodes:
        if ckpt.exists():
            agent.load(ckpt)
        refill(agent, ds, task)
    episodes = -(-steps // spec.episode_length)
    bar = tqdm(total=episodes * spec.episode_length, initial=ds.num_steps, disable=not progress, unit="step",
               desc=f"collect {domain}/{explorer}")
    while ds.num_episodes < episodes:
        ds.append_episode(run_episode(ds, task, agent, seed, ds.num_episodes))
        agent.save(ckpt, ds.num_episodes)
        bar.update(spec.episode_length)
    bar.close()
    return ds
