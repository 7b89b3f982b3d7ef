"""Batches of load cases on a local process pool or an existing Dask distributed cluster.

Each case runs in its own process (Exudyn systems are not shared) and writes into
``<out>/<case name>/`` (:func:`loads.runner.run_case`). A case that raises is recorded with its
error and does not stop the others; a case whose ``summary.json`` says ``completed`` is skipped
when the batch runs again. The batch table (one row per case: status, wall time, the mean of
the main channels and the procedure results) is written as ``batch.csv`` and
``batch.parquet``.
"""
from __future__ import annotations

import importlib.util
import io
import json
import re
import traceback
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd

from turbines.errors import DefinitionError

from .config import RunConfig
from .results import atomic_write_bytes
from .runner import SUMMARY_FILE, run_case

#: the channels whose means the batch table holds (aerodynamic and drive torque kept apart)
MAIN_CHANNELS = ("rotorPower", "aeroTorque", "driveTorque", "aeroPower", "rotorThrust",
                 "rotorSpeed", "generatorPower")


def _run_one(case_dict: dict, out_dir: str) -> dict:
    """Worker: run one case, never raise (errors are returned as the case's summary)."""
    case = RunConfig.from_dict(case_dict)
    folder = Path(out_dir) / case.name
    try:
        return run_case(case, folder, progress=False)
    except BaseException as exc:
        summary = {"case": case_dict, "status": f"failed: {type(exc).__name__}: {exc}",
                   "traceback": traceback.format_exc()}
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(folder / SUMMARY_FILE, json.dumps(summary, indent=2).encode())
        return summary


def finished(out_dir, name: str) -> dict | None:
    """The summary of a case that completed in an earlier run of the batch, else None."""
    path = Path(out_dir) / name / SUMMARY_FILE
    if not path.is_file():
        return None
    try:
        s = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return s if s.get("status") == "completed" else None


#: a Dask scheduler address: [protocol://]host:port
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ucx|ws|wss)://)?[A-Za-z0-9_.\-\[\]:]*[A-Za-z0-9_.\-\]]:\d+$")


def check_scheduler(address: str, option: str = "--scheduler") -> None:
    """The address has the form [tcp://]host:port and the Dask extra is installed; raises
    DefinitionError naming ``option``."""
    if not _ADDRESS.match(address):
        raise DefinitionError("expected a Dask scheduler address [tcp://]HOST:PORT", None,
                              option, address)
    if importlib.util.find_spec("distributed") is None:
        raise DefinitionError("needs Dask distributed: pip install 'flexrotor[dask]'", None,
                              option, address)


def run_batch(cases: list[RunConfig], out_dir, workers: int | None = None,
              scheduler: str | None = None, progress=None,
              connect_timeout_s: float = 10.0) -> pd.DataFrame:
    """Run ``cases`` (skipping completed ones) locally on ``workers`` processes, or on the Dask
    scheduler at ``scheduler`` (e.g. ``tcp://10.0.0.5:8786``; a scheduler that does not
    answer within ``connect_timeout_s`` [s] is a DefinitionError naming it). Returns the batch
    table."""
    if scheduler:
        check_scheduler(scheduler)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda msg: None)
    summaries, todo = {}, []
    for c in cases:
        done = finished(out, c.name)
        if done is not None:
            summaries[c.name] = {**done, "skipped": True}
            say(f"{c.name}: already completed, skipped")
        else:
            todo.append(c)
    if todo:
        args = [(c.as_dict(), str(out)) for c in todo]
        if scheduler:
            from distributed import Client  # the optional dask extra (checked above)
            try:
                client = Client(scheduler, timeout=f"{connect_timeout_s}s")
            except (OSError, TimeoutError) as exc:
                raise DefinitionError(f"no Dask scheduler answered within "
                                      f"{connect_timeout_s:g} s ({type(exc).__name__})", None,
                                      "--scheduler", scheduler) from None
            with client:
                futures = [client.submit(_run_one, *a, pure=False, key=f"flexrotor-{c.name}")
                           for a, c in zip(args, todo)]
                for c, f in zip(todo, futures):
                    summaries[c.name] = f.result()
                    say(f"{c.name}: {summaries[c.name]['status']}")
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_run_one, *a) for a in args]
                for c, f in zip(todo, futures):
                    summaries[c.name] = f.result()
                    say(f"{c.name}: {summaries[c.name]['status']}")
    table = batch_table([summaries[c.name] for c in cases])
    write_table(table, out)
    return table


def batch_table(summaries: list[dict]) -> pd.DataFrame:
    """One row per case: name, status, skipped, wall time, simulated time, the mean of the main
    channels present, and the torque-procedure results."""
    rows = []
    for s in summaries:
        case = s.get("case", {})
        turbine = case.get("turbine") or {}
        row = {"case": case.get("name"), "turbine": Path(str(turbine.get("name", ""))).name,
               "variant": turbine.get("variant"),
               "blade_model": ((case.get("structure") or {}).get("blade") or {}).get("model"),
               "wind_m_s": (case.get("wind") or {}).get("speed_m_s"),
               "procedure": (case.get("procedure") or {}).get("kind"),
               "status": s.get("status"),
               "skipped": bool(s.get("skipped", False)), "wall_time_s": s.get("wall_time_s"),
               "simulated_s": s.get("simulated_s")}
        for ch in MAIN_CHANNELS:
            st = (s.get("channels") or {}).get(ch)
            if st:
                row[f"{ch}_mean"] = st["mean"]
        for r in (s.get("procedure") or {}).get("results", []):
            tag = r.get("blade_model")
            row[f"mean_torque_Nm_{tag}"] = r.get("mean_torque_Nm")
            row[f"power_W_{tag}"] = r.get("power_W")
            row[f"mean_speed_rad_s_{tag}"] = r.get("mean_speed_rad_s")
        rows.append(row)
    return pd.DataFrame(rows)


def write_table(table: pd.DataFrame, out: Path) -> None:
    atomic_write_bytes(out / "batch.csv", table.to_csv(index=False).encode())
    buf = io.BytesIO()
    table.astype({c: "string" for c in ("case", "turbine", "variant", "blade_model",
                                         "procedure", "status") if c in table}).to_parquet(buf)
    atomic_write_bytes(out / "batch.parquet", buf.getvalue())
