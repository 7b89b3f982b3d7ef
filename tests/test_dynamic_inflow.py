"""Oye's dynamic-inflow filter against its analytic step response."""
import numpy as np

from aero.bem import RotorGeometry
from aero.coupling import UnsteadyBEM


def test_oye_filter_follows_the_analytic_step_response(iwt):
    """A step dW in the quasi-steady induced velocity at t = 0: Oye's two first-order stages
    W_int + tau1 W_int' = W_qs + k tau1 W_qs', W + tau2 W' = W_int (k = 0.6) give
    W_int = W0 + dW (1 - (1 - k) e^(-t/tau1)) and
    W = W0 + dW (1 - c e^(-t/tau1) - (1 - c) e^(-t/tau2)), c = (1 - k) tau1 / (tau1 - tau2),
    with tau1 = 1.1 R / V0 at small induction and tau2 = (0.39 - 0.26 (r/R)^2) tau1. The
    filter's stepping (h = 0.02 s) stays within 0.5 % of dW of it over 90 s at every station
    (measured 0.08 %)."""
    rotor = RotorGeometry.from_turbine(iwt)
    bem = UnsteadyBEM(rotor, "oye")
    n = len(rotor.chord)
    shape = (3, n)
    radius = np.broadcast_to(np.linspace(5.0, rotor.tip_radius - 1.0, n), shape).copy()
    Vx = np.full(shape, 1e6)          # a = W / Vx ~ 0: tau1 takes its small-induction value
    V0 = 10.0
    W0, dW = np.zeros((*shape, 2)), np.zeros((*shape, 2))
    dW[..., 0], dW[..., 1] = 2.0, -0.3
    target = {"W": W0}
    bem._target = lambda *args: target["W"]
    bem.W, bem.W_int = W0.copy(), W0.copy()
    dummy = np.zeros(shape)
    bem._update_induction(0.0, dummy, dummy, dummy, Vx, dummy, radius, V0)
    target["W"] = W0 + dW
    tau1 = 1.1 * rotor.tip_radius / V0
    tau2 = (0.39 - 0.26 * (radius / rotor.tip_radius) ** 2) * tau1
    c = 0.4 * tau1 / (tau1 - tau2)
    h, worst = 0.02, 0.0
    for k in range(1, 4501):
        t = k * h
        bem._update_induction(t, dummy, dummy, dummy, Vx, dummy, radius, V0)
        shape_t = 1 - c * np.exp(-t / tau1) - (1 - c) * np.exp(-t / tau2)
        worst = max(worst, float(np.abs(bem.W - (W0 + dW * shape_t[..., None])).max()
                                 / np.abs(dW).max()))
    assert worst < 0.005
    # and it ends at the new quasi-steady value
    np.testing.assert_allclose(bem.W, W0 + dW, atol=0.01 * np.abs(dW).max())
