"""Convergence of the IWT-7.5-164 blade frequencies with element count (beam) and mode count
(cms), against the independent Timoshenko reference of the tests (400 elements).

Run: python benchmarks/convergence.py   (about a minute on 2 cores). Prints a table; the
defaults in turbines.structure.bodies (beam 32 elements, cms 10 modes + static shapes) come from it.
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference_beam import ReferenceBeam, blade_axis

from turbines import load_turbine
from turbines.structure.bodies import BodyOptions
from turbines.structure.modal import blade_modes


def row(name, f, ref, seconds):
    err = " ".join(f"{100 * (a / b - 1):+6.2f}" for a, b in zip(f, ref))
    print(f"{name:22s} " + " ".join(f"{v:7.4f}" for v in f) + f"   {err}   {seconds:5.1f} s")


def main():
    blade = load_turbine("iwt-7.5-164").blade
    ref = ReferenceBeam(blade_axis(blade, 400)).frequencies(8)[0]
    print("first 8 clamped-blade frequencies [Hz] and error against the reference [%]")
    print(f"{'reference (400 el.)':22s} " + " ".join(f"{v:7.4f}" for v in ref))
    for n in (8, 16, 24, 32, 48, 64):
        t = time.perf_counter()
        f = [m.frequency_hz for m in blade_modes(blade, BodyOptions(model="beam", n_elements=n))]
        row(f"beam {n} elements", f, ref, time.perf_counter() - t)
    for n in (4, 6, 8, 10, 12, 16):
        for static in (False, True):
            t = time.perf_counter()
            f = [m.frequency_hz for m in blade_modes(
                blade, BodyOptions(model="cms", n_modes=n, static_modes=static))]
            f = (f + [np.nan] * 8)[:8]
            row(f"cms {n} modes{' +static' if static else ''}", f, ref, time.perf_counter() - t)


if __name__ == "__main__":
    main()
