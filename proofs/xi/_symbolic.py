"""Small helpers for symbolic matrices (sympy): matrices of independent symbols, Kronecker
products, stacked block vectors and the entry of a ``1 x 1`` matrix."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.matrices import kronecker_product


def sym_matrix(name: str, r: int, c: int) -> sp.Matrix:
    """A matrix of independent real symbols ``name_ij``."""
    return sp.Matrix(r, c, lambda i, j: sp.Symbol(f"{name}_{i + 1}{j + 1}", real=True))


def sym_symmetric(name: str, d: int) -> sp.Matrix:
    """A symmetric matrix of real symbols."""
    return sp.Matrix(d, d, lambda i, j: sp.Symbol(f"{name}_{min(i, j) + 1}{max(i, j) + 1}", real=True))


def kron(A: sp.MatrixBase, B: sp.MatrixBase) -> sp.Matrix:
    return sp.Matrix(kronecker_product(sp.Matrix(A), sp.Matrix(B)))


def block_vec(blocks: Sequence[sp.Matrix]) -> sp.Matrix:
    return sp.Matrix.vstack(*blocks)


def scalar(M: sp.MatrixBase) -> sp.Expr:
    """The single entry of a 1 x 1 matrix."""
    assert M.shape == (1, 1), M.shape
    return M[0, 0]
