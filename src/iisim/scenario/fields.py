"""Read one section of a scenario file with validation.

A :class:`Section` wraps the raw dictionary of one TOML table. Each accessor reads one key,
checks its type and range and raises :class:`~iisim.errors.ConfigError` naming the dotted
field (``star.radius_ls``), the value given and what is allowed. :meth:`Section.finish`
rejects any key that no accessor asked for, so a typo never passes silently.
"""

from __future__ import annotations

import math
from typing import Any

from iisim.errors import ConfigError

REQUIRED = object()


class Section:
    """Validated access to one table of a scenario file."""

    def __init__(self, raw: Any, path: str):
        if not isinstance(raw, dict):
            raise ConfigError(path, raw, "must be a table (a [section] of key = value pairs)")
        self.raw = raw
        self.path = path
        self._seen: set[str] = set()

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return key in self.raw

    def _get(self, key: str, default):
        self._seen.add(key)
        if key in self.raw:
            return self.raw[key]
        if default is REQUIRED:
            raise ConfigError(self.field(key), None, "this field is required")
        return default

    def number(self, key: str, default=REQUIRED, *, gt=None, ge=None, lt=None, le=None,
               unit: str = "") -> float:
        """A finite real number within the given bounds."""
        value = self._get(key, default)
        if value is None:
            return None
        allowed = _bounds_text(gt, ge, lt, le, unit)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(self.field(key), value, f"must be a number{allowed}")
        value = float(value)
        if not math.isfinite(value) or (gt is not None and not value > gt) or \
                (ge is not None and not value >= ge) or (lt is not None and not value < lt) or \
                (le is not None and not value <= le):
            raise ConfigError(self.field(key), value, f"must be a finite number{allowed}")
        return value

    def integer(self, key: str, default=REQUIRED, *, ge=None, le=None) -> int:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or \
                (ge is not None and value < ge) or (le is not None and value > le):
            raise ConfigError(self.field(key), value,
                              f"must be a whole number{_bounds_text(None, ge, None, le, '')}")
        return value

    def string(self, key: str, default=REQUIRED, *, choices=None) -> str:
        value = self._get(key, default)
        if not isinstance(value, str):
            raise ConfigError(self.field(key), value, "must be a text string in quotes")
        if choices is not None and value not in choices:
            raise ConfigError(self.field(key), value,
                              "allowed values: " + ", ".join(repr(c) for c in choices))
        return value

    def boolean(self, key: str, default=REQUIRED) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise ConfigError(self.field(key), value, "must be true or false")
        return value

    def numbers(self, key: str, default=REQUIRED, *, unit: str = "") -> tuple[float, ...]:
        """A list of finite real numbers (possibly empty)."""
        value = self._get(key, default)
        if not isinstance(value, (list, tuple)) or any(
                isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                for v in value):
            raise ConfigError(self.field(key), value,
                              f"must be a list of finite numbers{' in ' + unit if unit else ''}")
        return tuple(float(v) for v in value)

    def strings(self, key: str, default=REQUIRED) -> tuple[str, ...]:
        value = self._get(key, default)
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ConfigError(self.field(key), value, "must be a list of text strings")
        return tuple(value)

    def table(self, key: str, default=REQUIRED) -> "Section":
        value = self._get(key, default)
        return Section({} if value is None else value, self.field(key))

    def tables(self, key: str) -> list["Section"]:
        """An array of tables (``[[section.key]]``)."""
        value = self._get(key, REQUIRED)
        if not isinstance(value, list) or not value:
            raise ConfigError(self.field(key), value, "must be a non-empty array of tables")
        return [Section(item, f"{self.field(key)}[{i}]") for i, item in enumerate(value)]

    def finish(self) -> None:
        """Reject keys nobody asked for."""
        unknown = sorted(set(self.raw) - self._seen)
        if unknown:
            raise ConfigError(self.field(unknown[0]), self.raw[unknown[0]],
                              "unknown key; allowed keys here: " + ", ".join(sorted(self._seen)))


def _bounds_text(gt, ge, lt, le, unit) -> str:
    parts = []
    if gt is not None:
        parts.append(f"> {gt:g}")
    if ge is not None:
        parts.append(f">= {ge:g}")
    if lt is not None:
        parts.append(f"< {lt:g}")
    if le is not None:
        parts.append(f"<= {le:g}")
    text = (" " + " and ".join(parts)) if parts else ""
    return text + (f" ({unit})" if unit else "")
