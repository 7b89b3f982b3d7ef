"""Validated CSV distribution tables (blade, tower, polars).

A table is described by a :class:`TableSpec`: its columns, their units, which are required, which
must be positive or non-negative, and which column is the station coordinate that must increase.
:func:`read_table` checks a CSV file against a spec and returns a :class:`pandas.DataFrame` with the
columns in spec order; every problem is reported as a :class:`DefinitionError` naming the file, the
column and the row.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import DefinitionError


@dataclass(frozen=True)
class Column:
    """One column of a table.

    ``check`` is one of ``"any"``, ``"positive"`` (> 0), ``"nonneg"`` (>= 0) or ``"fraction"``
    (0..1). ``kind`` is ``"float"`` or ``"str"``.
    """

    name: str
    unit: str
    description: str
    required: bool = True
    check: str = "any"
    kind: str = "float"
    default: float | str | None = None


@dataclass(frozen=True)
class TableSpec:
    """Columns of a table and its station column.

    ``station`` must be strictly increasing, or non-decreasing when ``allow_repeat`` is set (towers
    repeat a height to describe a step in section properties).
    """

    name: str
    columns: tuple[Column, ...]
    station: str | None = None
    allow_repeat: bool = False
    min_rows: int = 2
    extra_ok: bool = False
    _by_name: dict = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        object.__setattr__(self, "_by_name", {c.name: c for c in self.columns})

    def column(self, name: str) -> Column:
        return self._by_name[name]

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.columns]


def validate_frame(df: pd.DataFrame, spec: TableSpec, source: str) -> pd.DataFrame:
    """Check a frame against ``spec``; return a copy with spec column order and dtypes."""
    unknown = [c for c in df.columns if c not in spec._by_name]
    if unknown and not spec.extra_ok:
        raise DefinitionError(f"unknown column(s) {unknown} in {spec.name} table; expected "
                              f"{spec.names}", source, unknown[0])
    out = {}
    nrows = len(df)
    if nrows < spec.min_rows:
        raise DefinitionError(f"{spec.name} table needs at least {spec.min_rows} rows, has {nrows}",
                              source)
    for col in spec.columns:
        if col.name not in df.columns:
            if col.required:
                raise DefinitionError(f"missing required column in {spec.name} table "
                                      f"({col.unit}: {col.description})", source, col.name)
            if col.default is None:
                continue
            out[col.name] = np.full(nrows, col.default,
                                    dtype=object if col.kind == "str" else float)
            continue
        values = df[col.name]
        if col.kind == "str":
            if values.isna().any():
                row = int(np.flatnonzero(values.isna().to_numpy())[0])
                raise DefinitionError("empty entry", source, f"{col.name}[row {row + 1}]", "")
            out[col.name] = values.astype(str).to_numpy()
            continue
        numeric = pd.to_numeric(values, errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(numeric)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise DefinitionError(f"not a finite number ({col.unit})", source,
                                  f"{col.name}[row {row + 1}]", values.iloc[row])
        _check_sign(numeric, col, source)
        out[col.name] = numeric
    frame = pd.DataFrame(out)
    if spec.station is not None:
        s = frame[spec.station].to_numpy()
        step = np.diff(s)
        bad = step < 0 if spec.allow_repeat else step <= 0
        if bad.any():
            row = int(np.flatnonzero(bad)[0]) + 1
            rule = "non-decreasing" if spec.allow_repeat else "strictly increasing"
            raise DefinitionError(f"station column must be {rule} (previous row: {s[row - 1]!r})",
                                  source, f"{spec.station}[row {row + 1}]", float(s[row]))
    return frame


def _check_sign(values: np.ndarray, col: Column, source: str) -> None:
    rules = {
        "positive": (values <= 0, "must be > 0"),
        "nonneg": (values < 0, "must be >= 0"),
        "fraction": ((values < 0) | (values > 1), "must lie in 0..1"),
    }
    if col.check not in rules:
        return
    bad, text = rules[col.check]
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise DefinitionError(f"{text} ({col.unit})", source, f"{col.name}[row {row + 1}]",
                              float(values[row]))


def read_table(path: Path, spec: TableSpec) -> pd.DataFrame:
    """Read and validate one CSV table. Lines starting with ``#`` are comments."""
    path = Path(path)
    if not path.is_file():
        raise DefinitionError(f"{spec.name} table file not found", str(path))
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise DefinitionError(f"cannot parse {spec.name} CSV table: {exc}", str(path)) from None
    df.columns = [str(c).strip() for c in df.columns]
    return validate_frame(df, spec, str(path))


def write_table(df: pd.DataFrame, path: Path, spec: TableSpec, header: str = "") -> None:
    """Write a table as CSV with a unit comment block; floats keep full (round-trip) precision."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"# {line}" for line in header.splitlines()] if header else []
    for col in spec.columns:
        if col.name in df.columns:
            lines.append(f"# {col.name} [{col.unit}]: {col.description}")
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", newline="") as fh:
        fh.write("\n".join(lines) + ("\n" if lines else ""))
        df.to_csv(fh, index=False, lineterminator="\n")
    tmp.replace(path)
