"""The pure definition layer: turbine definitions (typed, validated), their files and schema,
blade geometry and every frame transformation (:mod:`.frames`). numpy, pandas and YAML only:
no Exudyn, so :mod:`aero` can use it."""
from .turbine import Blade, Layout, Material, Operation, Polar, RigidBody, Tower, TurbineDefinition

__all__ = ["Blade", "Layout", "Material", "Operation", "Polar", "RigidBody", "Tower",
           "TurbineDefinition"]
