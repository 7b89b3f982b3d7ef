"""The VAWT commands of the command line: ``steady`` (operating curve of a streamtube
model), ``tables`` (load tables), ``torque`` (D2.6's imposed-rotation procedure) and the
rotor's modes at speed (``modal VAWT --component rotor``)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from aero.tables import read_load_tables, streamtube_tables
from aero.vawt import STREAMTUBE_MODELS, rotors_from_definition
from turbines import DefinitionError, load_turbine
from turbines.structure.bodies import BodyOptions
from turbines.structure.modal import tower_modes
from turbines.structure.vawt import rotor_top_mass
from turbines.structure.vawt_mass import arm_top_mass
from turbines.structure.vawt_modal import nearest_harmonic, response_modes, rotor_modes

from .build import check_table, torque_case
from .cli_args import _range, _writable_dir, _writable_file
from .config import (
    AeroConfig,
    DriveConfig,
    ProcedureConfig,
    RunConfig,
    StructureConfig,
    TurbineRef,
    WindConfig,
)
from .plots import speed_torque_plot, torque_azimuth_plot
from .procedures import compare_cases
from .progress import Bar, say
from .results import atomic_write_bytes, write_frame


def _steady_vawt(defn, args) -> int:
    rotors = rotors_from_definition(defn)
    omega = defn.rotor_speed_rpm * np.pi / 30
    R = defn.max_radius_m
    area = sum(r.swept_area for r in rotors)
    points = []
    tsrs = _range(args.tsr, "--tsr", 0.1, 50.0)
    bar = Bar(f"{args.model}", "point", quiet=args.quiet)
    solve = STREAMTUBE_MODELS.get(args.model)
    for tsr in tsrs:
        V = omega * R / tsr
        res = [solve(r, V, omega) for r in rotors]
        bar(len(points) + 1, len(tsrs))
        power = sum(r.power for r in res)
        points.append({"tsr": float(tsr), "wind_speed_m_s": V,
                       "cp": power / (0.5 * defn.air_density_kg_m3 * area * V**3),
                       "torque_Nm": sum(r.torque for r in res), "power_W": power,
                       "thrust_N": sum(r.thrust for r in res),
                       "converged_fraction": float(np.mean(np.concatenate(
                           [r.converged.ravel() for r in res])))})
    # no rotor extracts more than Betz's 16/27 of the wind's power: a model that says so is
    # outside its validity (APP2 has no self-induction, docs/aero-vawt.md)
    warnings = [f"Cp {p['cp']:.3f} at TSR {p['tsr']:g} exceeds the Betz limit 16/27 = 0.593: "
                f"the {args.model} model is outside its validity there"
                for p in points if p["cp"] > 16 / 27]
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.json:
        print(json.dumps({"model": args.model, "points": points, "warnings": warnings},
                         indent=2))
        return 0
    print(f"{defn.name}: {args.model}, {defn.rotor_speed_rpm:g} rpm, swept area {area:.1f} m^2")
    print(f"{'TSR':>6s} {'V [m/s]':>8s} {'Cp':>7s} {'Q [N m]':>10s} {'P [kW]':>8s} {'T [N]':>9s}")
    for p in points:
        print(f"{p['tsr']:6.2f} {p['wind_speed_m_s']:8.2f} {p['cp']:7.3f} {p['torque_Nm']:10.0f} "
              f"{p['power_W'] / 1e3:8.1f} {p['thrust_N']:9.0f}")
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
    with Bar(f"load tables ({args.model})", "solve", quiet=args.quiet) as bar:
        tabs = streamtube_tables(defn, _range(args.wind, "--wind", 0.5, 80.0, "m/s"),
                                 _omega_law(defn, args), n_azimuth=args.azimuth_points // 2,
                                 model=args.model, progress=bar)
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
                        unsteady=args.unsteady, streamtube_model=args.model),
        procedure=ProcedureConfig(kind="rigid-vs-flexible", max_revolutions=args.max_revolutions,
                                  min_revolutions=min(12, args.max_revolutions),
                                  average_revolutions=min(6, args.max_revolutions)),
        time_step_s=args.h,
        structure=StructureConfig(secondary_rotors=args.secondary_rotors,
                                  cross_arm=None if args.cross_arm == "rigid" else
                                  BodyOptions(model=args.cross_arm),
                                  vawt_tower=args.tower != "rigid",
                                  tower=BodyOptions(model="cms" if args.tower == "rigid"
                                                    else args.tower)))
    if args.secondary_rotors and not any(g.secondary_rotor for g in defn.groups):
        raise DefinitionError("the definition has no secondary_rotor entry", None,
                              "--secondary-rotors", defn.name)
    if args.cross_arm != "rigid" and defn.cross_arm is None:
        raise DefinitionError("the definition has no cross_arm section", None, "--cross-arm",
                              defn.name)
    if args.tower != "rigid" and defn.tower is None:
        raise DefinitionError("the definition has no tower section", None, "--tower",
                              defn.name)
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
            if r.ripple_run is not None:
                write_frame(r.ripple_run, out / f"ripple_{tag}.csv")
        torque_azimuth_plot({k: (r.torque_vs_azimuth, r.mean_torque_nm)
                             for k, r in results.items()}, out / "torque_vs_azimuth.png",
                            title=f"{defn.name}, {args.wind:g} m/s, {args.omega:g} rad/s")
        speed_torque_plot(results, out / "torque_speed_history.png")
        atomic_write_bytes(out / "summary.json", json.dumps({"results": rows}, indent=2).encode())
    # a run that diverged or could not be tuned: its status on stderr, exit 1 (what it
    # computed is in the output)
    failed = [(label, r.status) for label, r in results.items() if r.status != "completed"]
    for label, r in results.items():
        off_speed = r.ripple_speed_warning()
        if r.status == "completed" and r.ripple_status not in ("completed", "not run"):
            print(f"warning: {label}: periodic ripple not measured, its continued free run "
                  f"{r.ripple_status}", file=sys.stderr)
        elif r.status == "completed" and off_speed:
            print(f"warning: {label}: {off_speed}", file=sys.stderr)
    if args.json:
        print(json.dumps({"turbine": defn.name, "variant": defn.variant, "wind_m_s": args.wind,
                          "omega_rad_s": args.omega, "results": rows}, indent=2))
        return _report_failed(failed)
    print(f"{defn.name}{' (' + defn.variant + ')' if defn.variant else ''}: imposed-rotation "
          f"torque extraction at {args.wind:g} m/s, {args.omega:g} rad/s, {args.loads} loads "
          f"({args.model if args.table is None else args.table}, {args.frame} frame)")
    print(f"{'blades':10s} {'Q [kN m]':>10s} {'P [kW]':>9s} {'dP [%]':>7s} {'w [rad/s]':>10s} "
          f"{'ripple':>8s} {'periodic':>8s} {'revs':>5s} {'tip out up/low [m]':>19s}")
    for _, r in table.iterrows():
        print(f"{r['model']:10s} {r['mean_torque_Nm'] / 1e3:10.1f} {r['power_W'] / 1e3:9.1f} "
              f"{r['power_change_pct']:7.2f} {r['mean_speed_rad_s']:10.5f} "
              f"{r['speed_ripple_rad_s']:8.4f} {r['periodic_ripple_rad_s']:8.4f} "
              f"{r['revolutions']:5.1f} "
              f"{r['tip_out_upper_m']:9.2f} {r['tip_out_lower_m']:9.2f}"
              f"{'' if r['converged'] else '  (not converged)'}"
              f"{'' if r.get('periodic', True) else '  (imposed response not periodic)'}")
    for label, r in results.items():
        sec = r.secondary
        if sec is not None:
            print(f"{label}: secondary rotors at thrust coefficient "
                  f"{sec['thrust_coefficient']:.4f} (induction {sec['induction']:.3f}, gain "
                  f"{sec['torque_gain_Nm_s2']:.4g} N m s^2): thrust moment "
                  f"{sec['thrust_torque_Nm'] / 1e3:.1f} kN m, generators "
                  f"{sec['power_W'] / 1e3:.1f} kW of {r.power_w / 1e3:.1f} kW primary shaft "
                  f"power")
    return _report_failed(failed)


def _report_failed(failed) -> int:
    for label, status in failed:
        print(f"{label}: {status}", file=sys.stderr)
    return 1 if failed else 0


def rotor_modal(defn, args) -> int:
    """``flexrotor modal VAWT --component rotor``: the rotor's modes at speed (rotating
    frame) and each one's margin to the nearest harmonic nP."""
    if args.component == "tower":
        return _tower_modal(defn, args)
    if args.component not in (None, "rotor"):
        raise DefinitionError("a VAWT's components are its rotor (central body, blades, "
                              "point masses) and its tower: use --component rotor or tower",
                              None, "--component", args.component)
    if args.blade_model not in ("cms", "beam"):
        raise DefinitionError("the rotor modes need flexible blades (cms or beam)", None,
                              "--blade-model", args.blade_model)
    rpm = defn.rotor_speed_rpm if args.rpm is None else args.rpm
    opts = BodyOptions(model=args.blade_model, n_elements=args.elements, n_modes=args.modes)
    with Bar("rotor modes", "solve", quiet=args.quiet) as bar:
        bar(0, 1)
        # beams from their free response (two runs of 60 s: minutes), cms linearised
        find = response_modes if args.blade_model == "beam" and rpm > 0 else rotor_modes
        try:
            modes = find(defn, opts, omega_rad_s=rpm * np.pi / 30, n_modes=args.n)
        except RuntimeError as exc:       # the spin-up diverged or was interrupted
            print(f"flexrotor modal: error: {exc}", file=sys.stderr)
            return 1
        bar(1, 1)
    result = {"turbine": defn.name, "variant": defn.variant, "component": "rotor",
              "model": args.blade_model, "rpm": rpm, "omega_rad_s": rpm * np.pi / 30,
              "modes": [m.as_dict() for m in modes]}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    _print_modes(f"{defn.name} rotor ({args.blade_model} blades), {rpm:g} rpm "
                 f"({rpm * np.pi / 30:.3f} rad/s), rotating frame", result["modes"])
    return 0


def _print_modes(title: str, rows) -> None:
    """A table of modes (dicts with label, frequency_hz, damping_ratio, harmonic, margin)."""
    print(title)
    print(f"{'mode':28s} {'frequency [Hz]':>15s} {'damping [%]':>12s} {'nearest nP':>11s} "
          f"{'margin [%]':>11s}")
    for r in rows:
        near = f"{r['harmonic']}P" if r["harmonic"] else "-"
        margin = "-" if r["margin"] is None else f"{100 * r['margin']:.1f}"
        print(f"{r['label']:28s} {r['frequency_hz']:15.4f} {100 * r['damping_ratio']:12.3f} "
              f"{near:>11s} {margin:>11s}")


def _tower_modal(defn, args) -> int:
    """``flexrotor modal VAWT --component tower``: the definition's tower clamped at its base
    with the whole rotor as a rigid mass on top (the rotor locked), and each mode's margin
    to the rotor harmonics at the design speed (fixed frame: a symmetric rotor's hub loads
    repeat at its even harmonics)."""
    if defn.tower is None and defn.cross_arm is None:
        raise DefinitionError("the definition has no tower (its bearing is on the ground) and "
                              "no cross arm", None, "--component", "tower")
    if args.tower_model not in ("cms", "beam"):
        raise DefinitionError("a tower is a cms or beam body", None, "--tower-model",
                              args.tower_model)
    opts = BodyOptions(model=args.tower_model, n_elements=args.elements, n_modes=args.modes)
    with Bar("tower modes", "solve", quiet=args.quiet) as bar:
        bar(0, 2)
        modes = [] if defn.tower is None else \
            tower_modes(defn, opts, n_modes=args.n, top=rotor_top_mass(defn))
        bar(1, 2)
        # each cross-arm half clamped on the axis, its blades rigid on its tip, at rest
        arm = [] if defn.cross_arm is None else \
            tower_modes(defn, opts, n_modes=args.n, top=arm_top_mass(defn),
                        structure=defn.cross_arm)
        bar(2, 2)
    omega = defn.rotor_speed_rpm * np.pi / 30
    names = {"fore-aft": "vertical", "side-side": "in-plane"}

    def rows_of(ms, rename=False):
        out = []
        for m in ms:
            n, margin = nearest_harmonic(m.frequency_hz, omega)
            d = {**m.as_dict(), "harmonic": n, "margin": margin}
            if rename:
                fam, _, k = d["label"].rpartition(" ")
                d["label"] = f"{names.get(fam, fam)} {k}"
            out.append(d)
        return out
    rows, arm_rows = rows_of(modes), rows_of(arm, rename=True)
    result = {"turbine": defn.name, "variant": defn.variant, "component": "tower",
              "model": args.tower_model, "rpm": defn.rotor_speed_rpm, "modes": rows,
              "cross_arm_modes": arm_rows}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    if rows:
        _print_modes(f"{defn.name} tower ({args.tower_model}) with the rotor on top (locked); "
                     f"margins at {defn.rotor_speed_rpm:g} rpm", rows)
    if arm_rows:
        _print_modes(f"{defn.name} cross-arm half ({args.tower_model}) clamped on the axis, its "
                     f"blades rigid on its tip, at rest (rotating frame: margins at "
                     f"{defn.rotor_speed_rpm:g} rpm)", arm_rows)
    return 0
