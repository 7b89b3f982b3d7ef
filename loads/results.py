"""Writing results: atomic files, units beside the data."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pandas as pd


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename, so a
    reader never sees a half-written file. The file gets the permissions of an ordinary new
    file (0666 less the user's umask), not the temporary file's private 0600."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_frame(df: pd.DataFrame, path: Path) -> Path:
    """CSV with a ``# units: {...}`` first line (from ``df.attrs['units']``), written atomically."""
    units = df.attrs.get("units", {})
    text = f"# units: {json.dumps(units)}\n" + df.to_csv(index=False)
    atomic_write_bytes(Path(path), text.encode())
    return Path(path)


def read_frame(path: Path) -> pd.DataFrame:
    """Read a CSV written by :func:`write_frame`, restoring ``attrs['units']``."""
    path = Path(path)
    with open(path) as fh:
        first = fh.readline()
    units = json.loads(first.split(":", 1)[1]) if first.startswith("# units:") else {}
    df = pd.read_csv(path, comment="#")
    df.attrs["units"] = units
    return df
