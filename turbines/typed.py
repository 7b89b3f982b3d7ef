"""Typed configuration classes: one style for every option object of the project.

A configuration class is a frozen dataclass deriving from :class:`Config` whose fields are
declared with :func:`option` (default, unit, description, validators). Construction validates
and coerces every field (numbers finite and in range, choices from a tuple or a
:class:`~turbines.registry.Registry`, nested configurations from mappings), so an object that
exists is valid, whether it came from Python, YAML or the command line.

:meth:`Config.from_dict` rejects unknown keys and reports the full dotted path of a bad field
(``structure.blade.n_modes``); :meth:`Config.as_dict` is its inverse
(``C.from_dict(c.as_dict()) == c``).
"""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable, Mapping
from typing import Any, Union

from .errors import DefinitionError

_MISSING = dataclasses.MISSING


def option(default: Any = _MISSING, *, factory: Callable[[], Any] | None = None, unit: str = "",
           doc: str = "", choices: Any = None, ge: float | None = None, gt: float | None = None,
           le: float | None = None, lt: float | None = None) -> Any:
    """A configuration field.

    Parameters
    ----------
    default, factory : the default value, or a callable making it (mutable defaults)
    unit : SI unit of the value ('' for dimensionless or non-numeric)
    doc : one-line description (shown by the CLI and in the field table of the docs)
    choices : allowed strings: a tuple, or an object with ``names()`` (a registry), read at
        validation time so that models registered later are accepted
    ge, gt, le, lt : bounds of a number (also applied to each element of a tuple)
    """
    meta = {"unit": unit, "doc": doc, "choices": choices, "ge": ge, "gt": gt, "le": le, "lt": lt}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _choices(spec) -> tuple:
    if spec is None:
        return ()
    return tuple(spec.names()) if hasattr(spec, "names") else tuple(spec)


def _fail(message, path, value):
    raise DefinitionError(message, None, path, value)


def _is_optional(tp) -> tuple[bool, Any]:
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return True, args[0]
    return False, tp


def _coerce(value, tp, meta, path):
    """``value`` checked and converted to the annotation ``tp``; raises DefinitionError."""
    optional, tp = _is_optional(tp)
    if tp is Any:
        return value
    if value is None:
        if optional:
            return None
        _fail("a value is required", path, value)
    origin = typing.get_origin(tp)
    if isinstance(tp, type) and issubclass(tp, Config):
        if isinstance(value, tp):
            return value
        if isinstance(value, Mapping):
            return tp.from_dict(value, path)
        _fail(f"expected a mapping of {tp.__name__} fields", path, value)
    if tp is bool:
        if not isinstance(value, bool):
            _fail("expected true or false", path, value)
        return value
    if tp in (int, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            _fail("expected a number" if tp is float else "expected an integer", path, value)
        if tp is int and not float(value).is_integer():
            _fail("expected an integer", path, value)
        value = tp(value)
        if not math.isfinite(value):
            _fail("expected a finite number", path, value)
        for key, ok, word in (("ge", value.__ge__, ">="), ("gt", value.__gt__, ">"),
                              ("le", value.__le__, "<="), ("lt", value.__lt__, "<")):
            bound = meta.get(key)
            if bound is not None and not ok(bound):
                _fail(f"must be {word} {bound:g}", path, value)
        return value
    if tp is str:
        if not isinstance(value, str):
            _fail("expected a string", path, value)
        spec = meta.get("choices")
        if spec is not None and value not in _choices(spec):
            _fail(f"unknown option; choose one of {list(_choices(spec))}", path, value)
        return value
    if origin is tuple:
        if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
            _fail("expected a list", path, value)
        inner = typing.get_args(tp)[0] if typing.get_args(tp) else Any
        return tuple(_coerce(v, inner, meta, f"{path}[{i}]") for i, v in enumerate(value))
    if origin in (dict, Mapping) or tp in (dict, Mapping):
        if not isinstance(value, Mapping):
            _fail("expected a mapping", path, value)
        args = typing.get_args(tp)
        vt = args[1] if len(args) == 2 else Any
        allowed = _choices(meta.get("choices"))
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                _fail("expected string keys", path, k)
            if allowed and k not in allowed:
                _fail(f"unknown key; choose from {sorted(allowed)}", f"{path}.{k}", v)
            out[k] = _coerce(v, vt, meta, f"{path}.{k}")
        return types.MappingProxyType(out)
    if tp is Any:
        return value
    if isinstance(tp, type) and not isinstance(value, tp):
        _fail(f"expected {tp.__name__}", path, value)
    return value


@dataclasses.dataclass(frozen=True)
class Config:
    """Base of the configuration classes (module docstring). Subclasses may define
    ``_check(self)`` for rules across fields; it runs after the fields are coerced."""


    @classmethod
    def _types(cls) -> dict:
        if cls.__dict__.get("_resolved") is None:
            cls._resolved = typing.get_type_hints(cls)
        return cls._resolved

    def __post_init__(self):
        hints = self._types()
        for f in dataclasses.fields(self):
            value = _coerce(getattr(self, f.name), hints[f.name], f.metadata, f.name)
            object.__setattr__(self, f.name, value)
        self._check()

    def _check(self) -> None:
        """Cross-field rules (override)."""

    # -- dictionaries -----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping | None, path: str = ""):
        """Build from a mapping (YAML), rejecting unknown keys; errors name the dotted path."""
        data = {} if data is None else data
        if not isinstance(data, Mapping):
            _fail(f"expected a mapping of {cls.__name__} fields", path or None, data)
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = [k for k in data if k not in names]
        if unknown:
            _fail(f"unknown key; allowed keys: {sorted(names)}", _join(path, unknown[0]),
                  data[unknown[0]])
        try:
            return cls(**dict(data))
        except DefinitionError as exc:
            if path and exc.field is not None and not exc.field.startswith(path + "."):
                raise DefinitionError(_message(exc), exc.source, _join(path, exc.field),
                                      exc.value) from None
            raise

    def as_dict(self) -> dict:
        """Plain data (dicts, lists, numbers, strings) that :meth:`from_dict` reads back."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def replace(self, **changes):
        """A copy with ``changes`` (validated)."""
        return dataclasses.replace(self, **changes)

    # -- introspection ----------------------------------------------------------------------
    @classmethod
    def describe(cls, prefix: str = "") -> list[dict]:
        """Every leaf field: dotted path, type, unit, default, description."""
        rows = []
        hints = cls._types()
        for f in dataclasses.fields(cls):
            _, tp = _is_optional(hints[f.name])
            path = _join(prefix, f.name)
            if isinstance(tp, type) and issubclass(tp, Config):
                rows.append({"path": path, "type": tp.__name__, "unit": "", "default": "",
                             "doc": f.metadata.get("doc", ""), "config": tp})
                rows.extend(tp.describe(path))
                continue
            default = (f.default_factory() if f.default_factory is not _MISSING  # type: ignore[misc]
                       else f.default)
            rows.append({"path": path, "type": _type_name(hints[f.name]),
                         "unit": f.metadata.get("unit", ""), "default": _plain(default),
                         "doc": f.metadata.get("doc", ""),
                         "choices": _choices(f.metadata.get("choices"))})
        return rows


def _join(prefix, name):
    return f"{prefix}.{name}" if prefix else name


def _message(exc: DefinitionError) -> str:
    text = str(exc)
    return text.split(": ", 1)[1] if ": " in text and (exc.field or exc.source) else text


def _type_name(tp) -> str:
    if typing.get_origin(tp) is not None:
        return str(tp).replace("typing.", "").replace("collections.abc.", "")
    return getattr(tp, "__name__", None) or str(tp)


def _plain(value):
    if isinstance(value, Config):
        return value.as_dict()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    return value
