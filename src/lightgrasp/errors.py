"""Typed exceptions shared by every layer.

Every error a user can cause derives from :class:`LightgraspError`; the CLI turns
these into one line on stderr and exit code 2. Errors about bad values also derive
from :class:`ValueError` so generic callers can catch them the usual way.
"""

from __future__ import annotations


class LightgraspError(Exception):
    """Base class of all errors raised on purpose by lightgrasp."""


class InputError(LightgraspError, ValueError):
    """An argument, array or file does not have the expected shape, type or range."""


class ConfigError(InputError):
    """A YAML configuration is invalid; the message names the offending key."""


class DepthError(InputError):
    """No valid depth where one is needed (NaN, zero, out of range)."""


class PerceptionError(LightgraspError):
    """Detection, segmentation or pose estimation could not give a usable result."""


class NoGraspError(PerceptionError):
    """No feasible grasp exists for the object; ``reason`` says why."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class ModelNotInstalledError(LightgraspError):
    """A perception model file is missing."""
