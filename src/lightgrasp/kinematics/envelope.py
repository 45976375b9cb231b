"""Work envelope of the TCP in the arm base frame (the paper's "no possible solutions")."""

from __future__ import annotations

import numpy as np

from lightgrasp.config.robot import EnvelopeConfig
from lightgrasp.errors import InputError
from lightgrasp.kinematics.errors import OutOfEnvelopeError


def _check_point(P_tcp_base: np.ndarray) -> np.ndarray:
    P = np.asarray(P_tcp_base, dtype=float)
    if P.shape != (3,) or not np.all(np.isfinite(P)):
        raise InputError(f"TCP position must be 3 finite numbers (metres), got {P_tcp_base!r}")
    return P


def check_envelope(P_tcp_base: np.ndarray, envelope: EnvelopeConfig) -> None:
    """Raise :class:`OutOfEnvelopeError` for the first axis (x, y, z) out of its limits."""
    P = _check_point(P_tcp_base)
    for axis, value, limits in zip("xyz", P, (envelope.x, envelope.y, envelope.z), strict=True):
        if not limits[0] <= value <= limits[1]:
            raise OutOfEnvelopeError(axis, float(value), limits)


def within_envelope(P_tcp_base: np.ndarray, envelope: EnvelopeConfig) -> bool:
    """Whether the TCP position lies inside the envelope (limits included)."""
    try:
        check_envelope(P_tcp_base, envelope)
    except OutOfEnvelopeError:
        return False
    return True
