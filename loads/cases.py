"""Load-case files: one :class:`~loads.config.RunConfig` mapping per file, or a base case plus
lists to sweep over any of its fields by dotted path.

```yaml
name: xrotor-sweep
turbine: {name: xrotor}
drive: {mode: imposed, speed_rpm: 7.926, ramp_s: 10.0}
aero: {model: tabulated}
duration_s: 60.0
sweep:                                  # every combination becomes a case
  wind.speed_m_s: [8.0, 10.0, 12.5]     # named <name>_wind-8.0_blade-rigid, ...
  structure.blade.model: [rigid, cms]
```

:func:`load_cases` validates everything before any simulation (unknown key, wrong type,
out-of-range value, missing table or series file, a model the turbine kind does not have) and
raises :class:`turbines.DefinitionError` naming the file, the dotted field and the value.
"""
from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping
from pathlib import Path

import yaml

from turbines import load_turbine
from turbines.errors import DefinitionError

from .config import RunConfig, check_for_turbine, resolve_paths
from .iec import expand_dlc

#: short tags of common sweep paths in case names (others: the path's last segment)
SWEEP_TAGS = {"wind.speed_m_s": "wind", "structure.blade.model": "blade",
              "turbine.variant": "variant", "drive.speed_rpm": "rotor", "seed": "seed"}


#: fields that replace each other: a swept one drops the other from the base case
ALTERNATIVES = {"drive.speed_rpm": "drive.omega_rad_s", "drive.omega_rad_s": "drive.speed_rpm"}


def _leaf_paths() -> set[str]:
    return {r["path"] for r in RunConfig.describe() if "config" not in r}


def _set(data: dict, path: str, value, source: str) -> None:
    keys = path.split(".")
    target = data
    for k in keys[:-1]:
        target = target.setdefault(k, {})
        if not isinstance(target, dict):
            raise DefinitionError("expected a mapping", source, k, target)
    target[keys[-1]] = value


def expand(data: Mapping, source: str) -> list[dict]:
    """A base mapping with an optional ``sweep`` (dotted path -> list) -> one mapping per
    combination, named ``<name>_<tag>-<value>...``."""
    base = {k: v for k, v in data.items() if k != "sweep"}
    if isinstance(base.get("turbine"), str):        # shorthand: turbine: NAME
        base["turbine"] = {"name": base["turbine"]}
    sweep = data.get("sweep") or {}
    if not isinstance(sweep, Mapping):
        raise DefinitionError("expected a mapping of dotted field paths to lists", source,
                              "sweep", sweep)
    leaves = _leaf_paths()
    for k, v in sweep.items():
        if k not in leaves or k == "name":
            raise DefinitionError("unknown field to sweep; give a dotted path such as "
                                  "wind.speed_m_s or structure.blade.model", source,
                                  f"sweep.{k}", v)
        if not isinstance(v, list) or not v:
            raise DefinitionError("expected a non-empty list", source, f"sweep.{k}", v)
    keys = list(sweep)
    out = []
    for combo in itertools.product(*(sweep[k] for k in keys)) if keys else [()]:
        d = copy.deepcopy(base)
        tags = []
        for k, v in zip(keys, combo):
            if k in ALTERNATIVES:
                section, other = ALTERNATIVES[k].rsplit(".", 1)
                d.get(section, {}).pop(other, None)
            _set(d, k, v, source)
            tags.append(f"{SWEEP_TAGS.get(k, k.split('.')[-1])}-{v}")
        d["name"] = "_".join([str(base.get("name", "case")), *tags])
        out.append(d)
    return out


def expand_all(data: Mapping, source: str, folder: Path | None = None) -> list[dict]:
    """:func:`expand`, and before it a ``dlc:`` section (:func:`loads.iec.expand_dlc`): every
    load case of it on the base case, then each swept."""
    spec = data.get("dlc")
    if not isinstance(spec, Mapping):
        return expand(data, source)
    base = {k: v for k, v in data.items() if k not in ("dlc", "sweep")}
    turbine = base.get("turbine") or {}
    turbine = {"name": turbine} if isinstance(turbine, str) else dict(turbine)
    try:
        defn = load_turbine(turbine.get("name", "iwt-7.5-164"), turbine.get("variant"))
    except DefinitionError:
        defn = load_turbine(Path(folder or ".") / turbine.get("name", ""), turbine.get("variant"))
    if defn.kind != "hawt":
        raise DefinitionError("the IEC load cases are for HAWTs", source, "dlc", defn.name)
    out = []
    for case in expand_dlc(base, spec, source, defn):
        if data.get("sweep"):
            case = {**case, "sweep": data["sweep"]}
        out += expand(case, source)
    return out


def config_from_dict(data: Mapping, source: str = "<dict>", folder: Path | None = None,
                     definitions: dict | None = None) -> RunConfig:
    """Validate one (already swept) case mapping against the tree and its turbine; relative
    paths are taken from ``folder``; ``definitions`` keeps the loaded turbine definitions
    between the cases of one file (a DLC matrix has hundreds of cases of one turbine)."""
    data = dict(data)
    if isinstance(data.get("turbine"), str):        # shorthand: turbine: NAME
        data["turbine"] = {"name": data["turbine"]}
    try:
        config = RunConfig.from_dict(data)
        config = resolve_paths(config, Path(folder or "."), source)
        key = (config.turbine.name, config.turbine.variant)
        defns = {} if definitions is None else definitions
        if key not in defns:
            defns[key] = load_turbine(*key)
        defn = defns[key]
        check_for_turbine(config, defn.kind, source)
    except DefinitionError as exc:
        if exc.source in (None, source):
            raise DefinitionError(_bare(exc), source, exc.field, exc.value) from None
        raise
    return config


def _bare(exc: DefinitionError) -> str:
    text = str(exc)
    return text.split(": ", 1)[1] if (exc.field or exc.source) and ": " in text else text


def load_cases(path) -> list[RunConfig]:
    """Read and validate a case file (one case, or a base case with a sweep)."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise DefinitionError("case file not found", source)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise DefinitionError(f"invalid YAML: {exc}", source) from None
    if not isinstance(data, Mapping):
        raise DefinitionError("expected a mapping of run fields", source, None, data)
    definitions: dict = {}
    cases = [config_from_dict(d, source, path.parent, definitions)
             for d in expand_all(data, source, path.parent)]
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise DefinitionError("case names must be unique after the sweep", source, "name", names)
    return cases
