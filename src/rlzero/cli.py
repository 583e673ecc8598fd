"""The ``rlzero`` command: a thin shell that parses arguments, calls the library and prints."""

from __future__ import annotations

import json
import os
from pathlib import Path

# Multi-threaded BLAS on the tiny matrices of per-step acting is 25x slower than one thread on two cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import typer  # noqa: E402

from .cli_common import check_domain, fail  # noqa: E402
from .envs import DOMAINS  # noqa: E402
from .imitate import DEFAULT_METHOD, IMAGINED_METHOD, MEASURED_METHODS, METHODS  # noqa: E402
from .imitate.configs import RepertoireConfig  # noqa: E402
from .language import DEFAULT_ROUTE, ROUTES  # noqa: E402

app = typer.Typer(
    help="Zero-shot policies from language or video: imagine -> project -> imitate on a Forward-Backward model.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


@app.command()
def collect(
    domain: str = typer.Option(..., help=f"one of {', '.join(DOMAINS)}"),
    steps: int = typer.Option(..., help="transitions to collect in total (rounded up to whole episodes)"),
    out: Path = typer.Option(..., help="dataset folder; an existing one of the same domain is resumed"),
    explorer: str = typer.Option(
        "rnd", help="rnd (ExoRL-style RND), random, or task:<task> (an actor-critic on that task's reward)"
    ),
    seed: int = typer.Option(0),
    overrides: list[str] = typer.Option(
        [], "--set", help="override an rnd or task:<task> explorer setting, e.g. --set update_every=4"
    ),
    quiet: bool = typer.Option(False, help="no progress bar"),
    ray: bool = typer.Option(False, "--ray", help="run on Ray workers (pip install 'rlzero[ray]'): a local Ray, "
                             "or the cluster at --ray-address"),
    ray_address: str = typer.Option(None, envvar="RLZERO_RAY_ADDRESS", help="a running Ray cluster (ray://host:10001 "
                                    "or host:6379); implies --ray"),
    workers: int = typer.Option(2, help="with --ray: workers (a learning explorer's run resumes on as many)"),
) -> None:
    """Collect transitions with an explorer (reward-free, or a task agent's replay); resumes after an
    interruption."""
    check_domain(domain)
    if steps <= 0:
        fail(f"--steps must be positive, got {steps}")
    from .data.explorer_config import config_class, explorer_task

    try:
        explorer_task(explorer, domain)
    except ValueError as exc:
        fail(str(exc))
    settings = config_class(explorer)
    if overrides and settings is None:
        fail(f"--set configures the rnd and task:<task> explorers; {explorer} has no settings")
    config = settings(**_parse_overrides(overrides, settings)) if settings else None
    import torch

    from .data.collect import collect as run
    from .data.store import DatasetError

    torch.set_num_threads(1)  # small nets: one thread each, so two collections can share two cores
    try:
        if ray or ray_address:
            from .data.ray_jobs import collect_ray

            ds = collect_ray(domain, explorer, steps, out, seed=seed, config=config, workers=workers,
                             address=ray_address, progress=not quiet).dataset
        else:
            ds = run(domain, explorer, steps, out, seed=seed, config=config, progress=not quiet)
    except (DatasetError, ValueError, RuntimeError) as exc:
        fail(str(exc))
    typer.echo(f"{out}: {ds.num_steps} {domain} transitions in {ds.num_episodes} episodes")


@app.command()
def render(
    dataset: Path = typer.Option(..., help="dataset folder"),
    workers: int = typer.Option(2, help="parallel rendering processes"),
    max_steps: int = typer.Option(None, help="render only the episodes covering the first N steps"),
    quiet: bool = typer.Option(False),
    ray: bool = typer.Option(False, "--ray", help="run on Ray workers (pip install 'rlzero[ray]'): a local Ray, "
                             "or the cluster at --ray-address"),
    ray_address: str = typer.Option(None, envvar="RLZERO_RAY_ADDRESS", help="a running Ray cluster (ray://host:10001 "
                                    "or host:6379); implies --ray"),
) -> None:
    """Render 64x64 frames from the stored physics states (resumable)."""
    from .data.render import render_dataset
    from .data.store import DatasetError

    try:
        if ray or ray_address:
            from .data.ray_jobs import render_ray

            ds = render_ray(dataset, workers=workers, address=ray_address, max_steps=max_steps, progress=not quiet)
        else:
            ds = render_dataset(dataset, workers=workers, max_steps=max_steps, progress=not quiet)
    except (DatasetError, ValueError, RuntimeError) as exc:
        fail(str(exc))
    typer.echo(f"{dataset}: frames for {len(ds.rendered_episodes)} of {ds.num_episodes} episodes")


@app.command()
def info(dataset: Path = typer.Argument(..., help="dataset folder")) -> None:
    """Print what a dataset holds, after checking it."""
    from .data.store import Dataset, DatasetError

    try:
        ds = Dataset.open(dataset)
        ds.load(keys=("state",), verify=True)
    except DatasetError as exc:
        fail(str(exc))
    m = ds.manifest
    typer.echo(json.dumps({"domain": m.domain, "explorer": m.explorer, "seed": m.seed, "steps": ds.num_steps,
                           "episodes": ds.num_episodes, "rendered_episodes": len(ds.rendered_episodes),
                           "state_dim": m.state_dim, "action_dim": m.action_dim, "physics_dim": m.physics_dim}))


@app.command()
def verify(path: Path = typer.Argument(Path("artifacts"), help="a folder: every artefact under it is checked")) -> None:
    """Check models, grounding sets, caption libraries and datasets against the checksums written with them."""
    from .verify import VerifyError
    from .verify import verify as run

    try:
        results = run(path)
    except VerifyError as exc:
        fail(str(exc))
    if not results:
        fail(f"no rlzero artefact under {path}")
    for folder, what, problem in results:
        typer.echo(f"{'ok  ' if not problem else 'FAIL'} {folder}: {what or problem}")
    if any(problem for _, _, problem in results):
        raise typer.Exit(2)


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
        fail(str(exc))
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

    check_domain(domain)
    try:
        ds = run(folder, out, domain=domain)
    except DatasetError as exc:
        fail(str(exc))
    typer.echo(f"{out}: {ds.num_steps} transitions in {ds.num_episodes} episodes")


@app.command()
def train(
    domain: str = typer.Option(...),
    dataset: list[Path] = typer.Option(
        ..., help="dataset of the same domain; repeat to train on several together (e.g. RND + task replay)"
    ),
    preset: str = typer.Option("cpu", help="cpu (sized for 2 cores) or paper (the paper's values)"),
    out: Path = typer.Option(None, help="run folder (default runs/<domain>-<preset>); rerun to resume"),
    steps: int = typer.Option(None, help="gradient steps (default: the preset's)"),
    eval_every: int = typer.Option(10_000, help="zero-shot evaluation every N steps (0: never)"),
    eval_episodes: int = typer.Option(2),
    checkpoint_every: int = typer.Option(2_000, help="gradient steps between resumable checkpoints"),
    bf16: bool = typer.Option(None, "--bf16/--fp32", help="bf16 autocast (default: the preset's)"),
    overrides: list[str] = typer.Option([], "--set", help="override a preset field, e.g. --set f_hidden=512"),
    seed: int = typer.Option(0),
    threads: int = typer.Option(2, help="torch threads (1 is faster when other jobs share the cores)"),
    publish: bool = typer.Option(False, help="copy the final model into artifacts/<domain>/bfm"),
    init: Path = typer.Option(None, help="warm-start a run without a checkpoint from this published model folder "
                              "(e.g. artifacts/walker/bfm): its networks go on training, Adam starts fresh"),
    quiet: bool = typer.Option(False),
) -> None:
    """Train a Forward-Backward model on one or more datasets (checkpoints, resumes after a kill)."""
    check_domain(domain)
    import shutil

    import numpy as np
    import torch

    from .bfm import CheckpointError, FBConfig, FBModel
    from .bfm import preset as make_preset
    from .bfm.trainer import CHECKPOINT_FILE, Transitions, check_warm_start
    from .bfm.trainer import train as run
    from .data.store import Dataset, DatasetError
    from .evaluate.zero_shot import INFERENCE_FILE, InferenceData, checksum_path, zero_shot

    torch.set_num_threads(threads)
    if len({d.resolve() for d in dataset}) < len(dataset):
        fail("a --dataset is given twice; each dataset's transitions would count double")
    datasets: list[Dataset] = []
    for folder in dataset:
        try:
            datasets.append(Dataset.open(folder))
        except DatasetError as exc:
            fail(str(exc))
        if datasets[-1].domain != domain:
            fail(f"{folder} holds {datasets[-1].domain} data, not {domain}; every --dataset must hold {domain} data")
    manifest = datasets[0].manifest
    out = out or Path("runs") / f"{domain}-{preset}"
    fields = _parse_overrides(overrides, FBConfig)
    if bf16 is not None:
        fields["bf16"] = bf16
    try:
        config = make_preset(preset, manifest.state_dim, manifest.action_dim, **fields)
    except (ValueError, TypeError) as exc:
        fail(str(exc))
    lengths = sorted({d.manifest.episode_length for d in datasets})
    episode_length = lengths[0] if len(lengths) == 1 else 0  # window z's need whole episodes of one length
    if config.z_window_ratio and not episode_length:
        fail(f"--set z_window_ratio needs datasets of one episode length, got lengths {lengths}")
    keys = ("state", "action", "next_state")
    parts = [d.load(keys=keys) for d in datasets]
    data = parts[0] if len(parts) == 1 else {k: np.concatenate([part[k] for part in parts]) for k in keys}
    start_from = None
    if init is not None and not (out / CHECKPOINT_FILE).exists():
        try:
            start_from = FBModel.load(init, expected_domain=domain)
            check_warm_start(config, start_from, domain, config.num_steps if steps is None else steps)
        except (CheckpointError, ValueError) as exc:
            fail(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    if start_from is not None:  # the published training curve, continued by this run
        for name in ("log.csv", "eval.csv"):
            if (init / f"train_{name}").exists() and not (out / name).exists():
                shutil.copy(init / f"train_{name}", out / name)
    inference_path = out / INFERENCE_FILE
    if not inference_path.exists() or not checksum_path(inference_path).exists():
        InferenceData.from_dataset(datasets).save(inference_path)
    inference = InferenceData.load(inference_path, domain)

    def evaluate(model, step: int) -> dict[str, float]:
        return {t: zero_shot(model, inference, t, episodes=eval_episodes, seed=10_000).mean
                for t in inference.rewards}

    transitions = Transitions(data["state"], data["action"], data["next_state"], episode_length)
    run(config, transitions, out, domain=domain, seed=seed, steps=steps, checkpoint_every=checkpoint_every,
        progress=not quiet, eval_fn=evaluate if eval_every else None, eval_every=eval_every or None,
        datasets=[d.describe() for d in datasets], init=start_from)
    if publish:
        _publish_run(out, domain)
    typer.echo(f"model in {out / 'model'}")


def _parse_overrides(items: list[str], config: type) -> dict[str, object]:
    from .configs import parse_overrides

    try:
        return parse_overrides(items, config)
    except ValueError as exc:
        fail(str(exc))


def _publish_run(run: Path, domain: str) -> None:
    """Copy a run's latest checkpoint (as an inference model), its relabelled sample and logs into
    artifacts/<domain>/bfm."""
    import shutil

    from .artifacts import bfm_dir
    from .bfm.trainer import export_checkpoint, truncate_csv
    from .evaluate.zero_shot import INFERENCE_FILE, checksum_path

    target = bfm_dir(domain)
    model, step = export_checkpoint(run, target)
    if model.domain != domain:
        fail(f"{run} trained a {model.domain} model, not {domain}")
    shutil.copy(run / INFERENCE_FILE, target / INFERENCE_FILE)
    shutil.copy(checksum_path(run / INFERENCE_FILE), checksum_path(target / INFERENCE_FILE))
    for name in ("log.csv", "eval.csv"):  # rows past the checkpoint describe steps the model does not hold
        if (run / name).exists():
            shutil.copy(run / name, target / f"train_{name}")
            truncate_csv(target / f"train_{name}", step)
    typer.echo(f"published {target} (gradient step {step})")


@app.command("publish-model")
def publish_model(
    run: Path = typer.Option(..., help="a `rlzero train` run folder (training may still be running)"),
    domain: str = typer.Option(...),
) -> None:
    """Publish a run's latest checkpoint as the committed FB model of its domain."""
    check_domain(domain)
    try:
        _publish_run(run, domain)
    except FileNotFoundError as exc:
        fail(str(exc))


@app.command("eval")
def evaluate(
    domain: str = typer.Option(...),
    task: str = typer.Option(..., help="task whose reward is inferred zero-shot and scored"),
    episodes: int = typer.Option(10),
    model: Path = typer.Option(None, help="FB model folder (default: the committed artifacts/<domain>/bfm)"),
    seed: int = typer.Option(0),
    center: bool = typer.Option(False, "--center-rewards", help="infer z from mean-centred rewards (not the "
                                "paper's; better on some tasks, worse on others: benchmarks/results/zero_shot.md)"),
    as_json: bool = typer.Option(False, "--json", help="print the result as JSON"),
) -> None:
    """Zero-shot reward inference for a task, rolled out and scored with its ground-truth reward."""
    import time

    from .artifacts import bfm_dir, missing_bfm_message
    from .bfm import CheckpointError, FBModel
    from .envs import get_domain
    from .evaluate.zero_shot import INFERENCE_FILE, InferenceData, inference_beside, zero_shot

    check_domain(domain)
    if task not in get_domain(domain).spec.tasks:
        fail(f"unknown task {task!r} for {domain}; known: {', '.join(get_domain(domain).spec.tasks)}")
    if episodes <= 0:
        fail(f"--episodes must be positive, got {episodes}")
    folder = model or bfm_dir(domain)
    if model is None and not (folder / "config.json").exists():
        fail(missing_bfm_message(domain))
    try:
        fb = FBModel.load(folder, expected_domain=domain)
        inference = InferenceData.load(folder / INFERENCE_FILE if model is None else inference_beside(folder), domain)
    except CheckpointError as exc:
        fail(str(exc))
    start = time.perf_counter()
    result = zero_shot(fb, inference, task, episodes=episodes, seed=seed, center=center)
    summary = {"domain": domain, "task": task, "episodes": episodes, "centred_rewards": center,
               "return_mean": result.mean, "return_std": result.std, "returns": result.returns.tolist(),
               "model": str(folder), "seconds": time.perf_counter() - start}
    if as_json:
        typer.echo(json.dumps(summary))
    else:
        typer.echo(f"{domain}/{task}: return {result.mean:.1f} +- {result.std:.1f} over {episodes} episodes")


@app.command()
def imitate(
    video: Path = typer.Argument(..., help="mp4, gif or a folder of images of the behaviour"),
    domain: str = typer.Option(...),
    out: Path = typer.Option(Path("outputs/imitate"), help="folder for the pictures, videos and summary"),
    task: str = typer.Option(None, help="also report the ground-truth return of this task"),
    method: str = typer.Option(None, help="default: the measured best for the domain and encoder ("
                               + ", ".join(f"{m} for {d} with {e}" for (d, e), m in MEASURED_METHODS.items())
                               + f", else {DEFAULT_METHOD}; why: rlzero.imitate); closed_form (the paper's), "
                               "discriminator (Theorem 1), kernel (reward inference on the clip's kernel density), "
                               "matching (the z whose occupancy F predicts nearest the clip's), profile (reward "
                               "inference on the clip's per-dimension mean and spread), repertoire (the z whose "
                               "observed rollouts look most like the clip; `rlzero repertoire`), search "
                               "(candidate z's tried in short simulated rollouts) or tracking (a z per phase of the "
                               "clip, in order)"),
    model: Path = typer.Option(None, help="FB model folder (default: artifacts/<domain>/bfm)"),
    index_dataset: Path = typer.Option(None, help="a rendered dataset with a frame index to search instead of the "
                                       "grounding set"),
    encoder: str = typer.Option(None, help="state-cnn (default: the learned state encoder over the grounding set), "
                                "pose (a person's video -> the stickman, by MediaPipe keypoints) or a frame "
                                "encoder of the frame index: pixels, efficientnet-lite0, siglip"),
    mirror: bool = typer.Option(None, "--mirror/--no-mirror", help="pose: the person faces the image's left "
                                "(mirror) or right; by default both are tried and the better match kept"),
    seed: int = typer.Option(0),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """Video -> project -> imitate -> rollout: a policy from a video, no training (skips imagine)."""
    _request(lambda rz: rz.from_video(video, method=method), f"projecting {video.name}", domain=domain, out=out,
             task=task, method=method, model=model, index_dataset=index_dataset, encoder=encoder, mirror=mirror,
             seed=seed, as_json=as_json)


_REPERTOIRE = RepertoireConfig()


@app.command()
def repertoire(
    domain: str = typer.Option(..., help="walker, cheetah, quadruped or stickman"),
    out: Path = typer.Option(None, help="folder to write (default runs/repertoire/<domain>)"),
    publish: bool = typer.Option(False, help="write it to artifacts/<domain>/repertoire instead"),
    rewards: int = typer.Option(_REPERTOIRE.rewards, help="z's of random linear state rewards (every second one "
                                "sparse)"),
    windows: int = typer.Option(_REPERTOIRE.windows, help="z's that distribution-match a window of the grounding "
                                "rollouts"),
    episodes: int = typer.Option(_REPERTOIRE.episodes, help="rollouts per z, from different seeded resets"),
    horizon: int = typer.Option(_REPERTOIRE.horizon, help="steps per rollout"),
    skip: int = typer.Option(_REPERTOIRE.skip, help="first steps of each rollout left out of its description"),
    retrieval: str = typer.Option(_REPERTOIRE.retrieval, help="how a clip is compared with the rows: sum (every "
                                  "term alike) or balanced (the sustained motion weighs as much as the rest)"),
    pairs: bool = typer.Option(_REPERTOIRE.pairs, "--pairs/--no-pairs", help="also reward inference on every "
                               "pair of state dimensions, each up or down (4 C(D, 2) more z's: 1104 for the walker)"),
    seed: int = typer.Option(_REPERTOIRE.seed),
) -> None:
    """Propose reward-free z's and observe what each does: the table the repertoire method retrieves from."""
    import time

    from .artifacts import repertoire_dir
    from .pipeline import ArtefactError, RLZero

    check_domain(domain)
    if out is not None and publish:
        fail("give --out or --publish, not both")
    try:
        cfg = RepertoireConfig(rewards=rewards, windows=windows, episodes=episodes, horizon=horizon, skip=skip,
                               seed=seed, retrieval=retrieval, pairs=pairs)
    except ValueError as exc:
        fail(str(exc))
    start = time.perf_counter()
    try:
        rz = RLZero.load(domain)
        table = rz.build_repertoire(cfg, progress=lambda done, total: typer.echo(
            f"{domain}: {done}/{total} rollouts, {time.perf_counter() - start:.0f} s", err=True))
    except (ArtefactError, ValueError) as exc:
        fail(str(exc))
    folder = table.save(repertoire_dir(domain) if publish else out or Path("runs/repertoire") / domain)
    typer.echo(f"{domain}: {len(table)} behaviours in {time.perf_counter() - start:.0f} s -> {folder}")


@app.command()
def prompt(
    text: str = typer.Argument(None, metavar="PROMPT", help='what the agent should do, e.g. "do lunges"'),
    domain: str = typer.Option(...),
    video: Path = typer.Option(None, help="a reference video as the prompt instead of text (works offline)"),
    out: Path = typer.Option(Path("outputs/prompt"), help="folder for the pictures, videos and summary"),
    task: str = typer.Option(None, help="also report the ground-truth return of this task"),
    method: str = typer.Option(IMAGINED_METHOD, help="closed_form (the paper's; why it is the default for "
                               "imagined clips: rlzero.imitate), discriminator (Theorem 1), search or tracking"),
    model: Path = typer.Option(None, help="FB model folder (default: artifacts/<domain>/bfm)"),
    index_dataset: Path = typer.Option(None, help="a rendered dataset with a frame index to search instead of the "
                                       "grounding set"),
    encoder: str = typer.Option(None, help="state-cnn (default: the learned state encoder over the grounding set), "
                                "pose (a person's video -> the stickman, by MediaPipe keypoints) or a frame "
                                "encoder of the frame index: pixels, efficientnet-lite0, siglip"),
    mirror: bool = typer.Option(None, "--mirror/--no-mirror", help="pose: the person faces the image's left "
                                "(mirror) or right; by default both are tried and the better match kept"),
    route: str = typer.Option(DEFAULT_ROUTE, help="behaviours (default: the z whose own rollout is captioned "
                              "nearest the prompt), captions (the nearest captioned grounding clips, imitated), "
                              "mapper (prompt embedding -> z) or imagine (the paper's video model; needs a "
                              "video-language encoder's weights)"),
    seed: int = typer.Option(0),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """Prompt -> policy, no training: by default the z whose own rollout is captioned nearest the prompt (or the
    matched clips imitated, an imagined clip, or a video prompt), then rolled out."""
    if video is not None:
        if text:
            fail("give either a text PROMPT or --video, not both")
        _request(lambda rz: rz.from_video_prompt(video, method=method), f"imagining from {video.name}",
                 domain=domain, out=out, task=task, method=method, model=model, index_dataset=index_dataset,
                 encoder=encoder, mirror=mirror, seed=seed, as_json=as_json)
        return
    if mirror is not None:
        fail("--mirror applies to a video (--encoder pose), not to a text prompt")
    if not text or not text.strip():
        fail("the prompt is empty; say what the agent should do, e.g. \"do lunges\"")
    _check_method(method)
    if route not in ROUTES:
        fail(f"unknown --route {route!r}; choose one of: {', '.join(ROUTES)}")
    if route in ("behaviours", "mapper") and method != IMAGINED_METHOD:
        fail(f"--method {method} imitates states; the {route} route gives a z without them "
             "(use --route captions or --route imagine)")
    stage = "imagining, projecting and imitating" if route == "imagine" else "matching captions"
    _request(lambda rz: rz.from_prompt(text, method=method, route=route), stage, domain=domain,
             out=out, task=task, method=method, model=model, index_dataset=index_dataset, encoder=encoder, seed=seed,
             as_json=as_json)


def _check_method(method: str | None) -> None:
    if method is not None and method not in METHODS:
        fail(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}")


def _check_output_folder(out: Path) -> None:
    """Refuse an --out that cannot become the outputs' folder before any work, not after it."""
    if out.exists() and not out.is_dir():
        fail(f"--out {out} is a file; name a folder for the outputs")
    parent = next((p for p in [out, *out.parents] if p.exists()), Path("."))
    if not parent.is_dir() or not os.access(parent, os.W_OK):
        fail(f"--out {out}: cannot write in {parent}")


def _request(make, stage: str, *, domain: str, out: Path, task: str | None, method: str | None, model: Path | None,
             index_dataset: Path | None, encoder: str | None, seed: int, as_json: bool,
             mirror: bool | None = None) -> None:
    """What `imitate` and `prompt` share: checks, loading, ``make(rz) -> Result``, rollout and outputs,
    with a spinner on stderr (shown on a terminal only) through the long stages. Arguments are checked before
    torch and the simulator are imported, so a typo costs a second, not ten."""
    from .envs import get_domain

    check_domain(domain)
    _check_method(method)
    _check_output_folder(out)
    if mirror is not None and encoder != "pose":
        fail("--mirror applies to --encoder pose only (a person's video)")
    if task is not None and task not in get_domain(domain).spec.tasks:
        fail(f"unknown task {task!r} for {domain}; known: {', '.join(get_domain(domain).spec.tasks)}")
    from rich.console import Console

    from .bfm import CheckpointError
    from .encoders import EncoderError
    from .imagine import ImagineError
    from .pipeline import ArtefactError, RLZero, write_outputs
    from .project import EmbeddingError, VideoError

    console = Console(stderr=True)
    try:
        with console.status(f"loading the {domain} model and projection index"):
            rz = RLZero.load(domain, model_dir=model, index_dataset=index_dataset, encoder=encoder, mirror=mirror)
        with console.status(stage):
            result = make(rz)
    except (ArtefactError, EmbeddingError, EncoderError, VideoError, CheckpointError, ImagineError) as exc:
        fail(str(exc))
    with console.status(f"rolling out pi_z{f' on {task}' if task else ''} and writing {out}"):
        summary = write_outputs(result, out, task=task, seed=seed)
    for warning in summary["warnings"]:
        console.print(f"[yellow]warning:[/yellow] {warning}")
    typer.echo(json.dumps(summary, indent=None if as_json else 2))


@app.command("publish-index")
def publish_index(
    dataset: Path = typer.Option(..., help="a rendered dataset"),
    episodes: int = typer.Option(10, help="rendered episodes to copy into the small index"),
    select: str = typer.Option("frames", help="frames or states (reward-free, most coverage of the dataset's "
                               "frame embeddings or states) or first"),
    out: Path = typer.Option(None, help="target (default: artifacts/<domain>/index)"),
) -> None:
    """Cut a small committed frame index (frames, 8x8-pixel embeddings, exact index) out of a dataset."""
    from .artifacts import index_dir
    from .data.store import Dataset, DatasetError
    from .project.publish import publish_index as run

    try:
        target = out or index_dir(Dataset.open(dataset).domain)
        run(dataset, target, episodes=episodes, select=select)
    except (DatasetError, ValueError) as exc:
        fail(str(exc))
    typer.echo(f"published {target}")


from .project.cli import register as _register_project

_register_project(app)
from .imagine.cli import register as _register_imagine

_register_imagine(app)
from .language.cli import register as _register_language

_register_language(app)
from .web.cli import register as _register_web

_register_web(app)

if __name__ == "__main__":
    app()
