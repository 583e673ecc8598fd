"""What every dataclass config shares: a dict round trip that rejects unknown keys, and named presets.

The configs themselves (``bfm.config``, ``imagine.config``, the baselines') hold only their fields, their
checks and their presets; a saved ``config.json`` from a newer or misspelt version fails to load by name.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

C = TypeVar("C", bound="Config")


class Config:
    """Mixin for ``@dataclass`` configs."""

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)  # type: ignore[call-overload]

    @classmethod
    def from_dict(cls: type[C], d: dict[str, Any]) -> C:
        """Build from a dict, rejecting unknown keys so a typo or a newer format fails loudly."""
        unknown = set(d) - {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        if unknown:
            raise ValueError(f"unknown {cls.__name__} fields: {sorted(unknown)}")
        return cls(**d)


def from_preset(cls: type[C], presets: dict[str, dict[str, Any]], name: str, what: str, **fields: Any) -> C:
    """``cls`` built from the preset ``name`` with ``fields`` on top; an unknown name lists the known ones."""
    if name not in presets:
        raise ValueError(f"unknown {what} preset {name!r}; choose one of {sorted(presets)}")
    return cls(**{**presets[name], **fields})


_BOOLS = {"1": True, "true": True, "yes": True, "0": False, "false": False, "no": False}


def parse_overrides(items: list[str], config: type, exclude: tuple[str, ...] = ()) -> dict[str, Any]:
    """``key=value`` strings (a command line's ``--set``) typed after the field of ``config`` they name.

    Raises ValueError naming the item: an unknown or ``exclude``d key, or a value its field's type rejects.
    """
    types = {f.name: f.type for f in dataclasses.fields(config) if f.name not in exclude}
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in types:
            raise ValueError(f"--set {item!r}: expected key=value with key one of {', '.join(sorted(types))}")
        kind = types[key]
        kind = kind if isinstance(kind, str) else kind.__name__
        try:
            if kind == "bool":
                out[key] = _BOOLS[value.lower()]
            else:
                out[key] = float(value) if kind == "float" else int(value)
        except (KeyError, ValueError):
            raise ValueError(f"--set {item!r}: {value!r} is not a valid {kind}") from None
    return out
