"""The ``rlzero`` command: a thin shell that parses arguments, calls the library and prints."""

from __future__ import annotations

import json
import os
from pathlib import Path

# Multi-threaded BLAS on the tiny matrices of per-step acting is 25x slower than one thread on two cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import typer  # noqa: E402

from .envs import DOMAINS  # noqa: E402

app = typer.Typer(
    help="Zero-shot policies from language or video: imagine -> project -> imitate on a Forward-Backward model.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


def _fail(message: str) -> None:
    typer.secho(f"error: {message}", fg=typer.colors.RED, err=True)
    raise typer.Exit(2)


def _check_domain(domain: str) -> str:
    if domain not in DOMAINS:
        _fail(f"unknown domain {domain!r}; choose one of: {', '.join(DOMAINS)}")
    return domain


@app.command()
def collect(
    domain: str = typer.Option(..., help=f"one of {', '.join(DOMAINS)}"),
    steps: int = typer.Option(..., help="transitions to collect in total (rounded up to whole episodes)"),
    out: Path = typer.Option(..., help="dataset folder; an existing one of the same domain is resumed"),
    explorer: str = typer.Option("rnd", help="rnd (ExoRL-style RND) or random"),
    seed: int = typer.Option(0),
    quiet: bool = typer.Option(False, help="no progress bar"),
) -> None:
    """Collect reward-free transitions with an explorer; resumes after an interruption."""
    import torch

    from .data.collect import collect as run
    from .data.explorers import EXPLORERS
    from .data.store import DatasetError

    _check_domain(domain)
    if steps <= 0:
        _fail(f"--steps must be positive, got {steps}")
    if explorer not in EXPLORERS:
        _fail(f"unknown explorer {explorer!r}; choose one of: {', '.join(EXPLORERS)}")
    torch.set_num_threads(1)  # small nets: one thread each, so two collections can share two cores
    try:
        ds = run(domain, explorer, steps, out, seed=seed, progress=not quiet)
    except DatasetError as exc:
        _fail(str(exc))
    typer.echo(f"{out}: {ds.num_steps} {domain} transitions in {ds.num_episodes} episodes")


@app.command()
def render(
    dataset: Path = typer.Option(..., help="dataset folder"),
    workers: int = typer.Option(2, help="parallel rendering processes"),
    max_steps: int = typer.Option(None, help="render only the episodes covering the first N steps"),
    quiet: bool = typer.Option(False),
) -> None:
    """Render 64x64 frames from the stored physics states (resumable)."""
    from .data.render import render_dataset
    from .data.store import DatasetError

    try:
        ds = render_dataset(dataset, workers=workers, max_steps=max_steps, progress=not quiet)
    except (DatasetError, ValueError) as exc:
        _fail(str(exc))
    typer.echo(f"{dataset}: frames for {len(ds.rendered_episodes)} of {ds.num_episodes} episodes")


@app.command()
def info(dataset: Path = typer.Argument(..., help="dataset folder")) -> None:
    """Print what a dataset holds, after checking it."""
    from .data.store import Dataset, DatasetError

    try:
        ds = Dataset.open(dataset)
        ds.load(keys=("state",), verify=True)
    except DatasetError as exc:
        _fail(str(exc))
    m = ds.manifest
    typer.echo(json.dumps({"domain": m.domain, "explorer": m.explorer, "seed": m.seed, "steps": ds.num_steps,
                           "episodes": ds.num_episodes, "rendered_episodes": len(ds.rendered_episodes),
                           "state_dim": m.state_dim, "action_dim": m.action_dim, "physics_dim": m.physics_dim}))


@app.command("export-exorl")
def export_exorl(
    dataset: Path = typer.Option(...),
    out: Path = typer.Option(..., help="folder for the per-episode .npz files"),
    task: str = typer.Option(None, help="task whose rewards fill the reward key (the domain's first task)"),
) -> None:
    """Write the dataset in ExoRL's per-episode .npz layout."""
    from .data.exorl import export_exorl as run
    from .data.store import DatasetError

    try:
        paths = run(dataset, out, task=task)
    except (DatasetError, ValueError) as exc:
        _fail(str(exc))
    typer.echo(f"wrote {len(paths)} episodes to {out}")


@app.command("import-exorl")
def import_exorl(
    folder: Path = typer.Option(..., help="folder of ExoRL .npz episodes"),
    domain: str = typer.Option(...),
    out: Path = typer.Option(..., help="new dataset folder"),
) -> None:
    """Build a dataset from ExoRL's per-episode .npz files (frames can then be rendered)."""
    from .data.exorl import import_exorl as run
    from .data.store import DatasetError

    _check_domain(domain)
    try:
        ds = run(folder, out, domain=domain)
    except DatasetError as exc:
        _fail(str(exc))
    typer.echo(f"{out}: {ds.num_steps} transitions in {ds.num_episodes} episodes")


if __name__ == "__main__":
    app()
