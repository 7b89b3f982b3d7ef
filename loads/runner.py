"""Running one load case: build the model from a :class:`~loads.config.RunConfig`, run it
with progress, write the channels (Parquet, units in the file's metadata) and a summary (JSON:
mean, std, min, max per channel, procedure results, status). Files are written atomically; a
run that diverges or is interrupted keeps what it computed and says why it stopped."""
from __future__ import annotations

import io
import itertools
import json
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from aero.tables import read_load_tables
from turbines import load_turbine
from turbines.errors import DefinitionError

from .build import build, check_table, torque_case
from .config import RunConfig, default_time_step
from .hawt import stall_warnings
from .post import statistics
from .procedures import compare_cases, imposed_rotation_torque
from .progress import Bar
from .progress import say as progress_say
from .results import atomic_write_bytes

CHANNELS_FILE, SUMMARY_FILE = "channels.parquet", "summary.json"


def package_version() -> str:
    """The installed distribution's version (``flexrotor --version``, result summaries)."""
    try:
        return version("flexrotor")
    except PackageNotFoundError:       # running from a source tree that is not installed
        return "0+unknown"


def _select(df: pd.DataFrame, channels):
    if not channels:
        return df
    keep = list(dict.fromkeys([c for c in ("blade_model", "phase") if c in channels]
                              + ["time"] + [c for c in channels if c != "time"]))
    out = df[keep].copy()
    out.attrs = {"units": {k: v for k, v in df.attrs.get("units", {}).items() if k in keep},
                 "status": df.attrs.get("status")}
    return out


def write_channels(df: pd.DataFrame, path: Path, meta: dict | None = None,
                   precision: str = "float32") -> Path:
    """Parquet (zstd) with ``units`` (JSON: channel -> unit) and ``status`` in the file
    metadata, written atomically. ``precision`` 'float32' stores the float channels in single
    precision (about 7 significant digits, half the size) except ``time``, kept in float64 so
    that output times stay exact; 'float64' stores them as computed. Read back with
    :func:`read_channels` (or plain ``pd.read_parquet``)."""
    if precision not in ("float32", "float64"):
        raise ValueError(f"precision must be 'float32' or 'float64' (got {precision!r})")
    attrs = dict(df.attrs)
    df = df.reset_index(drop=True)
    if precision == "float32":
        single = [c for c in df.columns if c != "time" and df[c].dtype == "float64"]
        df = df.astype(dict.fromkeys(single, "float32"))
    table = pa.Table.from_pandas(df, preserve_index=False)
    md = dict(table.schema.metadata or {})
    md[b"flexrotor.units"] = json.dumps(attrs.get("units", {})).encode()
    md[b"flexrotor.status"] = str(attrs.get("status", "")).encode()
    for k, v in (meta or {}).items():
        md[f"flexrotor.{k}".encode()] = json.dumps(v).encode()
    buf = io.BytesIO()
    pq.write_table(table.replace_schema_metadata(md), buf, compression="zstd")
    atomic_write_bytes(Path(path), buf.getvalue())
    return Path(path)


def read_channels(path) -> pd.DataFrame:
    """Channels written by :func:`write_channels`, with ``attrs['units']`` and ``['status']``."""
    table = pq.read_table(path)
    md = table.schema.metadata or {}
    df = table.to_pandas()
    df.attrs["units"] = json.loads(md.get(b"flexrotor.units", b"{}"))
    df.attrs["status"] = md.get(b"flexrotor.status", b"").decode()
    return df


def stats_window(case: RunConfig, df: pd.DataFrame, rotor_rpm: float) -> tuple:
    """The statistics window of a simulated case: (start, end [s], note). By default it starts
    after the speed ramp and ``outputs.settle_s`` (two revolutions) and spans the whole
    revolutions that fit before the end, counted back from the end (a partial revolution
    biases the mean of a periodic signal); ``outputs.stats_from_s`` sets the start. Without a
    whole revolution after the transient the whole run is used and the note says so."""
    end = float(df["time"].iloc[-1]) if len(df) else 0.0
    o = case.outputs
    if o.stats_from_s is not None:
        return min(o.stats_from_s, end), end, "from outputs.stats_from_s"
    omega = case.drive.omega(rotor_rpm)
    T = 2 * np.pi / omega if omega > 0 else None
    ramp = case.drive.ramp_s if case.drive.mode == "imposed" else 0.0
    settle = o.settle_s if o.settle_s is not None else (2 * T if T else 0.0)
    start = ramp + settle
    if T is None:
        return (start, end, "after the settling time") if start < end else \
            (0.0, end, "the whole run (shorter than the settling time)")
    n = int(np.floor((end - start) / T + 1e-9))
    if n < 1:
        return 0.0, end, ("the whole run: no whole revolution after the ramp and settling "
                          f"({start:g} s); set outputs.stats_from_s or run longer")
    return end - n * T, end, f"{n} whole revolutions after the ramp and settling"


#: revolution means of the power that differ by more than this (relative) make a response
#: count as not periodic
PERIODIC_TOL = 0.01


def periodicity_warning(df: pd.DataFrame, window, omega: float) -> list[str]:
    """A warning when the revolution means of the power within ``window`` differ by more than
    :data:`PERIODIC_TOL` of their mean: the window's mean is then not a steady value."""
    ch = next((c for c in ("rotorPower", "aeroPower") if c in df), None)
    if ch is None or omega <= 0:
        return []
    T = 2 * np.pi / omega
    t = df["time"].to_numpy(float)
    edges = np.arange(window[0], window[1] + 1e-9, T)
    means = [df.loc[(t >= a - 1e-9) & (t < b - 1e-9), ch].mean()
             for a, b in itertools.pairwise(edges)]
    if len(means) < 2:
        return []
    ref = abs(np.mean(means))
    spread = (max(means) - min(means)) / ref if ref > 0 else 0.0
    if spread > PERIODIC_TOL:
        return [f"the response is not periodic: {ch} revolution means vary by "
                f"{100 * spread:.1f} % over the statistics window; its mean is not a steady "
                "value (run longer, or use the imposed-rotation-torque procedure)"]
    return []


def run_case(case: RunConfig, out_dir, progress: bool = True) -> dict:
    """Run ``case`` and write ``channels.parquet`` and ``summary.json`` into ``out_dir``;
    returns the summary. Requested channels are checked against the model's before the run."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    defn = load_turbine(case.turbine.name, case.turbine.variant)
    summary = {"case": case.as_dict(), "status": "running", "version": package_version()}
    procedure = {}
    if case.procedure.kind == "simulate":
        model, coupling = build(case, defn)
        extra = getattr(coupling, "channels", None)
        if case.outputs.channels:
            known = set(model.channels(0.0))
            if extra is not None:          # aerodynamic channels exist once loads were computed
                coupling(model, 0.0)
                known |= set(extra(model))
            missing = [c for c in case.outputs.channels if c not in known]
            if missing:
                raise DefinitionError(f"unknown channel; the model has {len(known)} channels "
                                      f"(e.g. {sorted(known)[:6]})", case.name,
                                      "outputs.channels", missing[0])
        h = case.time_step_s or default_time_step(case, defn.kind, defn)
        with Bar(case.name, "s", quiet=not progress) as bar:
            df = model.run(case.duration_s, h=h, on_step=coupling,
                           output_dt=case.outputs.dt_s, progress=bar, extra_channels=extra)
        status = df.attrs["status"]
        warnings = stall_warnings(df, h)
        rpm = defn.rotor_speed_rpm if defn.kind == "vawt" else \
            defn.operation.rated_rotor_speed_rpm
        t0, t1, note = stats_window(case, df, rpm)
        if note.startswith("the whole run"):
            warnings.append(f"statistics over {note}")
        elif case.drive.mode == "imposed":
            warnings += periodicity_warning(df, (t0, t1), case.drive.omega(rpm))
        window = {"start_s": t0, "end_s": t1, "note": note}
        df = _select(df, case.outputs.channels)
    else:
        df, status, procedure = _run_procedure(case, progress)
        warnings = []
        window = None
    write_channels(df, out / CHANNELS_FILE, {"case": case.name}, case.outputs.precision)
    summary.update({"status": status, "wall_time_s": time.perf_counter() - started,
                    "simulated_s": float(df["time"].iloc[-1]) if len(df) else 0.0,
                    "warnings": warnings, "statistics_window": window,
                    "channels": statistics(df, (window["start_s"], window["end_s"])
                                           if window else None),
                    "procedure": procedure})
    atomic_write_bytes(out / SUMMARY_FILE, json.dumps(summary, indent=2, default=str).encode())
    return summary


def _run_procedure(case: RunConfig, progress: bool):
    tables = None
    if case.aero.model == "tabulated" and case.aero.table is not None:
        tables = read_load_tables(case.aero.table, case.aero.table_convention)
        defn = load_turbine(case.turbine.name, case.turbine.variant)
        check_table(tables, case.wind.speed_m_s, case.drive.speed(defn.rotor_speed_rpm),
                    case.aero.table)
    say = progress_say(quiet=not progress)
    blade = case.structure.blade.model
    if case.procedure.kind == "imposed-rotation-torque":
        res = imposed_rotation_torque(torque_case(case, tables=tables), say)
        results = {blade: res}
        table = None
    else:
        models = tuple(dict.fromkeys((*case.procedure.compare_models, blade)))
        table, results = compare_cases([torque_case(case, m, tables) for m in models], say)
    frames = []
    for label, res in results.items():
        for phase, d in (("imposed", res.imposed), ("free", res.free)):
            d = d.copy()
            d.insert(0, "blade_model", label)
            d.insert(1, "phase", phase)
            frames.append(d)
    df = pd.concat(frames, ignore_index=True)
    df.attrs["units"] = next(iter(results.values())).imposed.attrs.get("units", {})
    status = "completed" if all(r.status == "completed" for r in results.values()) else \
        "; ".join(f"{k}: {r.status}" for k, r in results.items() if r.status != "completed")
    df.attrs["status"] = status
    proc = {"results": [r.summary() for r in results.values()]}
    if table is not None:
        proc["comparison"] = table.to_dict("records")
    if case.outputs.channels:
        df = _select(df, ["blade_model", "phase", *case.outputs.channels])
    return df, status, proc
