"""Checks and conversions between NumPy arrays and the native module's lists."""

import numpy as np


def tensor(name, value):
    """One tensor ``[xx, yy, xy]`` as a list of three finite floats."""
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must be one tensor [xx, yy, xy] (shape (3,)), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} is not finite: {a.tolist()}")
    return a.tolist()


def tensors(name, value):
    """A batch of tensors: an array of shape ``(n, 3)`` (or one tensor, as
    ``(1, 3)``), and whether a single tensor was given."""
    a = np.asarray(value, dtype=float)
    single = a.ndim == 1
    if single:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (3,) or (n, 3), got shape {np.shape(value)}")
    bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
    if bad.size:
        raise ValueError(f"{name} is not finite in row {int(bad[0])}: {a[bad[0]].tolist()}")
    return a, single


def matrix(name, value):
    """A 3x3 matrix as a list of rows."""
    a = np.asarray(value, dtype=float)
    if a.shape != (3, 3):
        raise ValueError(f"{name} must be a 3x3 matrix in Mandel components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} is not finite")
    return a.tolist()


def direction(name, value):
    """A direction ``[d, s, q]`` as a list of three floats."""
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must be [d, s, q] components (shape (3,)), got shape {a.shape}")
    return a.tolist()
