"""Reliability: every loader against every damage, a fuzz run over inputs, and kill -9 during training.

1. Fault table. Each committed walker artefact is copied, damaged one way (the weights truncated to
   half, 64 bytes flipped in the middle, the weights deleted, the metadata made invalid JSON, another
   domain's folder put in its place) and loaded as a user's request would load it. A cell says whether the
   damage was refused with the loader's own error naming the file, refused otherwise, crashed with a
   stray exception, or loaded silently.
2. Fuzz run. Random frame arrays (any shape, dtype, channel count, NaN) through ``RLZero.from_video`` and
   randomly cut, flipped and padded copies of the demo mp4 through ``load_video``: each case ends in a
   result, a clear error (``VideoError`` / ``EncoderError``) or a crash.
3. kill -9 during collection and training. ``rlzero collect`` (RND) and a tiny ``rlzero train`` are killed
   with SIGKILL mid-run, then rerun with the same command; the dataset is compared episode by episode, and
   the loss curve step by step, with an uninterrupted run's.

    python benchmarks/reliability.py [--cases 300]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rlzero.artifacts import REPO_ARTIFACTS
from rlzero.bfm import CheckpointError, FBModel
from rlzero.data.store import DatasetError
from rlzero.encoders import EncoderError
from rlzero.encoders.state_cnn import StateEncoder
from rlzero.evaluate.zero_shot import INFERENCE_FILE, InferenceData, checksum_path
from rlzero.files import atomic_write_text
from rlzero.imagine import ImagineError
from rlzero.imagine.mapper import LatentMapper
from rlzero.imagine.model import ImagineModel
from rlzero.language.library import CaptionLibrary, LanguageError
from rlzero.pipeline import ArtefactError, RLZero
from rlzero.project import EmbeddingError, VideoError, load_video
from rlzero.project.grounding import GroundingError, GroundingSet

RESULTS = Path(__file__).parent / "results"
REFERENCE = REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4"
DAMAGES = ("truncate", "flip", "delete", "bad json", "other domain")


def _frame_index_request(folder: Path, domain: str) -> None:
    """A whole request on a frame index: load it and project the demo clip."""
    RLZero.load(domain, index_dataset=folder, encoder="pixels").from_video(REFERENCE, with_frames=False)


# name: (folder under artifacts/<domain>, file damaged, other domain's folder, load(folder, domain), errors)
LOADERS = {
    "FB model": ("bfm", "model.safetensors", "cheetah", lambda p, d: FBModel.load(p, expected_domain=d),
                 (CheckpointError,)),
    "reward-inference sample": ("bfm", INFERENCE_FILE, "cheetah", lambda p, d: InferenceData.load(p / INFERENCE_FILE, d),
                                (CheckpointError,)),
    "state encoder": ("state_encoder", "model.safetensors", "cheetah",
                      lambda p, d: StateEncoder.load(p, expected_domain=d), (EncoderError,)),
    "grounding set": ("grounding", "states.safetensors", "cheetah", lambda p, d: GroundingSet.load(p, expected_domain=d),
                      (GroundingError,)),
    "caption library": ("language/behaviours", "captions.safetensors", "cheetah",
                        lambda p, d: CaptionLibrary.load(p, expected_domain=d), (LanguageError,)),
    "caption mapper": ("language/mapper", "model.safetensors", "cheetah",
                       lambda p, d: LatentMapper.load(p, expected_domain=d), (ImagineError,)),
    "video model": ("imagine", "model.safetensors", None, lambda p, d: ImagineModel.load(p, expected_domain=d),
                    (ImagineError,)),
    "frame index (a request)": ("index", None, "stickman", _frame_index_request,
                                (ArtefactError, DatasetError, EmbeddingError, VideoError)),
}


def _chunk(folder: Path) -> Path:
    """The chunk of states of the frame index episode the demo request retrieves most: rows it reads."""
    from rlzero.data import Dataset

    ds = Dataset.open(folder)
    steps = RLZero.load("walker", index_dataset=folder, encoder="pixels").from_video(
        REFERENCE, with_frames=False).projection.indices
    episodes, counts = np.unique(np.asarray(steps) // ds.manifest.episode_length, return_counts=True)
    return ds.chunk_path("state", int(episodes[np.argmax(counts)]))


def damage(folder: Path, name: str | None, how: str) -> Path | None:
    """Apply one damage in place; the file damaged (None if it does not apply)."""
    target = folder / name if name else _chunk(folder)
    if how == "bad json" and name == INFERENCE_FILE:
        target = checksum_path(target)
        target.write_text("{not json")
    elif how == "bad json":
        target = next(p for p in (folder / "config.json", folder / "grounding.json", folder / "captions.json",
                                  folder / "manifest.json", folder / "encoder.json") if p.exists())
        target.write_text("{not json")
    elif how == "delete":
        target.unlink()
    else:
        data = bytearray(target.read_bytes())
        if how == "truncate":
            data = data[: len(data) // 2]
        else:
            mid = len(data) // 2
            data[mid : mid + 64] = bytes(b ^ 0xA5 for b in data[mid : mid + 64])
        target.write_bytes(bytes(data))
    return target


def fault_table(tmp: Path) -> dict:
    table = {}
    for loader, (rel, name, other, load, errors) in LOADERS.items():
        row = {}
        for how in DAMAGES:
            folder = tmp / "copy"
            shutil.rmtree(folder, ignore_errors=True)
            if how == "other domain":
                if other is None:
                    row[how] = "n/a (one domain has one)"
                    continue
                shutil.copytree(REPO_ARTIFACTS / other / rel, folder)
            else:
                shutil.copytree(REPO_ARTIFACTS / "walker" / rel, folder)
                damage(folder, name, how)
            try:
                load(folder, "walker")
                row[how] = "loaded silently"
            except errors as exc:
                row[how] = "refused, names the file" if str(folder) in str(exc) else f"refused: {str(exc)[:60]}"
            except Exception as exc:  # what the table is for: any other exception is a crash
                row[how] = f"crash: {type(exc).__name__}"
        table[loader] = row
        print(loader, row, flush=True)
    return table


def fuzz(cases: int, seed: int, tmp: Path) -> dict:
    rng = np.random.default_rng(seed)
    rz = RLZero.load("walker")
    counts = {"arrays": {"result": 0, "clear error": 0, "crash": 0}, "files": {"result": 0, "clear error": 0, "crash": 0}}
    crashes = []
    dtypes = [np.uint8, np.uint16, np.int32, np.float32, np.float64, np.bool_]
    for _ in range(cases):
        shape = [int(rng.integers(0, 6)), int(rng.integers(0, 80)), int(rng.integers(0, 80))]
        channels = rng.choice([0, 1, 2, 3, 4, 5])
        if channels:
            shape.append(int(channels))
        if rng.random() < 0.3:
            shape = shape[1:]
        values = rng.random(shape) * rng.choice([1.0, 255.0, 70000.0, -3.0])
        if values.size and rng.random() < 0.3:
            values.flat[0] = rng.choice([np.nan, np.inf])
        with np.errstate(invalid="ignore"):
            frames = values.astype(dtypes[int(rng.integers(len(dtypes)))])
        try:
            rz.from_video(frames, with_frames=False)
            counts["arrays"]["result"] += 1
        except (VideoError, EncoderError):
            counts["arrays"]["clear error"] += 1
        except Exception as exc:
            counts["arrays"]["crash"] += 1
            crashes.append(f"array {frames.dtype} {frames.shape}: {type(exc).__name__}: {exc}")
    pristine = REFERENCE.read_bytes()
    for _ in range(cases):
        data = bytearray(pristine[: int(rng.integers(0, len(pristine) + 1))])
        for _ in range(int(rng.integers(0, 8))):
            if data:
                data[int(rng.integers(len(data)))] ^= 0xFF
        data += rng.bytes(int(rng.integers(0, 64)))
        path = tmp / "clip.mp4"
        path.write_bytes(bytes(data))
        try:
            load_video(path)
            counts["files"]["result"] += 1
        except VideoError:
            counts["files"]["clear error"] += 1
        except Exception as exc:
            counts["files"]["crash"] += 1
            crashes.append(f"file of {len(data)} bytes: {type(exc).__name__}: {exc}")
    return {"cases": cases, "counts": counts, "crashes": crashes[:20]}


TINY = ["--set", "z_dim=8", "--set", "f_hidden=32", "--set", "b_hidden=32", "--set", "actor_hidden=32",
        "--set", "batch_size=64"]


def _losses(run: Path) -> dict[int, dict[str, float]]:
    with (run / "log.csv").open() as f:
        return {int(r["step"]): {k: float(v) for k, v in r.items() if k != "step" and v not in ("", None)}
                for r in csv.DictReader(f)}


def kill_during_training(tmp: Path, steps: int = 6000, logged: int = 2000) -> dict:
    """Kill a run 0.5 s after it logs step ``logged`` (between two checkpoints), resume it, compare."""
    rlzero = [sys.executable, "-m", "rlzero.cli"]
    data = tmp / "data"
    subprocess.run([*rlzero, "collect", "--domain", "walker", "--explorer", "random", "--steps", "5000", "--out",
                    str(data), "--quiet"], check=True, capture_output=True)
    train = ["train", "--domain", "walker", "--dataset", str(data), "--steps", str(steps), "--eval-every", "0",
             "--checkpoint-every", "500", "--threads", "1", "--quiet", *TINY]
    subprocess.run([*rlzero, *train, "--out", str(tmp / "whole")], check=True, capture_output=True)
    killed = tmp / "killed"
    proc = subprocess.Popen([*rlzero, *train, "--out", str(killed)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        log = killed / "log.csv"
        if log.exists() and len(log.read_text().splitlines()) > 1 and max(_losses(killed)) >= logged:
            time.sleep(0.5)
            break
        time.sleep(0.2)
    killed_at = max(_losses(killed)) if (killed / "log.csv").exists() else None  # the last step it logged
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    subprocess.run([*rlzero, *train, "--out", str(killed)], check=True, capture_output=True)
    whole, resumed = _losses(tmp / "whole"), _losses(killed)
    common = sorted(set(whole) & set(resumed))
    keys = sorted(set.intersection(*(set(whole[s]) & set(resumed[s]) for s in common)) - {"steps_per_s"})
    diff = max(abs(whole[s][k] - resumed[s][k]) for s in common for k in keys)
    steps_logged = sorted(resumed)
    return {"killed_at_step": killed_at, "steps_logged": len(steps_logged), "steps_whole": len(whole),
            "duplicate_or_missing_steps": steps_logged != sorted(whole), "max_abs_loss_difference": diff,
            "compared": keys, "final_model": (killed / "model" / "config.json").exists()}


def kill_during_collection(tmp: Path, steps: int = 8000, after: int = 3) -> dict:
    """Kill an RND collection once ``after`` episodes are committed, resume it, compare with a whole run."""
    from rlzero.data import Dataset

    rlzero = [sys.executable, "-m", "rlzero.cli", "collect", "--domain", "walker", "--explorer", "rnd", "--steps",
              str(steps), "--seed", "3", "--quiet", "--set", "seed_steps=1000"]
    subprocess.run([*rlzero, "--out", str(tmp / "whole-data")], check=True, capture_output=True)
    killed = tmp / "killed-data"
    proc = subprocess.Popen([*rlzero, "--out", str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        manifest = killed / "manifest.json"
        if manifest.exists() and json.loads(manifest.read_text()).get("num_episodes", 0) >= after:
            time.sleep(0.7)  # inside the next episode
            break
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    at_kill = json.loads((killed / "manifest.json").read_text())["num_episodes"]
    subprocess.run([*rlzero, "--out", str(killed)], check=True, capture_output=True)
    whole, resumed = Dataset.open(tmp / "whole-data"), Dataset.open(killed)
    return {"killed_after_episodes": at_kill, "episodes": resumed.num_episodes,
            "identical": whole.manifest.checksums == resumed.manifest.checksums}


def markdown(r: dict) -> str:
    lines = ["# Reliability", "", f"`{r['command']}`", "", "## Each damage x each loader", "",
             "| loader | " + " | ".join(DAMAGES) + " |", "|---|" + "---|" * len(DAMAGES)]
    for loader, row in r["faults"].items():
        lines.append(f"| {loader} | " + " | ".join(row[h] for h in DAMAGES) + " |")
    f = r["fuzz"]
    lines += ["", "## Fuzz run", "", "| inputs | cases | result | clear error | crash |", "|---|---|---|---|---|"]
    for kind, c in f["counts"].items():
        lines.append(f"| {kind} | {f['cases']} | {c['result']} | {c['clear error']} | {c['crash']} |")
    lines += [f"- {c}" for c in f["crashes"]]
    c = r["kill_collection"]
    lines += ["", "## kill -9 during collection", "",
              f"`rlzero collect --explorer rnd` (walker, 8 episodes) was killed with SIGKILL with {c['killed_after_episodes']} "
              f"episodes committed and rerun with the same command: {c['episodes']} episodes, "
              f"{'every episode checksum equal to' if c['identical'] else 'checksums DIFFERENT from'} an uninterrupted run's."]
    k = r["kill"]
    lines += ["", "## kill -9 during training", "",
              f"A tiny walker run (a log row every 1000 gradient steps, a checkpoint every 500) was killed with "
              f"SIGKILL after it had logged step {k['killed_at_step']} and rerun with the same command. Steps logged: {k['steps_logged']} (duplicates "
              f"or gaps: {'yes' if k['duplicate_or_missing_steps'] else 'none'}); the largest difference of any "
              f"logged loss ({', '.join(k['compared'])}) from an uninterrupted run at the same step: "
              f"{k['max_abs_loss_difference']:.3g}; final model written: {'yes' if k['final_model'] else 'no'}."]
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        result = {"faults": fault_table(tmp), "fuzz": fuzz(args.cases, args.seed, tmp),
                  "kill_collection": kill_during_collection(tmp), "kill": kill_during_training(tmp), "command": f"python benchmarks/reliability.py --cases {args.cases}"}
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "reliability.json", json.dumps(result, indent=1))
    atomic_write_text(args.out / "reliability.md", markdown(result))
    print(markdown(result))


if __name__ == "__main__":
    main()
