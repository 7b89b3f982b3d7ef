"""Eigen-analysis of an assembled Exudyn system: system matrices, damped modes with coordinates
held, and mode-family labels of a body's share of the kinetic energy. It builds no bodies, so
the builders (damping calibration) and :mod:`.modal` both use it."""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
import scipy.linalg

from .reduction import number_labels


@dataclass(frozen=True)
class Mode:
    """One mode: ``label`` (e.g. 'flap 1'), undamped natural frequency [Hz], damping ratio [-]."""

    label: str
    frequency_hz: float
    damping_ratio: float

    def as_dict(self) -> dict:
        return {"label": self.label, "frequency_hz": self.frequency_hz,
                "damping_ratio": self.damping_ratio}


def solver_settings(h=0.01, end=1.0):
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = int(round(end / h))
    s.timeIntegration.endTime = end
    s.timeIntegration.generalizedAlpha.spectralRadius = 0.7
    s.timeIntegration.newton.useModifiedNewton = True
    s.timeIntegration.newton.relativeTolerance = 1e-7
    s.timeIntegration.newton.absoluteTolerance = 1e-2   # [N]: residuals scale with EA ~ 1e10 N
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.solution.file.write = False
    s.show.computationTime = False
    s.show.statistics = False
    return s


def node_coordinates(mbs, nodes) -> list[int]:
    out = []
    for n in nodes:
        out += list(mbs.systemData.GetNodeLTGODE2(n))
    return out


def system_matrices(mbs):
    """Mass, stiffness, damping (ODE2, dense) and the constraint Jacobian C_q at the initial
    state, obtained from Exudyn's static solver as ``ComputeODE2Eigenvalues`` does (done here
    because its complex branch fails with ``constrainedCoordinates`` in 1.13.6)."""
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.staticSolver.verboseMode = 0
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, settings)
    n, n_ae = solver.GetODE2size(), solver.GetAEsize()
    solver.ComputeMassMatrix(mbs)
    M = np.array(solver.GetSystemMassMatrix())
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=-1, scalarFactor_ODE2_t=0,
                                  scalarFactor_ODE1=0)
    K = np.array(solver.GetSystemJacobian())[:n, :n]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=0, scalarFactor_ODE2_t=-1,
                                  scalarFactor_ODE1=0)
    D = np.array(solver.GetSystemJacobian())[:n, :n]
    Cq = np.zeros((0, n))
    if n_ae:
        solver.ComputeJacobianAE(mbs, scalarFactor_ODE2=1.0, scalarFactor_ODE2_t=0.0,
                                 scalarFactor_ODE1=0.0, velocityLevel=False)
        Cq = np.array(solver.GetSystemJacobian())[n:n + n_ae, :n]
    solver.FinalizeSolver(mbs, settings)
    return M, K, D, Cq


def complex_modes(mbs, fixed: list[int], n: int):
    """Damped modes with ``fixed`` ODE2 coordinates held and the system's constraints enforced
    (null-space projection): (omega_n [rad/s], zeta, displacement eigenvectors (n_coords, n))."""
    M, K, D, Cq = system_matrices(mbs)
    size = M.shape[0]
    rows = [Cq, np.eye(size)[fixed]] if fixed else [Cq]
    C = np.vstack(rows)
    C = C[np.abs(C).sum(1) > 0]
    if len(C):
        _, sv, vt = np.linalg.svd(C)
        rank = int((sv > 1e-10 * sv.max()).sum())
        N = vt[rank:].T
    else:
        N = np.eye(size)
    Mr, Kr, Dr = (N.T @ A @ N for A in (M, K, D))
    nf = N.shape[1]
    # generalised state-space form: a (nearly) singular mass (ANCF slopes) gives infinite roots
    A = np.block([[np.zeros((nf, nf)), np.eye(nf)], [-Kr, -Dr]])
    B = np.block([[np.eye(nf), np.zeros((nf, nf))], [np.zeros((nf, nf)), Mr]])
    lam, vec = scipy.linalg.eig(A, B)
    keep = np.isfinite(lam) & (lam.imag > 1e-6) & (np.abs(lam) < 1e6)
    lam, vec = lam[keep], vec[:nf, keep]
    order = np.argsort(np.abs(lam))[:n]
    lam, vec = lam[order], vec[:, order]
    wn = np.abs(lam)
    return wn, -lam.real / wn, N @ vec



BLADE_PARTS = ("edge", "flap", "axial", "torsion")      # body x, y, z translation; rotation
TOWER_PARTS = ("fore-aft", "side-side", "axial", "torsion")


def family(mbs, body, M, v, parts) -> str:
    """Mode family by kinetic-energy share: translations along the body axes (x, y, z) and
    rotational coordinates (torsion; bending rotary inertia is small in comparison)."""
    if body.model == "cms":
        idx = list(mbs.systemData.GetNodeLTGODE2(body.modal_node))
        u = body.basis @ v[idx]                       # complex for rotating (gyroscopic) modes
        Mu = body.fe.M @ u
        e = np.real(np.conj(u) * Mu).reshape(-1, 6)
        tang = body.fe.frame[:, :, 2]
        rot = u.reshape(-1, 6)[:, 3:]
        tors = np.real(np.sum(np.conj((rot * tang).sum(1))
                              * (Mu.reshape(-1, 6)[:, 3:] * tang).sum(1)))
        energy = [e[:, 0].sum(), e[:, 1].sum(), e[:, 2].sum(), tors]
    else:
        R = current_body_rotation(mbs, body)
        energy = np.zeros(4)
        for n in body.nodes:
            c = list(mbs.systemData.GetNodeLTGODE2(n))
            u = R.T @ v[c[:3]]
            m = np.real(np.diag(M)[c[:3]]).mean()
            energy[:3] += m * np.abs(u) ** 2
            r = v[c[3:]]
            energy[3] += np.real(np.conj(r) @ M[np.ix_(c[3:], c[3:])] @ r)
    return parts[int(np.argmax(energy))]


def current_body_rotation(mbs, body):
    """Orientation (global <- body frame) of a node-based body in the linearisation state."""
    now = np.asarray(mbs.GetNodeOutput(body.nodes[0], exu.OutputVariableType.RotationMatrix,
                                       configuration=exu.ConfigurationType.Initial)).reshape(3, 3)
    return now @ body.root_rotation_ref.T @ body.body_rotation_ref


def root_nodes(body):
    if body.model == "cms":
        return [body.node]
    return [body.nodes[0]]



def assembled_modes(mbs, body, n_modes: int, parts=BLADE_PARTS, extra_fixed=()) -> list[Mode]:
    """Damped modes of the assembled ``mbs`` with ``body``'s root coordinates (and
    ``extra_fixed`` ODE2 coordinates) held, labelled by ``body``'s kinetic-energy shares."""
    fixed = node_coordinates(mbs, root_nodes(body)) + list(extra_fixed)
    M = system_matrices(mbs)[0]
    wn, zeta, disp = complex_modes(mbs, fixed, n_modes)
    families = [family(mbs, body, M, disp[:, k], parts) for k in range(len(wn))]
    return [Mode(lab, float(w / (2 * np.pi)), float(z))
            for lab, w, z in zip(number_labels(families), wn, zeta)]
