"""Optional compiled loops (numba, the ``fast`` extra) shared by the kernel modules
(:mod:`aero.kernels`, :mod:`turbines.structure.bodies.kernels`).

A kernel module writes its loops as plain Python functions over arrays and scalars and lists
their names; :func:`compile_loops` replaces them in the module's namespace by their numba
versions at the first call (numba is imported there, so that processes that never call a
kernel do not pay for loading it), cached on disk, with IEEE semantics for 0/0 and x/0 (on
which the numpy code they replicate relies).
"""
from __future__ import annotations

import importlib.util

#: numba is installed (the kernels can run)
AVAILABLE = importlib.util.find_spec("numba") is not None


def compile_loops(namespace: dict, names) -> None:
    """Replace the functions ``names`` in ``namespace`` (a module's ``globals()``) by their
    compiled versions, once."""
    if namespace.get("_loops_compiled"):
        return
    import numba  # the optional 'fast' extra
    for name in names:
        namespace[name] = numba.njit(cache=True, error_model="numpy")(namespace[name])
    namespace["_loops_compiled"] = True
