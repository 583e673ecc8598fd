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
