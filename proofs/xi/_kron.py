"""Symbolic Kronecker algebra for identities that hold for every ``N``, graph, ``d`` and ``p``.

Operators on ``R^N (x) R^d`` are sums ``c (W_N (x) W_d)`` of Kronecker products of *words*:
products of named matrices on each side (``Ut^T L_w Ut`` on the agent side, ``R B B^T R`` on the
state side), with commutative sympy coefficients (``gamma``, ``mu``, ``N``). Nothing fixes a
dimension: a word is a product of matrix symbols, so an identity proved here holds for every
``N``, every graph, every ``d`` and ``p`` and all matrices satisfying the stated relations.

The relations are rewriting rules on words, stated per proof and recorded in the evidence, e.g.
for the eigenbasis ``U = [1_N / sqrt(N), Ut]`` of Section III (Xi et al.)::

    Ut^T Ut = I,  Ut^T 1 = 0,  Ut Ut^T = I - 1 1^T / N,  1^T 1 = N,
    L_w 1 = 0 (with L_w symmetric),  L_0 = Ut Lambda Ut^T (eigendecomposition).

Every rule comes with its transpose. Vectors (the stacked state ``x``, the nonlinearity
``F(x)`` of (22)) are opaque symbols; scalars are bilinear forms ``v^T (W_N (x) W_d) v'``.
Two quadratic forms in the same vector are compared after symmetrization
(``x^T M x = x^T M^T x``), which is exact. A zero normal form proves the identity; a nonzero
normal form is only a candidate: it is made a counterexample by evaluating it exactly on a
concrete instance (:func:`instantiate`), else the prover reports "undecided".

The Kronecker mixed-product rule ``(a (x) b)(c (x) d) = ac (x) bd`` and
``(a (x) b)^T = a^T (x) b^T`` are the only facts about Kronecker products used.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Self, overload

import sympy as sp

from gpc_verify.core.verdict import Outcome

from ._outcomes import general_outcome

Word = tuple[str, ...]
Repl = list[tuple[Any, Word]]


def word(s: str | Word | None) -> Word:
    """``"Ut^T L_w Ut"`` -> ``("Ut^T", "L_w", "Ut")``; ``""``/``None`` -> the identity ``()``."""
    if s is None:
        return ()
    if isinstance(s, tuple):
        return s
    return tuple(t for t in s.split() if t and t != "I")


@dataclass
class Rules:
    """Transposes and rewriting rules of one side (agent side ``N`` or state side ``d``).

    ``transpose`` maps each symbol to its transpose (symmetric symbols to themselves; a
    symbol not listed gets ``name^T`` and back). ``rules`` are ``(pattern, replacement)``
    with replacement a list of ``(coefficient, word)``; an empty list rewrites to 0. The
    transpose of every rule is added automatically.
    """

    symmetric: set[str] = field(default_factory=set)
    rules: list[tuple[Word, Repl]] = field(default_factory=list)
    statements: list[str] = field(default_factory=list)

    def t(self, s: str) -> str:
        if s in self.symmetric:
            return s
        return s[:-2] if s.endswith("^T") else s + "^T"

    def tw(self, w: Word) -> Word:
        return tuple(self.t(s) for s in reversed(w))

    def add(self, lhs: str, rhs: Sequence[tuple[Any, str]] | str | int, statement: str = "") -> Rules:
        """Add ``lhs -> rhs`` (and its transpose); ``rhs`` is ``0``, a word, or ``[(c, word), ...]``."""
        pat = word(lhs)
        if isinstance(rhs, int) and rhs == 0:
            repl: Repl = []
        elif isinstance(rhs, str):
            repl = [(sp.Integer(1), word(rhs))]
        else:
            assert not isinstance(rhs, int), "a rewriting rule's right side is 0, a word or a list of terms"
            repl = [(sp.sympify(c), word(w)) for c, w in rhs]
        self.rules.append((pat, repl))
        tpat = self.tw(pat)
        trepl = [(c, self.tw(w)) for c, w in repl]
        if tpat != pat or trepl != repl:
            self.rules.append((tpat, trepl))
        self.statements.append(statement or f"{lhs} = {rhs}")
        return self

    def reduce(self, w: Word, rounds: int = 200) -> dict[Word, Any]:
        """Normal form of a word: a dict ``{word: coefficient}``."""
        todo: dict[Word, Any] = {w: sp.Integer(1)}
        done: dict[Word, Any] = {}
        for _ in range(rounds):
            if not todo:
                break
            nxt: dict[Word, Any] = {}
            for cur, c in todo.items():
                hit = None
                for pat, repl in self.rules:
                    m = len(pat)
                    for j in range(len(cur) - m + 1):
                        if cur[j:j + m] == pat:
                            hit = (j, m, repl)
                            break
                    if hit:
                        break
                if hit is None:
                    done[cur] = done.get(cur, 0) + c
                    continue
                j, m, repl = hit
                for c2, w2 in repl:
                    nw = cur[:j] + w2 + cur[j + m:]
                    nxt[nw] = nxt.get(nw, 0) + c * c2
            todo = nxt
        else:  # pragma: no cover - a rule set that does not terminate is a bug of the proof
            raise RuntimeError("word rewriting did not terminate")
        return done


@dataclass(frozen=True)
class Algebra:
    """The two sides' rules (``N``: agents, ``d``: states) and the list of stated relations."""

    n: Rules
    d: Rules

    def relations(self) -> list[str]:
        return [f"[agent side] {s}" for s in self.n.statements] + [f"[state side] {s}" for s in self.d.statements]


class Lin:
    """A linear combination ``{key: coefficient}`` (operators, vectors or scalar forms)."""

    def __init__(self, terms: Mapping[Any, Any] | None = None) -> None:
        self.terms: dict[Any, Any] = {}
        for k, c in (terms or {}).items():
            self._acc(k, c)

    def _acc(self, k: Any, c: Any) -> None:
        self.terms[k] = self.terms.get(k, 0) + c

    def _new(self, terms: Mapping[Any, Any]) -> Self:
        return type(self)(terms)

    def __add__(self, o: Self) -> Self:
        out = self._new(self.terms)
        for k, c in o.terms.items():
            out._acc(k, c)
        return out

    def __neg__(self) -> Self:
        return self._new({k: -c for k, c in self.terms.items()})

    def __sub__(self, o: Self) -> Self:
        return self + (-o)

    def __rmul__(self, c: Any) -> Self:
        return self._new({k: sp.sympify(c) * v for k, v in self.terms.items()})


class Op(Lin):
    """An operator ``sum c (W_N (x) W_d)``; keys ``(W_N, W_d)``."""

    @overload
    def __matmul__(self, o: Op) -> Op: ...

    @overload
    def __matmul__(self, o: Vec) -> Vec: ...

    def __matmul__(self, o: Op | Vec) -> Op | Vec:
        if isinstance(o, Op):
            return Op({(a1 + a2, b1 + b2): c1 * c2 for (a1, b1), c1 in self.terms.items()
                       for (a2, b2), c2 in o.terms.items()})
        out = Vec()
        for (a1, b1), c1 in self.terms.items():
            for (a2, b2, v), c2 in o.terms.items():
                out._acc((a1 + a2, b1 + b2, v), c1 * c2)
        return out

    def T(self, alg: Algebra) -> Op:
        return Op({(alg.n.tw(a), alg.d.tw(b)): c for (a, b), c in self.terms.items()})


class Vec(Lin):
    """A vector ``sum c (W_N (x) W_d) v``; keys ``(W_N, W_d, v)`` with ``v`` a vector symbol."""


class Form(Lin):
    """A scalar ``sum c v^T (W_N (x) W_d) v'``; keys ``(v, W_N, W_d, v')``."""


def op(n: str | Word = "", d: str | Word = "", c: Any = 1) -> Op:
    """``c (W_N (x) W_d)``."""
    return Op({(word(n), word(d)): sp.sympify(c)})


def vec(name: str) -> Vec:
    """The opaque vector ``name`` (e.g. the stacked state ``x``)."""
    return Vec({((), (), name): sp.Integer(1)})


def dot(alg: Algebra, a: Vec, b: Vec, M: Op | None = None) -> Form:
    """The scalar ``a^T M b`` (``M = I`` by default)."""
    M = op() if M is None else M
    out = Form()
    for (n1, d1, v1), c1 in a.terms.items():
        for (nm, dm), cm in M.terms.items():
            for (n2, d2, v2), c2 in b.terms.items():
                out._acc((v1, alg.n.tw(n1) + nm + n2, alg.d.tw(d1) + dm + d2, v2), c1 * cm * c2)
    return out


def quad(alg: Algebra, v: Vec, M: Op) -> Form:
    """``v^T M v``."""
    return dot(alg, v, v, M)


def deriv(alg: Algebra, f: Form, rates: Mapping[str, Vec]) -> Form:
    """Time derivative of a form along ``v' = rates[v]`` (product rule; words are constant, as
    ``U`` and the Laplacians are on a switching interval)."""
    out = Form()
    for (v1, n, d, v2), c in f.terms.items():
        if v1 in rates:
            out = out + c * dot(alg, rates[v1], Vec({((), (), v2): 1}), op(n, d))
        if v2 in rates:
            out = out + c * dot(alg, Vec({((), (), v1): 1}), rates[v2], op(n, d))
    return out


def _clean_coef(c: Any) -> Any:
    return sp.expand(sp.radsimp(sp.expand(c)))


def normal(alg: Algebra, obj: Lin) -> Lin:
    """Normal form: every word rewritten to normal form on its side, forms in the same vector
    symmetrized (``v^T M v = v^T M^T v``), forms in two vectors oriented by vector name, zero
    coefficients dropped."""
    out = type(obj)()
    for key, c in obj.terms.items():
        if isinstance(obj, Form):
            v1, n, d, v2 = key
            nf, df = alg.n.reduce(n), alg.d.reduce(d)
            for wn, cn in nf.items():
                for wd, cd in df.items():
                    k = (v1, wn, wd, v2)
                    kt = (v2, alg.n.tw(wn), alg.d.tw(wd), v1)
                    if v1 == v2:
                        out._acc(min(k, kt), c * cn * cd)
                    else:
                        out._acc(k if v1 <= v2 else kt, c * cn * cd)
        elif isinstance(obj, Vec):
            n, d, v = key
            for wn, cn in alg.n.reduce(n).items():
                for wd, cd in alg.d.reduce(d).items():
                    out._acc((wn, wd, v), c * cn * cd)
        else:
            n, d = key
            for wn, cn in alg.n.reduce(n).items():
                for wd, cd in alg.d.reduce(d).items():
                    out._acc((wn, wd), c * cn * cd)
    out.terms = {k: cc for k, c in out.terms.items() if (cc := _clean_coef(c)) != 0}
    return out


def show(obj: Lin) -> str:
    """A readable rendering of a normal form (for evidence)."""
    parts = []
    for key, c in obj.terms.items():
        if isinstance(obj, Form):
            v1, n, d, v2 = key
            parts.append(f"({c}) {v1}^T ({' '.join(n) or 'I'} (x) {' '.join(d) or 'I'}) {v2}")
        elif isinstance(obj, Vec):
            n, d, v = key
            parts.append(f"({c}) ({' '.join(n) or 'I'} (x) {' '.join(d) or 'I'}) {v}")
        else:
            n, d = key
            parts.append(f"({c}) ({' '.join(n) or 'I'} (x) {' '.join(d) or 'I'})")
    return " + ".join(parts) if parts else "0"


# --------------------------------------------------------------------------------------
# concrete evaluation (witnesses)
# --------------------------------------------------------------------------------------


def _eval_word(alg_side: Rules, w: Word, env: Mapping[str, sp.Matrix], dim: int) -> sp.Matrix:
    M = sp.eye(dim)
    for s in w:
        if s in env:
            M = M * env[s]
        else:
            base = alg_side.t(s)
            if base not in env:
                raise KeyError(s)
            M = M * env[base].T
    return M


def instantiate(alg: Algebra, obj: Lin, env_n: Mapping[str, sp.Matrix], env_d: Mapping[str, sp.Matrix],
                vectors: Mapping[str, sp.Matrix], scalars: Mapping[sp.Symbol, Any], n: int, d: int) -> Any:
    """Exact value of a form (a number) or vector (a column) on a concrete instance: agent-side
    symbols from ``env_n`` (``N x N`` etc.), state-side from ``env_d``, vectors of length
    ``N d``, scalar coefficients from ``scalars``."""
    from sympy.matrices import kronecker_product

    total: Any = sp.Integer(0) if isinstance(obj, Form) else sp.zeros(n * d, 1)
    for key, c in obj.terms.items():
        cv = sp.sympify(c).subs(scalars)
        if isinstance(obj, Form):
            v1, wn, wd, v2 = key
            Mn = _eval_word(alg.n, wn, env_n, n)
            Md = _eval_word(alg.d, wd, env_d, d)
            K = sp.Matrix(kronecker_product(Mn, Md))
            total += cv * (vectors[v1].T * K * vectors[v2])[0, 0]
        elif isinstance(obj, Vec):
            wn, wd, v = key
            Mn = _eval_word(alg.n, wn, env_n, n)
            Md = _eval_word(alg.d, wd, env_d, d)
            total += cv * sp.Matrix(kronecker_product(Mn, Md)) * vectors[v]
    if isinstance(obj, Form):
        return sp.nsimplify(sp.expand(sp.radsimp(total)))
    return total.applyfunc(lambda z: sp.nsimplify(sp.expand(sp.radsimp(z))))


@dataclass
class KronIdentity:
    """One identity ``lhs == rhs`` of forms, vectors or operators, with a label."""

    label: str
    lhs: Lin
    rhs: Lin


def prove(alg: Algebra, identities: Iterable[KronIdentity], method: str, argument: str,
          witness: Witness | None = None, details: dict[str, Any] | None = None) -> Outcome:
    """Prove identities in the Kronecker algebra ``alg`` (general in ``N``, the graph, ``d``, ``p``).

    Each residual ``lhs - rhs`` is brought to normal form. All zero: ``proved`` (scope
    ``general``). A nonzero residual is evaluated exactly on the concrete ``witness`` instance:
    nonzero there, ``refuted`` with that instance as the counterexample; zero there (the
    rewriting may simply lack a relation), ``inconclusive``.
    """
    ids = list(identities)
    residuals = {}
    for idn in ids:
        r = normal(alg, idn.lhs - idn.rhs)
        if r.terms:
            residuals[idn.label] = r
    info: dict[str, Any] = {"relations used": alg.relations(), "identities": [i.label for i in ids],
                            **(details or {})}
    if not residuals:
        return general_outcome(True, method, argument, info)
    info["nonzero normal forms"] = {k: show(v)[:800] for k, v in residuals.items()}
    cex = None
    if witness is not None:
        for label, r in residuals.items():
            try:
                val = witness.evaluate(alg, r)
            except KeyError as exc:
                info["witness error"] = f"no value for symbol {exc}"
                continue
            nonzero = (val != 0) if not isinstance(val, sp.MatrixBase) else any(z != 0 for z in val)
            if nonzero:
                cex = {"identity": label, "residual (normal form)": show(r)[:800],
                       "instance": witness.describe(), "residual value": str(val)[:400]}
                break
    return general_outcome(False if cex else None, method, argument, info, counterexample=cex)


@dataclass
class Witness:
    """A concrete instance on which nonzero residual normal forms are evaluated exactly."""

    n: int
    d: int
    env_n: dict[str, sp.Matrix]
    env_d: dict[str, sp.Matrix]
    vectors: dict[str, sp.Matrix]
    scalars: dict[sp.Symbol, Any]
    text: str

    def evaluate(self, alg: Algebra, r: Lin) -> Any:
        return instantiate(alg, r, self.env_n, self.env_d, self.vectors, self.scalars, self.n, self.d)

    def describe(self) -> dict[str, Any]:
        return {"description": self.text, "N": self.n, "d": self.d,
                "agent side": {k: [[str(v) for v in M.row(i)] for i in range(M.rows)] for k, M in self.env_n.items()},
                "state side": {k: [[str(v) for v in M.row(i)] for i in range(M.rows)] for k, M in self.env_d.items()},
                "vectors": {k: [str(v) for v in M] for k, M in self.vectors.items()},
                "scalars": {str(k): str(v) for k, v in self.scalars.items()}}
