"""Rounding and exact projection: steps 2 and 3 of the rounding-projection method of Peyrl and
Parrilo ("Computing sum of squares decompositions with rational coefficients", Theoretical
Computer Science 409, 2008).

A numeric solution is rounded to the nearest multiple of ``10**-k`` (:func:`round_fraction`)
and projected *exactly* onto the affine constraints: symmetry ``X -> (X + X^T)/2`` and, for the
audits of given gains, the orthogonal (Frobenius) projection onto ``{R = R^T : B^T R = K_u}``
(:func:`project_onto_gain_constraint`).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from gpc_verify.exact.rational import FMat, inverse_rows, sym, to_fraction_matrix, zeros

__all__ = ["GainProjector", "ProjectionInfeasible", "project_onto_gain_constraint", "round_fraction",
           "round_matrix"]


class ProjectionInfeasible(ValueError):
    """The affine set ``{R = R^T : B^T R = K_u}`` is empty (exactly)."""


def round_fraction(x: Fraction, digits: int) -> Fraction:
    """The nearest multiple of ``10**-digits`` to ``x`` (denominator divides ``10**digits``)."""
    scale = 10**digits
    return Fraction(round(x * scale), scale)


def round_matrix(M: FMat, digits: int) -> FMat:
    """Every entry rounded by :func:`round_fraction`."""
    out = M.copy()
    for idx, x in enumerate(M.flat):
        out.flat[idx] = round_fraction(x, digits)
    return out


@dataclass
class GainProjector:
    """Orthogonal projection (Frobenius inner product on symmetric matrices) onto
    ``{R = R^T : B^T R = K}``, in exact rational arithmetic.

    ``R`` is parametrized by its upper triangle ``v`` (``v_ij``, ``i <= j``); the Frobenius norm
    is ``sum_i v_ii^2 + 2 sum_{i<j} v_ij^2 = v^T W v``. The constraint is ``C v = k``. The
    projection of ``v0`` is ``v0 - W^-1 C^T lam`` with ``(C W^-1 C^T) lam = C v0 - k`` (the normal
    equations), after reducing ``[C | k]`` to independent rows exactly (an inconsistent row
    means the affine set is empty).
    """

    n: int
    pairs: list[tuple[int, int]]
    C: list[list[Fraction]]  # independent rows
    k: list[Fraction]
    Winv: list[Fraction]
    Ginv: list[list[Fraction]]

    @classmethod
    def build(cls, B: FMat, K: FMat) -> GainProjector:
        n, p = B.shape
        pairs = [(i, j) for i in range(n) for j in range(i, n)]
        col = {pr: c for c, pr in enumerate(pairs)}
        rows: list[list[Fraction]] = []
        rhs: list[Fraction] = []
        for a in range(p):
            for j in range(n):
                row = [Fraction(0)] * len(pairs)
                for i in range(n):
                    if B[i][a]:
                        row[col[(min(i, j), max(i, j))]] += B[i][a]
                rows.append(row)
                rhs.append(K[a][j])
        # exact row reduction of [C | k]
        aug = [r + [b] for r, b in zip(rows, rhs)]
        m = len(pairs)
        red: list[list[Fraction]] = []
        r0 = 0
        for c in range(m):
            piv = next((r for r in range(r0, len(aug)) if aug[r][c] != 0), None)
            if piv is None:
                continue
            aug[r0], aug[piv] = aug[piv], aug[r0]
            pv = aug[r0][c]
            aug[r0] = [v / pv for v in aug[r0]]
            for r in range(len(aug)):
                if r != r0 and aug[r][c] != 0:
                    f = aug[r][c]
                    aug[r] = [v - f * w for v, w in zip(aug[r], aug[r0])]
            r0 += 1
        for r in range(r0, len(aug)):
            if aug[r][m] != 0:
                raise ProjectionInfeasible(
                    "no symmetric R satisfies B^T R = K_u exactly (the constraints are inconsistent; "
                    "for example K_u B must be symmetric)")
        red = aug[:r0]
        C = [r[:m] for r in red]
        kvec = [r[m] for r in red]
        Winv = [Fraction(1) if i == j else Fraction(1, 2) for (i, j) in pairs]
        G = [[sum((ci[t] * Winv[t] * cj[t] for t in range(m) if ci[t] and cj[t]), Fraction(0)) for cj in C]
             for ci in C]
        Ginv = inverse_rows(G) if C else []
        return cls(n, pairs, C, kvec, Winv, Ginv)

    def project(self, R: FMat) -> FMat:
        """The projection of ``(R + R^T)/2``."""
        Rs = sym(R)
        v = [Rs[i][j] for (i, j) in self.pairs]
        if self.C:
            res = [sum((c * x for c, x in zip(row, v) if c), Fraction(0)) - b for row, b in zip(self.C, self.k)]
            lam = [sum((g * r for g, r in zip(grow, res) if g and r), Fraction(0)) for grow in self.Ginv]
            for t in range(len(v)):
                s = sum((self.C[q][t] * lam[q] for q in range(len(lam)) if self.C[q][t]), Fraction(0))
                if s:
                    v[t] -= self.Winv[t] * s
        out = zeros(self.n, self.n)
        for (i, j), x in zip(self.pairs, v):
            out[i, j] = x
            out[j, i] = x
        return out


def project_onto_gain_constraint(R: object, B: object, K_u: object) -> FMat:
    """Exact orthogonal projection of ``(R + R^T)/2`` onto ``{R = R^T : B^T R = K_u}``.

    The projection is orthogonal for the Frobenius inner product on symmetric matrices and is
    computed from the normal equations over Q (see :class:`GainProjector`), as in step 3 of the
    rounding-projection method of Peyrl and Parrilo (2008).

    Parameters
    ----------
    R, B, K_u
        ``n x n``, ``n x p``, ``p x n``; entries as in :func:`to_fraction`.

    Raises
    ------
    ProjectionInfeasible
        If no symmetric ``R`` satisfies ``B^T R = K_u`` (e.g. ``K_u B`` is not symmetric).
    """
    Rm = to_fraction_matrix(R, "R")
    Bm = to_fraction_matrix(B, "B", vector="column")
    Km = to_fraction_matrix(K_u, "K_u", vector="row")
    return GainProjector.build(Bm, Km).project(Rm)
