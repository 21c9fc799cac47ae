"""Gain design (Theorem 1, Theorem 2, Corollaries 1-2) and the audit of given gains.

Every design is re-checked here with numpy, independently of ``design.checks``: the Riccati
residual, the theorem's inequality, the corollaries' LMIs and closed-loop stability.
No solver is mocked; no timing is asserted.
"""

from __future__ import annotations

import json
import math

import cvxpy as cp
import numpy as np
import pytest

from gpc_verify.core.errors import DesignError, SpecError
from gpc_verify.design import methods as dz
from gpc_verify.design.methods import (
    OBJECTIVES,
    audit_given,
    design_corollary1,
    design_corollary2,
    design_for_spec,
    design_theorem1,
    design_theorem2,
    theorem1_lhs,
    theorem2_lhs,
    xi_hat,
    xi_tilde,
)
from gpc_verify.design.sdp import solve_sdp
from gpc_verify.inputs.model import is_stabilizable
from gpc_verify.inputs.spec import load_spec

from .paper_examples import PaperExample

EXAMPLES = {p.stem: p for p in __import__("gpc_verify.inputs.spec", fromlist=["x"]).bundled_examples()}

# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


def random_system(rng: np.random.Generator, d_c: int, d_u: int, p: int) -> tuple[np.ndarray, np.ndarray]:
    """A stabilizable (A, B): a controllable part (possibly unstable) and ``d_u`` uncontrollable
    but stable modes, hidden by a random orthogonal change of coordinates."""
    A11 = rng.normal(size=(d_c, d_c))
    B1 = rng.normal(size=(d_c, p))
    M = rng.normal(size=(d_u, d_u))
    A22 = -(M @ M.T) - 0.5 * np.eye(d_u)
    A12 = rng.normal(size=(d_c, d_u))
    A = np.block([[A11, A12], [np.zeros((d_u, d_c)), A22]])
    B = np.vstack([B1, np.zeros((d_u, p))])
    T, _ = np.linalg.qr(rng.normal(size=(d_c + d_u, d_c + d_u)))
    return T @ A @ T.T, T @ B


def random_spd(rng: np.random.Generator, d: int) -> np.ndarray:
    M = rng.normal(size=(d, d))
    return M @ M.T / d + 0.1 * np.eye(d)


def lmax(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2)[-1])


def lmin(M: np.ndarray) -> float:
    return float(np.linalg.eigvalsh((M + M.T) / 2)[0])


def hurwitz(M: np.ndarray) -> bool:
    return bool(np.max(np.linalg.eigvals(M).real) < 0)


def cases(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d_c, d_u, p = int(rng.integers(1, 4)), int(rng.integers(0, 3)), int(rng.integers(1, 3))
        A, B = random_system(rng, d_c, d_u, p)
        yield rng, A, B, random_spd(rng, d_c + d_u)


def paper(ex: PaperExample):
    s = ex.spec
    return s.agent.A, s.agent.B, s.Q, s


# --------------------------------------------------------------------------------------
# residual helpers
# --------------------------------------------------------------------------------------


def test_schur_complement_identities() -> None:
    """theorem1_lhs(R) = R S~ R with S~ the Schur complement of Xi~ (Corollary 1), and
    theorem2_lhs(P) = P S^ P for Xi^ (Corollary 2), at R = Rt^{-1}."""
    rng = np.random.default_rng(1)
    for _ in range(10):
        d = int(rng.integers(1, 5))
        A, B, Q = rng.normal(size=(d, d)), rng.normal(size=(d, 2)), random_spd(rng, d)
        Rt, gamma, mu = random_spd(rng, d), float(rng.uniform(0.1, 5)), float(rng.uniform(0, 1))
        R = np.linalg.inv(Rt)
        X = xi_tilde(Rt, A, B, Q, gamma)
        S1 = X[:d, :d] - X[:d, d:] @ np.linalg.solve(X[d:, d:], X[d:, :d])
        assert np.allclose(theorem1_lhs(R, A, B, Q, gamma), R @ S1 @ R, atol=1e-9)
        Xh = xi_hat(Rt, A, B, Q, gamma, mu)
        S2 = Xh[:d, :d] - Xh[:d, d:] @ np.linalg.solve(Xh[d:, d:], Xh[d:, :d])
        assert np.allclose(theorem2_lhs(R, A, B, Q, gamma, mu), R @ S2 @ R, atol=1e-9)
        assert np.allclose(X, X.T) and np.allclose(Xh, Xh.T)


# --------------------------------------------------------------------------------------
# Theorem 1
# --------------------------------------------------------------------------------------


def test_theorem1_random_solves_riccati_and_stabilizes() -> None:
    n_uncontrollable = 0
    for rng, A, B, Q in cases(seed=11, n=25):
        gamma = float(rng.uniform(0.05, 20))
        D = design_theorem1(A, B, Q, gamma)
        R = D.R
        lhs = theorem1_lhs(R, A, B, Q, gamma)
        rel = np.linalg.norm(lhs) / max(1.0, np.linalg.norm(2 * Q), np.linalg.norm(R @ A))
        assert rel <= 1e-8, rel
        assert lmin(R) > 0
        assert hurwitz(A - gamma * B @ B.T @ R)
        assert np.allclose(D.K_u, B.T @ R) and np.allclose(D.K_w, R @ B @ B.T @ R)
        assert D.ok, [c.name for c in D.failed()]
        n_uncontrollable += np.linalg.matrix_rank(np.hstack(
            [np.linalg.matrix_power(A, k) @ B for k in range(A.shape[0])])) < A.shape[0]
    assert n_uncontrollable >= 3  # uncontrollable-but-stable modes were exercised


def test_theorem1_example1(example1: PaperExample) -> None:
    A, B, Q, _ = paper(example1)
    D = design_theorem1(A, B, Q, 5.0)
    print("Example 1, Theorem 1, gamma = 5: K_u =", np.round(D.K_u, 4), "(published [0.2653 1.0549 0.7878 0.6790])")
    assert D.ok
    assert np.allclose(D.K_u, [[0.1100, 0.3478, 0.2104, 0.3472]], atol=1e-4)
    assert D.solver["differences"]["control_vs_schur"] <= 1e-8


# --------------------------------------------------------------------------------------
# Theorem 2
# --------------------------------------------------------------------------------------


def _theorem2_cases(n_wanted: int):
    found = 0
    for rng, A, B, Q in cases(seed=21, n=200):
        gamma, mu = float(rng.uniform(1, 20)), float(rng.uniform(0, 0.5))
        try:
            D = design_theorem2(A, B, Q, gamma, mu, route="riccati")
        except DesignError:
            continue
        if not D.ok:
            continue
        yield A, B, Q, gamma, mu, D
        found += 1
        if found == n_wanted:
            return


def test_theorem2_riccati_route_random() -> None:
    n = 0
    for A, B, Q, gamma, mu, D in _theorem2_cases(8):
        P = D.R
        lhs = theorem2_lhs(P, A, B, Q, gamma, mu)
        d = A.shape[0]
        rel = np.linalg.norm(lhs) / max(1.0, np.linalg.norm(2 * Q + mu**2 * np.eye(d)), np.linalg.norm(P @ A))
        assert rel <= 1e-8
        assert lmin(P) > 0
        assert hurwitz(A - (gamma * B @ B.T - np.eye(d)) @ P)  # stabilizing solution
        auto = design_theorem2(A, B, Q, gamma, mu)
        assert auto.solver["route"] == "riccati" and np.allclose(auto.R, P)
        n += 1
    assert n == 8


def test_theorem2_lmi_route_agrees_with_riccati() -> None:
    """The LMI route (Corollary 2's Xi^ with gamma fixed, epsilon dropped) returns P > 0 with
    Theorem 2's inequality; minimizing trace(P) it lands just above the stabilizing solution."""
    for A, B, Q, gamma, mu, D in _theorem2_cases(4):
        L = design_theorem2(A, B, Q, gamma, mu, route="lmi")
        assert L.solver["route"] == "lmi" and L.solver["status"] == "optimal"
        assert L.ok, [c.name for c in L.failed()]
        # the solver's Pt was symmetric before it was symmetrized, and the design says so
        assert [c.passed for c in L.checks if c.name.startswith("Pt symmetric")] == [True]
        P = L.R
        assert lmin(P) > 0
        tol = 1e-8 * max(1.0, np.linalg.norm(P @ A, 2), np.linalg.norm(P, 2) ** 2 * (gamma * lmax(B @ B.T) + 1))
        assert lmax(theorem2_lhs(P, A, B, Q, gamma, mu)) <= tol
        assert lmax(xi_hat(L.Rtilde, A, B, Q, gamma, mu)) < 0
        assert lmin(P - D.R) >= -1e-6 * max(1.0, np.abs(D.R).max())
        assert np.abs(P - D.R).max() <= 1e-2 * max(1.0, np.abs(D.R).max())


def test_theorem2_no_design_raises() -> None:
    # d = 1, a = 0, b = 1, gamma = 0.5: -(gamma - 1) p^2 + 2q + mu^2 > 0 for every p, and the
    # Hamiltonian has eigenvalues on the imaginary axis, so the LMI fallback runs and fails.
    with pytest.raises(DesignError, match="no design for this gamma") as exc:
        design_theorem2([[0.0]], [[1.0]], [[1.0]], 0.5, 0.1)
    msg = str(exc.value)
    assert "imaginary axis" in msg and "LMI" in msg


def test_theorem2_stabilizing_solution_that_fails_the_checks() -> None:
    """d = 1, a = 1, b = 1, gamma = 0.5, q = 0.5: the stabilizing solution of the indefinite
    Riccati equation is p = -(2 + sqrt 2) < 0. ``auto`` rejects it and falls back to the LMI,
    which is infeasible, so no design; ``riccati`` returns it with its failed checks shown;
    the solver record says whether the Riccati route was tried."""
    with pytest.raises(DesignError) as exc:
        design_theorem2([[1.0]], [[1.0]], [[0.5]], 0.5, 0.0)
    msg = str(exc.value)
    assert "Riccati solution fails: P > 0" in msg and "infeasible" in msg
    forced = design_theorem2([[1.0]], [[1.0]], [[0.5]], 0.5, 0.0, route="riccati")
    assert forced.R[0, 0] == pytest.approx(-(2 + math.sqrt(2)), rel=1e-12)
    assert not forced.ok and forced.solver["route"] == "riccati"
    assert {c.name.split(":")[0] for c in forced.failed()} == {"P > 0", "A - gamma B B^T P Hurwitz"}
    assert forced.solver["hamiltonian"]["tried"] is True
    assert design_theorem2([[1.0]], [[1.0]], [[0.5]], 5.0, 0.0, route="lmi").solver["riccati_attempt"] == {
        "tried": False}


def test_theorem2_example2(example2: PaperExample) -> None:
    A, B, Q, s = paper(example2)
    D = design_theorem2(A, B, Q, 21.1207, s.agent.mu)
    print("Example 2, Theorem 2, gamma = 21.1207: route", D.solver["route"], "K_u =", np.round(D.K_u, 4))
    assert D.ok


# --------------------------------------------------------------------------------------
# Corollaries 1 and 2
# --------------------------------------------------------------------------------------


def _check_corollary(D, A, B, Q, eps, mu, cor2: bool) -> None:
    d = A.shape[0]
    Rt, gamma, R = D.Rtilde, D.gamma, D.R
    Xi = xi_hat(Rt, A, B, Q, gamma, mu) if cor2 else xi_tilde(Rt, A, B, Q, gamma)
    delta = D.solver["margin"]
    assert lmax(Xi) <= -0.1 * delta
    tau = 1e-8 * max(1.0, np.linalg.norm(Rt, 2))
    assert lmin(Rt - np.eye(d) / eps) >= -tau
    assert np.allclose(R @ Rt, np.eye(d), atol=1e-8 * max(1.0, np.linalg.cond(Rt)))
    lhs = theorem2_lhs(R, A, B, Q, gamma, mu) if cor2 else theorem1_lhs(R, A, B, Q, gamma)
    assert lmax(lhs) < 0
    assert lmax(R) <= eps / (1 - eps * tau)  # R = Rt^{-1}, Rt >= (1/eps - tau) I
    assert gamma > 0
    assert np.allclose(D.K_u, B.T @ R)


@pytest.mark.parametrize("cor2", [False, True])
def test_corollaries_random(cor2: bool) -> None:
    objectives = list(OBJECTIVES)
    k = 0
    ok_objectives: set[str] = set()
    for rng, A, B, Q in cases(seed=31 + cor2, n=12):
        B = B / max(1.0, math.sqrt(lmax(B @ B.T)))  # the corollaries' hypothesis lambda_max(BB^T) <= 1
        if cor2:
            A = A - np.eye(A.shape[0])  # Xi^ carries "+ I": keep the random cases mostly feasible
        eps, mu = float(rng.uniform(0.5, 20)), float(rng.uniform(0, 0.5)) if cor2 else 0.0
        obj = objectives[k % len(objectives)]
        k += 1
        # the trace objectives drive gamma to its bound; keep that bound moderate
        gmax = dz.GAMMA_MAX if obj == dz.DEFAULT_OBJECTIVE else 1e3
        try:
            D = (design_corollary2(A, B, Q, eps, mu, objective=obj, gamma_max=gmax) if cor2
                 else design_corollary1(A, B, Q, eps, obj, gamma_max=gmax))
        except DesignError as exc:
            assert "no design for epsilon" in str(exc) and "Clarabel status" in str(exc)
            continue
        assert D.solver["objective"] == obj
        if D.solver["status"] != "optimal":   # reported as a failure, never as a pass
            assert not D.ok and any("not 'optimal'" in n for n in D.notes)
            continue
        assert D.ok, [c.name for c in D.failed()]
        _check_corollary(D, A, B, Q, eps, mu, cor2)
        ok_objectives.add(obj)
    assert ok_objectives == set(objectives)


def test_corollary2_example2(example2: PaperExample) -> None:
    A, B, Q, s = paper(example2)
    for eps in (5.0, 10.0):
        D = design_corollary2(A, B, Q, eps, s.agent.mu)
        print(f"Example 2, Corollary 2, epsilon = {eps:g}, objective {D.solver['objective']}: "
              f"gamma = {D.gamma:.4f}, K_u = {np.round(D.K_u, 4)}")
        assert D.ok
        _check_corollary(D, A, B, Q, eps, s.agent.mu, True)


def test_corollary_hypothesis_reported_not_enforced(example1: PaperExample) -> None:
    A, B, Q, _ = paper(example1)  # B = [0, 1.5, 0, 0]^T: lambda_max(BB^T) = 2.25 > 1
    D = design_corollary1(A, B, Q, 5.0)
    failed = [c.name for c in D.failed()]
    assert failed == ["hypothesis lambda_max(B B^T) <= 1"]
    assert not D.ok and D.R is not None
    _check_corollary(D, A, B, Q, 5.0, 0.0, False)


def test_corollary_infeasible_epsilon_raises() -> None:
    # Rt >= I/epsilon with tiny epsilon forces Rt huge; in the direction e2, which B cannot reach,
    # -2 Rt + 2 Rt Q Rt > 0 then, so Xi~ < 0 is impossible.
    with pytest.raises(DesignError, match="no design for epsilon"):
        design_corollary1(-np.eye(2), [[1.0], [0.0]], np.eye(2), 1e-4)


# --------------------------------------------------------------------------------------
# input validation: one test per rule, the message names the field
# --------------------------------------------------------------------------------------

A0, B0, Q0 = np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([[0.0], [1.0]]), np.eye(2)

VALIDATION = {
    "A not square": (lambda: design_theorem1([[0.0, 1.0]], B0, Q0, 1.0), "agent.A"),
    "A non-finite": (lambda: design_theorem1([[math.nan, 1.0], [0.0, 0.0]], B0, Q0, 1.0), "agent.A"),
    "B rows != d": (lambda: design_theorem1(A0, [[1.0]], Q0, 1.0), "agent.B"),
    "Q wrong shape": (lambda: design_theorem1(A0, B0, np.eye(3), 1.0), "cost.Q"),
    "Q not symmetric": (lambda: design_theorem1(A0, B0, [[1.0, 0.5], [0.0, 1.0]], 1.0), "cost.Q"),
    "Q not positive definite": (lambda: design_theorem1(A0, B0, [[1.0, 0.0], [0.0, 0.0]], 1.0), "cost.Q"),
    "gamma <= 0": (lambda: design_theorem1(A0, B0, Q0, 0.0), "design.gamma"),
    "gamma negative (theorem2)": (lambda: design_theorem2(A0, B0, Q0, -1.0, 0.1), "design.gamma"),
    "gamma infinite": (lambda: design_theorem1(A0, B0, Q0, math.inf), "design.gamma"),
    "gamma nan": (lambda: design_theorem2(A0, B0, Q0, math.nan, 0.1), "design.gamma"),
    "gamma not a number": (lambda: design_theorem1(A0, B0, Q0, "5"), "design.gamma"),
    "epsilon <= 0": (lambda: design_corollary1(A0, B0, Q0, 0.0), "design.epsilon"),
    "epsilon negative (cor2)": (lambda: design_corollary2(A0, B0, Q0, -2.0, 0.1), "design.epsilon"),
    "mu < 0": (lambda: design_theorem2(A0, B0, Q0, 1.0, -0.1), "agent.lipschitz"),
    "mu < 0 (cor2)": (lambda: design_corollary2(A0, B0, Q0, 1.0, -0.1), "agent.lipschitz"),
    "unknown objective": (lambda: design_corollary1(A0, B0, Q0, 1.0, "feasp"), "design.objective"),
    "unknown route": (lambda: design_theorem2(A0, B0, Q0, 1.0, 0.0, route="x"), "design.route"),
    "K_u wrong shape": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0, 3.0]], 1.0), "design.K_u"),
    "R wrong shape": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0]], 1.0, R=np.eye(3)), "design.R"),
    "K_w wrong shape": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0]], 1.0, K_w=np.eye(3)), "design.K_w"),
    "x0 wrong shape": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0]], 1.0, x0=np.ones((3, 3))), "initial.x0"),
    "audit gamma <= 0": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0]], -1.0), "design.gamma"),
    "audit epsilon <= 0": (lambda: audit_given(A0, B0, Q0, [[1.0, 2.0]], 1.0, epsilon=0.0), "design.epsilon"),
}


@pytest.mark.parametrize("rule", sorted(VALIDATION))
def test_validation_names_field(rule: str) -> None:
    call, fieldname = VALIDATION[rule]
    with pytest.raises(SpecError) as exc:
        call()
    assert exc.value.field == fieldname
    assert str(exc.value).startswith(fieldname + ":")


# unstable uncontrollable mode: A = diag(1, -1), B = e2
A_NS, B_NS = np.diag([1.0, -1.0]), np.array([[0.0], [1.0]])


@pytest.mark.parametrize("call", [
    lambda: design_theorem1(A_NS, B_NS, np.eye(2), 1.0),
    lambda: design_theorem2(A_NS, B_NS, np.eye(2), 1.0, 0.1),
    lambda: design_corollary1(A_NS, B_NS, np.eye(2), 1.0),
    lambda: design_corollary2(A_NS, B_NS, np.eye(2), 1.0, 0.1),
], ids=["theorem1", "theorem2", "corollary1", "corollary2"])
def test_not_stabilizable_is_spec_error(call) -> None:
    assert not is_stabilizable(A_NS, B_NS)
    with pytest.raises(SpecError, match="not stabilizable") as exc:
        call()
    assert exc.value.field == "agent.B"


# --------------------------------------------------------------------------------------
# solver status handling (a real infeasible problem, no mock)
# --------------------------------------------------------------------------------------


def test_non_optimal_status_is_never_a_pass() -> None:
    X = cp.Variable((2, 2), symmetric=True)
    sdp = solve_sdp(cp.Minimize(cp.trace(X)), [X >> np.eye(2), X << -np.eye(2)], {"X": X},
                        lambda v: [], "infeasible test")
    assert sdp.status.startswith("infeasible")
    assert sdp.values is None and not sdp.checks[0].passed and sdp.notes


# --------------------------------------------------------------------------------------
# audit of given gains
# --------------------------------------------------------------------------------------


def test_audit_theorem1_gain_is_certified() -> None:
    for rng, A, B, Q in cases(seed=41, n=6):
        gamma = float(rng.uniform(0.5, 10))
        D = design_theorem1(A, B, Q, gamma)
        N = 4
        x0 = rng.normal(size=(N, A.shape[0]))
        a = audit_given(A, B, Q, D.K_u, gamma, R=D.R, x0=x0, K_w=D.K_w, epsilon=2 * lmax(D.R))
        main = a.variant("theorem1")
        assert main.status == "optimal" and main.certificate
        assert main.posteriori_margin >= -1e-7 * max(1.0, np.linalg.norm(D.R @ A, 2), np.linalg.norm(2 * Q, 2))
        assert a.variant("given R").certificate
        assert a.variant("theorem1 + R <= epsilon I").certificate
        assert a.certificate_exists and a.design.ok and a.design.method == "given"
        assert a.kw_max_abs_diff <= 1e-12
        # the stabilizing R is feasible for the J*_x(0) minimization, so the minimum is no larger
        L = np.eye(N) - np.ones((N, N)) / N
        J_R = float(np.trace(x0.T @ L @ x0 @ D.R))
        assert a.J_star_x0 is not None and a.J_star_x0 <= J_R * (1 + 1e-6) + 1e-8
        Rc = a.design.R
        assert np.abs(B.T @ Rc - D.K_u).max() <= 1e-6 and lmin(Rc) > 0
        json.dumps(a.to_json())


def test_audit_theorem2_gain_is_certified() -> None:
    for A, B, Q, gamma, mu, D in _theorem2_cases(3):
        a = audit_given(A, B, Q, D.K_u, gamma, mu)
        assert a.form == "theorem2" and a.certificate_exists


def test_audit_gamma_free_finds_no_larger_gamma() -> None:
    for rng, A, B, Q in cases(seed=51, n=3):
        gamma = float(rng.uniform(0.5, 10))
        D = design_theorem1(A, B, Q, gamma)
        a = audit_given(A, B, Q, D.K_u, None)
        assert a.certificate_exists
        assert a.gamma <= gamma * (1 + 2 * dz.GAMMA_BISECT_RTOL)
        assert a.design.gamma == a.gamma and a.design.ok


def test_audit_infeasible_gains() -> None:
    A = np.array([[1.0, 1.0], [0.0, 2.0]])  # unstable
    B = np.array([[0.0], [1.0]])
    Q = np.eye(2)
    a = audit_given(A, B, Q, np.zeros((1, 2)), 1.0)   # K_u = 0: no R > 0 has B^T R = 0
    assert not a.certificate_exists and not a.design.ok and a.design.R is None
    assert any("K_u B is not symmetric positive definite" in n for n in a.notes)
    D = design_theorem1(A, B, Q, 1.0)
    a = audit_given(A, B, Q, 1e-3 * D.K_u, 1.0)       # K_u B > 0 but the gain is far too small
    assert not a.certificate_exists and a.design.R is None
    main = a.variant("theorem1")
    assert main.status != "optimal" or main.posteriori_margin < 0
    json.dumps(a.to_json())


@pytest.mark.parametrize("name", ["example1_published", "example2_eps5_published", "example2_eps10_published"])
def test_audit_published_gains_well_formed(name: str) -> None:
    """The paper's published gains: the outcome is printed, not asserted."""
    s = load_spec(EXAMPLES[name])
    A, B, Q = s.agent.A, s.agent.B, s.Q
    ds = s.design
    a = audit_given(A, B, Q, ds.K_u, ds.gamma, s.agent.mu, ds.epsilon, ds.R, s.x0, K_w=ds.K_w,
                    form="theorem2" if s.agent.f is not None else "theorem1")
    out = a.to_json()
    json.dumps(out)
    assert out["form"] in ("theorem1", "theorem2")
    assert isinstance(out["certificate_exists"], bool)
    assert out["kw_max_abs_diff"] is not None
    assert all({"name", "status", "certificate", "margin", "checks"} <= set(v) for v in out["variants"])
    print(f"\n{name}: form {a.form}, gamma {a.gamma}, certificate {a.certificate_exists}, "
          f"J*_x(0) {a.J_star_x0}, |K_w - K_u^T K_u| {a.kw_max_abs_diff:.2e}")
    for v in a.variants:
        print(f"  {v.name}: status {v.status}, certificate {v.certificate}, margin {v.margin}, "
              f"a-posteriori margin {v.posteriori_margin}")


# --------------------------------------------------------------------------------------
# JSON and dispatch
# --------------------------------------------------------------------------------------

DESIGN_KEYS = {"method", "gamma", "epsilon", "R", "K_u", "K_w", "checks", "solver", "notes", "Rtilde", "mu"}


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_design_for_spec_bundled_examples(name: str) -> None:
    s = load_spec(EXAMPLES[name])
    D = design_for_spec(s)
    assert D.method == s.design.method
    out = D.to_json()
    assert set(out) == DESIGN_KEYS
    assert all({"name", "value", "tolerance", "passed"} <= set(c) for c in out["checks"])
    json.dumps(out, allow_nan=False)
    assert np.array(out["K_u"]).shape == (s.agent.p, s.agent.d)
    assert np.array(out["K_w"]).shape == (s.agent.d, s.agent.d)
    if s.design.method != "given":
        assert D.ok, [c.name for c in D.failed()]


def test_design_methods_table_drives_the_dispatch() -> None:
    from dataclasses import replace

    from gpc_verify.inputs.method import METHOD_NAMES
    from gpc_verify.inputs.spec import design_methods

    # the spec files (a layer below the designs) accept exactly the table's methods, in its order
    assert tuple(dz.DESIGN_METHODS) == METHOD_NAMES == design_methods()
    for name, m in dz.DESIGN_METHODS.items():
        assert m.name == name and m.requires and m.result
        assert (m.solve is None) == (name == "given")
    s = load_spec(EXAMPLES["example1"])
    assert dz.DESIGN_METHODS["theorem1"].run(s).to_json() == design_for_spec(s).to_json()
    # a required field missing at dispatch is named; an unknown method lists the table
    with pytest.raises(SpecError, match=r"design\.gamma: is required for method 'theorem1'"):
        design_for_spec(replace(s, design=replace(s.design, gamma=None)))
    with pytest.raises(SpecError, match=r"design\.method: unknown method 'theorem3' \(one of theorem1, theorem2"):
        design_for_spec(replace(s, design=replace(s.design, method="theorem3")))


# --------------------------------------------------------------------------------------
# near misses: what each objective optimizes, and evidence that re-derives
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("cor2", [False, True])
def test_each_corollary_objective_optimizes_what_it_names(example2: PaperExample, cor2: bool) -> None:
    """All objectives solve the same LMI (same feasible set); each one is best at its own
    objective: min_gamma the smallest gamma, min/max_trace_Rtilde the extreme trace(Rt),
    min_trace_Rinv the smallest trace(Rt^-1) = trace(R)."""
    A, B, Q, s = paper(example2)
    mu = s.agent.mu if cor2 else 0.0
    eps = 5.0
    out = {}
    for obj in OBJECTIVES:
        D = (design_corollary2(A, B, Q, eps, mu, objective=obj, gamma_max=50.0) if cor2
             else design_corollary1(A - np.eye(A.shape[0]), B, Q, eps, obj, gamma_max=50.0))
        assert D.ok, (obj, [c.name for c in D.failed()])
        assert np.array_equal(D.Rtilde, D.Rtilde.T)
        out[obj] = D
    rel = 1e-6

    def best(key, f, sign: float = 1.0) -> None:
        v = {o: sign * float(f(D)) for o, D in out.items()}
        assert v[key] <= min(v.values()) + rel * max(1.0, abs(v[key])), (key, v)

    best("min_gamma", lambda D: D.gamma)
    best("min_trace_Rtilde", lambda D: np.trace(D.Rtilde))
    best("max_trace_Rtilde", lambda D: np.trace(D.Rtilde), -1.0)
    best("min_trace_Rinv", lambda D: np.trace(D.R))
    # a trace objective that ends at gamma_max says its result is that bound's; min_gamma never does
    at_bound = {o for o, D in out.items() if D.gamma >= 50.0 * (1 - 1e-3)}
    noted = {o for o, D in out.items() if any("drove gamma to its bound" in n for n in D.notes)}
    assert "min_gamma" not in at_bound and len(at_bound) >= 2, {o: D.gamma for o, D in out.items()}
    assert noted == at_bound


def test_theorem1_for_a_lipschitz_agent_says_it_covers_the_linear_part_only() -> None:
    from gpc_verify.inputs.spec import loads_spec

    text = EXAMPLES["example2_eps5"].read_text()
    spec = loads_spec(text.replace('method = "corollary2"\nepsilon = 5.0', 'method = "theorem1"\ngamma = 2.0'))
    assert 0 < spec.agent.mu < 1 and spec.design.method == "theorem1"
    D = design_for_spec(spec)
    assert any("Theorem 1 covers only the linear agent" in n for n in D.notes)
    linear = loads_spec(EXAMPLES["example1"].read_text())
    assert not any("Lipschitz" in n for n in design_for_spec(linear).notes)


def test_theorem2_lmi_check_value_is_lambda_max_of_xi_hat_at_the_solution() -> None:
    for A, B, Q, gamma, mu, _ in _theorem2_cases(2):
        L = design_theorem2(A, B, Q, gamma, mu, route="lmi")
        c = next(c for c in L.checks if c.name.startswith("Xi^(Pt) < 0 (gamma fixed)"))
        assert c.value == pytest.approx(lmax(xi_hat(L.Rtilde, A, B, Q, gamma, mu)), rel=1e-9, abs=1e-12)
