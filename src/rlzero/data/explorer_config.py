"""The explorers' names and settings, apart from their networks: `rlzero collect` checks its arguments with
these before it imports torch (:mod:`rlzero.data.explorers` holds the explorers themselves)."""

from __future__ import annotations

from dataclasses import dataclass

from ..envs import get_domain

TASK_PREFIX = "task:"
EXPLORERS = ("rnd", "random", f"{TASK_PREFIX}<task>")


@dataclass(frozen=True)
class ActorCriticConfig:
    """What every actor-critic explorer has: its nets, its learning and its replay buffer."""

    hidden: int = 128
    batch_size: int = 128
    lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.01
    noise_std: float = 0.2
    noise_clip: float = 0.3
    update_every: int = 4
    seed_steps: int = 4000
    buffer_size: int = 200_000


@dataclass(frozen=True)
class RNDConfig(ActorCriticConfig):
    rnd_dim: int = 128


@dataclass(frozen=True)
class TaskConfig(ActorCriticConfig):
    """No RND nets, and one update every 2 steps instead of 4 (URLB's DDPG rate).

    RND only has to keep moving; a task agent's replay is only worth adding if the agent actually learns
    the task (gets the stickman up), so it learns twice as often. Having no RND nets to train, it still
    runs at about 3/4 of RND's steps/s (stickman, 125 vs 170 on a loaded core).
    """

    update_every: int = 2


def explorer_task(name: str, domain: str | None) -> str | None:
    """The task of a ``task:<task>`` explorer name, None for the reward-free explorers.

    Raises ValueError naming the choices for an unknown explorer, or for a task ``domain`` does not have.
    """
    if name in ("rnd", "random"):
        return None
    if not name.startswith(TASK_PREFIX):
        raise ValueError(f"unknown explorer {name!r}; choose one of: {', '.join(EXPLORERS)}")
    if domain is None:
        raise ValueError(f"explorer {name!r} learns a task: give the domain to check it against")
    task = name[len(TASK_PREFIX):]
    tasks = get_domain(domain).spec.tasks
    if task not in tasks:
        raise ValueError(f"explorer {name!r}: {domain} has no task {task!r}; choose one of: "
                         + ", ".join(f"{TASK_PREFIX}{t}" for t in tasks))
    return task


def config_class(name: str) -> type[ActorCriticConfig] | None:
    """The settings dataclass of an explorer name (None: the random explorer has no settings)."""
    if name == "rnd":
        return RNDConfig
    return TaskConfig if name.startswith(TASK_PREFIX) else None
