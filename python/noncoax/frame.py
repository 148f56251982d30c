"""The frame ``(d, s, q)`` of a stress and the split of a tensor into its
coaxial and non-coaxial parts.

``d = δ/√2`` is the isotropic direction, ``s`` the direction of the
deviatoric stress, ``q`` the deviatoric direction at 45° to it: a stress
increment along ``q`` turns the principal axes and leaves ``p`` and ``q``
unchanged to first order. ``A_d = A:d`` and so on (tensor double
contraction), so that ``A = A_d·d + A_s·s + A_q·q``.
"""

from dataclasses import dataclass

import numpy as np

from . import _native
from ._arrays import tensor, tensors


@dataclass(frozen=True)
class Frame:
    """The unit tensors of the frame of a stress, as ``[xx, yy, xy]``."""

    d: np.ndarray
    s: np.ndarray
    q: np.ndarray


def frame(sigma):
    """The frame ``(d, s, q)`` of the stress ``sigma``. An isotropic stress
    has no ``s``: ``ValueError``."""
    d, s, q = _native.stress_basis(tensor("sigma", sigma))
    return Frame(np.array(d), np.array(s), np.array(q))


def _map(fn, name, sigma, a):
    sig = tensor("sigma", sigma)
    rows, single = tensors(name, a)
    out = np.array([fn(sig, r) for r in rows.tolist()])
    return out[0] if single else out


def components(sigma, a):
    """``[A_d, A_s, A_q]`` of the tensor ``a`` (or of each row of an
    ``(n, 3)`` array) on the frame of ``sigma``."""
    return _map(_native.components, "a", sigma, a)


def from_components(sigma, c):
    """The tensor ``[xx, yy, xy]`` of the components ``c = [A_d, A_s, A_q]``
    (or of each row) on the frame of ``sigma``."""
    return _map(_native.from_components, "c", sigma, c)


def split(sigma, a):
    """``(a_p, a_q)``: the coaxial (in-plane, on ``d`` and ``s``) and the
    non-coaxial (out-of-plane, on ``q``) parts of ``a`` with ``sigma``;
    ``a = a_p + a_q``."""
    sig = tensor("sigma", sigma)
    rows, single = tensors("a", a)
    parts = [_native.split(sig, r) for r in rows.tolist()]
    p = np.array([x[0] for x in parts])
    q = np.array([x[1] for x in parts])
    return (p[0], q[0]) if single else (p, q)
