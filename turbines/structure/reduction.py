"""Craig-Bampton reduction of the project's beam FE and mode-family labels: pure numpy,
testable without Exudyn."""
from __future__ import annotations

import numpy as np

from .beamfe import BeamFE


def craig_bampton(fe: BeamFE, n_modes: int, interface: tuple[int, ...] = (),
                  static_loads: np.ndarray | None = None):
    """Craig-Bampton basis of a beam FE clamped at node 0: fixed-interface normal modes, a static
    constraint mode per interface DOF, and optional static correction shapes ``K^-1 B`` for load
    patterns ``B`` (n_dof, k), made mass-orthogonal to the rest (residual flexibility for
    distributed loads). Returns (T (n_dof, m), number of normal modes)."""
    clamped = (0, *tuple(interface))
    _, phi = fe.modes(clamped=clamped, n=n_modes)
    cols = [phi]
    free = fe.free_dofs((0,))
    if interface:
        bnd = np.concatenate([np.arange(6 * k, 6 * k + 6) for k in interface])
        inner = np.setdiff1d(free, bnd)
        psi = np.zeros((fe.n_dof, len(bnd)))
        psi[bnd] = np.eye(len(bnd))
        psi[inner] = -np.linalg.solve(fe.K[np.ix_(inner, inner)], fe.K[np.ix_(inner, bnd)])
        cols.append(psi)
    T = np.hstack(cols)
    if static_loads is not None:
        fr = fe.free_dofs(clamped)
        for b in np.asarray(static_loads).T:
            x = np.zeros(fe.n_dof)
            x[fr] = np.linalg.solve(fe.K[np.ix_(fr, fr)], b[fr])
            x -= T @ np.linalg.solve(T.T @ fe.M @ T, T.T @ fe.M @ x)      # M-orthogonal
            norm = np.sqrt(x @ fe.M @ x)
            if norm > 1e-12 * np.sqrt(abs(np.diag(fe.M)).sum()):
                T = np.hstack([T, (x / norm)[:, None]])
    return T, n_modes


def uniform_load_patterns(fe: BeamFE, order: int = 1) -> np.ndarray:
    """Nodal loads of flap (y_b), edge (x_b) force and torsion moment per length, uniform and,
    for ``order`` > 1, also varying as (s / L)^k, k < order, along the blade (3 order columns)."""
    B = np.zeros((fe.n_dof, 3 * order))
    seg = np.gradient(fe.arc)
    x = fe.arc / fe.arc[-1]
    for k in range(order):
        w = seg * x**k
        for i in range(fe.n_nodes):
            B[6 * i + 1, 3 * k] = w[i]
            B[6 * i + 0, 3 * k + 1] = w[i]
            B[6 * i + 3:6 * i + 6, 3 * k + 2] = w[i] * fe.frame[i][:, 2]
    return B



def blade_families(fe: BeamFE):
    """Label function for blade modes: kinetic-energy share in edge (x_b), flap (y_b), axial,
    torsion (rotation about the local tangent)."""
    def label(vectors_full):
        return [_blade_family(fe, v) for v in vectors_full.T]
    return label


def _energy_parts(fe: BeamFE, v, tangents):
    e = v * (fe.M @ v)
    e = e.reshape(-1, 6)
    rot = v.reshape(-1, 6)[:, 3:]
    Mrot = (fe.M @ v).reshape(-1, 6)[:, 3:]
    tors = np.sum((rot * tangents).sum(1) * (Mrot * tangents).sum(1))
    return e[:, 0].sum(), e[:, 1].sum(), e[:, 2].sum(), tors


def _blade_family(fe, v):
    t = fe.frame[:, :, 2]
    ex, ey, ez, et = _energy_parts(fe, v, t)
    parts = {"edge": ex, "flap": ey, "axial": ez, "torsion": et}
    return max(parts, key=parts.get)


def tower_families(fe: BeamFE):
    def label(vectors_full):
        out = []
        for v in vectors_full.T:
            ex, ey, ez, et = _energy_parts(fe, v, fe.frame[:, :, 2])
            parts = {"fore-aft": ex, "side-side": ey, "axial": ez, "torsion": et}
            out.append(max(parts, key=parts.get))
        return out
    return label


def number_labels(families) -> list[str]:
    """['flap', 'edge', 'flap'] -> ['flap 1', 'edge 1', 'flap 2']."""
    count: dict[str, int] = {}
    out = []
    for f in families:
        count[f] = count.get(f, 0) + 1
        out.append(f"{f} {count[f]}")
    return out


