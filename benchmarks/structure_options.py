"""Exudyn's solver options on the flexible IWT-7.5-164 structure (not a test).

The structure alone (cms blades and tower, gravity, 10 rpm imposed, no aerodynamics, channels
at 10 Hz) is integrated for ``--duration`` s with each variant of the simulation settings of
``SimulationModel.settings`` (generalized-alpha rho_inf 0.6, modified Newton, relative
tolerance 1e-6, absolute 1 N, sparse solver, 2 threads). Per variant: simulated s per wall
s (best of ``--repeats``), Newton iterations per step and Jacobian updates (Exudyn's solver
statistics, ``df.attrs['solver']``), and the largest deviation of any channel from a
reference (full Newton to 1e-10) as a fraction of that channel's range over the run.

Run: python benchmarks/structure_options.py [--h 0.04] [--duration 10] [--repeats 2] [--json]
"""
import argparse
import json
import time

import exudyn as exu
import numpy as np

from loads.build import build
from loads.hawt import steady_wind

N = "timeIntegration.newton."
GA = "timeIntegration.generalizedAlpha."
ND = N + "numericalDifferentiation."
#: name -> settings changed from the default (dotted paths of exu.SimulationSettings)
VARIANTS = {
    "default": {},
    "relative tolerance 1e-5": {N + "relativeTolerance": 1e-5},
    "relative tolerance 1e-4": {N + "relativeTolerance": 1e-4},
    "relative tolerance 1e-3": {N + "relativeTolerance": 1e-3},
    "absolute tolerance 10 N": {N + "absoluteTolerance": 10.0},
    "Jacobian update at contractivity 0.2": {N + "modifiedNewtonContractivity": 0.2},
    "Jacobian every step": {N + "modifiedNewtonJacUpdatePerStep": True},
    "full Newton": {N + "useModifiedNewton": False},
    "numerical system Jacobian": {ND + "doSystemWideDifferentiation": True},
    "dense solver": {"linearSolver.solverType": exu.LinearSolverType.EXUdense},
    "1 thread": {"parallel.numberOfThreads": 1},
    "rho_inf 0.8": {GA + "spectralRadius": 0.8},
}
REFERENCE = {N + "useModifiedNewton": False, N + "relativeTolerance": 1e-10,
             N + "absoluteTolerance": 1e-4}


def run(options, h, duration):
    out_dt = 0.1 if abs(round(0.1 / h) * h - 0.1) < 1e-9 else 2 * h
    model, _ = build(steady_wind(wind_speed=11.0, rotor_speed_rpm=10.0, duration=duration,
                                 output_dt=out_dt, h=h))
    model.solver_options = dict(options)
    t0 = time.perf_counter()
    df = model.run(duration, h=h, output_dt=out_dt)
    return time.perf_counter() - t0, df


def deviation(df, ref):
    """Largest |channel - reference| over the run / the reference's range, and its channel."""
    worst = (0.0, "")
    for c in ref.columns:
        if c == "time" or not np.issubdtype(ref[c].dtype, np.number):
            continue
        r, d = ref[c].to_numpy(), df[c].to_numpy()
        span = np.ptp(r) + 1e-9 * np.abs(r).max() + 1e-30
        worst = max(worst, (float(np.abs(d - r).max() / span), c))
    return worst


def measure(h=0.04, duration=10.0, repeats=2, names=None):
    _, ref = run(REFERENCE, h, duration)
    rows = []
    for name in names or VARIANTS:
        wall, df = min((run(VARIANTS[name], h, duration) for _ in range(repeats)),
                       key=lambda r: r[0])
        st = df.attrs["solver"]
        dev, channel = deviation(df, ref)
        rows.append({"variant": name, "sim_per_wall": duration / wall,
                     "newton_per_step": st["newton_iterations"] / max(st["steps"], 1),
                     "jacobians": st["jacobians"], "max_deviation": dev,
                     "worst_channel": channel})
    return {"h": h, "duration_s": duration, "repeats": repeats, "rows": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.04, help="time step [s]")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=2, help="runs per variant (best kept)")
    ap.add_argument("--variant", action="append", choices=list(VARIANTS),
                    help="only these variants (repeatable)")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args(argv)
    out = measure(args.h, args.duration, args.repeats, args.variant)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"IWT-7.5-164 structure only (cms blades and tower, gravity, 10 rpm), h = {args.h:g} "
          f"s, {args.duration:g} s, best of {args.repeats}; deviation: against full Newton to "
          "1e-10, share of the channel's range")
    print(f"{'variant':38s} {'sim s/wall s':>12s} {'Newton/step':>11s} {'Jacobians':>9s} "
          f"{'max deviation':>13s}  channel")
    for r in out["rows"]:
        print(f"{r['variant']:38s} {r['sim_per_wall']:12.1f} {r['newton_per_step']:11.2f} "
              f"{r['jacobians']:9d} {r['max_deviation']:13.1e}  {r['worst_channel']}")


if __name__ == "__main__":
    main()
