"""Recursive least squares readout (Degrave et al. 2015, Sec. III.B), O(N^2) per update.

The paper's update, with x = x_rls(t), y = y(t):

    L = P x / (1 + x' P x)
    P <- P - P x x' P / (1 + x' P x)
    e = y - W x                  (a priori error, W before the update)
    W <- W + e L'

P starts as the identity and W as zeros (`p0` scales the start, P = p0 I: beyond the paper, a ridge
penalty 1/p0 on W). P is symmetric, so only its upper triangle is stored, packed
column by column (BLAS 'U' packed layout, N(N+1)/2 doubles). One update is one symmetric packed
matrix-vector product (BLAS dspmv) and one symmetric rank-1 update of the triangle (BLAS dspr): about
N^2 multiply-adds in all, half the memory traffic of the dense `P -= outer(k, Px)` form, no N^3 step,
and P stays exactly symmetric by construction.

`PanelRLS` does the same update in one sweep over P per step (the rank-1 update of one step fused with
the product of the next), for the largest N; `DenseRLS` is the plain numpy reference.
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import blas

from .errors import LocolabError



def _guarded_denominator(x: np.ndarray, px: np.ndarray, updates: int) -> float:
    """1 + x'Px, or RLSDiverged when P x is non-finite or P lost positive definiteness."""
    denom = 1.0 + float(x @ px)
    if not np.isfinite(denom) or denom <= 0.0 or not np.all(np.isfinite(px)):
        raise RLSDiverged(
            f"RLS update {updates}: P became non-finite or lost positive definiteness "
            f"(1 + x'Px = {denom!r}); learning stopped instead of producing NaN gaits")
    return denom

class RLSDiverged(LocolabError, FloatingPointError):
    """An RLS update produced a non-finite or non-positive quantity; learning is stopped."""


def _guarded_error(e: np.ndarray, updates: int) -> np.ndarray:
    """The a priori error e = y - W x, or RLSDiverged when it is non-finite (a NaN target, or W gone
    non-finite), before it can reach W."""
    if not np.all(np.isfinite(e)):
        raise RLSDiverged(
            f"RLS update {updates}: the a priori error y - W x is non-finite at output "
            f"{int(np.argmax(~np.isfinite(e)))}; learning stopped instead of producing NaN gaits")
    return e


def check_p0(p0) -> float:
    """P's start scale p0 (P = p0 I): a finite number > 0; the paper's is 1."""
    if isinstance(p0, bool) or not isinstance(p0, (int, float, np.integer, np.floating)) \
            or not np.isfinite(p0) or p0 <= 0:
        raise ValueError(f"RLS: the start scale p0 of P = p0 I must be a finite number > 0, got {p0!r}")
    return float(p0)


def _check_vector(name: str, v: np.ndarray, n: int) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (n,):
        raise ValueError(f"RLS: {name} has shape {v.shape}, expected ({n},)")
    if not np.all(np.isfinite(v)):
        bad = int(np.argmax(~np.isfinite(v)))
        raise ValueError(f"RLS: {name} contains a non-finite value at index {bad} ({v[bad]})")
    return v


class RLS:
    """RLS readout with M outputs from N inputs; P kept as a packed upper triangle.

    n_in: N (input length, bias included by the caller); n_out: M; p0: P starts as p0 I (the paper: 1).
    """

    def __init__(self, n_in: int, n_out: int, p0: float = 1.0):
        if int(n_in) < 1 or int(n_out) < 1:
            raise ValueError(f"RLS: n_in and n_out must be >= 1, got {n_in}, {n_out}")
        self.n_in, self.n_out = int(n_in), int(n_out)
        n = self.n_in
        self.ap = np.zeros(n * (n + 1) // 2)
        j = np.arange(n)
        self.ap[j * (j + 1) // 2 + j] = check_p0(p0)   # P = p0 I
        self.W = np.zeros((self.n_out, n))           # W = 0
        self.updates = 0

    def predict(self, x: np.ndarray) -> np.ndarray:
        return self.W @ x

    def update(self, x: np.ndarray, y: np.ndarray, *, check: bool = True) -> np.ndarray:
        """One RLS step on input x (N,) and target y (M,); returns the a priori error y - W x.

        Raises RLSDiverged (with the step number) instead of letting P or W turn non-finite.
        """
        if check:
            x = _check_vector("input x", x, self.n_in)
            y = _check_vector("target y", y, self.n_out)
        n = self.n_in
        px = blas.dspmv(n, 1.0, self.ap, x)                      # P x, O(N^2/2) reads
        denom = _guarded_denominator(x, px, self.updates)
        e = _guarded_error(y - self.W @ x, self.updates)
        self.ap = blas.dspr(n, -1.0 / denom, px, self.ap, overwrite_ap=1)   # P -= Px x'P / denom
        self.W += np.outer(e, px / denom)                         # W += e L'
        self.updates += 1
        return e

    @property
    def P(self) -> np.ndarray:
        """The full symmetric precision matrix (a copy, N x N)."""
        return unpack_upper(self.ap, self.n_in)


def unpack_upper(ap: np.ndarray, n: int) -> np.ndarray:
    """Full symmetric matrix from BLAS 'U' packed storage."""
    r, c = np.tril_indices(n)          # packed order: column j = r, row i = c <= j
    out = np.empty((n, n))
    out[c, r] = ap
    out[r, c] = ap
    return out


class DenseRLS:
    """Reference: the same update with a dense P and `P -= outer(k, Px)` (numpy only)."""

    def __init__(self, n_in: int, n_out: int, p0: float = 1.0):
        self.n_in, self.n_out = int(n_in), int(n_out)
        self.P = np.eye(self.n_in) * check_p0(p0)
        self.W = np.zeros((self.n_out, self.n_in))

    def update(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        px = self.P @ x
        denom = 1.0 + float(x @ px)
        k = px / denom
        e = y - self.W @ x
        self.P -= np.outer(k, px)
        self.W += np.outer(e, k)
        return e


class PanelRLS:
    """The same RLS with one pass over P per step instead of two.

    The upper triangle of P is stored as column panels of width nb (panel p: rows 0..j1, columns j0..j1,
    C order, so every block below is a Fortran-contiguous view BLAS can update in place). The rank-1
    update of step t is kept pending (c, k) and applied panel by panel in the same sweep that computes
    P x for step t+1, while the panel is in cache (BLAS dsyr/dger for the update, dsymv/dgemv for the
    product). W is exact after every step; `P` applies the pending update when read.
    """

    def __init__(self, n_in: int, n_out: int, nb: int = 64, p0: float = 1.0):
        if int(n_in) < 1 or int(n_out) < 1:
            raise ValueError(f"RLS: n_in and n_out must be >= 1, got {n_in}, {n_out}")
        self.n_in, self.n_out, self.nb = int(n_in), int(n_out), int(nb)
        n = self.n_in
        self.bounds = [(j0, min(n, j0 + self.nb)) for j0 in range(0, n, self.nb)]
        p0 = check_p0(p0)
        self.panels = []
        for j0, j1 in self.bounds:
            a = np.zeros((j1, j1 - j0))
            a[np.arange(j0, j1), np.arange(j1 - j0)] = p0             # P = p0 I
            self.panels.append(a)
        self.W = np.zeros((self.n_out, n))                          # W = 0
        self._c = 0.0
        self._k = np.zeros(n)
        self.updates = 0

    def predict(self, x: np.ndarray) -> np.ndarray:
        return self.W @ x

    def update(self, x: np.ndarray, y: np.ndarray, *, check: bool = True) -> np.ndarray:
        if check:
            x = _check_vector("input x", x, self.n_in)
            y = _check_vector("target y", y, self.n_out)
        c, k = self._c, self._k
        px = np.zeros(self.n_in)
        for (j0, j1), a in zip(self.bounds, self.panels):
            D = a[j0:j1].T                      # diagonal block, transposed: its lower triangle is valid
            if c:
                blas.dsyr(-c, k[j0:j1], lower=1, a=D, overwrite_a=1)
            px[j0:j1] += blas.dsymv(1.0, D, x[j0:j1], lower=1)
            if j0:
                RT = a[:j0].T                   # rows 0..j0 of the panel, transposed
                if c:
                    blas.dger(-c, k[j0:j1], k[:j0], a=RT, overwrite_a=1)
                px[:j0] += blas.dgemv(1.0, RT, x[j0:j1], trans=1)
                px[j0:j1] += blas.dgemv(1.0, RT, x[:j0])
        denom = _guarded_denominator(x, px, self.updates)
        e = _guarded_error(y - self.W @ x, self.updates)
        self.W += np.outer(e, px / denom)
        self._c, self._k = 1.0 / denom, px
        self.updates += 1
        return e

    @property
    def P(self) -> np.ndarray:
        n = self.n_in
        out = np.zeros((n, n))
        for (j0, j1), a in zip(self.bounds, self.panels):
            out[:j1, j0:j1] = a
        out -= self._c * np.outer(self._k, self._k)
        iu = np.triu_indices(n, 1)
        out[(iu[1], iu[0])] = out[iu]
        return out
