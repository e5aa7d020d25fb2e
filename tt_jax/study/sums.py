"""Sums and small least-squares fits whose last bit depends only on the values, never on their order or on the
machine.

Why not NumPy's: `np.linalg.lstsq` (and `np.dot`, and `np.linalg.norm` of a vector) go through the machine's
BLAS and LAPACK, whose kernel OpenBLAS picks for the CPU at run time (with or without fused multiply-add, with
another blocking), so the same rows gave 91 floats of `docs/results/evidence/evidence.json` other last digits
on another machine. A NumPy sum is pairwise in the order of the array, so shuffled rows change it.

Here every sum is `math.fsum` (correctly rounded, hence the same for any order of its terms), every product and
quotient is one IEEE 754 operation in Python, and the normal equations are solved by Gaussian elimination in a
fixed order: the same values give the same bits on any machine.
"""

from __future__ import annotations

import math

import numpy as np


def mean(values) -> float:
    """The mean, correctly rounded sum over n; nan for no values."""
    v = np.asarray(values, float).ravel()
    return math.fsum(v.tolist()) / len(v) if len(v) else float("nan")


def least_squares(X, y) -> list[float]:
    """The coefficients b minimising |y - X b|^2, X [n, p] with n >= p and full column rank, from the normal
    equations (X'X) b = X'y. The columns are centred on their correctly rounded means first (the constant column,
    if any, is left as it is), which keeps X'X well conditioned for the few columns this project fits.
    Raises ValueError for a rank-deficient X: one whose elimination meets a pivot below RANK_TOLERANCE times the
    largest diagonal entry of X'X (a relative test, as LAPACK's rank by rcond, on the squared condition number
    the normal equations carry), so a column that is a combination of the others in all but its rounding, a
    label confounded with the generation, is refused, not fitted to a large arbitrary coefficient."""
    X, y = np.asarray(X, float), np.asarray(y, float)
    n, p = X.shape
    if len(y) != n or n < p:
        raise ValueError(f"least_squares: X is {n}x{p} and y has {len(y)} values; need n = len(y) >= p")
    constant = [bool(np.all(X[:, j] == X[0, j])) and X[0, j] != 0 for j in range(p)]
    centred = any(constant)  # without a constant column, centring would change the model
    centre = [mean(X[:, j]) if centred and not constant[j] else 0.0 for j in range(p)]
    cols = [(X[:, j] - centre[j]).tolist() for j in range(p)]
    ys = y.tolist()
    A = [[math.fsum(a * b for a, b in zip(cols[i], cols[j])) for j in range(p)] for i in range(p)]
    r = [math.fsum(a * b for a, b in zip(cols[i], ys)) for i in range(p)]
    b = _solve(A, r)
    # undo the centring: y = sum_j b_j (x_j - c_j) + ... moves sum_j b_j c_j into the constant column
    shift = math.fsum(b[j] * centre[j] for j in range(p))
    for j in range(p):
        if constant[j]:
            b[j] -= shift / float(X[0, j])
            break
    return [float(v) for v in b]


RANK_TOLERANCE = 1e-10  # relative to X'X's largest diagonal entry: cond(X)^2 up to 1e10, cond(X) up to 1e5


def _solve(A: list[list[float]], r: list[float]) -> list[float]:
    """A x = r by Gaussian elimination with partial pivoting (the first largest pivot, so ties break the same way)."""
    p = len(r)
    scale = max(abs(A[i][i]) for i in range(p))
    A = [row[:] + [r[i]] for i, row in enumerate(A)]
    for k in range(p):
        pivot = max(range(k, p), key=lambda i: abs(A[i][k]))
        if abs(A[pivot][k]) <= RANK_TOLERANCE * scale:
            raise ValueError("least_squares: X is rank-deficient")
        A[k], A[pivot] = A[pivot], A[k]
        for i in range(k + 1, p):
            f = A[i][k] / A[k][k]
            A[i] = [a - f * c for a, c in zip(A[i], A[k])]
    x = [0.0] * p
    for k in reversed(range(p)):
        x[k] = (A[k][p] - math.fsum(A[k][j] * x[j] for j in range(k + 1, p))) / A[k][k]
    return x
