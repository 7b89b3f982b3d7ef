"""The ``flexrotor`` command line.

Every ``<turbine>`` argument is a shipped name (``flexrotor info --list``) or the path of a
definition folder. Errors in the input are printed as one line naming file, field and value, with
exit code 2.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path

import numpy as np
import pandas as pd

from aero.bem import HIGH_INDUCTION, BEMOptions
from aero.operating import operating_curve
from aero.tables import read_load_tables, streamtube_tables
from aero.unsteady import UNSTEADY_MODELS
from aero.vawt import STREAMTUBE_MODELS, dms, rotors_from_definition
from turbines import DefinitionError, list_turbines, load_turbine
from turbines.structure.bodies import BODY_MODELS, BodyOptions
from turbines.structure.hawt import TurbineOptions
from turbines.structure.modal import blade_modes, campbell, tower_modes, turbine_modes
from turbines.structure.vawt import rotor_mass_properties

from .batch import run_batch
from .build import check_table, torque_case
from .cases import load_cases
from .config import AeroConfig, DriveConfig, ProcedureConfig, RunConfig, TurbineRef, WindConfig
from .plots import campbell_plot, power_curve_plot, speed_torque_plot, torque_azimuth_plot
from .procedures import compare_cases
from .progress import Bar, say
from .results import atomic_write_bytes, write_frame
from .runner import CHANNELS_FILE, SUMMARY_FILE, package_version, run_case


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line naming the option (exit 2), as every input error; defaults
    shown in the help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _number(kind, lo=None, lo_open=False, even=False):
    """An argparse type: a finite number of ``kind`` (float or int) above ``lo``."""
    def convert(text):
        try:
            value = kind(text)
        except ValueError:
            what = "an integer" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if not np.isfinite(value):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        if lo is not None and (value <= lo if lo_open else value < lo):
            raise argparse.ArgumentTypeError(f"must be {'>' if lo_open else '>='} {lo:g}, "
                                             f"got {text}")
        if even and value % 2:
            raise argparse.ArgumentTypeError(f"must be even, got {text}")
        return value
    return convert


def _writable_dir(path, option: str) -> Path:
    """An output folder, created and probed before any work (a long run must not fail at the
    end for want of a place to write)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise DefinitionError("is a file, not a folder", None, option, str(p))
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=p, prefix=".flexrotor-probe-"):
            pass
    except OSError as exc:
        raise DefinitionError(f"cannot write there ({exc.strerror})", None, option,
                              str(p)) from None
    return p


def _writable_file(path, option: str) -> Path:
    """An output file whose folder exists or can be made and is writable."""
    p = Path(path)
    if p.is_dir():
        raise DefinitionError("is a folder, not a file", None, option, str(p))
    _writable_dir(p.parent if str(p.parent) else Path("."), option)
    return p


POSITIVE = _number(float, 0.0, lo_open=True)
NONNEG = _number(float, 0.0)
COUNT = _number(int, 1)


def _info(args) -> int:
    if args.list:
        print("\n".join(list_turbines()))
        return 0
    if not args.turbine:
        raise DefinitionError("give a turbine name or path (or --list)", None, "turbine")
    defn = load_turbine(args.turbine, args.variant)
    summary = defn.summary()
    masses = None
    if getattr(defn, "has_structure", False):
        masses = rotor_mass_properties(defn)
    if args.json:
        if masses is not None:
            summary["mass_properties"] = {"frames": masses.attrs["frames"],
                                          "bodies": masses.reset_index().to_dict("records")}
        print(json.dumps(summary, indent=2))
        return 0
    units = {"_m": "m", "_kg": "kg", "_kgm": "kg m", "_w": "W"}
    for key, value in summary.items():
        unit = next((u for s, u in units.items() if key.endswith(s)), "")
        if isinstance(value, float):
            value = f"{value:,.6g}"
        print(f"{key:32s} {value} {unit}".rstrip())
    if masses is not None:
        print(f"\nmass properties [kg, m, kg m^2] ({masses.attrs['frames']}):")
        with pd.option_context("display.width", 160, "display.float_format", "{:.4g}".format):
            print(masses.to_string())
    return 0


def _hawt(turbine, variant, command):
    defn = load_turbine(turbine, variant)
    if defn.kind != "hawt":
        raise DefinitionError(f"flexrotor {command} is for horizontal-axis turbines; for a VAWT "
                              "use flexrotor info (mass properties) or torque", None, "turbine",
                              turbine)
    return defn


def _modal(args) -> int:
    defn = _hawt(args.turbine, args.variant, "modal")
    # one solve (with a spin-up simulation for a rotating blade): the bar shows elapsed time
    with Bar(f"{args.component} modes", "solve", quiet=args.quiet) as bar:
        bar(0, 1)
        if args.component == "blade":
            opts = BodyOptions(model=args.blade_model, n_elements=args.elements,
                               n_modes=args.modes)
            modes = blade_modes(defn.blade, opts, rpm=args.rpm, n_modes=args.n,
                                layout=defn.layout)
        elif args.component == "tower":
            opts = BodyOptions(model=args.tower_model, n_elements=args.elements,
                               n_modes=args.modes)
            modes = tower_modes(defn, opts, n_modes=args.n)
        else:
            modes = turbine_modes(defn, _turbine_options(args), rpm=args.rpm, n_modes=args.n)
        bar(1, 1)
    result = {"turbine": defn.name, "variant": defn.variant, "component": args.component,
              "model": args.tower_model if args.component == "tower" else args.blade_model,
              "rpm": args.rpm, "modes": [m.as_dict() for m in modes]}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"{defn.name} {args.component} ({result['model']}), {args.rpm:g} rpm")
        print(f"{'mode':14s} {'frequency [Hz]':>15s} {'damping [%]':>12s}")
        for m in modes:
            print(f"{m.label:24s} {m.frequency_hz:15.4f} {100 * m.damping_ratio:12.3f}")
    return 0


def _turbine_options(args):
    return TurbineOptions(blade=BodyOptions(model=args.blade_model),
                          tower=BodyOptions(model=args.tower_model))


def _campbell(args) -> int:
    defn = _hawt(args.turbine, args.variant, "campbell")
    _writable_dir(args.out, "--out")
    rpm = np.arange(0.0, args.rpm_max + 1e-9, args.rpm_step)
    with Bar("campbell", "speed", quiet=args.quiet) as bar:
        df = campbell(defn, rpm, _turbine_options(args), n_modes=args.n, progress=bar)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_frame(df, out / "campbell.csv")
    png = campbell_plot(df, out / "campbell.png", title=f"{defn.name} Campbell diagram")
    print(f"wrote {out / 'campbell.csv'} and {png}")
    return 0


def _range(text: str, name: str, lo: float | None = None, hi: float | None = None,
           unit: str = ""):
    """'3:25:1' -> [3, 4, ..., 25]; '11' -> [11]; every value within [lo, hi]."""
    def bad(msg):
        raise DefinitionError(msg, None, name, text)
    try:
        parts = [float(p) for p in text.split(":")]
    except ValueError:
        bad("expected START:STOP:STEP or a number")
    if not all(np.isfinite(parts)):
        bad("expected finite numbers")
    if len(parts) == 2 or len(parts) > 3:
        bad("expected START:STOP:STEP or a number")
    if len(parts) == 3 and parts[2] <= 0:
        bad("STEP must be > 0")
    if len(parts) == 3 and parts[1] < parts[0]:
        bad("STOP must be >= START")
    values = np.array(parts) if len(parts) == 1 else \
        np.arange(parts[0], parts[1] + 0.5 * parts[2], parts[2])
    if (lo is not None and values.min() < lo - 1e-9) or (hi is not None and
                                                          values.max() > hi + 1e-9):
        bad(f"values must lie in {lo:g}..{hi:g} {unit}".rstrip())
    return values


def _steady_vawt(defn, args) -> int:
    rotors = rotors_from_definition(defn)
    omega = defn.rotor_speed_rpm * np.pi / 30
    R = defn.max_radius_m
    area = sum(r.swept_area for r in rotors)
    points = []
    tsrs = _range(args.tsr, "--tsr", 0.1, 50.0)
    bar = Bar(f"{args.model}", "point", quiet=args.quiet)
    for tsr in tsrs:
        V = omega * R / tsr
        res = [dms(r, V, omega) for r in rotors]
        bar(len(points) + 1, len(tsrs))
        power = sum(r.power for r in res)
        points.append({"tsr": float(tsr), "wind_speed_m_s": V,
                       "cp": power / (0.5 * defn.air_density_kg_m3 * area * V**3),
                       "torque_Nm": sum(r.torque for r in res), "power_W": power,
                       "thrust_N": sum(r.thrust for r in res),
                       "converged_fraction": float(np.mean(np.concatenate(
                           [r.converged.ravel() for r in res])))})
    if args.json:
        print(json.dumps({"model": args.model, "points": points}, indent=2))
        return 0
    print(f"{defn.name}: {args.model}, {defn.rotor_speed_rpm:g} rpm, swept area {area:.1f} m^2")
    print(f"{'TSR':>6s} {'V [m/s]':>8s} {'Cp':>7s} {'Q [N m]':>10s} {'P [kW]':>8s} {'T [N]':>9s}")
    for p in points:
        print(f"{p['tsr']:6.2f} {p['wind_speed_m_s']:8.2f} {p['cp']:7.3f} {p['torque_Nm']:10.0f} "
              f"{p['power_W'] / 1e3:8.1f} {p['thrust_N']:9.0f}")
    return 0


#: options of ``flexrotor steady`` per turbine kind (the others are refused, not ignored)
STEADY_OPTIONS = {"hawt": {"wind": "3:25:1", "high_induction": "buhl", "plot": None},
                  "vawt": {"tsr": "2:10:0.25", "model": "dms"}}


def _kind_options(args, table: dict, kind: str, command: str) -> None:
    """Fill the defaults of ``kind``'s options; an option of the other kind is an error."""
    for k, opts in table.items():
        for name, default in opts.items():
            if k != kind and getattr(args, name) is not None:
                raise DefinitionError(f"applies to {k.upper()}s only (flexrotor {command} "
                                      f"{args.turbine} is a {kind.upper()})", None,
                                      "--" + name.replace("_", "-"), getattr(args, name))
            if k == kind and getattr(args, name) is None:
                setattr(args, name, default)


def _steady(args) -> int:
    defn = load_turbine(args.turbine, args.variant)
    _kind_options(args, STEADY_OPTIONS, defn.kind, "steady")
    if defn.kind == "vawt":
        return _steady_vawt(defn, args)
    opts = BEMOptions(high_induction=args.high_induction)
    op = defn.operation
    winds = _range(args.wind, "--wind", op.cut_in_wind_m_s, op.cut_out_wind_m_s,
                   "m/s (the definition's cut-in to cut-out)")
    if args.plot:
        _writable_file(args.plot, "--plot")
    with Bar("operating curve", "point", quiet=args.quiet) as bar:
        points, summary = operating_curve(defn, winds, options=opts, progress=bar)
    if args.plot:
        power_curve_plot(points, args.plot, title=f"{defn.name} steady operating curve")
    if args.json:
        print(json.dumps({"points": points, "summary": summary}, indent=2))
        return 0
    print(f"{defn.name}: optimal TSR {summary['optimal_tsr']:.2f}, Cp_max {summary['cp_max']:.3f}"
          f" (fine pitch {summary['fine_pitch_deg']:.2f} deg, {summary['high_induction']}), "
          f"rated wind {summary['rated_wind_m_s']:.2f} m/s")
    print(f"{'V [m/s]':>8s} {'rpm':>6s} {'pitch':>6s} {'P_el [kW]':>10s} {'T [kN]':>8s} "
          f"{'Cp':>6s} {'Ct':>6s}")
    for p in points:
        print(f"{p['wind_speed_m_s']:8.1f} {p['rotor_speed_rpm']:6.2f} {p['pitch_deg']:6.2f} "
              f"{p['electrical_power_W'] / 1e3:10.0f} {p['thrust_N'] / 1e3:8.0f} {p['cp']:6.3f} "
              f"{p['ct']:6.3f}")
    return 0


def _vawt(turbine, variant):
    defn = load_turbine(turbine, variant)
    if defn.kind != "vawt":
        raise DefinitionError("this command needs a vertical-axis turbine (kind: vawt)", None,
                              "turbine", turbine)
    return defn


def _omega_law(defn, args):
    """Rotor speed [rad/s] per wind speed: --omega constant, or --tsr on the largest radius."""
    if args.tsr is not None:
        if args.omega is not None:
            raise DefinitionError("give --omega or --tsr, not both", None, "--tsr", args.tsr)
        return lambda w: args.tsr * w / defn.max_radius_m
    omega = 0.83 if args.omega is None else args.omega
    return lambda w: omega


def _tables(args) -> int:
    defn = _vawt(args.turbine, args.variant)
    _writable_file(args.out, "--out")
    with Bar("load tables", "solve", quiet=args.quiet) as bar:
        tabs = streamtube_tables(defn, _range(args.wind, "--wind", 0.5, 80.0, "m/s"),
                                 _omega_law(defn, args), n_azimuth=args.azimuth_points // 2,
                                 progress=bar)
    path = tabs.write(args.out)
    n = sum(len(t.arc) for t in tabs.groups.values())
    n_wind = len(next(iter(tabs.groups.values())).wind)
    print(f"wrote {path}: {n} load points per blade set, {n_wind} wind speeds, "
          f"{args.azimuth_points} azimuths")
    return 0


def _torque(args) -> int:
    defn = _vawt(args.turbine, args.variant)
    tables = None
    if args.table:
        tables = read_load_tables(args.table, args.table_convention)
    models = [m.strip() for m in args.blades.split(",") if m.strip()]
    if not models:
        raise DefinitionError("give at least one blade model: rigid, cms, beam", None,
                              "--blades", args.blades)
    if tables is not None:
        check_table(tables, args.wind, args.omega, args.table, "--table")
    if args.out:
        _writable_dir(args.out, "--out")
    for m in models:
        if m not in ("rigid", "cms", "beam"):
            raise DefinitionError("unknown blade model; choose from rigid, cms, beam", None,
                                  "--blades", m)

    progress = say(args.quiet)
    if args.unsteady != "none" and args.loads != "streamtube":
        raise DefinitionError("unsteady section aerodynamics need live loads (--loads "
                              "streamtube)", None, "--unsteady", args.unsteady)
    if args.loads == "streamtube" and args.unsteady == "none" and \
            any(m != "rigid" for m in models):
        print("warning: flexible blades under live (quasi-steady) streamtube loads do not reach a "
              "periodic response on the X-Rotor (a torsion limit cycle, docs/xrotor.md); "
              "use --unsteady attached or dynamic-stall, or tabulated loads", file=sys.stderr,
              flush=True)
    base = RunConfig(
        name="torque", turbine=TurbineRef(args.turbine, args.variant),
        drive=DriveConfig(omega_rad_s=args.omega), wind=WindConfig(speed_m_s=args.wind),
        aero=AeroConfig(model="tabulated" if args.loads == "tables" else "streamtube",
                        frame=args.frame, table_convention=args.table_convention,
                        unsteady=args.unsteady),
        procedure=ProcedureConfig(kind="rigid-vs-flexible", max_revolutions=args.max_revolutions,
                                  min_revolutions=min(12, args.max_revolutions),
                                  average_revolutions=min(6, args.max_revolutions)),
        time_step_s=args.h)
    cases = [torque_case(base.replace(structure=base.structure.replace(
        blade=BodyOptions(model=m))), tables=tables) for m in models]
    table, results = compare_cases(cases, progress=progress)
    rows = [r.summary() for r in results.values()]
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_frame(table, out / "comparison.csv")
        for label, r in results.items():
            tag = label.replace(" ", "_").replace("(", "").replace(")", "")
            write_frame(r.torque_vs_azimuth, out / f"torque_vs_azimuth_{tag}.csv")
            write_frame(r.imposed, out / f"imposed_{tag}.csv")
            write_frame(r.free, out / f"free_{tag}.csv")
        torque_azimuth_plot({k: (r.torque_vs_azimuth, r.mean_torque_nm)
                             for k, r in results.items()}, out / "torque_vs_azimuth.png",
                            title=f"{defn.name}, {args.wind:g} m/s, {args.omega:g} rad/s")
        speed_torque_plot(results, out / "torque_speed_history.png")
        atomic_write_bytes(out / "summary.json", json.dumps({"results": rows}, indent=2).encode())
    if args.json:
        print(json.dumps({"turbine": defn.name, "variant": defn.variant, "wind_m_s": args.wind,
                          "omega_rad_s": args.omega, "results": rows}, indent=2))
        return 0
    print(f"{defn.name}{' (' + defn.variant + ')' if defn.variant else ''}: imposed-rotation "
          f"torque extraction at {args.wind:g} m/s, {args.omega:g} rad/s, {args.loads} loads "
          f"({args.frame} frame)")
    print(f"{'blades':10s} {'Q [kN m]':>10s} {'P [kW]':>9s} {'dP [%]':>7s} {'w [rad/s]':>10s} "
          f"{'ripple':>8s} {'revs':>5s} {'tip out up/low [m]':>19s}")
    for _, r in table.iterrows():
        print(f"{r['model']:10s} {r['mean_torque_Nm'] / 1e3:10.1f} {r['power_W'] / 1e3:9.1f} "
              f"{r['power_change_pct']:7.2f} {r['mean_speed_rad_s']:10.5f} "
              f"{r['speed_ripple_rad_s']:8.4f} {r['revolutions']:5.1f} "
              f"{r['tip_out_upper_m']:9.2f} {r['tip_out_lower_m']:9.2f}"
              f"{'' if r['converged'] else '  (not converged)'}"
              f"{'' if r.get('periodic', True) else '  (imposed response not periodic)'}")
    return 0


def _run(args) -> int:
    cases = load_cases(args.case)
    if len(cases) != 1:
        raise DefinitionError(f"holds {len(cases)} cases (a sweep); use flexrotor batch",
                              args.case)
    out = _writable_dir(args.out, "--out")
    earlier = [f for f in (CHANNELS_FILE, SUMMARY_FILE) if (out / f).exists()]
    if earlier and not args.force:
        raise DefinitionError(f"holds the results of an earlier run ({', '.join(earlier)}); "
                              "use --force to overwrite them", None, "--out", str(out))
    s = run_case(cases[0], args.out, progress=not args.quiet)
    for w in s.get("warnings", []):
        print(f"flexrotor run: warning: {w}", file=sys.stderr)
    print(json.dumps({k: s[k] for k in ("status", "wall_time_s", "simulated_s", "warnings")}
                     | {"out": str(args.out)}, indent=2))
    return 0 if s["status"] == "completed" else 1


def _batch(args) -> int:
    if args.retries and not args.scheduler:
        raise DefinitionError("retries are Dask's (give --scheduler); a local case that fails "
                              "runs again with the next batch run", None, "--retries",
                              args.retries)
    if args.timeout is not None and args.scheduler:
        raise DefinitionError("the per-case timeout applies to local batches", None,
                              "--timeout", args.timeout)
    cases = load_cases(args.matrix)
    _writable_dir(args.out, "--out")
    table = run_batch(cases, args.out, workers=args.workers, scheduler=args.scheduler,
                      progress=None if args.quiet else say(), timeout_s=args.timeout,
                      force=args.force, retries=args.retries)
    with pd.option_context("display.width", 160, "display.max_columns", 12):
        print(table[[c for c in ("case", "status", "skipped", "wall_time_s") if c in table]]
              .to_string(index=False))
    if table.attrs.get("interrupted"):
        print("flexrotor batch: interrupted; the table lists what ran (run again to resume)",
              file=sys.stderr)
    return 0 if (table["status"] == "completed").all() else 1


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="flexrotor", description="Flexible-blade wind-turbine rotors on "
                     "Exudyn: turbine definitions, modal analysis, steady aerodynamics, load "
                     "tables, the D2.6 torque extraction, load cases and batches.",
                     epilog="A TURBINE is a shipped name (flexrotor info --list) or a "
                     "definition folder. Exit codes: 0 done; 1 a run failed at run time "
                     "(diverged, interrupted, a failed batch case; what was computed is kept); "
                     "2 an input error (one line naming the option, file or field).")
    parser.add_argument("--version", action="version",
                        version=f"flexrotor {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="headline numbers of a turbine definition")
    info.add_argument("turbine", nargs="?", help="shipped name or definition folder")
    info.add_argument("--variant", help="named variant, e.g. reduced-stiffness")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.add_argument("--list", action="store_true", help="list shipped turbines")
    info.set_defaults(func=_info)

    modal = sub.add_parser("modal", help="modes of a blade (clamped) or tower (with rigid RNA)")
    modal.add_argument("turbine", help="shipped name or definition folder")
    modal.add_argument("--component", choices=["blade", "tower", "turbine"], default="blade",
                       help="a clamped blade, the tower with the rigid RNA, or the whole turbine")
    modal.add_argument("--variant", help="named variant, e.g. reduced-stiffness")
    modal.add_argument("--blade-model", choices=list(BODY_MODELS.names()), default="cms",
                       help="blade body model")
    modal.add_argument("--tower-model", choices=["beam", "cms"], default="cms",
                       help="tower model (tower and turbine components)")
    modal.add_argument("--rpm", type=NONNEG, default=0.0, help="rotor speed [rpm] (blade)")
    modal.add_argument("--elements", type=COUNT, help="beam elements (beam/ancf)")
    modal.add_argument("--modes", type=COUNT, help="normal modes of a cms body")
    modal.add_argument("-n", type=COUNT, default=8, help="number of modes to report")
    modal.add_argument("--json", action="store_true", help="print JSON")
    modal.set_defaults(func=_modal)

    steady = sub.add_parser("steady", help="steady operating curve from BEM (rigid rotor)")
    steady.add_argument("turbine", help="shipped name or definition folder")
    steady.add_argument("--variant", help="named variant of the definition")
    steady.add_argument("--wind", help="HAWT: hub-height wind START:STOP:STEP or a number, "
                                       "within cut-in..cut-out [m/s] (default 3:25:1)")
    steady.add_argument("--high-induction", choices=list(HIGH_INDUCTION.names()),
                        help="HAWT: high-induction correction of the BEM (default buhl)")
    steady.add_argument("--tsr", help="VAWT: tip-speed ratios START:STOP:STEP "
                                      "(default 2:10:0.25)")
    steady.add_argument("--model", choices=list(STREAMTUBE_MODELS.names()),
                        help="VAWT: streamtube model (default dms; Keinan's modified model is "
                             "not available yet, docs/aero-vawt.md)")
    steady.add_argument("--json", action="store_true", help="print JSON")
    steady.add_argument("--plot", help="HAWT: PNG file for the power, thrust, pitch and speed "
                                       "curves")
    steady.set_defaults(func=_steady)

    camp = sub.add_parser("campbell", help="whole-turbine Campbell diagram (CSV and PNG)")
    camp.add_argument("turbine", help="shipped name or definition folder")
    camp.add_argument("--variant", help="named variant of the definition")
    camp.add_argument("--rpm-max", type=POSITIVE, default=12.0, help="highest rotor speed [rpm]")
    camp.add_argument("--rpm-step", type=POSITIVE, default=1.0, help="speed step [rpm]")
    camp.add_argument("--blade-model", choices=["beam", "cms", "rigid"], default="cms",
                      help="blade body model")
    camp.add_argument("--tower-model", choices=["beam", "cms"], default="cms",
                      help="tower body model")
    camp.add_argument("-n", type=COUNT, default=12, help="modes per speed")
    camp.add_argument("--out", required=True, help="output folder")
    camp.set_defaults(func=_campbell)

    tab = sub.add_parser("tables", help="VAWT: azimuth x wind load tables from the streamtube "
                                        "model (CSV, aero/tables.py format)")
    tab.add_argument("turbine", help="shipped name or definition folder (kind: vawt)")
    tab.add_argument("--variant", help="named variant of the definition")
    tab.add_argument("--wind", default="4:25:1", help="wind speeds START:STOP:STEP [m/s]")
    tab.add_argument("--omega", type=POSITIVE, help="rotor speed [rad/s] (default 0.83)")
    tab.add_argument("--tsr", type=POSITIVE, help="instead of --omega: tip-speed ratio on the "
                                                  "largest radius, omega = tsr V / R")
    tab.add_argument("--azimuth-points", type=_number(int, 4, even=True), default=72,
                     help="azimuths per revolution (even, >= 4; 72 = 5 deg)")
    tab.add_argument("--out", required=True, help="CSV file to write")
    tab.set_defaults(func=_tables)

    tq = sub.add_parser("torque", help="VAWT: D2.6 imposed-rotation torque extraction and "
                                       "constant-torque check, per blade model")
    tq.add_argument("turbine", help="shipped name or definition folder (kind: vawt)")
    tq.add_argument("--variant", help="named variant, e.g. stiff")
    tq.add_argument("--wind", type=POSITIVE, default=12.5, help="wind speed [m/s]")
    tq.add_argument("--omega", type=POSITIVE, default=0.83, help="rotor speed [rad/s]")
    tq.add_argument("--blades", default="rigid,cms", help="comma-separated: rigid, cms, beam")
    tq.add_argument("--loads", choices=["tables", "streamtube"], default="tables",
                    help="tabulated loads (validated) or live streamtube loads")
    tq.add_argument("--unsteady", choices=list(UNSTEADY_MODELS.names()), default="none",
                    help="unsteady section aerodynamics of live loads (--loads streamtube): "
                         "Wagner lag and apparent mass (attached), and separation dynamics "
                         "(dynamic-stall)")
    tq.add_argument("--table", help="load-table CSV (default: generated from the streamtube "
                                    "model for this wind and speed)")
    tq.add_argument("--table-convention", choices=["flexrotor", "d26"], default="flexrotor",
                    help="azimuth convention of --table")
    tq.add_argument("--frame", choices=["deformed", "undeformed"], default="deformed",
                    help="frame the tabulated loads act in")
    tq.add_argument("--h", type=POSITIVE, default=None,
                    help="time step [s] (default 0.04; 0.02 for beam blades or live loads)")
    tq.add_argument("--max-revolutions", type=COUNT, default=40,
                    help="limit of imposed revolutions while waiting for a periodic response")
    tq.add_argument("--out", help="folder for histories, torque-vs-azimuth CSV and PNG figures")
    tq.add_argument("--json", action="store_true", help="print JSON")
    tq.set_defaults(func=_torque)

    run = sub.add_parser("run", help="run one load case file (YAML; loads/cases.py)")
    run.add_argument("case", help="case file")
    run.add_argument("--out", required=True, help="output folder (channels.parquet, summary.json)")
    run.add_argument("--force", action="store_true",
                     help="overwrite the results of an earlier run in --out")
    run.set_defaults(func=_run)

    bat = sub.add_parser("batch", help="run a case matrix on a local pool or a Dask cluster")
    bat.add_argument("matrix", help="case file with a sweep")
    bat.add_argument("--out", required=True, help="output folder: one sub-folder per case")
    bat.add_argument("--workers", type=COUNT, help="local processes (default: CPU count)")
    bat.add_argument("--timeout", type=POSITIVE, help="wall-time limit per case [s] (local)")
    bat.add_argument("--force", action="store_true",
                     help="run every case again (default: skip those completed with the same "
                          "configuration and package version)")
    bat.add_argument("--retries", type=_number(int, 0), default=0,
                     help="Dask: retries of a case whose worker died")
    bat.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. "
                                         "tcp://host:8786")
    bat.set_defaults(func=_batch)
    for command in sub.choices.values():
        command.add_argument("--quiet", action="store_true",
                             help="no progress bars or messages on stderr (warnings and "
                                  "errors are still printed)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Exit codes: 0 done; 1 a run failed at run time (diverged, interrupted, a failed case
    in a batch; what was computed is kept); 2 an input error (one line on stderr naming the
    option, file or field)."""
    args = build_parser().parse_args(argv)
    # Ctrl-C (SIGINT) stops a run or a batch and keeps its results, also when the launcher
    # started us with SIGINT ignored (background jobs of a script inherit that)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return args.func(args)
    except DefinitionError as exc:
        print(f"flexrotor: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:        # flexrotor info ... | head: the reader left, nothing lost
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
