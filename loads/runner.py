"""Running one load case: build the model from a :class:`LoadCase`, run it with progress,
write the channels (Parquet, units in the file's metadata) and a summary (JSON: mean, std,
min, max per channel, procedure results, status). Files are written atomically; a run that
diverges or is interrupted keeps what it computed and says why it stopped."""
from __future__ import annotations

import io
import json
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from turbines import load_turbine
from turbines.structure.bodies import BodyOptions

from .cases import LoadCase
from .results import atomic_write_bytes

CHANNELS_FILE, SUMMARY_FILE = "channels.parquet", "summary.json"


def _series(path, column):
    df = pd.read_csv(path, comment="#")
    for c in ("time_s", column):
        if c not in df.columns:
            from turbines.errors import DefinitionError
            raise DefinitionError("missing required column", path, c)
    return df["time_s"].to_numpy(float), df[column].to_numpy(float)


def _wind_speed_of(case: LoadCase):
    """Hub wind speed [m/s] as a function of time [s]."""
    w = case.wind
    if w["kind"] == "file":
        t, v = _series(w["file"], "speed_m_s")
        return lambda x: float(np.interp(x, t, v))
    if w["kind"] == "step":
        return lambda x: w["to_m_s"] if x >= w["time_s"] else w["speed_m_s"]
    return lambda x: w["speed_m_s"]


def _torque_law(r):
    """Generator / resistant torque [N m]: constant, or torque_nm + k omega^2."""
    q0, k = r["torque_nm"], r.get("torque_k_nm_s2", 0.0)
    return q0 if k == 0 else (lambda w: q0 + k * w * w)


def _progress_bar(label):
    state = {"next": 0.0}

    def show(t, end):
        frac = t / end if end > 0 else 1.0
        if frac >= state["next"]:
            print(f"\r{label}: {100 * min(frac, 1):5.1f} % (t = {t:.1f} s)", end="",
                  file=sys.stderr, flush=True)
            state["next"] += 0.05
        if frac >= 1 - 1e-9:
            print(file=sys.stderr)
    return show


def build_hawt(case: LoadCase, defn):
    from aero.bem import BEMOptions, RotorGeometry
    from aero.coupling import UnsteadyBEM
    from turbines.structure.hawt import RotorMode, TurbineModel, TurbineOptions
    from .hawt import AeroCoupling
    from .wind import WindField
    r = case.rotor
    speed = r.get("speed_rpm", defn.operation.rated_rotor_speed_rpm)
    pitch = case.pitch_deg
    if isinstance(pitch, str):
        t, p = _series(pitch, "pitch_deg")
        pitch = lambda x: float(np.interp(x, t, p))  # noqa: E731
    model = TurbineModel(defn, TurbineOptions(
        blade=BodyOptions(model=case.blade_model),
        tower=None if case.tower_model == "rigid" else BodyOptions(model=case.tower_model),
        gravity=case.gravity, pitch_deg=pitch,
        rotor=RotorMode(case.rotor["mode"], speed, ramp_s=r["ramp_s"],
                        generator_torque=_torque_law(r))))
    if case.aero["model"] == "none":
        return model, None, None
    w = case.wind
    series = _series(w["file"], "speed_m_s") if w["kind"] == "file" else None
    wind = WindField(series[1][0] if series else w["speed_m_s"], w.get("exponent", 0.0),
                     defn.layout.hub_height_m, w.get("time_s"), w.get("to_m_s"), series,
                     direction=np.radians(w["direction_deg"]))
    rotor = RotorGeometry.from_turbine(defn, arcs=model.load_stations.arc)
    inflow = "oye" if case.aero["inflow"] == "oye" else "quasi-steady"
    coupling = AeroCoupling(model, UnsteadyBEM(rotor, inflow, BEMOptions(),
                                               dynamic_stall=case.aero["dynamic_stall"]), wind)
    return model, coupling, coupling.channels


def build_vawt(case: LoadCase, defn):
    from turbines.structure.vawt import VawtModel, VawtOptions
    from .vawt import make_coupling
    r = case.rotor
    omega = r.get("speed_rpm", defn.rotor_speed_rpm) * np.pi / 30
    mode = r["mode"]
    model = VawtModel(defn, VawtOptions(
        blade=BodyOptions(model=case.blade_model), omega_rad_s=0.0 if mode == "parked" else omega,
        imposed=mode != "free", ramp_s=r["ramp_s"] if mode == "imposed" else 0.0,
        resistant_torque_nm=r["torque_nm"], resistant_torque_k=r.get("torque_k_nm_s2", 0.0),
        gravity=case.gravity))
    a = case.aero
    if a["model"] == "none":
        return model, None, None
    wind = _wind_speed_of(case)
    tables = None
    if a["model"] == "tabulated":
        tables = _tables(case, defn, model, omega)
    coupling = make_coupling(model, "tables" if a["model"] == "tabulated" else "streamtube",
                             wind, tables, a["frame"], case.time_step_s)
    return model, coupling, None


def _tables(case, defn, model, omega):
    from aero.tables import read_load_tables, streamtube_tables
    if "table" in case.aero:
        return read_load_tables(case.aero["table"], case.aero["table_convention"])
    w = case.wind
    if w["kind"] == "file":
        v = _series(w["file"], "speed_m_s")[1]
        winds = np.unique(np.round(np.linspace(v.min(), v.max(), 5), 6))
    elif w["kind"] == "step":
        winds = np.unique([w["speed_m_s"], w["to_m_s"]])
    else:
        winds = [w["speed_m_s"]]
    return streamtube_tables(defn, winds, omega, points={i.group: len(i.arc) for i in model.info})


def _select(df: pd.DataFrame, channels):
    if channels == "all":
        return df
    keep = list(dict.fromkeys([c for c in ("blade_model", "phase") if c in channels]
                              + ["time"] + [c for c in channels if c != "time"]))
    out = df[keep].copy()
    out.attrs = {"units": {k: v for k, v in df.attrs.get("units", {}).items() if k in keep},
                 "status": df.attrs.get("status")}
    return out


def write_channels(df: pd.DataFrame, path: Path, meta: dict | None = None) -> Path:
    """Parquet with ``units`` (JSON: channel -> unit) and ``status`` in the file metadata,
    written atomically. Read back with :func:`read_channels` (or plain ``pd.read_parquet``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    table = pa.Table.from_pandas(df.reset_index(drop=True), preserve_index=False)
    md = dict(table.schema.metadata or {})
    md[b"flexrotor.units"] = json.dumps(df.attrs.get("units", {})).encode()
    md[b"flexrotor.status"] = str(df.attrs.get("status", "")).encode()
    for k, v in (meta or {}).items():
        md[f"flexrotor.{k}".encode()] = json.dumps(v).encode()
    buf = io.BytesIO()
    pq.write_table(table.replace_schema_metadata(md), buf)
    atomic_write_bytes(Path(path), buf.getvalue())
    return Path(path)


def read_channels(path) -> pd.DataFrame:
    """Channels written by :func:`write_channels`, with ``attrs['units']`` and ``['status']``."""
    import pyarrow.parquet as pq
    table = pq.read_table(path)
    md = table.schema.metadata or {}
    df = table.to_pandas()
    df.attrs["units"] = json.loads(md.get(b"flexrotor.units", b"{}"))
    df.attrs["status"] = md.get(b"flexrotor.status", b"").decode()
    return df


def statistics(df: pd.DataFrame) -> dict:
    """Mean, std, min, max per numeric channel, with its unit."""
    units = df.attrs.get("units", {})
    out = {}
    for c in df.columns:
        if c == "time" or not pd.api.types.is_numeric_dtype(df[c]):
            continue
        v = df[c].to_numpy(float)
        out[c] = {"mean": float(np.nanmean(v)), "std": float(np.nanstd(v)),
                  "min": float(np.nanmin(v)), "max": float(np.nanmax(v)),
                  "unit": units.get(c, "")}
    return out


def run_case(case: LoadCase, out_dir, progress: bool = True) -> dict:
    """Run ``case`` and write ``channels.parquet`` and ``summary.json`` into ``out_dir``;
    returns the summary. Requested channels are checked against the model's before the run."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    defn = load_turbine(case.turbine, case.variant)
    summary = {"case": case.to_dict(), "status": "running"}
    procedure = {}
    if case.procedure == "simulate":
        build = build_vawt if defn.kind == "vawt" else build_hawt
        model, coupling, extra = build(case, defn)
        if case.channels != "all":
            known = set(model.channels(0.0))
            if extra is not None:          # aerodynamic channels exist once loads were computed
                coupling(model, 0.0)
                known |= set(extra(model))
            missing = [c for c in case.channels if c not in known]
            if missing:
                from turbines.errors import DefinitionError
                raise DefinitionError(f"unknown channel; the model has {len(known)} channels "
                                      f"(e.g. {sorted(known)[:6]})", case.name, "channels",
                                      missing[0])
        bar = _progress_bar(case.name) if progress else None
        df = model.run(case.duration_s, h=case.time_step_s, on_step=coupling,
                       output_dt=case.output_dt_s, progress=bar, extra_channels=extra)
        status = df.attrs["status"]
        from .hawt import stall_warnings
        warnings = stall_warnings(df, case.time_step_s)
        df = _select(df, case.channels)
    else:
        df, status, procedure = _run_procedure(case, progress)
        warnings = []
    write_channels(df, out / CHANNELS_FILE, {"case": case.name})
    summary.update({"status": status, "wall_time_s": time.perf_counter() - t0,
                    "simulated_s": float(df["time"].iloc[-1]) if len(df) else 0.0,
                    "warnings": warnings, "channels": statistics(df), "procedure": procedure})
    atomic_write_bytes(out / SUMMARY_FILE, json.dumps(summary, indent=2, default=str).encode())
    return summary


def _run_procedure(case: LoadCase, progress: bool):
    from .procedures import TorqueCase, compare_blade_models, imposed_rotation_torque
    r = case.rotor
    defn = load_turbine(case.turbine, case.variant)
    omega = r.get("speed_rpm", defn.rotor_speed_rpm) * np.pi / 30
    if case.wind["kind"] != "uniform":
        from turbines.errors import DefinitionError
        raise DefinitionError("the torque procedures run in steady uniform wind", case.name,
                              "wind.kind", case.wind["kind"])
    tables = None
    if case.aero["model"] == "tabulated" and "table" in case.aero:
        from aero.tables import read_load_tables
        tables = read_load_tables(case.aero["table"], case.aero["table_convention"])
    kw = dict(turbine=case.turbine, wind=case.wind["speed_m_s"], omega=omega,
              loads="tables" if case.aero["model"] == "tabulated" else "streamtube",
              tables=tables, frame=case.aero["frame"], gravity=case.gravity,
              output_dt=case.output_dt_s)
    say = (lambda m: print(m, file=sys.stderr, flush=True)) if progress else None
    if case.procedure == "imposed-rotation-torque":
        res = imposed_rotation_torque(TorqueCase(blade=case.blade_model, variant=case.variant,
                                                 **kw), say)
        results = {case.blade_model: res}
        table = None
    else:
        models = ("rigid", case.blade_model) if case.blade_model != "rigid" else ("rigid",)
        table, results = compare_blade_models(models, (case.variant,), say, **kw)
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
    if case.channels != "all":
        df = _select(df, ["blade_model", "phase"] + list(case.channels))
    return df, status, proc
