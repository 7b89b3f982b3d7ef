"""Polar sets on disk: an ``index.csv`` naming one CSV per polar (schema in :mod:`.schema`)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..errors import DefinitionError
from . import schema
from .tables import read_table, write_table
from .turbine import Polar


def load_polar_set(index_path: Path) -> tuple[Polar, ...]:
    """Read a polar index CSV and every polar it lists; check each spans -180..180 deg."""
    index_path = Path(index_path)
    index = read_table(index_path, schema.POLAR_INDEX)
    polars = []
    for _, row in index.iterrows():
        path = index_path.parent / row["file"]
        table = read_table(path, schema.POLAR)
        alpha = table["alpha_deg"].to_numpy()
        if alpha[0] > -180 + 1e-6 or alpha[-1] < 180 - 1e-6:
            raise DefinitionError("polar must span -180..180 deg of angle of attack", str(path),
                                  "alpha_deg", f"{alpha[0]}..{alpha[-1]}")
        polars.append(Polar(name=row["name"], rel_thickness_pct=float(row["rel_thickness_pct"]),
                            reynolds=float(row["reynolds"]), table=table))
    names = [p.name for p in polars]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise DefinitionError("polar names must be unique", str(index_path), "name", sorted(dup)[0])
    return tuple(polars)


def save_polar_set(polars, folder: Path) -> None:
    """Write polars as one CSV each plus ``index.csv``."""
    rows = []
    for p in polars:
        write_table(p.table, folder / f"{p.name}.csv", schema.POLAR)
        rows.append({"name": p.name, "file": f"{p.name}.csv",
                     "rel_thickness_pct": p.rel_thickness_pct, "reynolds": p.reynolds})
    write_table(pd.DataFrame(rows), folder / "index.csv", schema.POLAR_INDEX)
