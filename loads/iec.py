"""IEC 61400-1 ed. 4 design load cases: the deterministic wind events of section 6.3.3 (EOG,
EDC, ECD, EWS), the load-case table (DLC 1.1-1.5, 6.1, 6.2, 6.4 of Table 2) and its expansion
into run configurations (a ``dlc:`` section of a case file, or ``flexrotor dlc``).

Times [s] count from the event's start; speeds [m/s]; directions [deg] positive from +x
towards +y (the yaw misalignment of :class:`loads.config.WindConfig`); linear shears are the
wind speed difference [m/s] across the rotor diameter D (:class:`loads.wind.WindField`).
"""
from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from turbines.errors import DefinitionError

from .turbulence import iec_class, length_scale, turbulence_sigma

#: gust models of the ``wind.gust`` option and how long each lasts [s] (6.3.3)
GUSTS = {"EOG": 10.5, "EDC": 6.0, "ECD": 10.0, "EWS-V": 12.0, "EWS-H": 12.0}
#: the partial safety factors for loads (Table 3): normal, abnormal, fatigue
SAFETY = {"N": 1.35, "A": 1.1, "F": 1.0}
#: the normal wind profile's power-law exponent (6.3.2.2)
NWP_SHEAR = 0.2


def gust_series(gust: str, sign: int, v_hub: float, turbine_class: str, diameter: float,
                hub_height: float, start: float, duration: float, dt: float = 0.05) -> dict:
    """The time series of an IEC event starting at ``start`` [s] in a run of ``duration`` [s]:
    ``time_s``, ``speed_m_s`` (hub), ``direction_deg``, ``vertical_shear_m_s`` and
    ``horizontal_shear_m_s``; ``sign`` +1 or -1 picks the direction of EDC, ECD and EWS.

    EOG: V - 0.37 V_gust sin(3 pi t/T)(1 - cos(2 pi t/T)), T = 10.5 s, V_gust = min(1.35
    (V_e1 - V_hub), 3.3 sigma_1 / (1 + 0.1 D / Lambda_1)), V_e1 = 0.8 x 1.4 V_ref.
    EDC: theta_e / 2 (1 - cos(pi t/T)), T = 6 s, theta_e = 4 atan(sigma_1 / (V_hub (1 + 0.1
    D / Lambda_1))). ECD: speed + V_cg / 2 (1 - cos(pi t/T)) with V_cg = 15 m/s and direction
    theta_cg / 2 (1 - cos(pi t/T)), theta_cg = 720 deg / V_hub (180 deg below 4 m/s), T = 10 s.
    EWS: shear (2.5 + 0.2 beta sigma_1 (D / Lambda_1)^(1/4)) (1 - cos(2 pi t/T)) across D,
    beta = 6.4, T = 12 s (vertical EWS-V or horizontal EWS-H). sigma_1 is the NTM's.
    """
    if gust not in GUSTS:
        raise DefinitionError(f"unknown gust; one of {list(GUSTS)}", None, "wind.gust", gust)
    v_ref, _ = iec_class(turbine_class, "wind.turbulence_class")
    s1 = turbulence_sigma(v_hub, turbine_class)
    lam = length_scale(hub_height)
    T = GUSTS[gust]
    t = np.unique(np.concatenate([np.arange(0.0, duration + 1e-9, dt),
                                  start + np.linspace(0.0, T, 201), [duration]]))
    t = t[t <= duration + 1e-9]
    x = np.clip((t - start) / T, 0.0, 1.0)              # 0 before, 1 after the event
    inside = (t >= start) & (t <= start + T)
    speed = np.full_like(t, v_hub)
    direction = np.zeros_like(t)
    vshear = np.zeros_like(t)
    hshear = np.zeros_like(t)
    if gust == "EOG":
        v_e1 = 0.8 * 1.4 * v_ref
        v_gust = min(1.35 * (v_e1 - v_hub), 3.3 * s1 / (1 + 0.1 * diameter / lam))
        speed -= np.where(inside, 0.37 * v_gust * np.sin(3 * np.pi * x)
                          * (1 - np.cos(2 * np.pi * x)), 0.0)
    elif gust == "EDC":
        theta = np.degrees(4 * np.arctan(s1 / (v_hub * (1 + 0.1 * diameter / lam))))
        direction = sign * 0.5 * min(theta, 180.0) * (1 - np.cos(np.pi * x))
    elif gust == "ECD":
        theta = 180.0 if v_hub < 4.0 else 720.0 / v_hub
        speed += 0.5 * 15.0 * (1 - np.cos(np.pi * x))
        direction = sign * 0.5 * theta * (1 - np.cos(np.pi * x))
    else:
        amp = (2.5 + 0.2 * 6.4 * s1 * (diameter / lam) ** 0.25) * (1 - np.cos(2 * np.pi * x))
        amp = np.where(inside, sign * amp, 0.0)
        vshear, hshear = (amp, hshear) if gust == "EWS-V" else (vshear, amp)
    return {"time_s": t, "speed_m_s": speed, "direction_deg": direction,
            "vertical_shear_m_s": vshear, "horizontal_shear_m_s": hshear}


# ---------------------------------------------------------------------------- the DLC table
@dataclass(frozen=True)
class DLC:
    """One design load case of Table 2: the wind (turbulence model or event), where it blows
    (winds: 'operating' cut-in..cut-out bins, 'rated' V_r and V_r +- 2 m/s, 'ref' V_ref,
    'parked' bins up to 0.7 V_ref), the turbine state, the analysis type (U ultimate, F
    fatigue) and the partial safety factor's category (N, A, F)."""

    name: str
    wind: str
    winds: str
    operating: bool
    analysis: str
    category: str
    description: str
    seeds: bool = True


DLCS = {d.name: d for d in [
    DLC("1.1", "NTM", "operating", True, "U", "N", "power production, NTM (ultimate loads; "
        "the standard extrapolates them, factor 1.25)"),
    DLC("1.2", "NTM", "operating", True, "F", "F", "power production, NTM (fatigue)"),
    DLC("1.3", "ETM", "operating", True, "U", "N", "power production, extreme turbulence"),
    DLC("1.4", "ECD", "rated", True, "U", "N", "power production, extreme coherent gust "
        "with direction change", seeds=False),
    DLC("1.5", "EWS", "operating", True, "U", "N", "power production, extreme wind shear",
        seeds=False),
    DLC("6.1", "EWM", "ref", False, "U", "N", "parked (idling), 50-year wind, yaw "
        "misalignment +-8 deg"),
    DLC("6.2", "EWM", "ref", False, "U", "A", "parked (idling), 50-year wind, grid loss: "
        "yaw errors (+-60 deg here; the BEM takes |yaw| < 90 deg)"),
    DLC("6.4", "NTM", "parked", False, "F", "F", "parked (idling), NTM below 0.7 V_ref "
        "(fatigue)"),
]}
#: extreme-load partial safety factor of a DLC (1.1 with extrapolation: 1.25)
DLC_SAFETY = {k: (1.25 if k == "1.1" else SAFETY[d.category]) for k, d in DLCS.items()}

#: run time kept out of the statistics at the start of each case [s] (start-up transient)
TRANSIENT_S = 30.0
#: channel interval of a load case [s] (12.5 Hz, a whole number of 0.04 and 0.02 s steps; a
#: record costs about as much as a structural step, docs/speed.md)
OUTPUT_DT_S = 0.08


def _winds(dlc: DLC, spec: Mapping, op, v_ref: float) -> list[float]:
    if dlc.winds == "ref":
        return [v_ref]
    if dlc.winds == "rated":
        return [op.rated_wind_m_s - 2.0, op.rated_wind_m_s, op.rated_wind_m_s + 2.0]
    w = spec.get("wind")
    if w is None:
        hi = 0.7 * v_ref if dlc.winds == "parked" else op.cut_out_wind_m_s
        lo = op.cut_in_wind_m_s if dlc.winds == "operating" else 4.0
        return [float(v) for v in np.arange(lo, hi + 1e-9, 2.0)]
    return [float(v) for v in w]


def _tag(v: float) -> str:
    return f"{v:02.0f}" if float(v).is_integer() else f"{v:04.1f}".replace(".", "p")


def expand_dlc(base: Mapping, spec: Mapping, source: str, defn) -> list[dict]:
    """The cases of a ``dlc:`` section on top of the ``base`` case mapping, for the turbine
    definition ``defn``. Keys: ``class`` (e.g. IB), ``cases`` (list of DLC names), ``wind``
    (hub winds [m/s]; default 2 m/s bins over the DLC's range), ``seeds`` (per wind and yaw),
    ``seed0`` (first seed, default 1001), ``duration_s`` (per turbulent seed, default 600,
    after a 30 s transient), ``yaw_deg`` (DLC 1.x misalignments, default [0]), ``controller``
    (default baseline). Names: ``dlc12_wsp10_wdir000_s1001``."""
    allowed = {"class", "cases", "wind", "seeds", "seed0", "duration_s", "yaw_deg",
               "controller"}
    unknown = sorted(set(spec) - allowed)
    if unknown:
        raise DefinitionError(f"unknown key; allowed keys: {sorted(allowed)}", source,
                              f"dlc.{unknown[0]}", spec[unknown[0]])
    tclass = str(spec.get("class", "IB"))
    v_ref, _ = iec_class(tclass, "dlc.class")
    names = spec.get("cases") or []
    names = [str(n) for n in (names if isinstance(names, list) else [names])]
    if not names:
        raise DefinitionError(f"give the load cases to run, e.g. [1.2, 6.1]; known: "
                              f"{list(DLCS)}", source, "dlc.cases", spec.get("cases"))
    for n in names:
        if n not in DLCS:
            raise DefinitionError(f"unknown load case; known: {list(DLCS)}", source,
                                  "dlc.cases", n)
    seeds = int(spec.get("seeds", 6))
    seed0 = int(spec.get("seed0", 1001))
    duration = float(spec.get("duration_s", 600.0))
    if seeds < 1 or duration <= 0:
        raise DefinitionError("seeds and duration_s must be positive", source,
                              "dlc.seeds" if seeds < 1 else "dlc.duration_s",
                              seeds if seeds < 1 else duration)
    yaws = [float(y) for y in spec.get("yaw_deg", [0.0])]
    controller = spec.get("controller", "baseline")
    op = defn.operation
    cases = []
    for n in names:
        d = DLCS[n]
        tag = "dlc" + n.replace(".", "")
        for v in _winds(d, spec, op, v_ref):
            if d.wind in ("ECD", "EWS"):
                gusts = ["ECD"] if d.wind == "ECD" else ["EWS-V", "EWS-H"]
                for g in gusts:
                    for sign in (1, -1):
                        case = _case(base, d, v, 0.0, None, tclass, controller)
                        case["wind"].update({"kind": "gust", "gust": g, "gust_sign": sign,
                                             "gust_start_s": TRANSIENT_S + 10.0})
                        case["duration_s"] = TRANSIENT_S + 40.0
                        pm = "p" if sign > 0 else "m"
                        case["name"] = f"{tag}_wsp{_tag(v)}_{g.lower().replace('-', '')}{pm}"
                        cases.append(case)
                continue
            yaw_set = yaws if d.operating else ([-8.0, 8.0] if n == "6.1" else
                                                [-60.0, -30.0, 0.0, 30.0, 60.0]
                                                if n == "6.2" else [0.0])
            for yaw in yaw_set:
                for k in range(seeds if d.seeds else 1):
                    seed = seed0 + k
                    case = _case(base, d, v, yaw, seed, tclass, controller)
                    case["duration_s"] = TRANSIENT_S + duration
                    case["name"] = (f"{tag}_wsp{_tag(v)}_wdir{int(round(yaw)) % 360:03d}"
                                    f"_s{seed}")
                    cases.append(case)
    return cases


def _case(base, d: DLC, v: float, yaw: float, seed, tclass: str, controller) -> dict:
    case = copy.deepcopy({k: v for k, v in base.items() if k != "dlc"})
    wind = {"kind": "turbulent", "speed_m_s": v, "shear_exponent": NWP_SHEAR,
            "direction_deg": yaw, "turbulence_class": tclass,
            "turbulence_model": d.wind if d.wind in ("NTM", "ETM", "EWM") else "NTM"}
    if d.wind == "EWM":
        wind["shear_exponent"] = 0.11              # the extreme wind profile (6.3.3.1)
    case["wind"] = {**(case.get("wind") or {}), **wind}
    drive = dict(case.get("drive") or {})
    if d.operating:
        drive.update({"mode": "free", "controller": controller})
    else:                                            # idling: feathered, no generator torque
        drive.update({"mode": "free", "controller": None, "speed_rpm": 0.0,
                      "torque_nm": 0.0, "pitch_deg": 90.0})
    case["drive"] = drive
    case["aero"] = {"model": "bem", **(case.get("aero") or {})}
    if seed is not None:
        case["seed"] = seed
    outputs = dict(case.get("outputs") or {})
    outputs.setdefault("stats_from_s", TRANSIENT_S)
    outputs.setdefault("dt_s", OUTPUT_DT_S)
    case["outputs"] = outputs
    case["dlc"] = d.name
    return case
