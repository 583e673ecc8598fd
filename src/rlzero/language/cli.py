"""`rlzero caption`: describe a domain's grounding clips in words and train the text -> z mapper."""

from __future__ import annotations

from pathlib import Path

import typer

from ..cli_common import check_domain, fail


def caption(
    domain: str = typer.Option(..., help="walker, cheetah, quadruped or stickman"),
    out: Path = typer.Option(None, help="folder for the libraries (default runs/language/<domain>)"),
    run: Path = typer.Option(None, help="cache of the z rollouts (default runs/behaviours/<domain>); resumes"),
    publish: bool = typer.Option(False, help="write it to artifacts/<domain>/language instead"),
    mapper_steps: int = typer.Option(3000, help="updates of the caption -> z mapper (0: no mapper)"),
    seed: int = typer.Option(0),
    resets: int = typer.Option(1, help="resets each behaviour z is rolled out from; a z keeps the captions all earn "
                               "(with --keep, kept clips that hold fewer are rolled out from the resets they lack)"),
    with_repertoire: bool = typer.Option(False, help="also roll out and caption the z's of the domain's repertoire"),
    keep: Path = typer.Option(None, help="a behaviours library of the first z's (e.g. the committed one): its clips "
                              "are kept and recaptioned, only the z's after them are rolled out"),
    checks: int = typer.Option(0, help="further resets every behaviour z is rolled out from to count, per caption, "
                               "the starts it is seen doing it from; a prompt replays the steadiest of its matches"),
) -> None:
    """Caption the grounding set's clips and z rollouts from resets, embed the captions offline, train the mapper."""
    import torch

    from ..artifacts import artifacts_root, bfm_dir, grounding_dir, repertoire_dir

    check_domain(domain)
    if out is not None and publish:
        fail("give --out or --publish, not both")
    if mapper_steps < 0:
        fail("--mapper-steps must be 0 or more")
    if resets < 1:
        fail("--resets must be at least 1")
    if checks < 0:
        fail("--checks must be 0 or more")
    if with_repertoire and not (repertoire_dir(domain) / "repertoire.json").exists():
        fail(f"--with-repertoire: no repertoire for {domain} at {repertoire_dir(domain)}; make one with "
             f"`rlzero repertoire --domain {domain} --publish`")
    if keep is not None and not (keep / "captions.json").exists():
        fail(f"--keep: no caption library at {keep} (its captions.json is missing)")
    from .build import build

    torch.set_num_threads(1)
    folder = artifacts_root() / domain / "language" if publish else (out or Path("runs/language") / domain)
    try:
        libraries, stats = build(domain, folder, model_dir=bfm_dir(domain), grounding_folder=grounding_dir(domain),
                                 run=run or Path("runs/behaviours") / domain, mapper_steps=mapper_steps, seed=seed,
                                 resets=resets, repertoire_folder=repertoire_dir(domain) if with_repertoire else None,
                                 keep=keep, checks=checks)
    except (RuntimeError, ValueError, OSError) as exc:
        fail(str(exc))
    for kind, library in libraries.items():
        typer.echo(f"{domain} {kind}: {len(library.clip_captions):,} clips, {len(library.captions)} captions "
                   f"-> {folder / kind}")
    if stats:
        typer.echo(f"mapper, cosine to the clip z on held-out episodes: {stats['val_cos_end']:.3f} (a constant "
                   f"guess: {stats['val_cos_mean_z']:.3f}, untrained: {stats['val_cos_start']:.3f})")
    if "bridge_val_cos_end" in stats:
        typer.echo(f"text bridge, cosine to the clip embedding on held-out windows: {stats['bridge_val_cos_end']:.3f} "
                   f"(a constant guess: {stats['bridge_val_cos_mean_z']:.3f})")


def register(app: typer.Typer) -> None:
    app.command("caption")(caption)
