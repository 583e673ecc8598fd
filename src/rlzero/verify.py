"""`rlzero verify`: check every artefact under a folder against the checksums written with it.

Each kind of folder is known by the file that describes it: ``config.json`` beside ``model.safetensors``
(FB models, video models, mappers, state encoders), ``grounding.json`` (grounding sets), ``captions.json``
(caption libraries), ``repertoire.json`` (repertoires) and ``manifest.json`` (datasets). Each is loaded the way
a request would load it, which verifies its checksums, so a damaged file is named before any work uses it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

from .files import CONFIG_FILE, WEIGHTS_FILE, verify_weights


class VerifyError(RuntimeError):
    """An artefact that does not match what was written."""


def _model_folder(folder: Path) -> str:
    from safetensors import SafetensorError
    from safetensors.numpy import load_file

    try:
        meta = json.loads((folder / CONFIG_FILE).read_text())
    except ValueError as exc:
        raise VerifyError(f"{folder / CONFIG_FILE}: not JSON ({exc})") from exc
    verify_weights(folder, meta, VerifyError)
    try:
        tensors = load_file(str(folder / WEIGHTS_FILE))
    except (SafetensorError, OSError) as exc:
        raise VerifyError(f"{folder / WEIGHTS_FILE}: unreadable: {exc}") from exc
    described = f"{meta.get('format', 'model')} of {meta.get('domain', '?')}, {len(tensors)} tensors"
    from .bfm import CheckpointError
    from .evaluate.zero_shot import INFERENCE_FILE, InferenceData

    if (folder / INFERENCE_FILE).exists():
        try:
            sample = InferenceData.load(folder / INFERENCE_FILE)
        except CheckpointError as exc:
            raise VerifyError(str(exc)) from exc
        described += f", with a reward-inference sample of {len(sample.states):,} states"
    return described


def _grounding(folder: Path) -> str:
    from .project.grounding import GroundingError, GroundingSet

    try:
        return f"grounding set of {len(GroundingSet.load(folder)):,} states"
    except GroundingError as exc:
        raise VerifyError(str(exc)) from exc


def _captions(folder: Path) -> str:
    """A library of grounding windows is also checked against the grounding set beside it (``<domain>/grounding``
    for ``<domain>/language/grounding``): it stores row numbers into that set, so a rebuilt set breaks it."""
    from .language.library import CaptionLibrary, LanguageError
    from .project.grounding import META_FILE

    beside = folder.parent.parent / "grounding"
    try:
        library = CaptionLibrary.load(folder, grounding_folder=beside if (beside / META_FILE).is_file() else None)
    except LanguageError as exc:
        raise VerifyError(str(exc)) from exc
    return f"caption library ({library.kind}) of {len(library.clip_captions):,} clips"


def _repertoire(folder: Path) -> str:
    """A repertoire is also checked against the FB model beside it (``<domain>/bfm`` for ``<domain>/repertoire``):
    its z's mean what they were seen to do only under the weights that acted on them."""
    from .imitate.repertoire import Repertoire, RepertoireError

    beside = folder.parent / "bfm" / CONFIG_FILE
    try:
        sha = json.loads(beside.read_text())["sha256"][WEIGHTS_FILE] if beside.is_file() else None
        table = Repertoire.load(folder, model_sha256=sha)
    except (RepertoireError, ValueError, KeyError) as exc:
        raise VerifyError(str(exc)) from exc
    return f"repertoire of {len(table):,} behaviours"


def _dataset(folder: Path) -> str:
    from .data.store import Dataset, DatasetError

    try:
        ds = Dataset.open(folder)
        ds.load(keys=("state",), verify=True)
    except DatasetError as exc:
        raise VerifyError(str(exc)) from exc
    return f"dataset of {ds.num_steps:,} steps"


CHECKS = {"manifest.json": _dataset, "grounding.json": _grounding, "captions.json": _captions,
          "repertoire.json": _repertoire, CONFIG_FILE: _model_folder}


def artefacts(root: Path) -> Iterator[tuple[Path, str]]:
    """(folder, marker file) of every artefact under ``root``, a dataset's inside not searched further."""
    for marker in CHECKS:
        if (root / marker).is_file() and (marker != CONFIG_FILE or (root / WEIGHTS_FILE).exists()):
            yield root, marker
            if marker == "manifest.json":
                return
            break
    for child in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        yield from artefacts(child)


def verify(root: str | Path) -> list[tuple[Path, str | None, str]]:
    """(folder, what it holds or None, the error or "") for every artefact under ``root``."""
    root = Path(root)
    if not root.is_dir():
        raise VerifyError(f"{root} is not a folder")
    out = []
    for folder, marker in artefacts(root):
        try:
            out.append((folder, CHECKS[marker](folder), ""))
        except VerifyError as exc:
            out.append((folder, None, str(exc)))
    return out
