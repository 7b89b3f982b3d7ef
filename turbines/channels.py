"""Channel specifications: every output channel is declared once, beside the code that
produces it, with its unit and what it holds. Families of channels (one per blade, station or
axis) are declared by a name ending in ``*`` (``tipDeflection_*``): a column matches the
longest such prefix unless it is declared exactly."""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import NamedTuple


class Channel(NamedTuple):
    """One channel (or a family, ``name`` ending in ``*``): SI ``unit`` and ``description``."""

    name: str
    unit: str
    description: str


class ChannelSet:
    """The channels one producer (a model, a coupling) writes."""

    def __init__(self, channels: Iterable[Channel]):
        self.channels = tuple(channels)
        names = [c.name for c in self.channels]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"channel declared twice: {sorted(dup)}")
        self._exact = {c.name: c for c in self.channels if not c.name.endswith("*")}
        self._families = sorted((c for c in self.channels if c.name.endswith("*")),
                                key=lambda c: -len(c.name))
        self._matched: dict = {}     # column -> declaration (records repeat the same columns)

    def __add__(self, other: ChannelSet) -> ChannelSet:
        return ChannelSet(self.channels + other.channels)

    def spec(self, column: str) -> Channel:
        """The declaration ``column`` falls under; KeyError if it has none."""
        found = self._matched.get(column)
        if found is not None:
            return found
        found = self._exact.get(column)
        if found is None:
            found = next((f for f in self._families if column.startswith(f.name[:-1])), None)
        if found is None:
            raise KeyError(f"channel {column!r} is not declared")
        self._matched[column] = found
        return found

    def __contains__(self, column: str) -> bool:
        try:
            self.spec(column)
        except KeyError:
            return False
        return True

    def unit(self, column: str) -> str:
        return self.spec(column).unit

    def units(self, columns: Iterable[str]) -> dict:
        """Units of ``columns`` ('' for undeclared ones, e.g. added by the user)."""
        return {c: self.spec(c).unit if c in self else "" for c in columns}

    def exact_units(self) -> dict:
        """name -> unit of the channels declared by exact name."""
        return {n: c.unit for n, c in self._exact.items()}

    def with_units(self, values: Mapping[str, float]) -> dict:
        """``values`` as name -> (value, unit); every name must be declared."""
        return {k: (v, self.unit(k)) for k, v in values.items()}

    def table(self) -> list[dict]:
        """Rows (name, unit, description) for documentation."""
        return [c._asdict() for c in self.channels]
