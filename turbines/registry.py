"""Named registries of models: body models, induction and inflow models, streamtube models,
couplings, turbine kinds. The CLI choices and the configuration validators read them, so a new
model is one module and one :meth:`Registry.register` call."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any


class Registry:
    """An ordered mapping name -> entry (a class, a function or a description).

    Parameters
    ----------
    kind : what the entries are, for messages ('body model', 'inflow model', ...)
    """

    def __init__(self, kind: str):
        self.kind = kind
        self._entries: dict[str, Any] = {}
        self._docs: dict[str, str] = {}

    def register(self, name: str, entry: Any = None, doc: str = "") -> Any:
        """Add ``entry`` under ``name`` (``None`` for a name with no object, e.g. an option
        that a class handles itself); returns ``entry``."""
        if name in self._entries:
            raise ValueError(f"{self.kind} {name!r} is registered twice")
        self._entries[name] = entry
        self._docs[name] = doc
        return entry

    def unregister(self, name: str) -> None:
        """Remove ``name`` (plugins and tests that register temporarily)."""
        self.get(name)
        del self._entries[name], self._docs[name]

    def decorator(self, name: str, doc: str = "") -> Callable:
        """``@registry.decorator(name)`` registers the decorated object."""
        def decorate(obj):
            self.register(name, obj, doc or (obj.__doc__ or "").strip().split("\n")[0])
            return obj
        return decorate

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def get(self, name: str) -> Any:
        if name not in self._entries:
            raise KeyError(f"unknown {self.kind} {name!r}; choose one of {list(self._entries)}")
        return self._entries[name]

    def doc(self, name: str) -> str:
        return self._docs.get(name, "")

    def __contains__(self, name) -> bool:
        return name in self._entries

    def __iter__(self):
        return iter(self._entries)

    def __repr__(self):
        return f"Registry({self.kind!r}, {list(self._entries)})"
