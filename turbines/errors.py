"""Errors raised for bad turbine definitions.

Every error names where the bad value came from (file and field) and the value itself, so that a
user can fix the input without reading a traceback.
"""
from __future__ import annotations


class DefinitionError(ValueError):
    """A turbine definition (YAML or CSV) is missing, malformed or physically invalid.

    Parameters
    ----------
    message : str
        What is wrong.
    source : str, optional
        File (or logical location) the value came from.
    field : str, optional
        Dotted field name or ``column[row]`` of the bad value.
    value : object, optional
        The offending value.
    """

    def __init__(self, message: str, source: str | None = None, field: str | None = None,
                 value: object = None):
        self.source, self.field, self.value = source, field, value
        parts = []
        if source:
            parts.append(str(source))
        if field:
            parts.append(f"field '{field}'")
        if value is not None:
            parts.append(f"value {value!r}")
        where = ", ".join(parts)
        super().__init__(f"{where}: {message}" if where else message)


class RunError(RuntimeError):
    """A component failed while a simulation ran (a controller library returned an error):
    the run stops there, keeps what it computed and reports the failure as its status."""
