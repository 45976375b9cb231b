"""Kinematics errors: no joint solution, target outside the work envelope."""

from __future__ import annotations

from lightgrasp.errors import LightgraspError


class NoSolutionError(LightgraspError):
    """No joint configuration reaches the requested pose (or none within the limits)."""


class OutOfEnvelopeError(NoSolutionError):
    """A TCP target lies outside the configured work envelope.

    ``axis`` is "x", "y" or "z", ``value`` the offending coordinate (metres, arm base
    frame) and ``limits`` the allowed ``(min, max)``.
    """

    def __init__(self, axis: str, value: float, limits: tuple[float, float]) -> None:
        self.axis = axis
        self.value = float(value)
        self.limits = (float(limits[0]), float(limits[1]))
        super().__init__(
            f"no possible solutions: TCP {axis} = {self.value:.4f} m is outside the work "
            f"envelope [{self.limits[0]:.4f}, {self.limits[1]:.4f}] m (arm base frame)"
        )
