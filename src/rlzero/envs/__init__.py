"""The four domains of the paper behind one interface: ``make(domain, task, seed)``."""

from __future__ import annotations

from .base import FRAME_SIZE, Domain, DomainSpec, Env, Step


def _registry() -> dict[str, Domain]:
    from . import dmc, stickman

    return {
        "walker": dmc.WALKER_DOMAIN,
        "cheetah": dmc.CHEETAH_DOMAIN,
        "quadruped": dmc.QUADRUPED_DOMAIN,
        "stickman": stickman.STICKMAN_DOMAIN,
    }


DOMAINS = ("walker", "cheetah", "quadruped", "stickman")


def get_domain(name: str) -> Domain:
    if name not in DOMAINS:
        raise ValueError(f"unknown domain {name!r}; choose one of: {', '.join(DOMAINS)}")
    return _registry()[name]


def make(domain: str, task: str | None = None, seed: int | None = None, fast_rendering: bool = True) -> Env:
    """Build ``domain`` with ``task`` as the online reward (the domain's first task by default)."""
    return get_domain(domain).make(task, seed, fast_rendering)


__all__ = ["DOMAINS", "FRAME_SIZE", "Domain", "DomainSpec", "Env", "Step", "get_domain", "make"]
