"""Importers of other tools' turbine models into this package's definition format."""
