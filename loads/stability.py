"""Aeroelastic modes of a HAWT blade linearised at an operating point (frozen wake).

The structure is blade k's reduced (``cms``) model, M q'' + D q' + K q = Q; the aerodynamic
generalised forces Q of the live BEM coupling are differentiated by finite differences in the
modal coordinates (aerodynamic stiffness) and velocities (aerodynamic damping) with the
induced velocities held (a frozen wake: fine for modes well above the dynamic-inflow time
constants, i.e. all blade modes). Not included: the floating frame's gyroscopic (Coriolis)
coupling and the other blades, hub and tower. Checked against the free decay of the time
domain in tests/test_coupling.py (docs/aero-hawt.md).
"""
from __future__ import annotations

import copy

import numpy as np
import pandas as pd


def blade_aeroelastic_modes(model, coupling, blade: int = 0, n_modes: int = 8,
                            eps_q: float = 1e-4, eps_v: float = 1e-3,
                            aero_stiffness: bool = True) -> pd.DataFrame:
    """Frequencies [Hz] and damping ratios [-] of blade ``blade`` at the model's current state.

    Parameters
    ----------
    model : turbines.structure.hawt.TurbineModel
        Run to the operating point (``cms`` blades).
    coupling : loads.hawt.AeroCoupling
        Its coupling (aerodynamic model and wind); its state is not changed.
    n_modes : int
        Modes returned, lowest frequency first.
    eps_q, eps_v : float
        Finite-difference steps in the modal coordinates [-] and velocities [1/s].
    aero_stiffness : bool
        Include the aerodynamic stiffness (False: aerodynamic damping only).

    Returns
    -------
    DataFrame with ``frequency_hz``, ``damping_ratio``, ``structural_frequency_hz``,
    ``structural_damping_ratio`` (the blade without aerodynamics), ``family`` (of the nearest
    structural mode); ``attrs['units']``. Overdamped modes (damping ratio >= 1, real
    eigenvalues: the first flap mode above rated) are not rows; ``attrs['overdamped_modes']``
    counts them.
    """
    M, D, K, families = model.blade_modal_system(blade)
    st = model.blade_state_arrays()
    t, hub, axis = model.time, model.hub_position(), model.shaft_axis
    wind = coupling.wind

    def modal_force(dq=None, dqd=None):
        s = model.blade_states_perturbed(blade, dq, dqd)
        pos, rot, vel = st.position.copy(), st.rotation.copy(), st.velocity.copy()
        pos[blade], rot[blade], vel[blade] = s.position, s.rotation, s.velocity
        f, m = copy.deepcopy(coupling.aero).loads(t, wind.velocity(pos, t), pos, rot, vel, hub,
                                                  axis, wind.hub_speed(t))
        return model.blade_modal_loads(blade, f[blade], m[blade])

    nm = len(M)
    Q0 = modal_force()
    Ka, Da = np.zeros((nm, nm)), np.zeros((nm, nm))
    for j in range(nm):
        e = np.zeros(nm)
        e[j] = 1.0
        if aero_stiffness:
            Ka[:, j] = -(modal_force(dq=eps_q * e) - Q0) / eps_q
        Da[:, j] = -(modal_force(dqd=eps_v * e) - Q0) / eps_v
    f_s, z_s, _ = _modes(M, D, K)
    f_a, z_a, n_real = _modes(M, D + Da, K + Ka)
    n = min(n_modes, len(f_a))
    near = [int(np.argmin(abs(f_s - f))) for f in f_a[:n]]
    # the body's family labels belong to its undamped reduced modes, in frequency order
    f_undamped = np.sqrt(np.maximum(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real),
                                    0.0)) / (2 * np.pi)
    label = [families[int(np.argmin(abs(f_undamped - f_s[i])))] for i in near]
    df = pd.DataFrame({"frequency_hz": f_a[:n], "damping_ratio": z_a[:n],
                       "structural_frequency_hz": f_s[near], "structural_damping_ratio": z_s[near],
                       "family": label})
    df.attrs["units"] = {"frequency_hz": "Hz", "damping_ratio": "-",
                         "structural_frequency_hz": "Hz", "structural_damping_ratio": "-"}
    df.attrs["overdamped_modes"] = n_real // 2
    return df


def _modes(M, D, K):
    """Damped modes of M q'' + D q' + K q = 0: frequencies |lambda| / 2 pi [Hz] and damping
    ratios -Re(lambda) / |lambda| of the oscillating modes, by frequency, and the number of
    real eigenvalues (overdamped motion)."""
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    n_real = int((np.abs(lam.imag) <= 1e-9).sum())
    lam = lam[lam.imag > 1e-9]
    lam = lam[np.argsort(np.abs(lam))]
    return np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam), n_real
