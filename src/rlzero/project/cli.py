"""``rlzero index`` and ``rlzero project``: build a dataset's retrieval index, project a video with it."""

from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from ..cli_common import fail

DEFAULT_ENCODER = "pixels"
DEFAULT_KIND = "ivf"


def _encoder(name: str, model: str | None, mirror: bool = False):
    from ..encoders import make_encoder

    config: dict = {}
    if model is not None:
        if name != "siglip":
            fail("--model applies to --encoder siglip only")
        config["model"] = model
    if mirror:
        if name != "pose":
            fail("--mirror applies to --encoder pose only")
        config["mirror"] = True
    return make_encoder(name, **config)


def index(
    dataset: Path = typer.Option(..., help="dataset folder (rendered, except for --encoder pose)"),
    encoder: str = typer.Option(DEFAULT_ENCODER, help="pixels, efficientnet, siglip or pose"),
    model: str = typer.Option(None, help="SigLIP: local checkpoint folder (or a cached hub name)"),
    k: int = typer.Option(3, help="frames per stack (the paper: 3, sometimes 5)"),
    stack: str = typer.Option("mean", help="mean or concat of the k frame embeddings"),
    kind: str = typer.Option(DEFAULT_KIND, help="exact (FAISS flat), hnsw, ivf, or chunked (stacks only)"),
    max_steps: int = typer.Option(None, help="embed only the episodes covering the first N steps"),
    rebuild: bool = typer.Option(False, help="embed again, replacing saved embeddings of this encoder"),
    quiet: bool = typer.Option(False),
) -> None:
    """Embed a dataset's frames and build a frame-stack index (once per dataset, encoder, k and kind)."""
    from ..data.store import Dataset, DatasetError
    from ..encoders import EncoderError
    from .embeddings import EmbeddingError
    from .index import build_index

    try:
        ds = Dataset.open(dataset)
        enc = _encoder(encoder, model)
        t = time.perf_counter()
        path = build_index(ds, enc, k=k, stack=stack, kind=kind, max_steps=max_steps, progress=not quiet,
                           rebuild=rebuild)
    except (DatasetError, EncoderError, EmbeddingError, ValueError) as exc:
        fail(str(exc))
    typer.echo(f"{path} ({time.perf_counter() - t:.1f} s)")


def project(
    video: Path = typer.Argument(..., help="mp4, gif, or a folder of images"),
    domain: str = typer.Option(..., help="the dataset's domain"),
    dataset: Path = typer.Option(..., help="dataset folder with an index (`rlzero index`)"),
    encoder: str = typer.Option(DEFAULT_ENCODER, help="pixels, efficientnet, siglip or pose"),
    model: str = typer.Option(None, help="SigLIP: local checkpoint folder (or a cached hub name)"),
    k: int = typer.Option(3, help="frames per stack"),
    stack: str = typer.Option("mean", help="mean or concat"),
    kind: str = typer.Option(DEFAULT_KIND, help="exact, hnsw, ivf or chunked"),
    mirror: bool = typer.Option(False, help="pose: the person faces the image's left"),
    out: Path = typer.Option(None, help="output folder (default outputs/project/<video name>)"),
) -> None:
    """Replace every frame of a video by the nearest real frame stack; write states, indices, a picture."""
    import numpy as np

    from ..data.store import Dataset, DatasetError
    from ..encoders import EncoderError
    from ..files import atomic_write_text
    from .embeddings import EmbeddingError
    from .index import ProjectionIndex
    from .projection import project_video, side_by_side
    from .video import VideoError, load_video

    out = out or Path("outputs/project") / video.stem
    try:
        ds = Dataset.open(dataset)
        if ds.domain != domain:
            fail(f"{dataset} holds {ds.domain} data, not {domain}")
        enc = _encoder(encoder, model, mirror)
        idx = ProjectionIndex.load(ds, enc, k=k, stack=stack, kind=kind)
        frames = load_video(video)
        t = time.perf_counter()
        proj = project_video(frames, idx, encoder=enc)
        seconds = time.perf_counter() - t
    except (DatasetError, EncoderError, EmbeddingError, VideoError, ValueError) as exc:
        fail(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / "projection.npz", states=proj.states, physics=proj.physics, indices=proj.indices,
             similarities=proj.similarities, valid=proj.valid)
    summary = {
        "video": str(video), "dataset": str(dataset), "domain": domain, "encoder": idx.spec, "k": k, "stack": stack,
        "kind": kind, "frames": len(proj.indices), "seconds": round(seconds, 3),
        "mean_similarity": float(proj.similarities.mean()), "frames_not_read": int((~proj.valid).sum()),
        "indices": proj.indices.tolist(), "similarities": [round(float(s), 5) for s in proj.similarities],
    }
    atomic_write_text(out / "projection.json", json.dumps(summary, indent=1))
    png = side_by_side(proj, out / "side_by_side.png")
    if (~proj.valid).any():
        typer.secho(f"warning: {int((~proj.valid).sum())} of {len(proj.valid)} frames could not be read by "
                    f"{encoder} and borrowed their nearest readable neighbour", fg=typer.colors.YELLOW, err=True)
    typer.echo(f"{len(proj.indices)} frames projected in {seconds:.2f} s (mean similarity "
               f"{summary['mean_similarity']:.3f}); wrote {out / 'projection.npz'}, {out / 'projection.json'}, {png}")


def register(app: typer.Typer) -> None:
    """Add the ``index`` and ``project`` commands to the ``rlzero`` app."""
    app.command("index")(index)
    app.command("project")(project)
