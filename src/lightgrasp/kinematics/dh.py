"""Denavit-Hartenberg chains in the standard and the modified (Craig) convention.

Standard DH, link i (frame i-1 -> frame i): ``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.
Modified DH, link i: ``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``; the tuples of a
modified chain hold ``a_{i-1}`` and ``alpha_{i-1}`` at index i-1. In both, the joint
angle enters as ``theta_i = q_i + theta_offset_i``.

Regrouping the standard product
``[Rz Tz][Tx(a_1) Rx(alpha_1)] [Rz Tz][Tx(a_2) Rx(alpha_2)] ...`` shows that the same arm in
the modified form has ``a_{i-1} = a_{i-1}^std`` (with ``a_0 = alpha_0 = 0``) and leaves a
fixed tail ``Tx(a_n) Rx(alpha_n)`` after the last joint; :func:`modified_from_standard`
builds that chain and requires the tail to be the identity (true for every UR arm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from lightgrasp.errors import InputError

Convention = Literal["standard", "modified"]


@dataclass(frozen=True)
class DHChain:
    """A serial chain of revolute joints described by DH parameters (metres, radians)."""

    a: tuple[float, ...]
    alpha: tuple[float, ...]
    d: tuple[float, ...]
    theta_offset: tuple[float, ...]
    convention: Convention = "standard"
    _arrays: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.convention not in ("standard", "modified"):
            raise InputError(
                f"DH convention must be 'standard' or 'modified', got {self.convention!r}"
            )
        n = len(self.a)
        if n == 0:
            raise InputError("a DH chain needs at least one joint")
        arrays = []
        for name in ("a", "alpha", "d", "theta_offset"):
            values = tuple(float(v) for v in getattr(self, name))
            if len(values) != n:
                raise InputError(f"DH {name} has {len(values)} values, expected {n} (len(a))")
            if not all(math.isfinite(v) for v in values):
                raise InputError(f"DH {name} contains NaN or inf: {values}")
            object.__setattr__(self, name, values)
            arrays.append(np.array(values))
        a, alpha, d, offset = arrays
        ca, sa = np.cos(alpha), np.sin(alpha)
        # link_i = K0 + cos(theta_i) Kc + sin(theta_i) Ks (constant (n, 4, 4) arrays)
        K0, Kc, Ks = (np.zeros((n, 4, 4)) for _ in range(3))
        K0[:, 3, 3] = 1.0
        if self.convention == "standard":
            Kc[:, 0, 0], Kc[:, 0, 3], Kc[:, 1, 1], Kc[:, 1, 2] = 1.0, a, ca, -sa
            Ks[:, 0, 1], Ks[:, 0, 2], Ks[:, 1, 0], Ks[:, 1, 3] = -ca, sa, 1.0, a
            K0[:, 2, 1], K0[:, 2, 2], K0[:, 2, 3] = sa, ca, d
        else:
            Kc[:, 0, 0], Kc[:, 1, 1], Kc[:, 2, 1] = 1.0, ca, sa
            Ks[:, 0, 1], Ks[:, 1, 0], Ks[:, 2, 0] = -1.0, ca, sa
            K0[:, 0, 3], K0[:, 1, 2], K0[:, 1, 3] = a, -sa, -sa * d
            K0[:, 2, 2], K0[:, 2, 3] = ca, ca * d
        object.__setattr__(self, "_arrays", (offset if offset.any() else None, K0, Kc, Ks))

    @property
    def n_joints(self) -> int:
        return len(self.a)


def check_joints(q: object, n: int = 6, *, name: str = "q") -> np.ndarray:
    """Return joint angles ``q`` as a float (n,) array after checking shape and values."""
    arr = np.asarray(q, dtype=float)
    if arr.shape != (n,):
        raise InputError(f"{name} must have {n} joint angles (radians), got shape {arr.shape}")
    if not math.isfinite(arr.sum()) and not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or inf: {arr.tolist()}")
    return arr


def link_transforms(chain: DHChain, Q: np.ndarray) -> np.ndarray:
    """Per-link transforms, frame i -> frame i-1, for joint arrays ``Q`` (..., n).

    Returns (..., n, 4, 4); ``out[..., i]`` is ``frame{i+1}2frame{i}``. No validation.
    """
    offset, K0, Kc, Ks = chain._arrays
    theta = np.asarray(Q, dtype=float)
    if offset is not None:
        theta = theta + offset
    return K0 + np.cos(theta)[..., None, None] * Kc + np.sin(theta)[..., None, None] * Ks


def chain_product(links: np.ndarray) -> np.ndarray:
    """Product of the link transforms along axis -3: (..., n, 4, 4) -> (..., 4, 4).

    Multiplies neighbouring pairs in one batched matmul per level (3 matmuls for 6).
    """
    n = links.shape[-3]
    if n == 1:
        return links[..., 0, :, :]
    out = chain_product(links[..., 0 : n - 1 : 2, :, :] @ links[..., 1:n:2, :, :])
    return out @ links[..., n - 1, :, :] if n % 2 else out


def dh_forward(chain: DHChain, q: np.ndarray) -> np.ndarray:
    """Forward kinematics: last DH frame -> base frame (4, 4) for joint angles ``q``."""
    return chain_product(link_transforms(chain, check_joints(q, chain.n_joints)))


def dh_forward_all(chain: DHChain, q: np.ndarray) -> np.ndarray:
    """``frame_i2base`` for i = 0..n (frame 0 = the base): shape (n + 1, 4, 4)."""
    links = link_transforms(chain, check_joints(q, chain.n_joints))
    out = np.empty((chain.n_joints + 1, 4, 4))
    out[0] = np.eye(4)
    for i in range(chain.n_joints):
        out[i + 1] = out[i] @ links[i]
    return out


def modified_from_standard(chain: DHChain) -> DHChain:
    """The same arm in the modified (Craig) convention, with identical last frame.

    Requires the standard chain's last ``a`` and ``alpha`` to be 0 (otherwise the last
    frame would need an extra fixed transform).
    """
    if chain.convention != "standard":
        raise InputError(f"expected a standard DH chain, got {chain.convention!r}")
    if chain.a[-1] != 0.0 or chain.alpha[-1] != 0.0:
        raise InputError(
            "the last link has a != 0 or alpha != 0: its modified form needs a fixed tail "
            f"transform (a = {chain.a[-1]}, alpha = {chain.alpha[-1]})"
        )
    return DHChain(
        a=(0.0, *chain.a[:-1]),
        alpha=(0.0, *chain.alpha[:-1]),
        d=chain.d,
        theta_offset=chain.theta_offset,
        convention="modified",
    )
