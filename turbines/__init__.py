"""Turbine definitions, data and (Exudyn) structural models.

Data flows one way: a :class:`TurbineDefinition` (this package, pure data) is turned into a
structural model, which is simulated by :mod:`loads`. This package never imports :mod:`aero` or
:mod:`loads`.
"""
from .definition.polar_files import load_polar_set
from .definition.store import list_turbines, load_turbine, resolve, save_turbine
from .definition.turbine import (
                         Blade,
                         Drivetrain,
                         Layout,
                         Material,
                         Operation,
                         Polar,
                         RigidBody,
                         Tower,
                         TurbineDefinition,
)
from .errors import DefinitionError

__all__ = ["Blade", "DefinitionError", "Drivetrain", "Layout", "Material", "Operation", "Polar",
           "RigidBody",
           "Tower", "TurbineDefinition", "list_turbines", "load_polar_set", "load_turbine",
           "resolve", "save_turbine"]
