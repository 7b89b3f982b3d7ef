"""Reading OpenFAST input files by label, not by line position.

OpenFAST files are lines ``VALUE  Label  - description`` between section rulers, with tables
after a count (``NBlInpSt``, ``NumBlNds``, ``NumAlf``, ...). The positional readers of
openfast-io (4.0 to 5.0) fail on decks one format version apart (the NREL 5 MW regression deck
has a v8.16 main file with later ElastoDyn and AeroDyn files); reading by label takes any
version that has the labels needed, and names the file and label that is missing.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DefinitionError

# VALUE LABEL ... (ElastoDyn, AeroDyn, ...) or VALUE ! LABEL ... (ROSCO's DISCON.IN)
_VALUE = re.compile(r'^\s*("[^"]*"|\S+)\s+(?:!\s*)?([A-Za-z_][\w()\-,.]*)')


def _number(token: str):
    try:
        return float(token)
    except ValueError:
        return None


@dataclass
class FastFile:
    """The labelled values and the raw lines of one OpenFAST input file."""

    path: Path
    lines: list[str]
    values: dict[str, str] = field(default_factory=dict)
    where: dict[str, int] = field(default_factory=dict)
    lists: dict[str, list[str]] = field(default_factory=dict)

    def raw(self, label: str) -> str:
        if label not in self.values:
            raise DefinitionError("label not found in the OpenFAST file", str(self.path), label)
        return self.values[label]

    def has(self, label: str) -> bool:
        return label in self.values

    def number(self, label: str, default=None) -> float:
        if default is not None and label not in self.values:
            return default
        text = self.raw(label)
        v = _number(text)
        if v is None or not np.isfinite(v):
            raise DefinitionError("expected a finite number", str(self.path), label, text)
        return v

    def flag(self, label: str) -> bool:
        text = self.raw(label).strip('"').lower()
        if text not in ("true", "false", "t", "f"):
            raise DefinitionError("expected True or False", str(self.path), label, text)
        return text.startswith("t")

    def string(self, label: str) -> str:
        return self.raw(label).strip('"')

    def file(self, label: str) -> Path | None:
        """A referenced file, relative to this file's folder (None for "NA"/"unused")."""
        name = self.string(label)
        if name.lower() in ("na", "unused", "none", "nan", ""):
            return None
        return (self.path.parent / name).resolve()

    def table(self, count_label: str, columns: int) -> np.ndarray:
        """The numeric table of ``count_label`` rows that follows the count's line (header
        and comment lines skipped): array (rows, columns)."""
        n = int(self.number(count_label))
        start = self.where[count_label] + 1
        rows = []
        for line in self.lines[start:]:
            if len(rows) == n:
                break
            tokens = line.replace(",", " ").split()
            nums = [_number(t) for t in tokens[:columns]]
            if len(tokens) >= columns and all(v is not None for v in nums):
                rows.append(nums)
            elif rows:
                break
        if len(rows) != n:
            raise DefinitionError(f"expected {n} table rows of {columns} numbers after the "
                                  "count", str(self.path), count_label, len(rows))
        return np.array(rows, float)


def read_fast_file(path) -> FastFile:
    """Parse one OpenFAST input file (any module): labelled values, and the quoted continuation
    lines of list inputs (``AFNames``, ``OutList``) under their label."""
    path = Path(path)
    if not path.is_file():
        raise DefinitionError("OpenFAST input file not found", str(path))
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as exc:
        raise DefinitionError(f"cannot read: {exc}", str(path)) from None
    out = FastFile(path, lines)
    last = None
    for i, line in enumerate(lines):
        s = line.strip()
        if not s or s[0] in "!#" or s.startswith(("--", "==")):   # comments and rulers
            continue
        if s.startswith('"') and last is not None and _VALUE.match(s) is None:
            out.lists.setdefault(last, [out.values[last].strip('"')]).append(s.split('"')[1])
            continue
        m = _VALUE.match(s)
        if m is None:
            continue
        value, label = m.group(1), m.group(2)
        if label in out.values or label.lower() in ("-",):
            continue
        out.values[label], out.where[label] = value, i
        last = label
    return out


def read_beamdyn_blade(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """BeamDyn blade file: (eta (n,), stiffness (n, 6, 6), mass (n, 6, 6)) per station."""
    f = read_fast_file(path)
    n = int(f.number("station_total"))
    start = next((i for i, l in enumerate(f.lines) if "DISTRIBUTED PROPERTIES" in l.upper()),
                 None)
    if start is None:
        raise DefinitionError("no DISTRIBUTED PROPERTIES section", str(f.path))
    nums = []
    for line in f.lines[start + 1:]:
        vals = [_number(t) for t in line.split()]
        if vals and all(v is not None for v in vals):
            nums.extend(vals)
    if len(nums) < 73 * n:
        raise DefinitionError(f"expected {n} stations of 1 + 36 + 36 numbers", str(f.path),
                              "station_total", n)
    a = np.array(nums[:73 * n]).reshape(n, 73)
    return a[:, 0], a[:, 1:37].reshape(n, 6, 6), a[:, 37:].reshape(n, 6, 6)


def read_airfoil(path) -> dict:
    """AirfoilInfo file (first table): name, alpha [deg], cl, cd, cm, Reynolds number [-],
    and the relative thickness where the file gives one (``RelThickness``)."""
    f = read_fast_file(path)
    cm_col = int(f.number("InCol_Cm", 4.0)) if f.has("InCol_Cm") else None
    n_cols = 4 if cm_col is None or cm_col > 0 else 3
    t = f.table("NumAlf", n_cols)
    return {"name": f.path.stem, "alpha_deg": t[:, 0], "cl": t[:, 1], "cd": t[:, 2],
            "cm": t[:, 3] if n_cols == 4 else np.zeros(len(t)),
            "reynolds": f.number("Re", 0.0) * 1e6,
            "rel_thickness": f.number("RelThickness") if f.has("RelThickness") else None}
