"""The ``lqr`` kind and the ``riccati`` solver: published numbers, closed forms, independent
recursions, scipy, Lyapunov evaluation and Monte Carlo rollouts of the stochastic system.

Where the numbers come from:
* python-control (not a dependency; its published test expectations are copied here):
  ``control/tests/statefbk_test.py`` (TestStatefbk.test_DLQR_4args / test_DLQR_3args with
  check_DLQR; TestStatefbk.test_dare) and ``control/tests/mateqn_test.py``
  (TestMatrixEquations.test_dare). python-control checks with ``assert_array_almost_equal``
  (|error| < 1.5e-6); rlcli is held to tighter, stated tolerances.
* Closed forms: the scalar DARE p = q + γa²p − γ²a²b²p²/(r + γb²p) is a quadratic in p; with
  a = b = q = r = γ = 1 it gives the golden ratio P = (1 + √5)/2 and K = P/(1 + P).
* scipy.linalg.solve_discrete_are, and plain-numpy recursions written here in the textbook
  (non-Joseph, explicitly discounted) form — independent of rlcli's √γ scaling and Joseph form.

Tolerances: the DARE and Lyapunov solvers are backward stable, so P carries a relative error of
about cond·n·ε; for the small, well-conditioned problems here (closed-loop spectral radius ≤ 0.95,
cond ≲ 1e2) 1e-10 relative leaves three orders of magnitude of slack while still catching any
algebra error (which shows up at 1e-3 or worse).
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

import rlcli
from rlcli import linear_systems as ls
from rlcli.errors import SpecError
from rlcli.models import LQModel
from rlcli.solvers import lq_kernels as lq
from rlcli.solvers import riccati

PHI = (1 + math.sqrt(5)) / 2
REL = 1e-10  # see the module docstring

DOUBLE_INTEGRATOR = {
    "kind": "lqr", "A": [[1.0, 0.1], [0.0, 1.0]], "B": [[0.005], [0.1]],
    "Q": [[1.0, 0.0], [0.0, 1.0]], "R": [[0.1]], "x0": [1.0, 0.0],
}


def spec(problem: dict, **rest) -> dict:
    return {"problem": problem, **rest}


def lqr(A, B, Q, R, x0=None, **extra) -> dict:
    A = np.atleast_2d(np.asarray(A, float))
    x0 = np.ones(len(A)) if x0 is None else x0
    return {"kind": "lqr", "A": A.tolist(), "B": np.atleast_2d(np.asarray(B, float)).tolist(),
            "Q": np.atleast_2d(np.asarray(Q, float)).tolist(),
            "R": np.atleast_2d(np.asarray(R, float)).tolist(),
            "x0": np.asarray(x0, float).tolist(), **extra}


def solve(problem: dict, **rest) -> rlcli.Result:
    return rlcli.solve(spec(problem, **rest))


def model_of(A, B, Q, R, *, discount=1.0, horizon=None, W=None, x0=None, QN=None) -> LQModel:
    """An LQModel built directly (bypassing the spec's checks, e.g. for python-control's
    indefinite Q)."""
    A, B, Q, R = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, Q, R))
    n = A.shape[-1]
    return LQModel(A=A, B=B, Q=Q, R=R, QN=Q if QN is None else np.asarray(QN, float),
                   W=np.zeros((n, n)) if W is None else np.asarray(W, float),
                   x0=np.ones(n) if x0 is None else np.asarray(x0, float),
                   discount=discount, horizon=horizon)


def assert_rel(actual, expected, rel=REL, what=""):
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = max(float(np.abs(expected).max(initial=0.0)), 1e-300)
    err = float(np.abs(actual - expected).max(initial=0.0)) / scale
    assert err <= rel, f"{what}: relative error {err:.3g} > {rel:g}\n{actual}\n{expected}"


# --- python-control's published expectations --------------------------------------------


@pytest.mark.parametrize("horizon", ["infinite", 200])
def test_python_control_statefbk_DLQR_4args(horizon) -> None:
    """python-control control/tests/statefbk_test.py, TestStatefbk.test_DLQR_4args (and
    test_DLQR_3args), checked by check_DLQR: A = 0, B = 1, Q = 10, R = 2 gives S = Q = 10,
    K = 0 and the closed-loop pole 0. With A = 0 the recursion is exact in floating point
    (BᵀPA = 0, so every stage gives K = 0, P = Q); the QZ-based DARE is within a few ulps."""
    result = solve(lqr(0.0, 1.0, 10.0, 2.0, horizon=horizon))
    d = result.to_dict()
    P = np.asarray(d["riccati"])
    K = np.asarray(d["gain"] if horizon == "infinite" else d["gains"])
    if horizon == "infinite":
        assert_rel(P, [[10.0]], 1e-14, "S")
    else:
        assert np.all(P == 10.0)
    assert np.all(K == 0.0)
    assert d["closed_loop_eigenvalues"] == [[0.0, 0.0]]


def test_python_control_statefbk_test_dare() -> None:
    """python-control statefbk_test.py, TestStatefbk.test_dare: A = diag(0.5, 2), B = Q = R = I;
    the stabilizing solution has closed-loop eigenvalues |L| < 1. The problem decouples into
    scalar DAREs p² − a²p − 1 = 0, so also p = (a² + √(a⁴ + 4))/2, K = ap/(1 + p), L = a/(1 + p)."""
    a = np.array([0.5, 2.0])
    d = solve(lqr(np.diag(a), np.eye(2), np.eye(2), np.eye(2), x0=[1.0, 1.0])).to_dict()
    L = np.array([complex(re, im) for re, im in d["closed_loop_eigenvalues"]])
    assert np.all(np.abs(L) < 1)
    p = (a**2 + np.sqrt(a**4 + 4)) / 2
    assert_rel(d["riccati"], np.diag(p), what="P")
    assert_rel(d["gain"], np.diag(a * p / (1 + p)), what="K")
    assert_rel(sorted(L.real), sorted(a / (1 + p)), what="closed-loop eigenvalues")


MATEQN_DARE = [  # python-control control/tests/mateqn_test.py, TestMatrixEquations.test_dare
    ([[-0.6, 0], [-0.1, -0.4]], [[2, 1], [0, 1]], [[2, 1], [1, 0]], [[1, 0], [0, 1]]),
    ([[1, 0], [-1, 1]], [[1], [0]], [[0, 1], [1, 1]], [[2]]),
]


@pytest.mark.parametrize("A, B, Q, R", MATEQN_DARE, ids=["mimo", "siso"])
def test_python_control_mateqn_test_dare(A, B, Q, R) -> None:
    """python-control mateqn_test.py, TestMatrixEquations.test_dare: G = (BᵀXB + R)⁻¹BᵀXA,
    X = AᵀXA − AᵀXBG + Q and |eig(A − BG)| < 1. Its Q's are indefinite (eigenvalues 1 ± √2 and
    (1 ± √5)/2), which rlcli's spec refuses (Q ⪰ 0), so the kernel is called directly here."""
    m = model_of(A, B, Q, R)
    X, G, residual = lq.dare(m)
    A, B, Q, R = m.A, m.B, m.Q, m.R
    assert_rel(G, np.linalg.solve(B.T @ X @ B + R, B.T @ X @ A), 1e-12, "G")
    assert_rel(X, A.T @ X @ A - A.T @ X @ B @ G + Q, 1e-12, "DARE")
    assert np.all(np.abs(np.linalg.eigvals(A - B @ G)) < 1.0)
    assert residual < 1e-14


def test_indefinite_q_of_python_control_is_refused_by_the_spec() -> None:
    A, B, Q, R = MATEQN_DARE[0]
    with pytest.raises(SpecError, match=r"problem\.Q: Q must be positive semidefinite.*-0\.414214"):
        solve(lqr(A, B, Q, R))


# --- closed forms ----------------------------------------------------------------------------


def test_golden_ratio() -> None:
    """A = B = Q = R = 1: p² = p + 1, so P = φ = (1 + √5)/2 and K = P/(1 + P) = 1/φ; the closed
    loop 1 − K = 1/φ²; the cost from x0 = 1 is ½φ. (Relative 1e-14: a 1×1 QZ problem.)"""
    result = solve(lqr(1, 1, 1, 1, x0=[1.0]))
    d = result.to_dict()
    assert d["riccati"][0][0] == pytest.approx(PHI, rel=1e-14)
    assert d["gain"][0][0] == pytest.approx(PHI / (1 + PHI), rel=1e-14)
    assert d["gain"][0][0] == pytest.approx(1 / PHI, rel=1e-14)
    assert d["closed_loop_eigenvalues"][0][0] == pytest.approx(1 / PHI**2, rel=1e-13)
    assert d["expected_cost"] == pytest.approx(PHI / 2, rel=1e-14)
    assert d["cost_criterion"] == "total"


def scalar_dare(a, b, q, r, g):
    """The positive root of γb²p² + (r − γa²r − γqb²)p − qr = 0 (the scalar discounted DARE)."""
    c1 = r - g * a * a * r - g * q * b * b
    return (-c1 + math.sqrt(c1 * c1 + 4 * g * b * b * q * r)) / (2 * g * b * b)


@pytest.mark.parametrize("a, b, q, r, g", [
    (1, 1, 1, 1, 1), (2, 1, 1, 1, 1), (2, 0.5, 3, 0.1, 0.8), (0.5, 2, 1, 5, 0.5),
    (1.5, 1, 1, 1, 0.3), (-1.2, 0.7, 2, 0.4, 0.95),
])
def test_scalar_closed_form(a, b, q, r, g) -> None:
    """Scalar P and K = γabP/(r + γb²P) from the quadratic; discounted, unstable and negative a."""
    p = scalar_dare(a, b, q, r, g)
    d = solve(lqr(a, b, q, r, x0=[1.0], discount=g)).to_dict()
    assert d["riccati"][0][0] == pytest.approx(p, rel=1e-12)
    assert d["gain"][0][0] == pytest.approx(g * a * b * p / (r + g * b * b * p), rel=1e-12)


# --- scipy, and independent recursions ----------------------------------------------------


def random_problem(seed: int):
    """A random stabilizable, detectable system: A with spectral radius ≈ 1.3, Q, R ≻ 0."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 7)), int(rng.integers(1, 4))
    A = rng.standard_normal((n, n))
    A *= 1.3 / max(np.abs(np.linalg.eigvals(A)).max(), 1e-3)
    B = rng.standard_normal((n, m))
    C, D = rng.standard_normal((n, n)), rng.standard_normal((m, m))
    Q = C.T @ C + 0.1 * np.eye(n)
    R = D.T @ D + 0.1 * np.eye(m)
    return A, B, 0.5 * (Q + Q.T), 0.5 * (R + R.T), rng.standard_normal(n)


def textbook_recursion(A_k, B_k, Q_k, R_k, QN, gamma, N):
    """Bertsekas (2017) Vol. I §4.1 with the discount written out: K_k = (R + γBᵀPB)⁻¹γBᵀPA,
    P_k = Q + γAᵀP A − γAᵀPB K_k (the non-Joseph form). Stage matrices are callables of k."""
    P = [None] * (N + 1)
    K = [None] * N
    P[N] = QN
    for k in range(N - 1, -1, -1):
        A, B, Q, R = A_k(k), B_k(k), Q_k(k), R_k(k)
        K[k] = np.linalg.solve(R + gamma * B.T @ P[k + 1] @ B, gamma * B.T @ P[k + 1] @ A)
        P[k] = Q + gamma * A.T @ P[k + 1] @ A - gamma * A.T @ P[k + 1] @ B @ K[k]
    return np.array(K), np.array(P)


@pytest.mark.parametrize("seed", range(12))
def test_dare_against_scipy_and_the_recursion(seed) -> None:
    """Infinite horizon: P equals scipy's solve_discrete_are on (√γA, √γB) — and, independently
    of scipy, the limit of the textbook discounted recursion run until the gains stop changing
    (geometric convergence at rate ρ(A − BK)²; N is chosen so that ρ^{2N} < 1e-16)."""
    from scipy.linalg import solve_discrete_are

    A, B, Q, R, x0 = random_problem(seed)
    gamma = [1.0, 0.9, 0.5][seed % 3]
    result = solve(lqr(A, B, Q, R, x0=x0, discount=gamma))
    P, K = result.solution.values, result.solution.policy
    g = math.sqrt(gamma)
    P_scipy = solve_discrete_are(g * A, g * B, Q, R)
    K_scipy = np.linalg.solve(R + gamma * B.T @ P_scipy @ B, gamma * B.T @ P_scipy @ A)
    assert_rel(P, P_scipy, what="P vs scipy")
    assert_rel(K, K_scipy, what="K vs scipy")
    rho = np.abs(np.linalg.eigvals(g * (A - B @ K))).max()
    assert rho < 1
    N = math.ceil(math.log(1e-16) / math.log(rho**2)) + 20
    K_rec, P_rec = textbook_recursion(lambda k: A, lambda k: B, lambda k: Q, lambda k: R,
                                      np.zeros_like(Q), gamma, N)
    assert_rel(P, P_rec[0], 1e-8, "P vs recursion")  # cond(P)·ε accumulates over N stages
    assert_rel(K, K_rec[0], 1e-8, "K vs recursion")
    assert result.to_dict()["residual"] < 1e-12


@pytest.mark.parametrize("seed", range(6))
def test_finite_horizon_against_the_textbook_recursion(seed) -> None:
    """Finite horizon, discounted, with a terminal weight: rlcli's Joseph-form recursion on
    (√γA, √γB) gives the same K_k and P_k as the explicitly discounted textbook form."""
    A, B, Q, R, x0 = random_problem(seed)
    gamma, N = [1.0, 0.7][seed % 2], 25
    QN = 2.0 * Q
    result = solve(lqr(A, B, Q, R, x0=x0, discount=gamma, horizon=N, QN=QN.tolist()))
    K_rec, P_rec = textbook_recursion(lambda k: A, lambda k: B, lambda k: Q, lambda k: R,
                                      QN, gamma, N)
    assert_rel(result.solution.policy, K_rec, 1e-9, "K_k")
    assert_rel(result.solution.values, P_rec, 1e-9, "P_k")


def test_time_varying_recursion_and_forward_pass() -> None:
    """Time-varying A_k, B_k, Q_k, R_k ((3.89)–(3.92)) against the textbook recursion, and the
    forward pass (3.103) against a simulation written here."""
    rng = np.random.default_rng(7)
    N, n, m = 6, 3, 2
    A = np.eye(n) + 0.3 * rng.standard_normal((N, n, n))
    B = rng.standard_normal((N, n, m))
    Q = np.array([np.diag(rng.uniform(0.5, 2, n)) for _ in range(N)])
    R = np.array([np.diag(rng.uniform(0.1, 1, m)) for _ in range(N)])
    x0 = rng.standard_normal(n)
    problem = {"kind": "lqr", "A": A.tolist(), "B": B.tolist(), "Q": Q.tolist(), "R": R.tolist(),
               "x0": x0.tolist(), "horizon": N, "QN": np.eye(n).tolist()}
    d = solve(problem).to_dict()
    K_rec, P_rec = textbook_recursion(lambda k: A[k], lambda k: B[k], lambda k: Q[k],
                                      lambda k: R[k], np.eye(n), 1.0, N)
    assert_rel(d["gains"], K_rec, 1e-9, "K_k")
    assert_rel(d["riccati"], P_rec, 1e-9, "P_k")
    assert d["stationary_gain"] is None  # no stationary problem to converge to
    x = [x0]
    for k in range(N):
        x.append(A[k] @ x[k] - B[k] @ K_rec[k] @ x[k])
    assert_rel(d["trajectory"]["states"], x, 1e-9, "forward pass")
    # W = 0: the cost along the optimal trajectory is the optimal cost ½x0ᵀP_0x0
    X, U = np.array(d["trajectory"]["states"]), np.array(d["trajectory"]["inputs"])
    cost = sum(0.5 * (X[k] @ Q[k] @ X[k] + U[k] @ R[k] @ U[k]) for k in range(N))
    cost += 0.5 * X[N] @ X[N]
    assert cost == pytest.approx(d["expected_cost"], rel=1e-10)


def test_finite_horizon_gains_converge_to_the_stationary_gain() -> None:
    """As N − k grows, K_k → K and P_k → P of the DARE (Bertsekas 2017 Vol. I Prop. 4.1.1); the
    report's ``gain_convergence`` shrinks towards k = 0 and ``stationary_gain`` is the infinite
    horizon's gain. Rate ρ(A − BK)² ≈ 0.81 per stage: 400 stages reach machine precision."""
    finite = solve({**DOUBLE_INTEGRATOR, "horizon": 400}).to_dict()
    infinite = solve(DOUBLE_INTEGRATOR).to_dict()
    assert_rel(finite["gains"][0], infinite["gain"], 1e-12, "K_0 vs K")
    assert_rel(finite["riccati"][0], infinite["riccati"], 1e-12, "P_0 vs P")
    assert_rel(finite["stationary_gain"], infinite["gain"], 1e-14, "stationary gain")
    gap = np.array(finite["gain_convergence"])
    assert gap[0] < 1e-12 < gap[-1]
    assert np.all(np.diff(gap[:-1][gap[:-1] > 1e-10]) >= 0)  # monotone until rounding
    errors = [np.linalg.norm(np.array(solve({**DOUBLE_INTEGRATOR, "horizon": N}).to_dict()
                                      ["gains"][0]) - infinite["gain"]) for N in (5, 20, 80)]
    assert errors[0] > errors[1] > errors[2]  # the first gain approaches K as N grows


def test_contract_example_gain() -> None:
    """The contract's §1.5 example policy K = [[2.59, 3.44]] is this double integrator's gain."""
    K = solve(DOUBLE_INTEGRATOR).to_dict()["gain"]
    assert np.round(K, 2).tolist() == [[2.59, 3.44]]


# --- policy evaluation -----------------------------------------------------------------------


@pytest.mark.parametrize("gamma, W", [(1.0, None), (0.9, [[0.01, 0], [0, 0.02]]),
                                      (1.0, [[0.01, 0], [0, 0.02]])])
def test_lyapunov_evaluation_of_the_optimal_gain_is_the_riccati_solution(gamma, W) -> None:
    """P^K of K = K* from the Lyapunov equation (3.80) equals the DARE's P; the cost gap is 0."""
    problem = {**DOUBLE_INTEGRATOR, "discount": gamma, **({"W": W} if W else {})}
    opt = solve(problem).to_dict()
    ev = solve(problem, policy={"kind": "linear", "K": opt["gain"]},
               solver={"algorithm": "policy_evaluation"}).to_dict()
    assert_rel(ev["value_matrix"], opt["riccati"], what="P^K*")
    assert ev["expected_cost"] == pytest.approx(opt["expected_cost"], rel=REL)
    assert abs(ev["cost_gap"]) <= REL * opt["expected_cost"]
    assert ev["cost_criterion"] == opt["cost_criterion"]


def test_finite_evaluation_of_the_optimal_gains_is_the_riccati_recursion() -> None:
    problem = {**DOUBLE_INTEGRATOR, "horizon": 30, "W": [[0.01, 0], [0, 0.01]]}
    opt = solve(problem).to_dict()
    ev = solve(problem, policy={"kind": "linear", "K": opt["gains"]},
               solver={"algorithm": "policy_evaluation"}).to_dict()
    assert_rel(ev["value_matrix"], opt["riccati"], 1e-12, "P_k")
    assert abs(ev["cost_gap"]) <= 1e-12 * opt["expected_cost"]


@pytest.mark.parametrize("seed", range(8))
def test_suboptimal_policies_cost_more(seed) -> None:
    """For a stabilizing K ≠ K*, P^K − P* ⪰ 0 (so every start costs more) and the reported gap is
    ½x0ᵀ(P^K − P*)x0 ≥ 0; eigenvalue tolerance 1e-10·‖P^K‖ for rounding."""
    rng = np.random.default_rng(seed)
    opt = solve(DOUBLE_INTEGRATOR).to_dict()
    K = np.array(opt["gain"]) * rng.uniform(0.6, 1.6, (1, 2))
    ev = solve(DOUBLE_INTEGRATOR, policy={"kind": "linear", "K": K.tolist()},
               solver={"algorithm": "policy_evaluation"}).to_dict()
    D = np.array(ev["value_matrix"]) - np.array(opt["riccati"])
    assert np.linalg.eigvalsh(D).min() >= -1e-10 * np.abs(ev["value_matrix"]).max()
    x0 = np.array(DOUBLE_INTEGRATOR["x0"])
    assert ev["cost_gap"] == pytest.approx(0.5 * x0 @ D @ x0, rel=1e-8, abs=1e-12)
    assert ev["optimal_expected_cost"] == pytest.approx(opt["expected_cost"], rel=1e-14)


def test_deterministic_trajectory_cost_equals_the_expected_cost() -> None:
    """W = 0, finite horizon: the cost summed along the reported forward pass is the reported
    expected cost ½x0ᵀP_0x0 — for the optimum and for a constant policy under evaluation."""
    N = 40
    problem = {**DOUBLE_INTEGRATOR, "horizon": N, "discount": 0.95}
    Q, R = np.eye(2), np.array([[0.1]])
    for extra in ({}, {"policy": {"kind": "linear", "K": [[1.0, 2.0]]},
                       "solver": {"algorithm": "policy_evaluation"}}):
        d = solve(problem, **extra).to_dict()
        X, U = np.array(d["trajectory"]["states"]), np.array(d["trajectory"]["inputs"])
        cost = sum(0.95**k * 0.5 * (X[k] @ Q @ X[k] + U[k] @ R @ U[k]) for k in range(N))
        cost += 0.95**N * 0.5 * X[N] @ Q @ X[N]
        assert cost == pytest.approx(d["expected_cost"], rel=1e-10)


# --- Monte Carlo: the stochastic system ------------------------------------------------------


def noise_factor(W: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = W for PSD (possibly singular) W, so w = L z with z ~ N(0, I)."""
    lam, V = np.linalg.eigh(W)
    return V * np.sqrt(np.clip(lam, 0.0, None))


def rollouts(problem: dict, K: np.ndarray, steps: int, M: int, seed: int,
             terminal: np.ndarray, terminal_const: float = 0.0, gamma: float = 1.0) -> np.ndarray:
    """Realized costs Σ_{k<steps} γ^k ½(xᵀQx + uᵀRu) + γ^steps (½x_TᵀTx_T + c) of M independent
    rollouts of x_{k+1} = Ax_k + Bu_k + w_k, u_k = −K_kx_k, w_k ~ N(0, W) (seeded Generator)."""
    rng = np.random.default_rng(seed)
    A, B = np.array(problem["A"]), np.array(problem["B"])
    Q, R, W = np.array(problem["Q"]), np.array(problem["R"]), np.array(problem["W"])
    L = noise_factor(W)
    x = np.tile(np.array(problem["x0"], float), (M, 1))
    cost = np.zeros(M)
    for k in range(steps):
        Kk = K[k] if K.ndim == 3 else K
        u = -x @ Kk.T
        stage = np.einsum("mi,ij,mj->m", x, Q, x) + np.einsum("mi,ij,mj->m", u, R, u)
        cost += gamma**k * 0.5 * stage
        x = x @ A.T + u @ B.T + rng.standard_normal((M, len(W))) @ L.T
    return cost + gamma**steps * (0.5 * np.einsum("mi,ij,mj->m", x, terminal, x) + terminal_const)


def within_four_standard_errors(samples: np.ndarray, expected: float) -> None:
    """The sample mean is within 4 standard errors (sample std / √M) of the exact expectation:
    a false alarm has probability ≈ 6e-5 under the CLT, and the seed is fixed."""
    se = samples.std(ddof=1) / math.sqrt(len(samples))
    assert abs(samples.mean() - expected) <= 4 * se, (
        f"mean {samples.mean():.6g} vs expected {expected:.6g}: "
        f"{abs(samples.mean() - expected) / se:.2f} SE")
    assert se < 0.02 * abs(expected), "the test has no power: standard error too large"


W_SINGULAR = [[0.0, 0.0], [0.0, 0.05]]  # noise on the velocity only
W_FULL = [[0.02, 0.005], [0.005, 0.05]]


@pytest.mark.parametrize("W", [W_SINGULAR, W_FULL], ids=["singular-W", "full-W"])
def test_monte_carlo_finite_horizon(W) -> None:
    """E[cost] = ½x0ᵀP_0x0 + ½Σ_k γ^{k+1} tr(WP_{k+1}) (finite horizon, discounted)."""
    N, gamma = 30, 0.97
    problem = {**DOUBLE_INTEGRATOR, "W": W, "horizon": N, "discount": gamma,
               "QN": [[5.0, 0.0], [0.0, 5.0]]}
    d = solve(problem).to_dict()
    samples = rollouts(problem, np.array(d["gains"]), N, 20_000, seed=1,
                       terminal=np.array(problem["QN"]), gamma=gamma)
    within_four_standard_errors(samples, d["expected_cost"])
    assert d["cost_terms"]["disturbance"] > 0.1 * d["expected_cost"]  # the W term matters here


def test_monte_carlo_discounted_infinite_horizon() -> None:
    """E[Σ γ^k c_k] = ½x0ᵀPx0 + ½γ/(1−γ)tr(WP). The rollouts stop at T and add γ^T V(x_T), with
    V(x) = ½xᵀPx + ½γ/(1−γ)tr(WP): by the Bellman equation this estimator is exactly unbiased
    (no truncation error), and its variance comes from 60 stages of noise."""
    gamma, T = 0.9, 60
    problem = {**DOUBLE_INTEGRATOR, "W": W_FULL, "discount": gamma}
    d = solve(problem).to_dict()
    P = np.array(d["riccati"])
    c = 0.5 * gamma / (1 - gamma) * float(np.trace(np.array(W_FULL) @ P))
    samples = rollouts(problem, np.array(d["gain"]), T, 20_000, seed=2, terminal=P,
                       terminal_const=c, gamma=gamma)
    within_four_standard_errors(samples, d["expected_cost"])
    assert d["cost_criterion"] == "discounted_total"


@pytest.mark.parametrize("K", [None, [[1.0, 2.0]]], ids=["optimal", "pd-policy"])
def test_monte_carlo_average_cost(K) -> None:
    """γ = 1 with noise: the average cost per stage is λ = ½tr(WP), and h(x) = ½xᵀPx solves
    h(x) + λ = c(x, u) + E h(x') for the policy, so E[Σ_{k<T} c_k + h(x_T)] = h(x0) + Tλ exactly."""
    T = 100
    problem = {**DOUBLE_INTEGRATOR, "W": W_FULL}
    extra = {} if K is None else {"policy": {"kind": "linear", "K": K},
                                  "solver": {"algorithm": "policy_evaluation"}}
    d = solve(problem, **extra).to_dict()
    P = np.array(d["riccati" if K is None else "value_matrix"])
    assert d["cost_criterion"] == "average_per_stage"
    lam = d["expected_cost"]
    assert lam == pytest.approx(0.5 * np.trace(np.array(W_FULL) @ P), rel=1e-14)
    samples = rollouts(problem, np.array(d["gain"]), T, 20_000, seed=3, terminal=P)
    within_four_standard_errors(samples, d["cost_terms"]["state"] + T * lam)


def test_certainty_equivalence() -> None:
    """The noise changes the cost, never the gains (Bertsekas 2017 Vol. I §4.1): bit for bit."""
    for horizon in ("infinite", 25):
        quiet = solve({**DOUBLE_INTEGRATOR, "horizon": horizon}).to_dict()
        noisy = solve({**DOUBLE_INTEGRATOR, "horizon": horizon, "W": W_FULL}).to_dict()
        key = "gain" if horizon == "infinite" else "gains"
        assert noisy[key] == quiet[key] and noisy["riccati"] == quiet["riccati"]
        assert noisy["trajectory"] == quiet["trajectory"]  # the mean path
        assert noisy["cost_terms"]["disturbance"] > 0 == quiet["cost_terms"]["disturbance"]


# --- PBH tests ---------------------------------------------------------------------------------


def hidden_mode(lam: float, seed: int, *, observable: bool = True):
    """A = T diag(A1, λ) T⁻¹ with B = T[B1; 0]: the mode λ is uncontrollable (and, if not
    ``observable``, also unobserved by Q = T⁻ᵀ diag(I, 0) T⁻¹), disguised by a random T."""
    rng = np.random.default_rng(seed)
    n = 4
    A1 = rng.standard_normal((n - 1, n - 1))
    T = rng.standard_normal((n, n)) + 3 * np.eye(n)
    Ti = np.linalg.inv(T)
    A = T @ np.block([[A1, np.zeros((n - 1, 1))], [np.zeros((1, n - 1)), np.array([[lam]])]]) @ Ti
    B = T @ np.vstack([rng.standard_normal((n - 1, 2)), np.zeros((1, 2))])
    return A, B, T, Ti


def uncontrollable_mode(A, B):
    """The stabilizability half of the builder's PBH test (its Q plays no part in it)."""
    return ls.stabilizable_and_detectable(A, B, np.eye(len(A)))[0]


def undetectable_mode(A, Q):
    """The detectability half of the builder's PBH test (its B plays no part in it)."""
    return ls.stabilizable_and_detectable(A, np.zeros((len(A), 1)), Q)[1]


@pytest.mark.parametrize("seed", range(5))
def test_pbh_finds_a_disguised_uncontrollable_mode(seed) -> None:
    A, B, _, _ = hidden_mode(1.3, seed)
    lam, w = uncontrollable_mode(A, B)
    assert lam == pytest.approx(1.3, rel=1e-8)
    w = np.asarray(w)
    assert np.linalg.norm(w.conj() @ B) < 1e-8 * np.linalg.norm(B)  # wᴴB = 0
    assert np.linalg.norm(w.conj() @ A - lam * w.conj()) < 1e-8 * np.linalg.norm(A)  # wᴴA = λwᴴ
    A_stable, B_stable, _, _ = hidden_mode(0.7, seed)  # an uncontrollable *stable* mode is fine
    assert uncontrollable_mode(A_stable, B_stable) is None or \
        abs(uncontrollable_mode(A_stable, B_stable)[0]) >= 1  # another mode of A1, if unstable


@pytest.mark.parametrize("seed", range(5))
def test_pbh_detectability(seed) -> None:
    A, _, _, Ti = hidden_mode(1.3, seed)
    Q = Ti.T @ np.diag([1.0, 1.0, 1.0, 0.0]) @ Ti  # ⪰ 0, blind to the last modal coordinate
    lam, v = undetectable_mode(A, Q)
    assert lam == pytest.approx(1.3, rel=1e-8)
    assert np.linalg.norm(Q @ v) < 1e-8 * np.linalg.norm(Q)
    assert np.linalg.norm(A @ v - lam * v) < 1e-8 * np.linalg.norm(A)
    assert undetectable_mode(A, Q + 1e-3 * np.eye(4)) is None
    # the builder's single-eigendecomposition form finds the same mode
    B = np.random.default_rng(seed).standard_normal((4, 2))  # generic: controllable
    uncontrollable, undetectable = ls.stabilizable_and_detectable(A, B, Q)
    assert uncontrollable is None and undetectable is not None
    assert undetectable[0] == pytest.approx(lam, rel=1e-12)


def test_stabilizability_is_judged_on_the_discounted_system() -> None:
    """An uncontrollable mode 1.05 is harmless when √γ·1.05 < 1 (γ = 0.9: 0.996) and fatal when
    not (γ = 0.95: √0.95·1.05 = 1.02341)."""
    A = [[1.05, 0.0], [0.0, 0.5]]
    B = [[0.0], [1.0]]
    assert solve(lqr(A, B, np.eye(2), 1.0, discount=0.9)).converged
    with pytest.raises(SpecError, match=r"mode λ = 1\.02341 of √γ·A \(γ = 0\.95\)"):
        solve(lqr(A, B, np.eye(2), 1.0, discount=0.95))
    assert solve(lqr(A, B, np.eye(2), 1.0, horizon=10)).converged  # finite: no condition


def test_controllable_jordan_block_is_stabilizable() -> None:
    """The double integrator's A is a Jordan block at λ = 1 (defective); (A, B) is controllable."""
    A = np.array(DOUBLE_INTEGRATOR["A"])
    B = np.array(DOUBLE_INTEGRATOR["B"])
    assert uncontrollable_mode(A, B) is None
    assert undetectable_mode(A, np.eye(2)) is None


# --- output shape and determinism --------------------------------------------------------------


def test_complex_eigenvalues_are_real_imag_pairs() -> None:
    """A lightly damped oscillator with expensive input keeps complex closed-loop eigenvalues:
    JSON pairs [re, im], conjugates adjacent, largest modulus first."""
    c, s = math.cos(0.3), math.sin(0.3)
    d = solve(lqr([[c, -s], [s, c]], [[0.0], [0.1]], np.eye(2), 100.0, x0=[1.0, 0.0])).to_dict()
    pairs = d["closed_loop_eigenvalues"]
    assert len(pairs) == 2 and all(len(p) == 2 for p in pairs)
    (re1, im1), (re2, im2) = pairs
    assert im1 != 0 and re1 == pytest.approx(re2, rel=1e-14)
    assert im1 == pytest.approx(-im2, rel=1e-14)
    K = np.array(d["gain"])
    expected = np.linalg.eigvals(np.array([[c, -s], [s, c]]) - np.array([[0.0], [0.1]]) @ K)
    def order(z: complex) -> tuple[float, float]:
        return (z.real, z.imag)

    assert sorted((complex(*p) for p in pairs), key=order) == pytest.approx(
        sorted(expected, key=order), rel=1e-12)


def test_json_keys_and_shapes() -> None:
    N = 12
    fin = solve({**DOUBLE_INTEGRATOR, "horizon": N}).to_dict()
    inf = solve(DOUBLE_INTEGRATOR, solver={"trajectory_steps": 7}).to_dict()
    for d in (fin, inf):
        assert {"closed_loop_eigenvalues", "expected_cost", "trajectory", "riccati",
                "cost_criterion", "cost_terms", "converged", "message"} <= set(d)
        assert d["problem"] == "lqr" and d["solver"] == "riccati"
    assert np.shape(fin["gains"]) == (N, 1, 2) and np.shape(fin["riccati"]) == (N + 1, 2, 2)
    assert np.shape(fin["trajectory"]["states"]) == (N + 1, 2)
    assert np.shape(fin["trajectory"]["inputs"]) == (N, 1)
    assert "gain" not in fin and "gains" not in inf
    assert np.shape(inf["gain"]) == (1, 2) and np.shape(inf["riccati"]) == (2, 2)
    assert np.shape(inf["trajectory"]["states"]) == (8, 2)
    assert fin["horizon"] == N and inf["horizon"] == "infinite"


def test_same_spec_same_json() -> None:
    def stable(problem, **rest):
        d = solve(problem, **rest).to_dict()
        d.pop("wall_time_s")
        return d

    for problem in ({**DOUBLE_INTEGRATOR, "W": W_FULL}, {**DOUBLE_INTEGRATOR, "horizon": 30}):
        assert stable(problem) == stable(problem)


def test_doctest_in_the_riccati_module() -> None:
    failures, tried = doctest.testmod(riccati)
    assert tried > 0 and failures == 0
