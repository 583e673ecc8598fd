"""``rlzero train-imagine``, ``rlzero imagine`` and ``rlzero train-mapper``: thin shells over the library."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import typer

from ..cli_common import check_domain, fail
from ..configs import parse_overrides

DEFAULT_ENCODER = "efficientnet-lite0"
ENCODER_HELP = "clip encoder: efficientnet-lite0, siglip, internvideo2, or state-cnn (the domain's state encoder)"
MODEL_HELP = "siglip / internvideo2 / state-cnn: local folder of the encoder's weights"


def _overrides(items: list[str], config: type) -> dict[str, object]:
    """``--set`` fields; ``embed_dim`` is the encoder's, not a choice."""
    try:
        return parse_overrides(items, config, exclude=("embed_dim",))
    except ValueError as exc:
        fail(str(exc))


def _clip_encoder(name: str, model: str | None, domain: str):
    from .video_encoders import STATE_CLIP, make_clip_encoder

    extra = {"domain": domain} if name == STATE_CLIP else {}
    return make_clip_encoder(name, **({"model": model} if model else {}), **extra)


def _publish(run: Path, domain: str) -> Path:
    """Copy a run's model (its latest checkpoint) and training curves into artifacts/<domain>/imagine."""
    from ..artifacts import imagine_dir
    from .trainer import publish

    target = imagine_dir(domain)
    step = publish(run, target)
    typer.echo(f"published {target} (step {step})")
    return target


def train_imagine(
    dataset: Path = typer.Option(..., help="a rendered dataset (`rlzero render`)"),
    encoder: str = typer.Option(DEFAULT_ENCODER, help=ENCODER_HELP),
    model: str = typer.Option(None, help=MODEL_HELP),
    preset: str = typer.Option("cpu", help="paper or cpu"),
    out: Path = typer.Option(None, help="run folder (default runs/<domain>-imagine-<preset>); an existing one resumes"),
    steps: int = typer.Option(None, help="updates in all (default: the preset's num_steps)"),
    max_minutes: float = typer.Option(None, help="stop (checkpointed) after this much wall time"),
    episodes: int = typer.Option(None, help="use only the first N rendered episodes"),
    holdout: int = typer.Option(2, help="rendered episodes held out for evaluation (the last ones)"),
    seed: int = typer.Option(0),
    overrides: list[str] = typer.Option([], "--set", help="override a config field, e.g. --set batch_size=4"),
    checkpoint_every: int = typer.Option(200),
    threads: int = typer.Option(1, help="torch threads"),
    publish: bool = typer.Option(False, help="copy the result to artifacts/<domain>/imagine"),
    quiet: bool = typer.Option(False, help="no progress bar"),
) -> None:
    """Train the video model on a domain's own clips and a frozen clip encoder (checkpoints, resumes)."""
    import torch

    from ..data.store import Dataset, DatasetError
    from ..encoders import EncoderError
    from .config import ImagineConfig
    from .config import preset as make_preset
    from .trainer import train

    torch.set_num_threads(threads)
    try:
        ds = Dataset.open(dataset)
        enc = _clip_encoder(encoder, model, ds.domain)
        cfg = make_preset(preset, enc.dim, **_overrides(overrides, ImagineConfig))
        run = out or Path("runs") / f"{ds.domain}-imagine-{preset}"
        train(cfg, ds, enc, run, holdout=holdout, episodes=episodes, seed=seed, steps=steps, max_minutes=max_minutes,
              checkpoint_every=checkpoint_every, progress=not quiet)
    except (DatasetError, EncoderError, ValueError) as exc:
        fail(str(exc))
    typer.echo(f"{run / 'model'}: trained; curves in {run / 'log.csv'} and {run / 'eval.csv'}")
    if publish:
        _publish(run, ds.domain)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-")[:40] or "prompt"


def imagine(
    prompt: str = typer.Argument(None, help="a text prompt (needs a video-language encoder)"),
    domain: str = typer.Option(..., help="the agent's domain"),
    video: Path = typer.Option(None, help="a reference clip (mp4, gif, image folder): a video prompt, works offline"),
    model_dir: Path = typer.Option(None, help="video model folder (default artifacts/<domain>/imagine)"),
    encoder_model: str = typer.Option(None, help="where the encoder's weights are, if not where training saw them"),
    steps: int = typer.Option(None, help="frames to imagine (default: the clip length)"),
    out: Path = typer.Option(None, help="output folder (default outputs/imagine/<prompt>)"),
) -> None:
    """Imagine a 64x64 clip of the domain from a prompt or a reference video; writes an mp4 and a strip."""
    from ..encoders import EncoderError
    from ..evaluate.video import write_video
    from ..files import atomic_write_text
    from ..project.video import VideoError
    from .inference import Imaginer, frame_strip
    from .model import ImagineError

    check_domain(domain)
    if (prompt is None) == (video is None):
        fail("give either a text PROMPT or --video REF.mp4")
    try:
        imaginer = Imaginer.load(domain, model_dir=model_dir, encoder_model=encoder_model)
        frames = imaginer.from_text(prompt, steps) if video is None else imaginer.from_video(video, steps)
    except (ImagineError, EncoderError, VideoError) as exc:
        fail(str(exc))
    out = out or Path("outputs/imagine") / (_slug(prompt) if video is None else video.stem)
    out.mkdir(parents=True, exist_ok=True)
    write_video(out / "imagined.mp4", frames, fps=10)
    frame_strip(frames, out / "strip.png")
    summary = {"domain": domain, "prompt": prompt, "video": str(video) if video else None, "frames": len(frames),
               "encoder": imaginer.model.encoder_spec.get("encoder"),
               "outputs": [str(out / "imagined.mp4"), str(out / "strip.png")]}
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
    typer.echo(f"imagined {len(frames)} frames: {out / 'imagined.mp4'}, {out / 'strip.png'}")


def train_mapper(
    domain: str = typer.Option(..., help="the agent's domain"),
    encoder: str = typer.Option(DEFAULT_ENCODER, help=ENCODER_HELP),
    model: str = typer.Option(None, help=MODEL_HELP),
    bfm: Path = typer.Option(None, help="FB model folder (default artifacts/<domain>/bfm)"),
    episodes: int = typer.Option(64, help="random-z rollouts"),
    episode_steps: int = typer.Option(1000, help="steps per rollout"),
    steps: int = typer.Option(3000, help="mapper updates"),
    out: Path = typer.Option(None, help="run folder (default runs/<domain>-mapper); generated data are reused"),
    seed: int = typer.Option(0),
    publish: bool = typer.Option(False, help="copy the mapper to artifacts/<domain>/imagine/mapper"),
    quiet: bool = typer.Option(False),
) -> None:
    """Imagination-free RLZero: learn embedding -> z_imit from the FB model's own random-z rollouts."""
    import torch

    from ..artifacts import bfm_dir, imagine_dir, missing_bfm_message
    from ..bfm import CheckpointError, FBModel
    from ..encoders import EncoderError
    from ..files import atomic_write_text
    from .inference import MAPPER_DIR
    from .mapper import MapperConfig, bfm_fingerprint, generate_data, rollout_groups
    from .mapper import train_mapper as fit

    torch.set_num_threads(1)
    folder = bfm or bfm_dir(domain)
    if not (folder / "config.json").exists():
        fail(missing_bfm_message(domain) if bfm is None else f"{folder} holds no FB model")
    run = out or Path("runs") / f"{domain}-mapper"
    try:
        fb = FBModel.load(folder, expected_domain=domain)
        enc = _clip_encoder(encoder, model, domain)
        cfg = MapperConfig(embed_dim=enc.dim, z_dim=fb.cfg.z_dim, episodes=episodes, episode_steps=episode_steps,
                           num_steps=steps)
        data = generate_data(fb, enc, cfg, run / "data", seed=seed, progress=not quiet)
        mapper, stats = fit(cfg, data["embedding"], data["z_imit"], groups=rollout_groups(data["z_rollout"]),
                            domain=domain, encoder_spec=enc.spec, bfm=bfm_fingerprint(fb), seed=seed,
                            progress=not quiet)
    except (CheckpointError, EncoderError, ValueError) as exc:
        fail(str(exc))
    mapper.save(run / "model")
    atomic_write_text(run / "stats.json", json.dumps(stats, indent=2))
    typer.echo(json.dumps(stats))
    if publish:
        target = mapper.save(imagine_dir(domain) / MAPPER_DIR)
        shutil.copy(run / "stats.json", target / "stats.json")
        typer.echo(f"published {target}")


def register(app: typer.Typer) -> None:
    """Add ``train-imagine``, ``imagine`` and ``train-mapper`` to the ``rlzero`` app."""
    app.command("train-imagine")(train_imagine)
    app.command("imagine")(imagine)
    app.command("train-mapper")(train_mapper)
