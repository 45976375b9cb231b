"""DH chains: standard vs modified (the paper's Table 1), validation, forward_all."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lightgrasp.errors import InputError
from lightgrasp.kinematics import (
    UR16E,
    DHChain,
    dh_forward,
    dh_forward_all,
    forward,
    forward_all,
    modified_from_standard,
)

HALF_PI = math.pi / 2

# The paper's Table 1 in the modified (Craig) form: row i holds a_{i-1}, alpha_{i-1}, d_i.
PAPER_MODIFIED = DHChain(
    a=(0.0, 0.0, -0.4784, -0.36, 0.0, 0.0),
    alpha=(0.0, HALF_PI, 0.0, 0.0, HALF_PI, -HALF_PI),
    d=(0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655),
    theta_offset=(0.0,) * 6,
    convention="modified",
)


def test_paper_modified_table_gives_the_standard_flange() -> None:
    # Standard a_6 = alpha_6 = 0, so no fixed tail follows joint 6 in the modified form.
    rng = np.random.default_rng(11)
    for q in rng.uniform(-2 * np.pi, 2 * np.pi, (300, 6)):
        np.testing.assert_allclose(dh_forward(PAPER_MODIFIED, q), forward(q), atol=1e-12)


def test_modified_from_standard_is_the_paper_table() -> None:
    assert modified_from_standard(UR16E.chain) == PAPER_MODIFIED


def test_modified_from_standard_refuses_a_tail() -> None:
    chain = DHChain((0.0, 0.1), (0.0, 0.3), (0.0, 0.0), (0.0, 0.0))
    with pytest.raises(InputError, match="tail"):
        modified_from_standard(chain)


def test_theta_offset_shifts_the_joint() -> None:
    off = (0.1, -0.2, 0.3, 0.0, 0.5, -0.6)
    c = UR16E.chain
    shifted = DHChain(c.a, c.alpha, c.d, off)
    q = np.array([0.2, -1.0, 1.1, 0.3, -0.4, 0.9])
    np.testing.assert_allclose(dh_forward(shifted, q), forward(q + np.array(off)), atol=1e-14)


def test_forward_all_chains_to_forward() -> None:
    q = np.array([0.4, -1.3, 1.2, -0.2, 0.8, -2.0])
    frames = forward_all(q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_array_equal(frames[0], np.eye(4))
    np.testing.assert_allclose(frames[6], forward(q), atol=1e-14)
    np.testing.assert_allclose(frames, dh_forward_all(UR16E.chain, q), atol=1e-15)
    assert frames[1][2, 3] == pytest.approx(0.1807)  # shoulder height d1


def test_forward_all_at_zero_matches_ur_geometry() -> None:
    f = forward_all(np.zeros(6))
    # UR zero pose: arm stretched along base -x, shoulder offset along -y
    np.testing.assert_allclose(f[6][:3, 3], [-0.8384, -0.2907, 0.06085], atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"a": (0.0,), "alpha": (0.0, 0.0), "d": (0.0,), "theta_offset": (0.0,)}, "alpha"),
        ({"a": (), "alpha": (), "d": (), "theta_offset": ()}, "at least one"),
        ({"a": (math.nan,), "alpha": (0.0,), "d": (0.0,), "theta_offset": (0.0,)}, "NaN"),
        (
            {"a": (0.0,), "alpha": (0.0,), "d": (0.0,), "theta_offset": (0.0,),
             "convention": "craig"},
            "convention",
        ),
    ],
)  # fmt: skip
def test_dhchain_rejects_bad_tables(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        DHChain(**kwargs)


@pytest.mark.parametrize(
    ("q", "match"), [(np.zeros(5), "6 joint angles"), ([0, 0, 0, 0, 0, np.inf], "NaN or inf")]
)
def test_forward_rejects_bad_joints(q: object, match: str) -> None:
    with pytest.raises(InputError, match=match):
        forward(q)  # type: ignore[arg-type]
