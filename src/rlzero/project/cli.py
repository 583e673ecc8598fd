"""``rlzero index`` and ``rlzero project``: build a dataset's retrieval index, project a video with it."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ..cli_common import check_domain, fail

if TYPE_CHECKING:
    from .grounding import ExtraEpisodes

DEFAULT_ENCODER = "pixels"
DEFAULT_KIND = "ivf"
#: resets of the --coverage episodes (plus --seed): apart from every evaluation's seeds
COVERAGE_SEED = 212_000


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
    ray: bool = typer.Option(False, "--ray", help="embed on Ray workers (pip install 'rlzero[ray]')"),
    ray_address: str = typer.Option(None, envvar="RLZERO_RAY_ADDRESS", help="a running Ray cluster; implies --ray"),
    workers: int = typer.Option(2, help="with --ray: workers"),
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
        chunk_map = None
        if ray or ray_address:
            from ..data.ray_jobs import embed_map

            chunk_map = embed_map(ds.root, enc.spec, workers=workers, address=ray_address)
        path = build_index(ds, enc, k=k, stack=stack, kind=kind, max_steps=max_steps, progress=not quiet,
                           rebuild=rebuild, chunk_map=chunk_map)
    except (DatasetError, EncoderError, EmbeddingError, ValueError, RuntimeError) as exc:
        fail(str(exc))
    typer.echo(f"{path} ({time.perf_counter() - t:.1f} s)")


def project(
    video: Path = typer.Argument(..., help="mp4, gif, or a folder of images"),
    domain: str = typer.Option(..., help="the video's domain"),
    dataset: Path = typer.Option(None, help="a dataset with a frame index (`rlzero index`) to search instead of "
                                 "the committed grounding set"),
    encoder: str = typer.Option(None, help="state-cnn (the default, onto the grounding set) or, with --dataset, "
                                "the frame encoder its index was built with: pixels, efficientnet, siglip, pose"),
    model: str = typer.Option(None, help="SigLIP: local checkpoint folder (or a cached hub name)"),
    k: int = typer.Option(3, help="frames per stack (frame index)"),
    stack: str = typer.Option("mean", help="mean or concat (frame index)"),
    kind: str = typer.Option(None, help="exact, hnsw, ivf or chunked (frame index; default ivf, chunked for the "
                             "committed one)"),
    mirror: bool = typer.Option(False, help="pose: the person faces the image's left"),
    out: Path = typer.Option(None, help="output folder (default outputs/project/<video name>)"),
) -> None:
    """Replace every frame of a video by the nearest grounding state (or real frame stack); write states,
    indices and a picture."""
    import numpy as np

    from ..data.store import Dataset, DatasetError
    from ..encoders import EncoderError
    from ..files import atomic_write_text
    from .embeddings import EmbeddingError
    from .grounding import GroundingError
    from .index import ProjectionIndex
    from .projection import FrameIndexProjector, side_by_side
    from .state_index import ENCODER_NAME, StateIndex
    from .video import VideoError, load_video

    out = out or Path("outputs/project") / video.stem
    encoder = encoder or (DEFAULT_ENCODER if dataset else ENCODER_NAME)
    try:
        if encoder == ENCODER_NAME:
            if dataset is not None:
                fail(f"--encoder {ENCODER_NAME} searches the grounding set; name the frame encoder of {dataset}")
            projector = StateIndex.load(domain)
        else:
            if dataset is None:
                from ..artifacts import index_dir
                from .publish import INDEX_KIND

                dataset, kind = index_dir(domain), kind or INDEX_KIND
            ds = Dataset.open(dataset)
            if ds.domain != domain:
                fail(f"{dataset} holds {ds.domain} data, not {domain}")
            # a bare name takes the configuration the index was built with (the committed one: 8x8 pixels)
            enc = _encoder(encoder, model, mirror) if model or mirror else encoder
            projector = FrameIndexProjector(ProjectionIndex.load(ds, enc, k=k, stack=stack, kind=kind or DEFAULT_KIND))
        frames = load_video(video)
        t = time.perf_counter()
        proj = projector.project(frames)
        seconds = time.perf_counter() - t
    except (DatasetError, EncoderError, EmbeddingError, GroundingError, VideoError, ValueError) as exc:
        fail(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / "projection.npz", states=proj.states, physics=proj.physics, indices=proj.indices,
             similarities=proj.similarities, valid=proj.valid)
    summary = {
        "video": str(video), "index": projector.describe(), "domain": domain, "encoder": projector.spec,
        "k": projector.k, "frames": len(proj.indices), "seconds": round(seconds, 3),
        "mean_similarity": float(proj.similarities.mean()),
        "distinct_states": int(len(np.unique(proj.indices))), "frames_not_read": int((~proj.valid).sum()),
        "indices": proj.indices.tolist(), "similarities": [round(float(s), 5) for s in proj.similarities],
    }
    atomic_write_text(out / "projection.json", json.dumps(summary, indent=1))
    png = side_by_side(proj, out / "side_by_side.png")
    if (~proj.valid).any():
        typer.secho(f"warning: {int((~proj.valid).sum())} of {len(proj.valid)} frames could not be read by "
                    f"{encoder} and borrowed their nearest readable neighbour", fg=typer.colors.YELLOW, err=True)
    typer.echo(f"{len(proj.indices)} frames projected onto {summary['distinct_states']} states in {seconds:.2f} s "
               f"(mean similarity {summary['mean_similarity']:.3f}); wrote {out / 'projection.npz'}, "
               f"{out / 'projection.json'}, {png}")


def ground(
    domain: str = typer.Option(..., help="walker, cheetah, quadruped or stickman"),
    run: Path = typer.Option(None, help="working folder (default runs/grounding/<domain>); rerun to resume"),
    episodes: int = typer.Option(200, help="rollouts of 1000 steps"),
    z_every: int = typer.Option(250, help="steps between z switches"),
    stride: int = typer.Option(2, help="keep every stride-th step in the published set"),
    segments: int = typer.Option(400, help="rendered segments the state encoder trains on"),
    segment_length: int = typer.Option(50, help="steps per rendered segment"),
    steps: int = typer.Option(4000, help="state encoder updates"),
    max_minutes: float = typer.Option(25.0, help="stop the encoder's training after this long, whatever --steps"),
    stack_gap: int = typer.Option(1, help="control steps between the encoder's stacked frames"),
    size: int = typer.Option(64, help="the encoder's input side in pixels"),
    pool: int = typer.Option(0, help="average-pool the encoder's conv features to pool x pool (0: no pooling)"),
    crop: float = typer.Option(1.0, help="the central share of each (square) frame the encoder reads (1: all)"),
    goal_balance: int = typer.Option(0, help="draw goal states evenly over this many state clusters (0: uniformly)"),
    balance: int = typer.Option(0, help="draw the encoder's segments evenly over this many state clusters "
                                        "(0: uniformly)"),
    b_weight: float = typer.Option(0.0, help="also fit the FB model's B of the predicted states, with this weight "
                                              "(0: states only)"),
    coverage: int = typer.Option(0, help="also train the encoder on one episode each of this many of the "
                                         "repertoire's sustained motions that the rollouts cover least (0: none)"),
    repertoire: Path = typer.Option(None, help="the repertoire --coverage picks from (default: "
                                               "artifacts/<domain>/repertoire)"),
    calibrate: bool = typer.Option(False, help="calibrate the encoder's velocity readings on its held-out segments "
                                               "(it reads fast motion too slow)"),
    seed: int = typer.Option(0),
    model: Path = typer.Option(None, help="FB model folder (default: artifacts/<domain>/bfm)"),
    publish: bool = typer.Option(False, help="write the set and encoder to artifacts/<domain>/"),
) -> None:
    """Roll out the FB model into a grounding set and train the state encoder that projects videos onto it."""
    import torch

    from ..artifacts import artifacts_root
    from ..encoders import EncoderError
    from ..encoders.state_cnn_trainer import TrainConfig
    from ..imitate.repertoire import RepertoireError, motion_dims
    from .grounding import GroundingConfig, GroundingError, build

    check_domain(domain)
    if min(episodes, z_every, stride, segments, segment_length, steps, stack_gap) < 1:
        fail("--episodes, --z-every, --stride, --segments, --segment-length, --steps and --stack-gap must be positive")
    if min(goal_balance, balance, coverage) < 0:
        fail(f"--goal-balance, --balance and --coverage must be 0 or positive, got {goal_balance}, {balance} and "
             f"{coverage}")
    if b_weight < 0:
        fail(f"--b-weight must be 0 or positive, got {b_weight:g}")
    if size < 32 or pool < 0 or max_minutes <= 0 or not 0 < crop <= 1:
        fail(f"--size must be at least 32 px, --pool at least 0, --max-minutes positive and --crop in (0, 1], got "
             f"{size}, {pool}, {max_minutes:g} and {crop:g}")
    torch.set_num_threads(1)  # small nets: one thread, so two builds share two cores
    try:
        extra = coverage_extra(domain, coverage, repertoire, model, seed) if coverage else None
        grounding = build(domain, run or Path("runs/grounding") / domain,
                          cfg=GroundingConfig(episodes=episodes, z_every=z_every, seed=seed, goal_balance=goal_balance),
                          train=TrainConfig(segments=segments, segment_length=segment_length, steps=steps, seed=seed,
                                            stack_gap=stack_gap, size=size, pool=pool, crop=crop,
                                            balance=balance, max_minutes=max_minutes, b_weight=b_weight),
                          stride=stride,
                          model_dir=model, publish=artifacts_root() if publish else None, extra=extra,
                          calibrate=motion_dims(domain) if calibrate else None)
    except (EncoderError, GroundingError, RepertoireError, ValueError, OSError) as exc:
        fail(str(exc))
    typer.echo(f"{domain}: grounding set of {len(grounding):,} states"
               f"{' published under ' + str(artifacts_root() / domain) if publish else ''}")


def coverage_extra(domain: str, count: int, repertoire: Path | None, model: Path | None,
                   seed: int) -> ExtraEpisodes:
    """The ``--coverage`` episodes as a build stage: the repertoire and model are opened now, so a missing or
    mismatched one fails before any rollout."""
    from ..artifacts import bfm_dir, repertoire_dir
    from ..bfm import FBModel
    from ..files import file_sha256
    from ..imitate.repertoire import TABLE_FILE, Repertoire, coverage_episodes
    from .grounding import ExtraEpisodes

    fb = FBModel.load(model or bfm_dir(domain), expected_domain=domain)
    folder = repertoire or repertoire_dir(domain)
    table = Repertoire.load(folder, domain, model_sha256=fb.sha256)
    resets = COVERAGE_SEED + seed
    meta = {"coverage": count, "seed": resets, "repertoire_sha256": file_sha256(Path(folder) / TABLE_FILE)}
    return ExtraEpisodes(meta, lambda base: coverage_episodes(fb, table, base, count, resets))


def register(app: typer.Typer) -> None:
    """Add the ``index``, ``project`` and ``ground`` commands to the ``rlzero`` app."""
    app.command("index")(index)
    app.command("project")(project)
    app.command("ground")(ground)
