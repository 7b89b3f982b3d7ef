"""``flexrotor dlc`` (an IEC 61400-1 load-case matrix for ``flexrotor batch``) and ``flexrotor
post`` (statistics, damage-equivalent and extreme loads of a results folder)."""
from __future__ import annotations

import json
import sys

import numpy as np
import yaml

from turbines import DefinitionError, load_turbine
from turbines.structure.bodies import BODY_MODELS

from .cases import load_cases
from .cli_args import COUNT, POSITIVE, _range, _writable_file
from .config import CONTROLLERS
from .iec import DLCS
from .postprocess import post_results, write_post
from .results import atomic_write_bytes
from .turbulence import iec_class


def _dlc(args) -> int:
    defn = load_turbine(args.turbine, args.variant)
    if defn.kind != "hawt":
        raise DefinitionError("the IEC load cases are for HAWTs", None, "turbine",
                              args.turbine)
    iec_class(args.turbine_class, "--class")
    names = [n.strip() for n in args.dlc.split(",") if n.strip()]
    for n in names:
        if n not in DLCS:
            raise DefinitionError(f"unknown load case; known: {', '.join(DLCS)}", None,
                                  "--dlc", n)
    op = defn.operation
    spec = {"class": args.turbine_class, "cases": names, "seeds": args.seeds,
            "seed0": args.seed0, "duration_s": args.duration, "controller": args.controller}
    if args.wind is not None:
        spec["wind"] = [float(v) for v in _range(args.wind, "--wind", op.cut_in_wind_m_s,
                                                 op.cut_out_wind_m_s, "m/s")]
    if args.yaw is not None:
        spec["yaw_deg"] = [float(v) for v in _range(args.yaw, "--yaw", -45.0, 45.0, "deg")]
    matrix = {"name": defn.name, "turbine": {"name": args.turbine, "variant": args.variant},
              "structure": {"blade": {"model": args.blade}, "tower": {"model": args.tower}},
              "dlc": spec}
    out = _writable_file(args.out, "--out")
    text = (f"# IEC 61400-1 ed. 4 load cases {', '.join(names)}, class {args.turbine_class}: "
            f"written by flexrotor dlc; run with flexrotor batch {out.name} --out DIR\n"
            + yaml.safe_dump(matrix, sort_keys=False))
    atomic_write_bytes(out, text.encode())
    try:
        cases = load_cases(out)            # what batch will read: checked before we say so
    except DefinitionError:
        out.unlink()
        raise
    print(f"wrote {out}: {len(cases)} cases (dlc {', '.join(names)}, class "
          f"{args.turbine_class})")
    return 0


def _wohler(text: str | None) -> dict:
    """'bladeRoot*=10,tower*=4' -> {pattern: m}."""
    out = {}
    for item in (text or "").split(","):
        if not item.strip():
            continue
        name, _, m = item.partition("=")
        try:
            value = float(m)
        except ValueError:
            value = np.nan
        if not name.strip() or not np.isfinite(value) or value <= 0:
            raise DefinitionError("expected CHANNEL=EXPONENT pairs with exponents > 0 (e.g. "
                                  "bladeRoot*=10)", None, "--wohler", item)
        out[name.strip()] = value
    return out


def _post(args) -> int:
    weibull = None
    if args.weibull is not None:
        try:
            k, a = (float(x) for x in args.weibull.split(","))
        except ValueError:
            k = a = np.nan
        if not (np.isfinite(k) and np.isfinite(a) and k > 0 and a > 0):
            raise DefinitionError("expected K,SCALE (shape > 0, scale [m/s] > 0), e.g. 2,8.5",
                                  None, "--weibull", args.weibull)
        weibull = (k, a)
    res = post_results(args.results, f_eq=args.feq, wohler=_wohler(args.wohler),
                       channels=[c for c in (args.channels or "").split(",") if c] or None,
                       openfast_names=args.openfast_names, weibull=weibull)
    files = write_post(res, args.results)
    data = res.as_json()
    if not args.delta:
        for case in data["cases"].values():
            for entry in case.values():
                entry.pop("del", None)
        data.pop("lifetime_del")
    if not args.extremes:
        data.pop("extremes")
    for name, why in res.skipped.items():
        print(f"flexrotor post: warning: case {name} left out ({why})", file=sys.stderr)
    if args.json:
        print(json.dumps(data, indent=2, default=float))
        return 0
    print(f"{res.statistics['case'].nunique()} cases, "
          f"{res.statistics['channel'].nunique()} channels; wrote "
          + ", ".join(str(f) for f in files))
    if args.delta and not res.lifetime.empty:
        print("\nlifetime damage-equivalent loads (1 Hz equivalent):")
        print(res.lifetime.to_string(index=False))
    if args.extremes and not res.extremes.empty:
        cols = ["dlc", "channel", "max", "min", "safety_factor", "design_max", "design_min"]
        print("\nextreme loads:")
        print(res.extremes[cols].to_string(index=False))
    return 0


def add_loads_parser(sub) -> None:
    """The ``dlc`` and ``post`` commands."""
    d = sub.add_parser("dlc", help="write an IEC 61400-1 load-case matrix (HAWT) for "
                                   "flexrotor batch")
    d.add_argument("turbine", help="shipped name or definition folder")
    d.add_argument("--variant", help="named variant of the definition")
    d.add_argument("--class", dest="turbine_class", default="IB",
                   help="IEC turbine class: I, II or III with A+, A, B or C")
    d.add_argument("--dlc", required=True, help=f"load cases, comma separated: "
                                                f"{', '.join(DLCS)}")
    d.add_argument("--wind", help="hub wind speeds START:STOP:STEP [m/s] (default: 2 m/s "
                                  "bins over each case's range)")
    d.add_argument("--seeds", type=COUNT, default=6, help="turbulence seeds per wind and yaw")
    d.add_argument("--seed0", type=COUNT, default=1001, help="first seed")
    d.add_argument("--duration", type=POSITIVE, default=600.0,
                   help="simulated time per turbulent seed after the 30 s transient [s]")
    d.add_argument("--yaw", help="yaw misalignments of DLC 1.x, START:STOP:STEP [deg] "
                                 "(default 0)")
    d.add_argument("--controller", choices=list(CONTROLLERS), default="baseline",
                   help="controller of the power-production cases")
    d.add_argument("--blade", default="cms", choices=list(BODY_MODELS), help="blade body model")
    d.add_argument("--tower", default="cms", choices=list(BODY_MODELS),
                   help="tower body model (rigid: nacelle fixed)")
    d.add_argument("--out", required=True, help="matrix file to write (YAML)")
    d.set_defaults(func=_dlc)
    p = sub.add_parser("post", help="statistics, damage-equivalent and extreme loads of a "
                                    "run or batch results folder")
    p.add_argument("results", help="results folder of flexrotor run or batch")
    p.add_argument("--del", dest="delta", action="store_true",
                   help="damage-equivalent loads per case and the lifetime DELs")
    p.add_argument("--extremes", action="store_true",
                   help="extreme loads per DLC with the partial safety factors")
    p.add_argument("--feq", type=POSITIVE, default=1.0, help="DEL equivalent frequency [Hz]")
    p.add_argument("--wohler", help="Woehler exponents CHANNEL=M,... (patterns allowed; "
                                    "defaults: blades 10, steel 4)")
    p.add_argument("--weibull", help="site wind distribution for the lifetime DELs: K,SCALE "
                                     "(default: the class's Rayleigh, mean 0.2 V_ref)")
    p.add_argument("--channels", help="channels to post-process, comma separated")
    p.add_argument("--openfast-names", action="store_true",
                   help="report channels by their OpenFAST names and units")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_post)
