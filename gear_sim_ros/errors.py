"""The project's exceptions, one per area."""

from __future__ import annotations


class GearSimError(Exception):
    """Base class of every error this package raises on purpose."""


class ParameterError(GearSimError, ValueError):
    """A parameter name, type or value the schema does not allow."""


class RecordingError(GearSimError):
    """A recording that cannot be written, read or recovered."""
