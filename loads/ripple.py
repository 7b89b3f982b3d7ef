"""The periodic speed ripple of the torque procedure's free rotor (:mod:`loads.procedures`,
step 4): the free run continued past the release transient against a generator law, and the
synchronous average of its revolutions.

The max - min of the speed over the procedure's free run holds the transient the release
starts (the free rotor's modes differ from the held one's; lightly damped edge modes ring for
7-12 revolutions), and under tabulated loads the free speed drifts (docs/xrotor.md, "Two
ripples"): the ripple to compare between models is measured here instead.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .post import azimuth_bins

#: relative speed error beyond which a periodic ripple is flagged
RIPPLE_SPEED_TOL = 0.01


class GeneratorLaw:
    """The load coupling, then the resistant torque Q_f (w / Omega)^2 of a generator law.

    Under tabulated loads the free speed is statically unstable (the flexible rotor's torque
    rises with its speed, e-folding in 15 revolutions for the off-harmonic cms rotor;
    docs/xrotor.md); a constant resistant torque lets the speed drift 1-2 % over the ripple
    revolutions. The law's slope 2 Q_f / Omega (17 MN m s at 7.1 MN m, six times that
    instability) holds the mean speed; against the 2P ripple it is a damper of c / (J 2 Omega)
    = 3 %, which changes the ripple's amplitude by 0.05 %."""

    def __init__(self, coupling, torque_nm, omega):
        self.coupling, self.k = coupling, torque_nm / omega**2

    def __call__(self, model, t):
        self.coupling(model, t)
        w = model.rotor_speed()
        model.set_resistant_torque(self.k * w * w)


def ripple_run(case, model, coupling, run, T, say, law=None):
    """The free run continued past the release transient: ``ripple_settle_revolutions`` with
    the blade damping raised ``ripple_damping`` times and lowered geometrically to nominal (the
    transient of the lightly damped edge modes decays in about one revolution instead of the
    7-12 its nominal damping takes; lowered slowly, the forced response follows), then
    ``ripple_revolutions`` at nominal damping; with ``law`` (a :class:`GeneratorLaw`) as the
    step hook instead of the constant resistant torque. A damping step the solver does not
    survive (the baseline beam's Newton iteration at 10x) is retried from the same state with
    its square root, down to nominal; an interrupted run is not. Returns (status, damping
    factor used, their records)."""
    n = case.ripple_settle_revolutions if case.blade != "rigid" else 0
    saved, saved_aero = model.save_state(), coupling.save_state()
    factor = case.ripple_damping if n else 1.0
    while True:
        status = "completed"
        for k in range(n):
            model.scale_blade_damping(factor ** (1 - k / n))
            status = run(T, integ=False, on_step=law)
            say(f"{case.blade}: ripple settling revolution {k + 1}/{n} (damping x{factor:.3g})")
            if status != "completed":
                break
        model.scale_blade_damping(1.0)
        # only a diverged step is retried: an interruption (Ctrl-C) stops here
        if not status.startswith("diverged") or factor <= 1.0:
            break
        factor = factor**0.5 if factor > 1.5 else 1.0
        say(f"{case.blade}: ripple settling {status}; again with damping x{factor:.3g}")
        model.restore_state(saved)
        coupling.restore_state(saved_aero)
    n_rec = len(model._records)
    if status == "completed":
        status = run((case.ripple_revolutions + 0.5) * T, integ=False, on_step=law)
        say(f"{case.blade}: {case.ripple_revolutions} revolutions of periodic ripple")
    return status, factor, model.results().iloc[n_rec:].reset_index(drop=True)


def periodic_ripple(free: pd.DataFrame, bin_deg: float = 5.0) -> float:
    """Max - min [rad/s] of the rotor speed's synchronous average: the records of the whole
    revolutions of ``free``, less their linear drift, averaged in azimuth bins of ``bin_deg``.
    A drift of the mean speed would otherwise add its rise over one revolution; a decaying
    transient at a blade mode's frequency, not a rotor harmonic, mostly
    averages out (what stays falls as 1 / revolutions: the free run is continued past it for
    this, :func:`ripple_run`)."""
    psi = np.unwrap(free["rotorAzimuth"].to_numpy(float))
    turns = int((psi[-1] - psi[0]) // (2 * np.pi)) if len(psi) else 0
    if turns < 1:
        return float("nan")
    rev = ((psi - psi[0]) // (2 * np.pi)).astype(int)
    whole = free[rev < turns].copy()
    t, w, rev = whole["time"].to_numpy(float), whole["rotorSpeed"].to_numpy(float), rev[rev < turns]
    if turns > 1:   # the drift from the revolution means (a periodic part has equal ones)
        t_rev = np.array([t[rev == k].mean() for k in range(turns)])
        w_rev = np.array([w[rev == k].mean() for k in range(turns)])
        whole["rotorSpeed"] = w - np.polyfit(t_rev, w_rev, 1)[0] * t
    mean = azimuth_bins(whole, "rotorSpeed", bin_deg=bin_deg)["rotorSpeed"]
    return float(mean.max() - mean.min())
