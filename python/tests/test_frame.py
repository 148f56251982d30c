"""The frame (d, s, q) and the split, against values worked by hand."""

import math

import numpy as np
import pytest

import noncoax

A = 1 / math.sqrt(2)


def ddot(a, b):
    """Tensor double contraction of [xx, yy, xy] components."""
    return a[0] * b[0] + a[1] * b[1] + 2 * a[2] * b[2]


def test_the_frame_of_a_stress_with_axes_on_x_and_y():
    # σ = diag(−0.7, −1.3): p = 1, s = σ + p·δ = diag(0.3, −0.3).
    f = noncoax.frame([-0.7, -1.3, 0.0])
    assert f.d == pytest.approx([A, A, 0.0], abs=1e-15)
    assert f.s == pytest.approx([A, -A, 0.0], abs=1e-15)
    # q = s × d in Mandel components is [0, 0, 1]: the tensor xy = 1/√2.
    assert f.q == pytest.approx([0.0, 0.0, A], abs=1e-15)


def test_the_frame_turns_with_the_stress():
    # The same stress turned by 30°: each unit tensor turns with it.
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    sigma = [-1.0 + 0.3 * c, -1.0 - 0.3 * c, 0.3 * s]
    f = noncoax.frame(sigma)
    assert f.s == pytest.approx([A * c, -A * c, A * s], abs=1e-15)
    assert f.q == pytest.approx([-A * s, A * s, A * c], abs=1e-15)
    for u in (f.d, f.s, f.q):
        assert ddot(u, u) == pytest.approx(1.0, abs=1e-15)
    assert ddot(f.d, f.s) == pytest.approx(0.0, abs=1e-15)
    assert ddot(f.s, f.q) == pytest.approx(0.0, abs=1e-15)


def test_components_split_and_back():
    sigma = [-0.8, -1.2, 0.1]
    rng = np.random.default_rng(3)
    a = rng.normal(size=(20, 3))
    c = noncoax.components(sigma, a)
    f = noncoax.frame(sigma)
    for row, comp in zip(a, c):
        assert comp == pytest.approx([ddot(row, f.d), ddot(row, f.s), ddot(row, f.q)], abs=1e-14)
    assert noncoax.from_components(sigma, c) == pytest.approx(a, abs=1e-14)
    p, q = noncoax.split(sigma, a)
    assert p + q == pytest.approx(a, abs=1e-14)
    # The non-coaxial part is the q component alone.
    assert q == pytest.approx(c[:, 2:3] * f.q, abs=1e-14)
    one_p, one_q = noncoax.split(sigma, a[0])
    assert one_p.shape == (3,) and one_q.tolist() == q[0].tolist()


def test_bad_input_is_refused_by_name():
    with pytest.raises(ValueError, match="sigma"):
        noncoax.frame([-1.0, -1.0])
    with pytest.raises(ValueError, match="a is not finite in row 1"):
        noncoax.components([-0.8, -1.2, 0.1], [[0.0, 0.0, 0.0], [0.0, float("nan"), 0.0]])
    # An isotropic stress has no deviatoric direction.
    with pytest.raises(ValueError, match="isotropic"):
        noncoax.frame([-1.0, -1.0, 0.0])
