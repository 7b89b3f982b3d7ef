"""Load-case files: one YAML mapping per case, or a base case plus lists to sweep.

```yaml
name: xrotor-12.5                  # optional; sweeps append their values
turbine: xrotor                    # shipped name or definition folder (relative to this file)
variant: null
blade_model: cms                   # rigid | cms | beam
tower_model: cms                   # HAWT only: rigid | cms | beam
wind: {kind: uniform, speed_m_s: 12.5}      # uniform | shear (exponent) | step (time_s, to_m_s)
                                            # | file (CSV with time_s, speed_m_s); HAWT:
                                            # direction_deg (yaw misalignment, default 0)
rotor: {mode: imposed, speed_rpm: 7.926, ramp_s: 0.0}  # imposed | parked | free: torque law
                                   # Q = torque_nm + torque_k_nm_s2 * omega^2 [N m]
pitch_deg: 0.0                     # HAWT: fixed, or the path of a CSV with time_s, pitch_deg
duration_s: 60.0
time_step_s: 0.02
output_dt_s: 0.1
gravity: true
aero: {model: tabulated, table: loads.csv}   # none | tabulated (VAWT; table optional) | bem
                                             # (HAWT; inflow: oye | quasi-steady,
                                             # dynamic_stall: false | true (Oye)) | streamtube
procedure: simulate                # simulate | imposed-rotation-torque | rigid-vs-flexible
channels: all                      # or a list of channel names (time is always kept)
sweep:                             # optional: every combination becomes a case
  wind_speed_m_s: [10.0, 12.5]
  blade_model: [rigid, cms]
```

:func:`load_cases` validates everything before any simulation (unknown key, wrong type,
negative or zero duration, missing table or series file, unknown option) and raises
:class:`turbines.DefinitionError` naming the file, the field and the value.
"""
from __future__ import annotations

import copy
import itertools
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from turbines.errors import DefinitionError

BLADE_MODELS = ("rigid", "cms", "beam")
TOWER_MODELS = ("rigid", "cms", "beam")
WIND_KINDS = ("uniform", "shear", "step", "file")
ROTOR_MODES = ("imposed", "free", "parked")
AERO_MODELS = ("none", "tabulated", "bem", "streamtube")
PROCEDURES = ("simulate", "imposed-rotation-torque", "rigid-vs-flexible")
SWEEPS = {"wind_speed_m_s": ("wind", "speed_m_s"), "blade_model": ("blade_model",),
          "variant": ("variant",), "seed": ("seed",), "rotor_speed_rpm": ("rotor", "speed_rpm")}
_TOP = {"name", "turbine", "variant", "blade_model", "tower_model", "wind", "rotor",
        "pitch_deg", "duration_s", "time_step_s", "output_dt_s", "gravity", "aero",
        "procedure", "channels", "seed", "sweep"}


@dataclass(frozen=True)
class LoadCase:
    """A validated load case (SI units; see the module docstring for the fields). Paths are
    absolute. ``wind``, ``rotor`` and ``aero`` are plain mappings with their defaults filled
    in."""

    name: str
    turbine: str
    variant: str | None = None
    blade_model: str = "cms"
    tower_model: str = "cms"
    wind: dict = field(default_factory=lambda: {"kind": "uniform", "speed_m_s": 11.0})
    rotor: dict = field(default_factory=lambda: {"mode": "imposed"})
    pitch_deg: float | str = 0.0
    duration_s: float = 60.0
    time_step_s: float = 0.02
    output_dt_s: float = 0.1
    gravity: bool = True
    aero: dict = field(default_factory=lambda: {"model": "none"})
    procedure: str = "simulate"
    channels: tuple | str = "all"
    seed: int | None = None

    def to_dict(self) -> dict:
        d = asdict(self)
        d["channels"] = d["channels"] if isinstance(d["channels"], str) else list(d["channels"])
        return d


def _err(msg, source, fieldname, value=None):
    return DefinitionError(msg, source, fieldname, value)


def _num(v, where, source, positive=False, nonneg=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v or v in (float("inf"),
                                                                                float("-inf")):
        raise _err("expected a finite number", source, where, v)
    if positive and v <= 0:
        raise _err("must be > 0", source, where, v)
    if nonneg and v < 0:
        raise _err("must be >= 0", source, where, v)
    return float(v)


def _choice(v, options, where, source):
    if v not in options:
        raise _err(f"unknown option; choose one of {list(options)}", source, where, v)
    return v


def _keys(d, allowed, where, source):
    if not isinstance(d, Mapping):
        raise _err("expected a mapping", source, where, d)
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise _err(f"unknown key; allowed keys: {sorted(allowed)}", source,
                   f"{where}.{unknown[0]}" if where else unknown[0], d[unknown[0]])


def _file(v, where, source, folder: Path) -> str:
    if not isinstance(v, str) or not v:
        raise _err("expected a file path", source, where, v)
    p = Path(v) if Path(v).is_absolute() else folder / v
    if not p.is_file():
        raise _err("file not found", source, where, str(p))
    return str(p)


def case_from_dict(data: Mapping, source: str = "<dict>", folder: Path | None = None) -> LoadCase:
    """Validate one (already swept) case mapping."""
    folder = Path(folder or ".")
    _keys(data, _TOP - {"sweep"}, "", source)
    if "turbine" not in data:
        raise _err("missing required key", source, "turbine")
    from turbines.definition.store import resolve
    turbine = data["turbine"]
    if not isinstance(turbine, str):
        raise _err("expected a turbine name or path", source, "turbine", turbine)
    try:
        path = resolve(turbine)
    except DefinitionError:
        path = resolve(folder / turbine)
    kind = (yaml.safe_load(path.read_text()) or {}).get("kind", "hawt")
    out: dict[str, Any] = {"turbine": str(path.parent), "name": str(data.get("name", "case"))}
    if data.get("variant") is not None and not isinstance(data["variant"], str):
        raise _err("expected a string", source, "variant", data["variant"])
    out["variant"] = data.get("variant")
    out["blade_model"] = _choice(data.get("blade_model", "cms"), BLADE_MODELS, "blade_model",
                                 source)
    out["tower_model"] = _choice(data.get("tower_model", "cms"), TOWER_MODELS, "tower_model",
                                 source)
    # wind
    w = dict(data.get("wind", {"kind": "uniform", "speed_m_s": 11.0}))
    _keys(w, {"kind", "speed_m_s", "exponent", "time_s", "to_m_s", "file", "direction_deg"},
          "wind", source)
    w["kind"] = _choice(w.get("kind", "uniform"), WIND_KINDS, "wind.kind", source)
    if w["kind"] == "file":
        w["file"] = _file(w.get("file"), "wind.file", source, folder)
    else:
        w["speed_m_s"] = _num(w.get("speed_m_s"), "wind.speed_m_s", source, positive=True)
    if w["kind"] == "shear":
        w["exponent"] = _num(w.get("exponent"), "wind.exponent", source, nonneg=True)
    if w["kind"] == "step":
        w["time_s"] = _num(w.get("time_s"), "wind.time_s", source, nonneg=True)
        w["to_m_s"] = _num(w.get("to_m_s"), "wind.to_m_s", source, positive=True)
    w["direction_deg"] = _num(w.get("direction_deg", 0.0), "wind.direction_deg", source)
    if abs(w["direction_deg"]) >= 90.0 or (kind == "vawt" and w["direction_deg"] != 0.0):
        raise _err("a yaw misalignment within +-90 deg, HAWT only", source, "wind.direction_deg",
                   w["direction_deg"])
    out["wind"] = w
    # rotor
    r = dict(data.get("rotor", {"mode": "imposed"}))
    _keys(r, {"mode", "speed_rpm", "omega_rad_s", "ramp_s", "torque_nm", "torque_k_nm_s2"},
          "rotor", source)
    r["mode"] = _choice(r.get("mode", "imposed"), ROTOR_MODES, "rotor.mode", source)
    if "speed_rpm" in r and "omega_rad_s" in r:
        raise _err("give speed_rpm or omega_rad_s, not both", source, "rotor.omega_rad_s",
                   r["omega_rad_s"])
    if "omega_rad_s" in r:
        r["speed_rpm"] = _num(r.pop("omega_rad_s"), "rotor.omega_rad_s", source,
                              nonneg=True) * 30 / 3.141592653589793
    if "speed_rpm" in r:
        r["speed_rpm"] = _num(r["speed_rpm"], "rotor.speed_rpm", source, nonneg=True)
    r["ramp_s"] = _num(r.get("ramp_s", 0.0), "rotor.ramp_s", source, nonneg=True)
    r["torque_nm"] = _num(r.get("torque_nm", 0.0), "rotor.torque_nm", source)
    r["torque_k_nm_s2"] = _num(r.get("torque_k_nm_s2", 0.0), "rotor.torque_k_nm_s2", source,
                               nonneg=True)
    out["rotor"] = r
    # pitch
    p = data.get("pitch_deg", 0.0)
    out["pitch_deg"] = _file(p, "pitch_deg", source, folder) if isinstance(p, str) else \
        _num(p, "pitch_deg", source)
    for key, default in (("duration_s", 60.0), ("time_step_s", 0.02), ("output_dt_s", 0.1)):
        out[key] = _num(data.get(key, default), key, source, positive=True)
    if out["time_step_s"] > out["duration_s"]:
        raise _err("longer than duration_s", source, "time_step_s", out["time_step_s"])
    g = data.get("gravity", True)
    if not isinstance(g, bool):
        raise _err("expected true or false", source, "gravity", g)
    out["gravity"] = g
    # aero
    a = data.get("aero", {"model": "none"})
    a = {"model": a} if isinstance(a, str) else dict(a)
    _keys(a, {"model", "table", "table_convention", "inflow", "frame", "dynamic_stall"},
          "aero", source)
    a["model"] = _choice(a.get("model", "none"), AERO_MODELS, "aero.model", source)
    allowed = {"hawt": ("none", "bem"), "vawt": ("none", "tabulated", "streamtube")}[kind]
    if a["model"] not in allowed:
        raise _err(f"not available for a {kind.upper()}; choose one of {list(allowed)}", source,
                   "aero.model", a["model"])
    if "table" in a:
        if a["model"] != "tabulated":
            raise _err("a table needs aero.model: tabulated", source, "aero.table", a["table"])
        a["table"] = _file(a["table"], "aero.table", source, folder)
    a["table_convention"] = _choice(a.get("table_convention", "flexrotor"), ("flexrotor", "d26"),
                                    "aero.table_convention", source)
    a["frame"] = _choice(a.get("frame", "deformed"), ("deformed", "undeformed"), "aero.frame",
                         source)
    a["inflow"] = _choice(a.get("inflow", "oye"), ("oye", "quasi-steady"), "aero.inflow", source)
    ds = a.get("dynamic_stall", False)
    if not isinstance(ds, bool):
        raise _err("expected true or false", source, "aero.dynamic_stall", ds)
    if ds and a["model"] != "bem":
        raise _err("dynamic stall is part of the BEM coupling (aero.model: bem)", source,
                   "aero.dynamic_stall", ds)
    a["dynamic_stall"] = ds
    out["aero"] = a
    out["procedure"] = _choice(data.get("procedure", "simulate"), PROCEDURES, "procedure", source)
    if out["procedure"] != "simulate":
        if kind != "vawt":
            raise _err("the torque procedures are for VAWT rotors", source, "procedure",
                       out["procedure"])
        if a["model"] == "none":
            raise _err("the torque procedures need aerodynamic loads", source, "aero.model",
                       a["model"])
    ch = data.get("channels", "all")
    if ch != "all":
        if not isinstance(ch, (list, tuple)) or not all(isinstance(c, str) for c in ch):
            raise _err("expected 'all' or a list of channel names", source, "channels", ch)
        ch = tuple(ch)
    out["channels"] = ch
    if data.get("seed") is not None:
        if not isinstance(data["seed"], int) or isinstance(data["seed"], bool):
            raise _err("expected an integer", source, "seed", data["seed"])
    out["seed"] = data.get("seed")
    if kind == "vawt" and out["blade_model"] == "beam" and out["time_step_s"] > 0.02:
        raise _err("beam blades need time_step_s <= 0.02 s", source, "time_step_s",
                   out["time_step_s"])
    return LoadCase(**out)


def expand(data: Mapping, source: str) -> list[dict]:
    """A base mapping with an optional ``sweep`` of lists -> one mapping per combination,
    named ``<name>_<key>-<value>...``."""
    base = {k: v for k, v in data.items() if k != "sweep"}
    sweep = data.get("sweep") or {}
    _keys(sweep, set(SWEEPS), "sweep", source)
    for k, v in sweep.items():
        if not isinstance(v, list) or not v:
            raise _err("expected a non-empty list", source, f"sweep.{k}", v)
    keys = list(sweep)
    out = []
    for combo in itertools.product(*(sweep[k] for k in keys)) if keys else [()]:
        d = copy.deepcopy(base)
        tags = []
        for k, v in zip(keys, combo):
            path = SWEEPS[k]
            target = d
            for p in path[:-1]:
                target = target.setdefault(p, {})
                if not isinstance(target, dict):
                    raise _err("expected a mapping", source, p, target)
            target[path[-1]] = v
            if path == ("rotor", "speed_rpm"):
                target.pop("omega_rad_s", None)      # the swept speed replaces the base's
            tags.append(f"{k.split('_')[0]}-{v}")
        d["name"] = "_".join([str(base.get("name", "case"))] + tags)
        out.append(d)
    return out


def load_cases(path) -> list[LoadCase]:
    """Read and validate a case file (one case, or a base case with a sweep)."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise DefinitionError("case file not found", source)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DefinitionError(f"invalid YAML: {exc}", source) from None
    _keys(data, _TOP, "", source)
    cases = [case_from_dict(d, source, path.parent) for d in expand(data, source)]
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise DefinitionError("case names must be unique after the sweep", source, "name", names)
    return cases
