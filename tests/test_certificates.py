"""Exact rational certificates (gpc_verify.exact.certificates): Theorem 1, Theorem 2, Corollary 1,
Corollary 2 and the audits of given gains, by the rounding-projection method of Peyrl and Parrilo
(2008), and the exact checker of certificate files."""

from __future__ import annotations

import copy
import json
import re
from fractions import Fraction
from types import SimpleNamespace

import cvxpy as cp
import numpy as np
import pytest
import scipy.linalg as sl

from gpc_verify.cli.main import main as cli_main
from gpc_verify.core.errors import SpecError
from gpc_verify.core.verdict import Verdict
from gpc_verify.design.riccati import solve_stabilizing
from gpc_verify.exact import certificates as C
from gpc_verify.exact import rational as X
from gpc_verify.exact.kinds import parse_inputs

from .paper_examples import EXAMPLE1, EXAMPLE2

# The paper's examples (Section V), from the bundled spec files
A1, B1, Q1, G1, K_U_PAPER = EXAMPLE1.A, EXAMPLE1.B, EXAMPLE1.Q, EXAMPLE1.gamma, EXAMPLE1.K_u_published
A2, B2, Q2, MU2, G2 = EXAMPLE2.A, EXAMPLE2.B, EXAMPLE2.Q, EXAMPLE2.mu, EXAMPLE2.gamma


def _arr(M):
    return np.array(M, dtype=float)


def _ex1_inputs():
    return {"A": A1, "B": B1, "Q": Q1, "gamma": G1}


def _ex1_equation_R() -> np.ndarray:
    """Example 1's stabilizing solution of Theorem 1's Riccati *equation* (no strict margin)."""
    return sl.solve_continuous_are(_arr(A1), _arr(B1), 2 * _arr(Q1), np.eye(1) / G1)


def _ex2_equation_P() -> np.ndarray:
    """Example 2's stabilizing solution of Theorem 2's Riccati *equation* at its gamma."""
    return solve_stabilizing(_arr(A2), G2 * _arr(B2) @ _arr(B2).T - np.eye(4), 2 * _arr(Q2) + MU2**2 * np.eye(4),
                             "test")


# ------------------------------------------------------------------------------------ exact basics


def test_exact_conversion_of_inputs():
    assert C.to_fraction(0.1) == Fraction(1, 10)  # shortest decimal string, not the binary double
    assert C.to_fraction(-3.375) == Fraction(-27, 8)
    assert C.to_fraction("-27/8") == Fraction(-27, 8)
    assert C.to_fraction("1e-3") == Fraction(1, 1000)
    assert C.to_fraction(np.float64(0.02)) == Fraction(1, 50)
    assert C.to_fraction(np.int64(7)) == 7
    import sympy

    assert C.to_fraction(sympy.Rational(2, 3)) == Fraction(2, 3)
    for bad in (float("nan"), float("inf"), True, "abc", "1/0", object()):
        with pytest.raises(SpecError):
            C.to_fraction(bad)
    assert C.to_fraction_matrix([0, 1.5, 0, 0]).tolist() == [[0], [Fraction(3, 2)], [0], [0]]  # 1-D B is a column


def test_ldl_pivots_and_exact_definiteness():
    M = [[4, 2, 0], [2, 5, 1], [0, 1, 3]]
    piv = C.ldl_pivots(M)
    assert piv == [4, 4, Fraction(11, 4)]
    assert np.prod([float(p) for p in piv]) == pytest.approx(np.linalg.det(_arr(M)))
    assert C.is_positive_definite(M) and not C.is_negative_definite(M)
    assert C.is_negative_definite([[-v for v in r] for r in M])
    # semidefinite with an exact zero: provable exactly (only rounding cannot produce it)
    S = [[1, 1, 0], [1, 1, 0], [0, 0, 0]]
    assert C.is_positive_semidefinite(S) and not C.is_positive_definite(S)
    assert C.is_negative_semidefinite([[-v for v in r] for r in S])
    assert not C.is_positive_semidefinite([[0, 1], [1, 0]])
    assert not C.is_positive_semidefinite([[1, 2], [2, 1]])
    # a margin of 10^-30 is decided exactly
    tiny = Fraction(1, 10**30)
    assert C.is_positive_definite([[tiny, 0], [0, 1]]) and not C.is_positive_definite([[-tiny, 0], [0, 1]])
    with pytest.raises(ValueError):
        C.ldl_pivots([[1, 2], [3, 4]])  # not symmetric


def test_exact_definiteness_of_large_rationals_12x12():
    rng = np.random.default_rng(5)
    X = rng.standard_normal((12, 12))
    M = X @ X.T + 1e-3 * np.eye(12)
    Mq = [[C.round_fraction(Fraction(v), 30) for v in r] for r in M]
    Mq = [[(Mq[i][j] + Mq[j][i]) / 2 for j in range(12)] for i in range(12)]
    assert C.is_positive_definite(Mq)
    Mq[0][0] -= Fraction(int(1e6))
    assert not C.is_positive_definite(Mq)


def test_exact_projection_onto_gain_constraint():
    rng = np.random.default_rng(3)
    n, p = 4, 2
    B = C.to_fraction_matrix(rng.integers(-3, 4, (n, p)).tolist())
    S = rng.integers(-5, 6, (n, n))
    S = C.to_fraction_matrix((S + S.T).tolist())
    K = B.T @ S  # consistent: K = B^T S with S symmetric
    R0 = C.to_fraction_matrix(rng.standard_normal((n, n)).round(6).tolist())
    R = C.project_onto_gain_constraint(R0, B, K)
    assert (B.T @ R == K).all() and (R == R.T).all()
    assert (C.project_onto_gain_constraint(R, B, K) == R).all()  # idempotent
    # orthogonality: the correction is Frobenius-orthogonal to the directions of the affine set
    D = X.sym(R0) - R
    for _ in range(5):
        E = rng.standard_normal((n, n))
        E = C.to_fraction_matrix((E + E.T).round(4).tolist())
        N = C.project_onto_gain_constraint(E, B, X.zeros(p, n))  # a direction of the affine set
        assert (B.T @ N == X.zeros(p, n)).all()
        assert sum(D[i][j] * N[i][j] for i in range(n) for j in range(n)) == 0
    # inconsistent gains: with B = [e1 e2], B^T R = K_u needs the 2 x 2 block K_u B to be symmetric
    Be = [[1, 0], [0, 1], [0, 0], [0, 0]]
    K_bad = [[1, Fraction(1, 7), 0, 0], [0, 1, 0, 0]]
    with pytest.raises(C.ProjectionInfeasible):
        C.project_onto_gain_constraint(R0, Be, K_bad)


# ---------------------------------------------------------------------- Theorem 1 (Example 1)


def test_theorem1_strict_variant_on_example1_is_proved_and_rechecked(tmp_path):
    cert = C.certify_theorem1_strict(A1, B1, Q1, G1, delta=1e-3)
    assert cert.outcome.verdict is Verdict.PROVED, cert.outcome.summary
    assert cert.outcome.evidence.details["exact"] is True and cert.outcome.evidence.tolerance == 0.0
    assert "proved (exact certificate)" in cert.outcome.summary
    data = cert.to_json()
    assert data["format"] == "gpc_verify-certificate/1" and data["kind"] == "theorem1"
    assert data["inputs"]["A"][0] == ["-27/8", "-9/2", "-33/8", "-13/4"]
    assert data["inputs"]["Q"][0][0] == "1/10" and data["inputs"]["gamma"] == "5"
    assert isinstance(data["precision_digits"], int)
    names = {c["name"]: c["matrix"] for c in data["claims"]}
    assert names["Theorem 1 Riccati inequality"] == "negative definite"
    assert names["R positive definite"] == "positive definite"
    # the certified gain is within the stated distance of the design's
    sv = cert.outcome.evidence.details["strict_variant"]
    R0 = _ex1_equation_R()
    K_cert = np.array([[float(v) for v in r] for r in cert.derived["K_u"]])
    assert np.max(np.abs(K_cert - _arr(B1).T @ R0)) == pytest.approx(sv["gain_difference_maxabs"], rel=1e-6)
    assert 0 < sv["gain_difference_maxabs"] < 1e-2
    assert sv["gain_difference_relative"] == pytest.approx(
        sv["gain_difference_maxabs"] / np.max(np.abs(_arr(B1).T @ R0)), rel=1e-9)
    R_cert = np.array([[float(v) for v in r] for r in cert.variables["R"]])
    assert sv["variable_difference_maxabs"] == pytest.approx(np.max(np.abs(R_cert - R0)), rel=1e-6)
    # the independent exact re-check, from the data and from a file
    assert C.check_certificate(data).verdict is Verdict.PROVED
    path = cert.write(tmp_path / "t1.json")
    out = C.check_certificate(path)
    assert out.verdict is Verdict.PROVED and out.evidence.details["status"] == "valid"
    assert cli_main(["check-certificate", str(path)]) == 0


def test_asymmetric_numeric_solution_is_projected_onto_symmetric_matrices():
    """The projection step of the rounding-projection method includes symmetry: a numeric R with
    a skew-symmetric part (as solvers return it; here larger than the rounding unit) is certified
    through its exactly symmetric projection, and the certificate's R is symmetric and re-checks."""
    R = sl.solve_continuous_are(_arr(A1), _arr(B1), 2 * (1 + 1e-3) * _arr(Q1), np.eye(1) / G1)  # strict
    skew = np.triu(np.ones((4, 4)), 1)
    R_asym = R + 3e-4 * (skew - skew.T)     # larger than the first rounding unit 10^-4
    cert = C.certify("theorem1", _ex1_inputs(), {"R": R_asym})
    assert cert.proved, cert.outcome.summary
    Rc = cert.variables["R"]
    assert X.is_symmetric(Rc)
    data = cert.to_json()
    assert C.check_certificate(data).verdict is Verdict.PROVED
    assert np.max(np.abs(X.to_floats(Rc) - R)) < 1e-6


@pytest.mark.parametrize("rows, relation, margin, scale", [
    ([[-1, 0], [0, Fraction(-1, 2)]], "negative definite", 0.5, 1.0),
    ([[Fraction(1, 4), 0], [0, Fraction(1, 2)]], "positive definite", 0.25, 1.0),
    ([[3, 0], [0, 2]], "positive semidefinite", 2.0, 3.0),
    ([[0, Fraction(1, 8)], [Fraction(1, 8), 0]], "zero", -0.125, 1.0),
    ([[-4, 0], [0, 1]], "negative semidefinite", -1.0, 4.0),
])
def test_numeric_margin_sign_and_scale(rows, relation, margin, scale):
    """The diagnostic margin is positive inside the required set and negative outside; the scale
    it is judged against is max(1, max |M_ij|)."""
    from gpc_verify.exact.kinds import Claim

    c = Claim("c", "M", relation, "test", X.fmat(rows), on_inputs=False)
    got = C._numeric_margin(c)
    assert got == (pytest.approx(margin, abs=1e-12), scale)


def test_a_margin_at_the_tightness_threshold_is_reported_as_tight():
    """|margin| <= 1e-9 max(1, max|M|) is "no strict margin" (here R = 1e-9 exactly, margin 1e-9);
    an exact point that holds is proved all the same, and the note says it was taken as given."""
    inputs = {"A": [["-1"]], "B": [["1"]], "Q": [["1/10000000000"]], "gamma": 1}
    tight = C.certify("theorem1", inputs, {"R": [["1/1000000000"]]})
    assert tight.proved and tight.precision_digits is None
    assert any("almost no margin in R positive definite" in n and "as given" in n for n in tight.notes)
    margins = tight.outcome.evidence.details["numeric_margins"]
    assert margins["R positive definite"] == pytest.approx(1e-9, rel=1e-12)
    assert margins["Theorem 1 Riccati inequality"] == pytest.approx(1.8e-9, rel=1e-6)
    roomy = C.certify("theorem1", inputs, {"R": [["2/1000000000"]]})
    assert roomy.proved and not roomy.notes


def test_theorem1_equality_solution_is_not_proved():
    R = _ex1_equation_R()
    cert = C.certify("theorem1", _ex1_inputs(), {"R": R})
    assert cert.outcome.verdict is Verdict.INCONCLUSIVE
    assert "no strict margin" in cert.outcome.summary
    assert cert.outcome.evidence.details["reason_code"] == "no_strict_margin"
    assert all(not a["proved"] for a in cert.outcome.evidence.details["attempts"])
    # its (honest) record is not a valid certificate
    assert C.check_certificate(cert.to_json()).evidence.details["status"] == "invalid"
    # through a duck-typed design object
    design = SimpleNamespace(method="theorem1", gamma=5.0, epsilon=None, R=R, K_u=_arr(B1).T @ R,
                             Rtilde=None, mu=0.0)
    cd = C.certify_design(design, A1, B1, Q1)
    assert cd.outcome.verdict is Verdict.INCONCLUSIVE
    assert "no strict margin" in cd.reason and "the design solves the Riccati equation" in cd.reason


def test_equality_solution_points_to_its_own_strict_variant():
    """A Riccati equation solution passed to certify() without a context names the strict variant
    of its own theorem: Theorem 1 -> certify_theorem1_strict, Theorem 2 -> certify_theorem2_strict."""
    R = _ex1_equation_R()
    c1 = C.certify("theorem1", _ex1_inputs(), {"R": R})
    P = _ex2_equation_P()
    c2 = C.certify("theorem2", {"A": A2, "B": B2, "Q": Q2, "gamma": G2, "mu": MU2}, {"P": P})
    for cert, own, other in ((c1, "certify_theorem1_strict", "certify_theorem2_strict"),
                             (c2, "certify_theorem2_strict", "certify_theorem1_strict")):
        assert cert.outcome.evidence.details["reason_code"] == "no_strict_margin"
        assert own in cert.reason and other not in cert.reason
        assert "makes the inequality an equality" in cert.reason


def test_strict_variants_share_the_default_delta_the_report_states():
    """Both strict variants, called with their defaults, perturb 2Q by the same delta = 1e-3 that
    the report's row label "strict variant (2(1 + 1e-3) Q)" states."""
    from gpc_verify.report.collect import certificate_rows

    R = _ex1_equation_R()
    P = _ex2_equation_P()
    designs = ((EXAMPLE1.spec, SimpleNamespace(method="theorem1", gamma=G1, epsilon=None, R=R, K_u=_arr(B1).T @ R,
                                               Rtilde=None, mu=0.0)),
               (EXAMPLE2.spec, SimpleNamespace(method="theorem2", gamma=G2, epsilon=None, R=P,
                                               K_u=_arr(B2).T @ P, Rtilde=None, mu=MU2)))
    for spec, design in designs:
        rows = certificate_rows("r", "s", "src", spec, design)
        strict = [r for r in rows if r["variant"].startswith("strict variant")]
        assert len(strict) == 1 and strict[0]["status"] == "proved", design.method
        label = re.search(r"2\(1 \+ ([0-9.e+-]+)\) Q", strict[0]["variant"])
        assert label is not None
        notes = " ".join(strict[0]["certificate"]["notes"])
        recorded = re.search(r"\(delta = ([0-9/]+), mode 'scale'\)", notes)
        assert recorded is not None, notes
        assert Fraction(recorded.group(1)) == Fraction(label.group(1)) == Fraction(1, 1000), design.method


def test_theorem1_strict_shift_mode_and_equivalence_with_scipy():
    cert = C.certify_theorem1_strict(A1, B1, Q1, G1, delta=1e-2, mode="shift")
    assert cert.proved
    Rd = sl.solve_continuous_are(_arr(A1), _arr(B1), 2 * _arr(Q1) + 1e-2 * np.eye(4), np.eye(1) / G1)
    Rc = np.array([[float(v) for v in r] for r in cert.variables["R"]])
    assert np.max(np.abs(Rc - Rd)) <= 10.0 ** -cert.precision_digits * 4


# ---------------------------------------------------------------------- Theorem 2 (Example 2)


def test_theorem2_strict_variant_on_example2_is_proved():
    cert = C.certify_theorem2_strict(A2, B2, Q2, G2, MU2, delta=1e-3)
    assert cert.proved, cert.outcome.summary
    assert C.check_certificate(cert.to_json()).verdict is Verdict.PROVED
    # the equality solution (design) is not
    P0 = _ex2_equation_P()
    design = SimpleNamespace(method="theorem2", gamma=G2, epsilon=None, R=P0, K_u=None, Rtilde=None, mu=MU2)
    cd = C.certify_design(design, A2, B2, Q2)
    assert cd.outcome.verdict is Verdict.INCONCLUSIVE and "no strict margin" in cd.reason


# ---------------------------------------------------------------------- Corollaries 1 and 2 (LMIs)


def _solve_corollary1(A, B, Q, eps, margin, objective):
    A, B, Q = _arr(A), _arr(B), _arr(Q)
    n = A.shape[0]
    Rt = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    Xi = cp.bmat([[A @ Rt + Rt @ A.T - g * B @ B.T, 2 * Rt @ Q], [2 * Q @ Rt, -2 * Q]])
    cons = [Xi << -margin * np.eye(2 * n), Rt >> (1 / eps) * np.eye(n), g >= 0]
    obj = cp.trace(Rt) if objective == "trace" else g + cp.trace(Rt)
    prob = cp.Problem(cp.Minimize(obj), cons)
    prob.solve(solver="CLARABEL")
    assert prob.status == "optimal"
    return Rt.value, float(g.value)


def test_corollary1_lmi_is_proved_and_rechecked():
    # Example 1's A and Q with B = e2 (lambda_max(B B^T) = 1, exactly on the bound of Corollary 1)
    Rt, g = _solve_corollary1(A1, B2, Q1, 5, 1e-3, "gamma")
    cert = C.certify("corollary1", {"A": A1, "B": B2, "Q": Q1, "epsilon": 5}, {"Rt": Rt, "gamma": g})
    assert cert.proved, cert.outcome.summary
    claims = {c["name"]: c["matrix"] for c in cert.to_json()["claims"]}
    assert claims["lambda_max(B B^T) <= 1"] == "positive semidefinite"  # I - B^T B = 0 exactly
    assert claims["Corollary 1 LMI Xi~ < 0"] == "negative definite"
    assert C.check_certificate(cert.to_json()).verdict is Verdict.PROVED


def test_corollary1_boundary_solution_needs_and_reports_interior_shift():
    # minimizing trace(Rt) puts Rt on the boundary Rt = eps^-1 I; the interior-point solver stays
    # ~1e-9 inside, so move it to 1e-7 outside (a typical solver tolerance). Rounding to 10^-k with
    # k >= 8 moves eigenvalues by at most n * 10^-k / 2 = 2e-8 < 1e-7: never provable that way
    Rt, g = _solve_corollary1(A1, B2, Q1, 5, 1e-3, "trace")
    Rt = Rt - (np.linalg.eigvalsh(Rt)[0] - 0.2 + 1e-7) * np.eye(4)
    inputs = {"A": A1, "B": B2, "Q": Q1, "epsilon": 5}
    plain = C.certify("corollary1", inputs, {"Rt": Rt, "gamma": g}, interior_shift=False, min_digits=8)
    assert not plain.proved
    assert plain.outcome.evidence.details["reason_code"] == "violated"
    assert "Rt - eps^-1 I >= 0" in plain.reason
    cert = C.certify("corollary1", inputs, {"Rt": Rt, "gamma": g})
    assert cert.proved, cert.outcome.summary
    assert "interior_shift" in cert.outcome.evidence.details
    assert any("shift" in n for n in cert.notes)
    assert C.check_certificate(cert.to_json()).verdict is Verdict.PROVED


def test_corollary1_on_example1_fails_its_input_hypothesis():
    # Example 1 has B = 1.5 e2: lambda_max(B B^T) = 9/4 > 1, so Corollary 1 does not apply
    Rt, g = _solve_corollary1(A1, B1, Q1, 5, 1e-3, "gamma")
    cert = C.certify("corollary1", {"A": A1, "B": B1, "Q": Q1, "epsilon": 5}, {"Rt": Rt, "gamma": g})
    assert cert.outcome.verdict is Verdict.INCONCLUSIVE
    assert cert.outcome.evidence.details["reason_code"] == "input_hypothesis_false"
    assert "lambda_max(B B^T) <= 1" in cert.reason


def test_corollary2_lmi_on_example2_is_proved():
    A, B, Q = _arr(A2), _arr(B2), _arr(Q2)
    n, eps = 4, 5
    Pt = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    Z = np.zeros((n, n))
    Xi = cp.bmat([[A @ Pt + Pt @ A.T - g * B @ B.T + np.eye(n), 2 * Pt @ Q, MU2 * Pt],
                  [2 * Q @ Pt, -2 * Q, Z], [MU2 * Pt, Z, -np.eye(n)]])
    prob = cp.Problem(cp.Minimize(g), [Xi << -1e-4 * np.eye(3 * n), Pt >> (1 / eps) * np.eye(n)])
    prob.solve(solver="CLARABEL")
    assert prob.status == "optimal"
    design = SimpleNamespace(method="corollary2", gamma=float(g.value), epsilon=eps, R=None, K_u=None,
                             Rtilde=Pt.value, mu=MU2)
    cert = C.certify_design(design, A2, B2, Q2)
    assert cert.proved, cert.outcome.summary
    assert cert.kind == "corollary2" and len(cert.variables["Pt"]) == 4
    data = cert.to_json()
    assert C.check_certificate(data).verdict is Verdict.PROVED
    # the derived gain K_u = B^T Pt^-1 is exact and re-checked
    K = np.array([[float(v) for v in r] for r in cert.derived["K_u"]])
    assert np.allclose(K, B.T @ np.linalg.inv(_arr([[float(v) for v in r] for r in cert.variables["Pt"]])))


# ---------------------------------------------------------------------- audits of given gains


def _audit_R(A, B, Q, K_u, gamma):
    A, B, Q, K = _arr(A), _arr(B), _arr(Q), _arr(K_u)
    n = A.shape[0]
    R = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    M = R @ A + A.T @ R - gamma * K.T @ K + 2 * Q
    prob = cp.Problem(cp.Minimize(t), [B.T @ R == K, R >> 1e-3 * np.eye(n), M << t * np.eye(n), t >= -1])
    prob.solve(solver="CLARABEL")
    assert prob.status == "optimal"
    return R.value


def test_audit_of_the_papers_printed_gain_is_proved_exactly(tmp_path):
    R = _audit_R(A1, B1, Q1, K_U_PAPER, G1)  # the solver's R satisfies B^T R = K_u only approximately
    design = SimpleNamespace(method="given", gamma=5.0, epsilon=None, R=R, K_u=np.array(K_U_PAPER),
                             Rtilde=None, mu=0.0)
    cert = C.certify_design(design, A1, B1, Q1)
    assert cert.kind == "audit_theorem1"
    assert cert.proved, cert.outcome.summary
    # the projection made B^T R = K_u hold exactly, with K_u the printed decimals
    assert (C.to_fraction_matrix(B1).T @ cert.variables["R"] == C.to_fraction_matrix(K_U_PAPER)).all()
    assert cert.to_json()["inputs"]["K_u"] == [["2653/10000", "10549/10000", "3939/5000", "679/1000"]]
    path = cert.write(tmp_path / "audit.json")
    assert cli_main(["check-certificate", str(path)]) == 0


def test_audit_theorem2_block_form_is_proved():
    gamma, mu = G2, MU2
    P = solve_stabilizing(_arr(A2), gamma * _arr(B2) @ _arr(B2).T - np.eye(4),
                          2 * 1.01 * _arr(Q2) + mu**2 * np.eye(4), "test")
    K_u = np.round(_arr(B2).T @ P, 6)  # given gain: 6 decimals
    # R with B^T R = K_u near P; the projection handles the rounding of K_u
    cert = C.certify("audit_theorem2", {"A": A2, "B": B2, "Q": Q2, "gamma": gamma, "mu": mu, "K_u": K_u}, {"R": P})
    assert cert.proved, cert.outcome.summary
    assert C.check_certificate(cert.to_json()).verdict is Verdict.PROVED


def test_audit_with_inconsistent_gain_is_projection_infeasible():
    # p = 2: B^T R = K_u needs K_u B symmetric; here it is not
    A = [[0, 1], [-1, -1]]
    B = [[1, 0], [0, 1]]
    K_u = [[1, "1/3"], ["1/2", 2]]
    cert = C.certify("audit_theorem1", {"A": A, "B": B, "Q": [[1, 0], [0, 1]], "gamma": 1, "K_u": K_u},
                     {"R": np.eye(2)})
    assert cert.outcome.verdict is Verdict.INCONCLUSIVE
    assert cert.outcome.evidence.details["reason_code"] == "projection_infeasible"
    assert "projection infeasible" in cert.outcome.summary


# ---------------------------------------------------------------------- infeasible is never proved


def _pinned_case(sign):
    """B = I pins R = K_u; Q is chosen so that the audit matrix is exactly -1e-6 I (feasible with a
    tiny margin); sign = +1 perturbs Q by +1e-6 I so that the matrix is +1e-6 I: infeasible for
    every R, since B^T R = K_u leaves no freedom."""
    A = C.to_fraction_matrix([[Fraction(-2), Fraction(1, 2), 0], [Fraction(1, 4), Fraction(-3), Fraction(1)],
                              [0, Fraction(-1, 2), -1]])
    R = C.to_fraction_matrix([[Fraction(2), Fraction(1, 3), 0], [Fraction(1, 3), Fraction(1), Fraction(1, 5)],
                              [0, Fraction(1, 5), Fraction(3, 2)]])
    g = Fraction(1)
    base = R @ A + A.T @ R - g * (R @ R)  # R A + A^T R - g R^2
    eta = Fraction(1, 10**6)
    Q = Fraction(1, 2) * (-base + X.eye(3, -eta))
    if sign > 0:
        Q = Q + X.eye(3, eta)
    assert C.is_positive_definite(Q)
    inputs = {"A": A, "B": X.eye(3), "Q": Q, "gamma": g, "K_u": R}
    return inputs, np.array([[float(v) for v in r] for r in R])


def test_tiny_margin_is_proved_but_perturbed_infeasible_case_never_is():
    inputs, Rf = _pinned_case(-1)
    assert C.certify("audit_theorem1", inputs, {"R": Rf}).proved
    inputs, Rf = _pinned_case(+1)
    kind = C.KINDS["audit_theorem1"]
    M = kind.variable_claims(parse_inputs(kind, inputs), {"R": inputs["K_u"]})[-1].matrix
    assert max(np.linalg.eigvalsh(np.array([[float(v) for v in r] for r in M]))) == pytest.approx(1e-6)
    rng = np.random.default_rng(0)
    for R_try in [Rf, Rf + 1e-3 * rng.standard_normal((3, 3)), Rf + 1e-7 * rng.standard_normal((3, 3))]:
        cert = C.certify("audit_theorem1", inputs, {"R": R_try}, max_digits=30, step=1)
        assert cert.outcome.verdict is Verdict.INCONCLUSIVE
        assert cert.outcome.evidence.details["reason_code"] == "violated"
        assert all(not a["proved"] for a in cert.outcome.evidence.details["attempts"])
    # a perturbed *input* of the Example 1 strict certificate breaks it, too
    # (Q + eta I with eta chosen so that the Riccati matrix gets the eigenvalue ~ +1e-6)
    cert = C.certify_theorem1_strict(A1, B1, Q1, G1, delta=1e-4)
    assert cert.proved
    lhs = next(c for c in C.KINDS["theorem1"].variable_claims(cert.inputs, cert.variables)
               if c.name == "Theorem 1 Riccati inequality")
    lam = max(np.linalg.eigvalsh(np.array([[float(v) for v in r] for r in lhs.matrix])))
    assert -1e-4 < lam < 0  # the strict margin is small
    eta = C.round_fraction(Fraction((-lam + 1e-6) / 2), 12)
    data = cert.to_json()
    data["inputs"]["Q"] = [[str(Fraction(v) + (eta if i == j else 0)) for j, v in enumerate(r)]
                           for i, r in enumerate(data["inputs"]["Q"])]
    out = C.check_certificate(data)
    assert out.verdict is Verdict.REFUTED and "Theorem 1 Riccati inequality" in out.summary


# ---------------------------------------------------------------------- tampering and bad files


@pytest.fixture(scope="module")
def audit_cert_json():
    R = _audit_R(A1, B1, Q1, K_U_PAPER, G1)
    cert = C.certify("audit_theorem1", {**_ex1_inputs(), "K_u": K_U_PAPER}, {"R": R})
    assert cert.proved
    return cert.to_json()


def _edit_digit(s: str) -> str:
    """Change the last digit of the numerator of a rational string by one."""
    num, sep, den = s.partition("/")
    d = int(num[-1])
    return num[:-1] + str((d + 1) % 10) + sep + den


def test_one_digit_edit_of_R_breaks_the_gain_constraint(audit_cert_json, tmp_path):
    assert C.check_certificate(audit_cert_json).verdict is Verdict.PROVED
    bad = copy.deepcopy(audit_cert_json)
    R = bad["variables"]["R"]
    R[1][2] = _edit_digit(R[1][2])
    R[2][1] = R[1][2]  # keep it symmetric: only B^T R = K_u (1.5 * R[1][:]) breaks
    out = C.check_certificate(bad)
    assert out.verdict is Verdict.REFUTED and out.evidence.details["status"] == "invalid"
    assert "B^T R = K_u" in out.summary
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(bad))
    assert cli_main(["check-certificate", str(path)]) == 1
    # one digit in R off the row pinned by K_u: symmetry breaks
    bad2 = copy.deepcopy(audit_cert_json)
    bad2["variables"]["R"][0][3] = _edit_digit(bad2["variables"]["R"][0][3])
    assert "R symmetric" in C.check_certificate(bad2).summary


def test_one_digit_edit_of_an_input_breaks_definiteness():
    data = C.certify_theorem1_strict(A1, B1, Q1, G1, delta=1e-3).to_json()
    assert data["inputs"]["Q"][0][0] == "1/10"
    data["inputs"]["Q"][0][0] = "9/10"
    out = C.check_certificate(data)
    assert out.verdict is Verdict.REFUTED
    assert "Theorem 1 Riccati inequality" in out.summary and "pivot" in out.summary


def test_weakened_or_missing_claims_and_wrong_verdict_are_rejected():
    rt, g = _solve_corollary1(A1, B2, Q1, 5, 1e-3, "gamma")
    data = C.certify("corollary1", {"A": A1, "B": B2, "Q": Q1, "epsilon": 5}, {"Rt": rt, "gamma": g}).to_json()
    weak = copy.deepcopy(data)
    for c in weak["claims"]:
        if c["name"] == "Corollary 1 LMI Xi~ < 0":
            c["matrix"] = "negative semidefinite"  # Corollary 1 requires < 0
    assert "weaker" in C.check_certificate(weak).summary
    dropped = copy.deepcopy(data)
    dropped["claims"] = [c for c in dropped["claims"] if c["name"] != "Rt - eps^-1 I >= 0"]
    assert "missing" in C.check_certificate(dropped).summary
    inc = copy.deepcopy(data)
    inc["verdict"] = "inconclusive"
    assert C.check_certificate(inc).evidence.details["status"] == "invalid"
    der = copy.deepcopy(data)
    der["derived"]["K_u"][0][1] = _edit_digit(der["derived"]["K_u"][0][1])
    assert "derived K_u" in C.check_certificate(der).summary


def test_float_instead_of_rational_string_is_rejected(audit_cert_json, tmp_path, capsys):
    bad = copy.deepcopy(audit_cert_json)
    bad["inputs"]["gamma"] = 5.0
    out = C.check_certificate(bad)
    assert out.verdict is Verdict.INCONCLUSIVE and out.evidence.details["status"] == "bad_format"
    assert "inputs.gamma" in out.summary and "rational string" in out.summary and "float" in out.summary
    bad = copy.deepcopy(audit_cert_json)
    bad["variables"]["R"][0][0] = 0.25
    out = C.check_certificate(bad)
    assert "variables.R[0][0]" in out.summary and out.evidence.details["status"] == "bad_format"
    path = tmp_path / "float.json"
    path.write_text(json.dumps(bad))
    assert cli_main(["check-certificate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "variables.R[0][0]" in err and "Traceback" not in err


@pytest.mark.parametrize("content", ["{not json", "[1, 2]", '{"format": "gpc_verify-certificate/1"}', ""])
def test_cli_exit_status_2_for_unreadable_files(tmp_path, capsys, content):
    path = tmp_path / "bad.json"
    path.write_text(content)
    assert cli_main(["check-certificate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and "Traceback" not in err


def test_cli_missing_file_and_bad_shapes(tmp_path, audit_cert_json, capsys):
    assert cli_main(["check-certificate", str(tmp_path / "nope.json")]) == 2
    bad = copy.deepcopy(audit_cert_json)
    bad["inputs"]["B"] = bad["inputs"]["B"][:3]
    assert C.check_certificate(bad).evidence.details["status"] == "bad_format"
    bad = copy.deepcopy(audit_cert_json)
    bad["inputs"]["gamma"] = "5/0"
    assert "zero denominator" in C.check_certificate(bad).summary
    bad = copy.deepcopy(audit_cert_json)
    bad["kind"] = "theorem9"
    assert C.check_certificate(bad).evidence.details["status"] == "bad_format"


def test_certify_rejects_bad_requests():
    with pytest.raises(SpecError):
        C.certify("theorem9", {}, {})
    with pytest.raises(SpecError) as e:
        C.certify("theorem1", {"A": A1, "B": B1, "Q": Q1}, {"R": np.eye(4)})
    assert e.value.field == "inputs.gamma"
    with pytest.raises(SpecError) as e:
        C.certify("theorem1", _ex1_inputs(), {"R": np.eye(3)})
    assert e.value.field == "variables.R"


def test_exact_variables_are_checked_as_given():
    # R = I and A = -I, B = 0-ish: R A + A^T R + 2Q = -2I + 2Q < 0 for Q = I/2, exactly
    inputs = {"A": [[-1, 0], [0, -1]], "B": [[0], [1]], "Q": [["1/2", 0], [0, "1/2"]], "gamma": 1}
    cert = C.certify("theorem1", inputs, {"R": [[1, 0], [0, 1]]})
    assert cert.proved and cert.precision_digits is None
    assert C.check_certificate(cert.to_json()).verdict is Verdict.PROVED


@pytest.mark.parametrize("kw, field", [({"delta": 0}, "delta"), ({"delta": -1e-3}, "delta"),
                                       ({"mode": "tilt"}, "mode"), ({"gamma": 0}, "gamma")])
def test_strict_variant_refuses_a_non_strict_perturbation(kw, field):
    """delta = 0 is the Riccati equation itself, whose solution has no margin: refused, named."""
    args = {"gamma": G1, **kw}
    gamma = args.pop("gamma")
    with pytest.raises(SpecError) as ei:
        C.certify_theorem1_strict(A1, B1, Q1, gamma, **args)
    assert ei.value.field == field


@pytest.mark.parametrize("A, B, Q, field, words", [
    ([[0, 1, 0], [0, 0, 1]], [[0], [1]], [[1, 0], [0, 1]], "A", "square"),
    ([[0, 1], [0, 0]], [[0], [1], [1]], [[1, 0], [0, 1]], "B", "rows"),
    ([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 1], [0, 0]], "Q", "3 x 2"),
    ([[0, 1], [0, 0]], [[0], [1]], [[1, 2], [0, 1]], "Q", "symmetric"),
    ([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, -1]], "Q", "positive definite"),
])
@pytest.mark.parametrize("theorem", [1, 2])
def test_strict_variants_name_the_bad_input(A, B, Q, field, words, theorem):
    """The strict variants check A (d x d), B (d rows) and Q = Q^T > 0 before they solve the
    Riccati equation, so bad input is a SpecError naming the field, not a numpy error."""
    with pytest.raises(SpecError) as ei:
        if theorem == 1:
            C.certify_theorem1_strict(A, B, Q, 1.0)
        else:
            C.certify_theorem2_strict(A, B, Q, 1.0, 0.1)
    assert ei.value.field == field and words in str(ei.value), str(ei.value)
