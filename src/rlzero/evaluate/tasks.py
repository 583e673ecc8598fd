"""The paper's evaluation task sets as data, and a small runner that scores any method over them.

Keeping the prompts and video descriptions in one place means every benchmark (win rates, distribution
matching returns, ground-truth returns) runs on the same 25 prompts and 17 videos, worded as in the paper
(Table 1 for the prompts, Appendix Tables 6-7 for the cross-embodied videos). The videos themselves are
not shipped: the user supplies them and attaches them with ``video_tasks(videos={name: path})``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True)
class PromptTask:
    """A language prompt for one domain (the language-to-behaviour experiments)."""

    domain: str
    prompt: str

    @property
    def label(self) -> str:
        return self.prompt


@dataclass(frozen=True)
class VideoTask:
    """A cross-embodied demonstration: ``description`` is the paper's wording, ``video`` the user's file."""

    domain: str
    name: str
    description: str
    video: str | Path | None = None

    @property
    def label(self) -> str:
        return self.name


Task = PromptTask | VideoTask

_PROMPTS: dict[str, tuple[str, ...]] = {
    "walker": ("Lying Down", "Walk like a human", "Run like a human", "Do lunges", "Cartwheel",
               "Strut like a horse", "Crawl like a worm"),
    "quadruped": ("Cartwheel", "Dance", "Walk using three legs", "Balancing on two legs", "Lie still", "Handstand"),
    "cheetah": ("Lie down", "Bunny hop", "Jump high", "Jump on back legs and backflip", "Quadruped walk",
                "Stand in place like a dog"),
    "stickman": ("Lie down stable", "Lunges", "Praying", "Headstand", "Punch", "Plank"),
}

# (name, description); stickman videos are YouTube clips or Meta AI generations, SMPL runs on HumEnv.
_VIDEOS: dict[str, tuple[tuple[str, str], ...]] = {
    "stickman": (
        ("backflip", "Human in backflip position"),
        ("downward_dog", "Downward facing dog yoga pose"),
        ("cow", "Cow yoga pose"),
        ("downward_dog_leg_raised", "Downward dog with one leg raised in the air"),
        ("lying_one_leg_raised", "Lying on back with one leg raised in the air"),
        ("lying_both_legs_raised", "Lying on back with both legs raised in the air"),
        ("high_plank", "High plank yoga pose"),
        ("sitting_legs_front", "Sitting down with legs laid in the front"),
        ("warrior_iii", "Warrior III pose"),
        ("front_splits", "Front splits"),
    ),
    "smpl": (
        ("kick", "A karate kick position"),
        ("handstand", "A cat doing a handstand"),
        ("arabesque", "An arabesque ballet position"),
        ("cartwheel", "Animated wikiHow demo of a cartwheel"),
        ("running", "Running"),
        ("crunches", "Lying crunches"),
        ("plank", "Plank position"),
    ),
}


def _check_domain(domain: str | None, known: Iterable[str]) -> None:
    if domain is not None and domain not in known:
        raise ValueError(f"no tasks for domain {domain!r}; choose one of: {', '.join(known)}")


def prompts(domain: str | None = None) -> tuple[PromptTask, ...]:
    """The 25 language prompts (7 walker, 6 quadruped, 6 cheetah, 6 stickman), or one domain's."""
    _check_domain(domain, _PROMPTS)
    return tuple(PromptTask(d, p) for d, ps in _PROMPTS.items() if domain in (None, d) for p in ps)


def video_tasks(domain: str | None = None, videos: Mapping[str, str | Path] | None = None) -> tuple[VideoTask, ...]:
    """The 17 cross-embodied video tasks (10 stickman, 7 smpl), with user videos attached by task name."""
    _check_domain(domain, _VIDEOS)
    tasks = tuple(VideoTask(d, n, desc) for d, vs in _VIDEOS.items() if domain in (None, d) for n, desc in vs)
    videos = dict(videos or {})
    unknown = sorted(set(videos) - {t.name for t in tasks})
    if unknown:
        raise ValueError(f"videos given for unknown task names {unknown}; names are: {[t.name for t in tasks]}")
    return tuple(replace(t, video=videos[t.name]) if t.name in videos else t for t in tasks)


def run_over_seeds(tasks: Iterable[Task], fn: Callable[[Task, int], Any], seeds: Sequence[int] = (0, 1, 2, 3, 4)
                   ) -> list[dict[str, Any]]:
    """One row per (task, seed): ``fn(task, seed)`` is a number (stored as ``value``) or a dict of metrics.

    It only collects: persisting the rows (and resuming) is the caller's business, so one runner serves
    cheap metrics and expensive judge calls alike.
    """
    rows = []
    for task in tasks:
        for seed in seeds:
            out = fn(task, seed)
            metrics = dict(out) if isinstance(out, Mapping) else {"value": out}
            rows.append({"domain": task.domain, "task": task.label, "seed": seed, **metrics})
    return rows


def _numeric(value: Any) -> bool:
    return isinstance(value, (numbers.Real, np.bool_))


def results_table(rows: Sequence[Mapping[str, Any]], metrics: Sequence[str] | None = None) -> str:
    """A Markdown table with mean ± std (population std, over seeds) of each metric per task.

    Boolean metrics (a judge's win) average to a rate. Metrics default to every numeric column of the rows
    other than ``seed``, in first-seen order.
    """
    if metrics is None:
        metrics = list(dict.fromkeys(k for r in rows for k, v in r.items()
                                     if k not in ("domain", "task", "seed") and _numeric(v)))
    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["domain"], r["task"]), []).append(r)
    lines = ["| domain | task | n | " + " | ".join(metrics) + " |", "|---|---|---|" + "---|" * len(metrics)]
    for (domain, task), group in groups.items():
        cells = []
        for m in metrics:
            values = [float(r[m]) for r in group if m in r and r[m] is not None]
            if not values:
                cells.append("–")
                continue
            mean = sum(values) / len(values)
            std = math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))
            cells.append(f"{mean:.3g} ± {std:.2g}")
        lines.append(f"| {domain} | {task} | {len(group)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


__all__ = ["PromptTask", "Task", "VideoTask", "prompts", "results_table", "run_over_seeds", "video_tasks"]
