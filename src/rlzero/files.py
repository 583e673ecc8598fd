"""Atomic file writes, the ``config.json`` + ``model.safetensors`` folder every saved model uses, and the
json + one safetensors table folder of the tables models are used with (grounding sets, repertoires).

One place for all of them, so that every artefact (datasets' manifests, indexes, videos, FB models, video
models, latent mappers, tables) is either fully written or not there at all, and every folder fails to
load with the same kind of message: the file at fault and what is wrong with it.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

if TYPE_CHECKING:  # torch is imported where tensors are read or written: datasets and manifests need none of it
    import torch
    from torch import nn

CONFIG_FILE = "config.json"
WEIGHTS_FILE = "model.safetensors"

T = TypeVar("T")


def _read_umask() -> int:
    """The process's umask (read once, at import: setting it to read it is not thread-safe later)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _read_umask()


def _mode_for(target: Path) -> int:
    """What ``open(target, "w")`` would leave: the existing file's mode, or 0o666 less the umask for a new one
    (mkstemp's temporary files are 0o600, which left every output unreadable to the user's group and others)."""
    try:
        return stat.S_IMODE(target.stat().st_mode)
    except FileNotFoundError:
        return 0o666 & ~_UMASK


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a fresh temporary sibling of ``path`` to write; on success fsync it and rename it over ``path``.

    The temporary name keeps the suffix (libraries that pick a format from it still work) and is unique,
    so concurrent writers of one target never share a temporary file. On error it is removed. The file gets
    the mode a plain write would give it.
    """
    target = Path(path)
    fd, name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}.", suffix=f".tmp{target.suffix}")
    os.close(fd)
    tmp = Path(name)
    try:
        os.chmod(tmp, _mode_for(target))
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def save_tensors(path: str | os.PathLike, tensors: dict[str, torch.Tensor | np.ndarray]) -> None:
    """A safetensors file of torch tensors or numpy arrays, written atomically."""
    import torch
    from safetensors.torch import save_file

    with atomic_path(path) as tmp:
        save_file({k: torch.as_tensor(v).detach().contiguous() for k, v in tensors.items()}, str(tmp))


def file_sha256(path: str | os.PathLike) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


#: keys every table's json holds, and that its loader does not hand back as the table's own metadata
TABLE_KEYS = ("format", "version", "domain", "rows", "sha256")


def save_table_folder(folder: str | os.PathLike, meta_file: str, table_file: str,
                      tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> Path:
    """Write the table, then the json naming its format and sha256 (a json always has its table)."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    save_tensors(out / table_file, tensors)
    atomic_write_text(out / meta_file, json.dumps({**meta, "sha256": {table_file: file_sha256(out / table_file)}},
                                                  indent=2))
    return out


def read_table_folder(folder: str | os.PathLike, meta_file: str, table_file: str, *, fmt: str, version: int,
                      what: str, hint: str, error: type[Exception], expected_domain: str | None = None
                      ) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The json and the tensors of a table folder, each checked: present, the json of ``fmt`` at ``version``
    and of ``expected_domain``, the table's sha256 the one recorded. Every problem raises ``error`` naming the
    file; a missing json says how one is made (``hint``)."""
    from safetensors import SafetensorError
    from safetensors.numpy import load_file

    root = Path(folder)
    meta_path, table_path = root / meta_file, root / table_file
    if not meta_path.is_file():
        raise error(f"{meta_path}: missing ({hint})")
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as err:
        raise error(f"{meta_path}: not JSON: {err}") from err
    if not isinstance(meta, dict) or meta.get("format") != fmt or meta.get("version") != version:
        raise error(f"{meta_path}: not a version {version} {what}")
    if expected_domain is not None and meta.get("domain") != expected_domain:
        raise error(f"{meta_path}: a {meta.get('domain')} {what}, not {expected_domain}")
    if not table_path.is_file():
        raise error(f"{table_path}: missing")
    if file_sha256(table_path) != (meta.get("sha256") or {}).get(table_file):
        raise error(f"{table_path}: checksum differs from {meta_path}; the file is damaged")
    try:
        return meta, load_file(str(table_path))
    except (SafetensorError, OSError) as err:
        raise error(f"{table_path}: unreadable: {err}") from err


def save_model_folder(folder: str | os.PathLike, meta: dict[str, Any], module: nn.Module) -> Path:
    """Write the weights, then ``config.json`` with their sha256 (a folder with a config always has its
    weights, and loading checks they are the ones written)."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    save_tensors(out / WEIGHTS_FILE, module.state_dict())
    meta = {**meta, "sha256": {WEIGHTS_FILE: file_sha256(out / WEIGHTS_FILE)}}
    atomic_write_text(out / CONFIG_FILE, json.dumps(meta, indent=2))
    return out


def verify_weights(folder: str | os.PathLike, meta: dict[str, Any], error: type[Exception]) -> None:
    """Raise ``error`` unless ``model.safetensors`` has the sha256 its ``config.json`` records: flipped bytes
    inside a tensor leave a readable file of the right shapes, so only the checksum tells."""
    root = Path(folder)
    recorded = (meta.get("sha256") or {}).get(WEIGHTS_FILE)
    if recorded is None:
        raise error(f"{root / CONFIG_FILE} records no sha256 of {WEIGHTS_FILE}, so its weights cannot be checked; "
                    "save the model again with this version of rlzero")
    actual = file_sha256(root / WEIGHTS_FILE)
    if actual != recorded:
        raise error(f"{root / WEIGHTS_FILE} is damaged or was replaced: its sha256 {actual[:16]}... is not the "
                    f"{recorded[:16]}... recorded in {root / CONFIG_FILE}")


def read_model_folder(
    folder: str | os.PathLike,
    *,
    fmt: str,
    version: int,
    parse: Callable[[dict[str, Any]], T],
    error: type[Exception],
    what: str,
    hint: str = "",
) -> tuple[dict[str, Any], T]:
    """Check a model folder's files, format tag and version; return its metadata and ``parse(meta)``.

    Every problem raises ``error`` naming the file: a missing file (with ``hint`` on how one is made), a
    config that is not JSON, of another format or version, or that ``parse`` rejects, and weights whose
    sha256 is not the one recorded.
    """
    root = Path(folder)
    cfg_path, weights_path = root / CONFIG_FILE, root / WEIGHTS_FILE
    if not cfg_path.is_file():
        raise error(f"{cfg_path}: missing (is {root} a {what} folder?{' ' + hint if hint else ''})")
    if not weights_path.is_file():
        raise error(f"{weights_path}: missing")
    try:
        meta = json.loads(cfg_path.read_text())
        if not isinstance(meta, dict):
            raise ValueError("not a JSON object")
        if meta.get("format") != fmt:
            raise ValueError(f"format is {meta.get('format')!r}, expected {fmt!r}")
        if meta.get("version") != version:
            raise ValueError(f"version {meta.get('version')!r} is not supported (expected {version})")
        parsed = parse(meta)
    except (ValueError, KeyError, TypeError) as err:
        raise error(f"{cfg_path}: invalid {what} config: {err}") from err
    verify_weights(root, meta, error)
    return meta, parsed


def load_model_weights(module: nn.Module, folder: str | os.PathLike, error: type[Exception]) -> None:
    """Load ``model.safetensors`` into ``module``; a truncated file or one of other shapes raises ``error``."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    weights_path = Path(folder) / WEIGHTS_FILE
    try:
        tensors = load_file(str(weights_path))
    except (SafetensorError, OSError, ValueError) as err:
        raise error(f"{weights_path}: unreadable or truncated safetensors file: {err}") from err
    expected = module.state_dict()
    missing = sorted(set(expected) - set(tensors))
    unexpected = sorted(set(tensors) - set(expected))
    wrong = [
        f"{k}: file {tuple(tensors[k].shape)} vs config {tuple(v.shape)}"
        for k, v in expected.items()
        if k in tensors and tensors[k].shape != v.shape
    ]
    if missing or unexpected or wrong:
        raise error(
            f"{weights_path} does not match {Path(folder) / CONFIG_FILE}: "
            f"missing {missing[:5]}, unexpected {unexpected[:5]}, shape mismatches {wrong[:5]}"
        )
    module.load_state_dict(tensors)
