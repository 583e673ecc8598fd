"""What every rlzero command line shares: one way to stop with an error, one check of a domain name."""

from __future__ import annotations

from typing import NoReturn

import typer

from .envs import DOMAINS


def fail(message: str) -> NoReturn:
    """Print ``error: message`` in red on stderr and exit with status 2 (bad input, as click does)."""
    typer.secho(f"error: {message}", fg=typer.colors.RED, err=True)
    raise typer.Exit(2)


def check_domain(domain: str) -> str:
    """``domain``, or stop naming the domains there are."""
    if domain not in DOMAINS:
        fail(f"unknown domain {domain!r}; choose one of: {', '.join(DOMAINS)}")
    return domain
