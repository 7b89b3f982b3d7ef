"""Options of the flexible bodies (:class:`BodyOptions`) and their defaults."""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from ...errors import DefinitionError

BODY_MODELS = ("rigid", "beam", "ancf", "cms")
DEFAULT_DAMPING = MappingProxyType({"flap": 0.005, "edge": 0.005, "torsion": 0.005,
                                    "fore-aft": 0.01, "side-side": 0.01, "axial": 0.005,
                                    "other": 0.005})
#: defaults chosen by the convergence study in ``benchmarks/convergence.py``
DEFAULT_ELEMENTS = {"beam": 32, "ancf": 16}
DEFAULT_MODES = {"blade": 8, "tower": 8}


@dataclass(frozen=True)
class BodyOptions:
    """How to build a flexible body.

    Parameters
    ----------
    model : {'rigid', 'beam', 'ancf', 'cms'}
    n_elements : int, optional
        Beam/ANCF elements (default 32 / 16).
    n_modes : int, optional
        Fixed-interface modes of a ``cms`` body (default 8 for blades and towers).
    fe_elements : int
        Elements of the project beam FE that a ``cms`` body is reduced from.
    damping : mapping of str to float
        Modal damping ratios [-] by mode family (``flap``, ``edge``, ``torsion``, ``fore-aft``,
        ``side-side``, ``axial``, ``other``). ``beam`` and ``ancf`` bodies meet them at the
        first mode of each family (stiffness-proportional per direction).
    reference_speed_rad_s : float
        Rotor speed [rad/s] at which the ``cms`` geometric stiffness is evaluated.
    static_modes : bool
        Add static correction shapes for uniform flap, edge and torsion loading to a ``cms``
        blade's basis (distributed aerodynamic loads then deflect it like the full FE).
    static_order : int
        With ``static_modes``: also shapes for loads varying as (s/L)^k, k < static_order
        (3 shapes per order); 1 = uniform only.
    foreshortening : bool
        Give a ``cms`` blade's station positions and velocities the second-order axial
        shortening of its deflection (see :class:`Foreshortening`). Without it the linear
        modal kinematics move the tip of a prebent blade outward as it bends.
    mode_damping : tuple of float
        ``cms`` only: damping ratios [-] of the body's first modes in frequency order (its
        reduced modes, at the reference speed), overriding the family values for those modes.
    shear_centre : bool, optional
        Blades: torsion about the definition's shear centre (True) or about the elastic centre
        (False). Default: True for ``cms`` (and ``rigid``); ``beam`` and ``ancf`` cannot carry
        the offset (Exudyn rejects coupled section stiffness) and refuse True. ``cms`` with
        False is the same structural model as ``beam``, for comparisons.
    """

    model: str = "cms"
    n_elements: int | None = None
    n_modes: int | None = None
    fe_elements: int = 40
    damping: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_DAMPING))
    reference_speed_rad_s: float = 0.0
    static_modes: bool = True
    static_order: int = 1
    foreshortening: bool = True
    mode_damping: tuple = ()
    shear_centre: bool | None = None

    def __post_init__(self):
        if self.model not in BODY_MODELS:
            raise DefinitionError(f"unknown option; choose one of {list(BODY_MODELS)}", None,
                                  "model", self.model)
        if self.shear_centre is not None and not isinstance(self.shear_centre, bool):
            raise DefinitionError("expected true, false or none", None, "shear_centre",
                                  self.shear_centre)
        if self.shear_centre and self.model in ("beam", "ancf"):
            raise DefinitionError(f"{self.model} bodies cannot carry a shear-centre offset; use "
                                  "cms", None, "shear_centre", self.shear_centre)
        for name in ("n_elements", "n_modes"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, int) or v < 1):
                raise DefinitionError("must be a positive integer", None, name, v)
        unknown = set(self.damping) - set(DEFAULT_DAMPING)
        if unknown:
            raise DefinitionError(f"unknown mode family; use {sorted(DEFAULT_DAMPING)}", None,
                                  "damping", sorted(unknown)[0])
        for k, v in self.damping.items():
            if not (0 <= v < 1):
                raise DefinitionError("damping ratio must lie in 0..1", None, f"damping.{k}", v)
        for i, v in enumerate(self.mode_damping):
            if not (isinstance(v, (int, float)) and 0 <= v < 1):
                raise DefinitionError("damping ratio must lie in 0..1", None,
                                      f"mode_damping[{i}]", v)
        object.__setattr__(self, "mode_damping", tuple(float(v) for v in self.mode_damping))
        merged = dict(DEFAULT_DAMPING)
        merged.update(self.damping)
        object.__setattr__(self, "damping", MappingProxyType(merged))


