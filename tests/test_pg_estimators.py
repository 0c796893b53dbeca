"""The policy-gradient estimators against exact answers (rlcli/solvers/gradient/).

Each test names the independent reference it is checked against: central finite differences of
an exact function, a closed form from the literature (Fazel et al. 2018), the definitions of
GAE / the clipped surrogate written out in the test, or — for the sampled estimators — the
exact gradient of ``exact.py`` inside a confidence interval computed from the samples
themselves. Seeds are fixed, so every test is deterministic; each tolerance is justified where
it is set.

Finite-difference tolerances. A central difference with step h has truncation error
h²/6·|f'''| and rounding error ≈ ε·|f|/h (ε = 2.2e-16). With h = 1e-5 and the O(1)–O(100)
objectives here both are ≤ 1e-8, so ``FD_RTOL`` = 1e-6 (relative to the gradient's norm, plus
an absolute 1e-9) leaves two orders of margin, while any wrong factor or missing term (e.g. a
missing 1/τ, ½, a dropped σ-term) is an O(1) relative error.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
import scipy.linalg as sla
from scipy import stats

from rlcli.api import build_model, load
from rlcli.models import FiniteMDP, LQModel
from rlcli.solvers.gradient import driver, exact, off_policy_pg, ppo, reinforce
from rlcli.solvers.gradient.critics import QuadraticCritic, TableCritic
from rlcli.solvers.gradient.driver import Agent, Context
from rlcli.solvers.gradient.optimizers import Ascent
from rlcli.solvers.gradient.policies import LinearGaussian, SoftmaxPolicy
from rlcli.solvers.gradient.rollouts import Batch, collect, gae, reward_to_go

FD_STEP = 1e-5
FD_RTOL = 1e-6

# A 3-state MDP whose episodes end fast: every (state, input) terminates with probability ≥ 0.3,
# rewards have a common offset (so a baseline has something to remove), γ = 0.9.
SMALL: dict[str, Any] = {
    "kind": "tabular", "states": ["s0", "s1", "s2", "end"], "actions": ["a", "b"],
    "discount": 0.9, "terminal_states": ["end"], "initial": {"s0": 1.0},
    "transitions": {
        "s0": {"a": {"s1": 0.5, "s2": 0.2, "end": 0.3}, "b": {"s0": 0.3, "s2": 0.3, "end": 0.4}},
        "s1": {"a": {"s0": 0.4, "s2": 0.3, "end": 0.3}, "b": {"s1": 0.2, "s0": 0.4, "end": 0.4}},
        "s2": {"a": {"s0": 0.3, "s1": 0.4, "end": 0.3},
               "b": {"s2": 0.35, "s1": 0.3, "end": 0.35}}},
    "rewards": {"s0": {"a": 1.0, "b": 2.0}, "s1": {"a": 3.0, "b": 0.5},
                "s2": {"a": 1.5, "b": 2.5}},
}
# The double integrator, infinite horizon (γ = 1), cost ½xᵀQx + ½uᵀRu per stage.
LQ: dict[str, Any] = {
    "kind": "lqr", "A": [[1.0, 0.1], [0.0, 1.0]], "B": [[0.005], [0.1]],
    "Q": [[1.0, 0.0], [0.0, 1.0]], "R": [[0.1]], "x0": [1.0, 0.0], "horizon": "infinite",
}
LQ_GAIN = [[1.0, 1.5]]  # stabilizing: A − BK has eigenvalues of modulus √0.855 ≈ 0.925


# --- helpers -----------------------------------------------------------------------------------


def context(problem: dict[str, Any], solver: dict[str, Any]) -> tuple[Context, np.ndarray]:
    """The Context and initial θ that ``driver.learn`` builds for this spec."""
    loaded = load({"problem": problem, "solver": solver})
    model = build_model(loaded)
    return driver.context(model, loaded.spec.solver, None)


class Frozen(Ascent):
    """An optimizer whose step is neutralized: θ stays where the estimate was taken."""

    def step(self, theta: np.ndarray, g: np.ndarray, alpha: float) -> np.ndarray:
        return theta


FIELDS = ("x", "u", "r", "x_next", "terminated", "alive", "logp")


def split(batch: Batch, size: int) -> list[Batch]:
    """Consecutive groups of ``size`` episodes; episodes of one ``collect`` are independent."""
    return [dataclasses.replace(batch, **{f: getattr(batch, f)[:, i:i + size] for f in FIELDS})
            for i in range(0, batch.episodes, size)]


def fd(f: Any, theta: np.ndarray, h: float = FD_STEP) -> np.ndarray:
    g = np.zeros_like(theta)
    for i in range(len(theta)):
        e = np.zeros_like(theta)
        e[i] = h
        g[i] = (f(theta + e) - f(theta - e)) / (2 * h)
    return g


def assert_close_fd(got: np.ndarray, ref: np.ndarray) -> None:
    assert np.abs(got - ref).max() <= FD_RTOL * np.linalg.norm(ref) + 1e-9, (got, ref)


def estimates(algorithm: Any, problem: dict[str, Any], solver: dict[str, Any],
              theta: np.ndarray, episodes: int, size: int, pilot: int,
              seed: int) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Independent estimates ĝ (one per group of ``size`` episodes) from ``algorithm.improve``,
    for baselines none, mean and value, all on the same episodes (common random numbers, so
    the variance ratios compare like with like); and the exact ∇J of ``exact.py``.

    The baselines are fitted once, by ``improve`` itself (its ``learn_baseline``, critic_rate 1:
    the least-squares fit) on an independent pilot batch, then frozen: every estimate uses a
    baseline that did not see its own batch, as in the algorithms (earlier batches only)."""
    rng = np.random.default_rng(seed)
    out, ctxs, agents = {}, {}, {}
    for kind in ("none", "mean", "value"):
        ctx, _ = context(problem, {**solver, "baseline": kind, "critic_rate": 1.0})
        agent = Agent(rng, theta.copy(), Frozen("sgd"))
        algorithm.setup(ctx, agent)
        ctxs[kind], agents[kind] = ctx, agent
    ctx = ctxs["none"]
    act = (off_policy_pg.act if algorithm is off_policy_pg else Context.on_policy)(ctx,
                                                                                agents["none"])
    warm = collect(ctx.env, act, pilot, ctx.config.max_steps, rng)
    for kind in ("mean", "value"):
        algorithm.improve(ctxs[kind], agents[kind], warm)
    big = collect(ctx.env, act, episodes, ctx.config.max_steps, rng)
    for kind in ("none", "mean", "value"):
        proto, rows = agents[kind], []
        for b in split(big, size):
            critic = None if proto.critic is None else type(proto.critic)(proto.critic.w.copy())
            agent = dataclasses.replace(proto, theta=theta.copy(), critic=critic)
            rows.append(algorithm.improve(ctxs[kind], agent, b).gradient)
            assert np.array_equal(agent.theta, theta)  # the step was neutralized
        out[kind] = np.array(rows)
    grad = ctx.exact(theta).gradient
    assert grad is not None
    return out, grad


def unbiased(G: np.ndarray, truth: np.ndarray, what: str,
             resolution: float = 1.0) -> dict[str, float]:
    """The mean of the N estimates (rows of G) against ``truth``, two ways:

    - per component, |mean − truth| < 4 standard errors (sample SD/√N): for a correct
      estimator the CLT makes each z ~ N(0, 1), two-sided p = 6e-5 per component;
    - Hotelling's T² = N(m − g)ᵀS⁺(m − g) below the χ²_r quantile at p = 1e-4 (r the rank of S:
      softmax scores sum to 0 over each state's inputs, so S is singular; N ≥ 1000 ≫ r makes
      the χ² limit of T² accurate).
    Over the ~100 comparisons of this file a correct implementation fails with probability
    < 1%; with the fixed seeds, a pass is reproducible. And the interval must be narrow enough
    to mean something: every standard error < ``resolution``·‖∇J‖, so a bias above
    4·resolution·‖∇J‖ in any component could not pass."""
    N = len(G)
    m = G.mean(axis=0)
    se = G.std(axis=0, ddof=1) / np.sqrt(N)
    z = np.where(se > 0, (m - truth) / np.where(se > 0, se, 1.0), 0.0)
    S = np.cov(G, rowvar=False)
    r = np.linalg.matrix_rank(S, tol=1e-10 * np.abs(S).max())
    d = m - truth
    t2 = float(N * d @ np.linalg.pinv(S, rcond=1e-10, hermitian=True) @ d)
    limit = float(stats.chi2.ppf(1 - 1e-4, r))
    assert se.max() < resolution * np.linalg.norm(truth), f"{what}: interval too wide {se}"
    assert np.abs(z).max() < 4.0, f"{what}: z = {z.round(2)}, mean {m}, exact {truth}"
    assert t2 < limit, f"{what}: Hotelling T² = {t2:.1f} ≥ {limit:.1f} (rank {r})"
    return {"max_z": float(np.abs(z).max()), "T2": t2, "rank": r,
            "se_rel": float(se.max() / np.linalg.norm(truth))}


def total_variance(G: np.ndarray) -> float:
    return float(G.var(axis=0, ddof=1).sum())


# --- 1. exact gradients ------------------------------------------------------------------------


FINITE_SPECS = [
    pytest.param({"problem": SMALL}, id="small-tabular"),
    pytest.param("specs/tabular_outcomes.yaml", id="gamble-unavailable-inputs-gamma1"),
    pytest.param("specs/tabular_transitions.yaml", id="forest"),
    pytest.param("specs/frozen_lake_4x4.yaml", id="frozen-lake"),
]


@pytest.mark.parametrize("spec", FINITE_SPECS)
def test_softmax_exact_gradient_is_the_derivative_of_the_exact_objective(spec: Any) -> None:
    """Reference: central differences of softmax_objective's own J(θ) = p(x0)ᵀV^π (a linear
    solve, independent of the policy-gradient theorem used for ∇J), at a random θ, τ = 0.7."""
    model = build_model(load(spec))
    assert isinstance(model, FiniteMDP)
    policy = SoftmaxPolicy(model.available.T.copy(), 0.7)
    theta = np.random.default_rng(0).normal(size=policy.size)
    got = exact.softmax_objective(model, policy, theta).gradient
    ref = fd(lambda t: exact.softmax_objective(model, policy, t).objective, theta)
    assert got is not None
    assert np.linalg.norm(ref) > 1e-4  # a non-trivial gradient
    assert_close_fd(got, ref)


@pytest.mark.parametrize("spec", ["specs/lqr_discounted.yaml", "specs/lqr_stochastic.yaml",
                                  {"problem": LQ}])
@pytest.mark.parametrize("learn_std", [True, False])
def test_gaussian_exact_gradient_is_the_derivative_of_the_exact_objective(
        spec: Any, learn_std: bool) -> None:
    """Reference: central differences of gaussian_objective's own J_T (the second-moment
    recursion), in K and ln σ, T = 200; the specs cover γ < 1, process noise W ≠ 0 and n = 3."""
    model = build_model(load(spec))
    assert isinstance(model, LQModel)
    policy = LinearGaussian(model.n_states, model.n_inputs, np.full(model.n_inputs, 0.4),
                            learn_std)
    K = np.array([[0.3, 1.0, 1.5]]) if model.n_states == 3 else np.array(LQ_GAIN)
    rng = np.random.default_rng(1)
    theta = policy.initial(K + 0.1 * rng.normal(size=K.shape))
    got = exact.gaussian_objective(model, policy, theta, 200).gradient
    ref = fd(lambda t: exact.gaussian_objective(model, policy, t, 200).objective, theta)
    assert got is not None
    assert_close_fd(got, ref)


@pytest.mark.parametrize("gain", [LQ_GAIN, [[2.5, 3.4]], [[0.4, 0.8]]])
def test_lq_gradient_matches_fazel_closed_form(gain: list[list[float]]) -> None:
    """Reference: Fazel, Ge, Kakade & Mesbahi (2018), Lemma 1, for the undiscounted cost
    C(K) = Σ_t x_tᵀ(Q + KᵀRK)x_t = x0ᵀP_Kx0 of u = −Kx:
        ∇C(K) = 2((R + BᵀP_KB)K − BᵀP_KA)Σ_K,
    P_K = Q + KᵀRK + A_clᵀP_KA_cl and Σ_K = Σ_t x_tx_tᵀ = A_clΣ_KA_clᵀ + x0x0ᵀ (both Lyapunov
    equations, solved by scipy). rlcli's stage cost is ½(xᵀQx + uᵀRu) and its objective is the
    reward J = −cost, so J(K) = −½C(K) and ∇_K J = −½∇C(K) = −((R + BᵀP_KB)K − BᵀP_KA)Σ_K, and
    J → −½x0ᵀP_Kx0. exact.py's J_T with σ = 0 (fixed) and T = 2000 must match: the tail left out
    is O(ρ(A_cl)^{2T}) ≤ 0.97^4000 ≈ 1e-53, so the tolerance 1e-9 (relative) is float rounding
    of the 2000-term sums."""
    model = build_model(load({"problem": LQ}))
    assert isinstance(model, LQModel)
    K = np.array(gain)
    Acl = model.A - model.B @ K
    assert np.abs(np.linalg.eigvals(Acl)).max() < 0.97
    P = sla.solve_discrete_lyapunov(Acl.T, model.Q + K.T @ model.R @ K)
    Sigma = sla.solve_discrete_lyapunov(Acl, np.outer(model.x0, model.x0))
    grad_C = 2.0 * ((model.R + model.B.T @ P @ model.B) @ K - model.B.T @ P @ model.A) @ Sigma
    deterministic = LinearGaussian(2, 1, np.zeros(1), learn_std=False)
    got = exact.gaussian_objective(model, deterministic, K.ravel(), 2000)
    assert got.gradient is not None and got.objective is not None
    np.testing.assert_allclose(got.gradient, -0.5 * grad_C.ravel(), rtol=1e-9,
                               atol=1e-9 * float(np.linalg.norm(grad_C)))
    np.testing.assert_allclose(got.objective, -0.5 * model.x0 @ P @ model.x0, rtol=1e-9)


# --- 2. unbiasedness and variance reduction ----------------------------------------------------


def truncation_bound(model: FiniteMDP, tau: float, T: int) -> float:
    """A bound on ‖∇J − ∇J_T‖, J_T the objective of episodes cut at T steps (what every sampled
    estimator is unbiased for): ∇(J − J_T) = E[Σ_{k≥T} γ^k r_k Σ_{j≤k} ∇ln π(u_j | x_j)], with
    P(alive at k) ≤ s^k (s the largest probability of not terminating in one step),
    ‖∇ln π‖ ≤ √2/τ for a softmax, so ‖∇J − ∇J_T‖ ≤ max|r|·(√2/τ)·Σ_{k≥T}(k + 1)(γs)^k."""
    n = model.n_states
    dense = model.P.scipy().toarray().reshape(model.n_actions, n, n)
    live = model.available  # (|U|, |X|)
    s = float((1.0 - dense[:, :, model.terminal].sum(axis=2))[live].max())
    k = np.arange(T, T + 10_000)
    return float(np.abs(model.R).max() * np.sqrt(2) / tau
                 * ((k + 1) * (model.discount * s) ** k).sum())


FINITE_THETA = np.random.default_rng(1).normal(size=8) * 0.8
FINITE_BASE = {"max_steps": 60, "optimizer": "sgd", "learning_rate": 0.01}


def test_finite_truncation_is_negligible() -> None:
    """The estimators below are unbiased for ∇J_T (60-step episodes); exact.py gives ∇J of the
    infinite horizon. Reference: the bound of ``truncation_bound`` (s = 0.7, γ = 0.9):
    ≈ 1e-9, a million times below the ≥ 1e-3 standard errors of the tests."""
    ctx, _ = context(SMALL, {"algorithm": "reinforce", **FINITE_BASE})
    assert isinstance(ctx.model, FiniteMDP)
    assert truncation_bound(ctx.model, 1.0, 60) < 1e-8


def test_reinforce_is_unbiased_and_baselines_reduce_variance_finite() -> None:
    """REINFORCE (reinforce.improve) at a fixed random θ on SMALL: 100,000 episodes in 2,000
    estimates of 50 episodes, for each baseline. Reference: the exact ∇J of exact.py (checked
    against finite differences above), inside the confidence interval of ``unbiased``
    (resolution: SE < 4% of ‖∇J‖ without a baseline, 2.5% with one; measured 2.7%, 1.6%).
    Variance: total variance tr Cov(ĝ) with a baseline / without; measured ≈ 0.35 (mean and
    value); asserted < 0.7: the ratio's own sampling error at N = 2,000 is a few %."""
    G, truth = estimates(reinforce, SMALL, {"algorithm": "reinforce", **FINITE_BASE},
                         FINITE_THETA, 100_000, 50, 2_000, seed=2)
    for kind, g in G.items():
        unbiased(g, truth, f"reinforce/{kind}", 0.04 if kind == "none" else 0.025)
    none = total_variance(G["none"])
    ratios = {k: total_variance(G[k]) / none for k in ("mean", "value")}
    assert ratios["mean"] < 0.7 and ratios["value"] < 0.7, ratios


@pytest.mark.parametrize("behavior", [{"kind": "uniform"},
                                      {"kind": "epsilon_soft", "epsilon": 0.3}],
                         ids=["uniform", "epsilon_soft"])
def test_off_policy_pg_is_unbiased_finite(behavior: dict[str, Any]) -> None:
    """off_policy_pg.improve on episodes of the behaviour β, same θ and MDP. Reference: exact
    ∇J of exact.py, confidence interval of ``unbiased`` (SE < 5% of ‖∇J‖; measured ≤ 3.2%),
    100,000 episodes in 2,000 estimates. Baselines reduce the variance here too (measured
    ≈ 0.46 uniform, 0.36 ε-soft); asserted < 0.8."""
    solver = {"algorithm": "off_policy_pg", "behavior": behavior, **FINITE_BASE}
    G, truth = estimates(off_policy_pg, SMALL, solver, FINITE_THETA, 100_000, 50, 2_000,
                         seed=3)
    for kind, g in G.items():
        unbiased(g, truth, f"off_policy/{behavior['kind']}/{kind}", 0.05)
    none = total_variance(G["none"])
    for kind in ("mean", "value"):
        assert total_variance(G[kind]) / none < 0.8, kind


@pytest.mark.parametrize("algorithm", [reinforce, off_policy_pg], ids=["reinforce", "off_policy"])
def test_baselines_come_from_earlier_batches(algorithm: Any) -> None:
    """What keeps the baselined estimates unbiased: the baseline a batch's estimate uses is
    fitted only on earlier batches. Reference: a fresh agent's baseline (mean 0, critic 0)
    makes the estimate with ``baseline: mean`` / ``value`` on a batch equal, exactly, to the one
    with ``baseline: none`` on the same batch — and that batch does move the baseline
    afterwards. (A baseline fitted on its own batch — e.g. learn_baseline called before
    score_gradient — gives a different first estimate and fails here; its O(1/visits) bias
    is too small for the statistical tests above to see.)"""
    solver: dict[str, Any] = {"algorithm": algorithm.__name__.rsplit(".", 1)[-1],
                              "critic_rate": 1.0, **FINITE_BASE}
    if algorithm is off_policy_pg:
        solver["behavior"] = {"kind": "uniform"}
    rng = np.random.default_rng(8)
    grads, agents = {}, {}
    batch = None
    for kind in ("none", "mean", "value"):
        ctx, _ = context(SMALL, {**solver, "baseline": kind})
        agent = Agent(rng, FINITE_THETA.copy(), Frozen("sgd"))
        algorithm.setup(ctx, agent)
        if batch is None:
            act = (off_policy_pg.act if algorithm is off_policy_pg else Context.on_policy)(
                ctx, agent)
            batch = collect(ctx.env, act, 50, ctx.config.max_steps, rng)
        grads[kind] = algorithm.improve(ctx, agent, batch).gradient
        agents[kind] = agent
    assert np.abs(grads["none"]).max() > 0
    np.testing.assert_array_equal(grads["mean"], grads["none"])
    np.testing.assert_array_equal(grads["value"], grads["none"])
    assert agents["mean"].baseline != 0.0
    critic = agents["value"].critic
    assert critic is not None and np.abs(critic.w).max() > 0


def test_unbiased_check_has_power() -> None:
    """The same check rejects a biased estimator on the same samples: off-policy PG with each
    ratio capped at max_ratio = 0.5 (documented as biased) under a uniform β. Without this the
    passes above could come from intervals too wide to see anything."""
    solver = {"algorithm": "off_policy_pg", "behavior": {"kind": "uniform"}, "max_ratio": 0.5,
              **FINITE_BASE}
    G, truth = estimates(off_policy_pg, SMALL, solver, FINITE_THETA, 10_000, 20, 500, seed=3)
    with pytest.raises(AssertionError):
        unbiased(G["none"], truth, "capped")


LQ_ACTOR = {"kind": "gaussian", "initial_gain": LQ_GAIN, "std": 0.5, "learn_std": True}
LQ_THETA = np.array([1.0, 1.5, np.log(0.5)])


def test_reinforce_is_unbiased_and_baselines_reduce_variance_lq() -> None:
    """REINFORCE on the double integrator, θ = (K = [1, 1.5], ln σ = ln 0.5), 100-step episodes
    (exact.py's J_T is the 100-step objective, so there is no truncation gap). 40,000 episodes
    in 1,000 estimates. Reference: exact ∇J_T (adjoint recursion, checked against finite
    differences and Fazel's closed form above), interval of ``unbiased`` (SE < 6% of ‖∇J‖;
    measured ≈ 5% without a baseline, 1% with the value baseline). Variance ratios measured
    ≈ 0.55 (mean) and 0.02 (value: the quadratic critic fitted on the pilot batch); asserted
    < 0.8 and < 0.2."""
    solver = {"algorithm": "reinforce", "max_steps": 100, "optimizer": "sgd",
              "actor": LQ_ACTOR}
    G, truth = estimates(reinforce, LQ, solver, LQ_THETA, 40_000, 40, 2_000, seed=4)
    for kind, g in G.items():
        unbiased(g, truth, f"reinforce-lq/{kind}", 0.06)
    none = total_variance(G["none"])
    assert total_variance(G["mean"]) / none < 0.8
    assert total_variance(G["value"]) / none < 0.2


def test_off_policy_pg_is_unbiased_lq() -> None:
    """off_policy_pg.improve with a Gaussian behaviour at the same gain and σ_β = 0.6 > σ = 0.5,
    30-step episodes (the per-step E_β[ρ²] = σ_β²/(σ√(2σ_β² − σ²)) = 1.05 compounds to ≈ 4
    over 30 steps; the default 1.5σ would give ≈ 250). 40,000 episodes in 2,000 estimates.
    Reference: exact ∇J_30, interval of ``unbiased`` (SE < 12% of ‖∇J‖; measured ≈ 10.6%
    without a baseline, 4.7% with the value baseline: the heavy-tailed importance weights).
    Variance ratios measured ≈ 0.5 (mean) and 0.2 (value); asserted < 0.8 and < 0.4."""
    solver = {"algorithm": "off_policy_pg", "max_steps": 30, "optimizer": "sgd",
              "actor": LQ_ACTOR, "behavior": {"kind": "gaussian", "std": 0.6}}
    G, truth = estimates(off_policy_pg, LQ, solver, LQ_THETA, 40_000, 20, 2_000, seed=5)
    for kind, g in G.items():
        unbiased(g, truth, f"off_policy-lq/{kind}", 0.12)
    none = total_variance(G["none"])
    assert total_variance(G["mean"]) / none < 0.8
    assert total_variance(G["value"]) / none < 0.4


# --- 3. GAE identities -------------------------------------------------------------------------


def _by_definition(batch: Batch, V: np.ndarray, Vn: np.ndarray, gamma: float,
                   lam: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per episode, by the definitions (3.169)–(3.171): G_k = Σ_{j<L} γ^{j−k}r_j,
    δ_k = r_k + γV(x_{k+1})·[not terminated] − V(x_k), A_k = Σ_{j<L−k} (γλ)^jδ_{k+j}."""
    G, D, A = (np.zeros_like(batch.r) for _ in range(3))
    for e in range(batch.episodes):
        L = int(batch.alive[:, e].sum())
        for k in range(L):
            G[k, e] = sum(gamma ** (j - k) * batch.r[j, e] for j in range(k, L))
            D[k, e] = batch.r[k, e] + gamma * (0.0 if batch.terminated[k, e] else Vn[k, e]) \
                - V[k, e]
        for k in range(L):
            A[k, e] = sum((gamma * lam) ** (j - k) * D[j, e] for j in range(k, L))
    return G, D, A


def _gae_batches() -> list[tuple[Batch, np.ndarray, np.ndarray, float]]:
    rng = np.random.default_rng(7)
    out = []
    ctx, theta = context(SMALL, {"algorithm": "reinforce", "max_steps": 6})
    agent = Agent(rng, rng.normal(size=theta.shape), Frozen("sgd"))
    b = collect(ctx.env, ctx.on_policy(agent), 300, 6, rng)
    critic = TableCritic(rng.normal(size=4) * 3)
    out.append((b, critic.values(b.x), critic.values(b.x_next), ctx.gamma))
    ctx, theta = context(LQ, {"algorithm": "reinforce", "max_steps": 12, "actor": LQ_ACTOR})
    agent = Agent(rng, theta, Frozen("sgd"))
    b = collect(ctx.env, ctx.on_policy(agent), 50, 12, rng)
    quad = QuadraticCritic(rng.normal(size=4))
    out.append((b, quad.values(b.x), quad.values(b.x_next), 0.97))  # γ < 1 exercised too
    return out


def test_gae_identities() -> None:
    """Reference: the definitions written out per episode in ``_by_definition``, on random
    batches (finite: 300 episodes cut at 6 steps, both terminated and truncated ones; LQ: all
    truncated) with random critics:
    λ = 1: A_k = G_k − V(x_k) if the episode terminated, G_k − V(x_k) + γ^{L−k}V(x_L) if it
    was truncated at L (x_L = x_next of its last step); λ = 0: A_k = δ_k (3.170); and general
    λ = 0.7 against the sum (3.169); reward_to_go against G_k. Tolerance 1e-10: sums of ≤ 12
    terms of size ≤ 100 in float64."""
    for batch, V, Vn, gamma in _gae_batches():
        alive = batch.alive
        L = alive.sum(axis=0)
        last = L - 1
        cols = np.arange(batch.episodes)
        ended = batch.terminated[last, cols]
        if batch.x.ndim == 2:  # finite: indices
            assert ended.any() and (~ended).any()  # both kinds present
        G, D, A = _by_definition(batch, V, Vn, gamma, 0.7)
        np.testing.assert_allclose(reward_to_go(batch, gamma), G, atol=1e-10)
        k = np.arange(len(alive))[:, None]
        V_L = Vn[last, cols]  # V of the state each episode was cut off in
        tail = np.where(ended, 0.0, V_L)[None, :] * gamma ** (L[None, :] - k)
        expected_1 = np.where(alive, G - V + tail, 0.0)
        np.testing.assert_allclose(gae(batch, V, Vn, gamma, 1.0), expected_1, atol=1e-10)
        np.testing.assert_allclose(gae(batch, V, Vn, gamma, 0.0), D, atol=1e-10)
        np.testing.assert_allclose(gae(batch, V, Vn, gamma, 0.7), A, atol=1e-10)


# --- 4. PPO ------------------------------------------------------------------------------------


def _ppo(problem: dict[str, Any], extra: dict[str, Any], seed: int
         ) -> tuple[Context, Agent, Batch]:
    solver = {"algorithm": "ppo", "epochs": 1, "minibatch": 100_000, "optimizer": "sgd",
              "learning_rate": 1e-3, "entropy_coef": 0.0, "clip": 0.2, **extra}
    ctx, theta = context(problem, solver)
    rng = np.random.default_rng(seed)
    theta = theta + 0.5 * rng.normal(size=theta.shape) if isinstance(ctx.policy, SoftmaxPolicy) \
        else theta
    agent = Agent(rng, theta, ctx.new_optimizer())
    ppo.setup(ctx, agent)
    assert agent.critic is not None
    agent.critic.w = rng.normal(size=agent.critic.w.shape)  # non-trivial advantages
    batch = collect(ctx.env, ctx.on_policy(agent), 200, ctx.config.max_steps, rng)
    return ctx, agent, batch


def _advantages(ctx: Context, agent: Agent, batch: Batch, normalize: bool) -> np.ndarray:
    """Â as Algorithm 5 defines it (GAE(λ) from the critic, optionally standardized)."""
    assert agent.critic is not None
    k, e = batch.samples()
    A = gae(batch, agent.critic.values(batch.x), agent.critic.values(batch.x_next), ctx.gamma,
            ctx.config.gae_lambda)[k, e]  # type: ignore[attr-defined]
    return (A - A.mean()) / (A.std() + 1e-8) if normalize else A


def _surrogate(ctx: Context, batch: Batch, A: np.ndarray, eps: float) -> Any:
    """L(θ) = mean_k min(l_kÂ_k, clip(l_k, 1 − ε, 1 + ε)Â_k), l_k = π_θ/π_old (3.173)–(3.175),
    written from the formula with the policy's log_prob only."""
    k, e = batch.samples()
    x, u, old = batch.x[k, e], batch.u[k, e], batch.logp[k, e]

    def L(theta: np.ndarray) -> float:
        ratio = np.exp(ctx.policy.log_prob(ctx.policy.dist(theta), x, u) - old)
        return float(np.minimum(ratio * A, np.clip(ratio, 1 - eps, 1 + eps) * A).mean())

    return L


@pytest.mark.parametrize("problem", [SMALL, LQ], ids=["finite", "lq"])
def test_ppo_surrogate_gradient_at_ratio_one_is_the_policy_gradient(
        problem: dict[str, Any]) -> None:
    """One epoch, one minibatch (the whole batch), plain SGD: θ_new − θ_old = α∇L(θ_old).
    References: (a) ppo.improve's own g0 = mean Â∇ln π (the plain PG with the same advantages
    the trace scores); (b) central differences of the clipped surrogate L written from
    (3.173) in ``_surrogate``, at θ_old where every ratio is 1 (inside the clip range, so L is
    smooth there). Tolerance: Δθ/α loses ε·|θ|/α ≈ 1e-12 to cancellation; FD as above."""
    extra = {"max_steps": 60} if problem is SMALL else {"max_steps": 20, "actor": LQ_ACTOR}
    ctx, agent, batch = _ppo(problem, extra, seed=11)
    A = _advantages(ctx, agent, batch, normalize=True)
    theta0 = agent.theta.copy()
    g0 = ppo.improve(ctx, agent, batch).gradient
    step = (agent.theta - theta0) / 1e-3
    k, e = batch.samples()
    plain = ctx.policy.score(theta0, batch.x[k, e], batch.u[k, e], A) / len(A)
    np.testing.assert_allclose(step, g0, rtol=1e-8, atol=1e-8 * float(np.linalg.norm(g0)))
    np.testing.assert_allclose(g0, plain, rtol=1e-10, atol=1e-12)
    assert_close_fd(step, fd(_surrogate(ctx, batch, A, 0.2), theta0, 1e-6))


def test_ppo_clipped_samples_contribute_nothing() -> None:
    """π_old is moved away from π_θ (by editing the batch's logged ln π_old) so the ratios sit
    at chosen places. Reference: the clipped-surrogate formula (3.173)–(3.175) in
    ``_surrogate``: (a) every sample beyond the clip range in the direction of its advantage
    (l = 1.5 with Â > 0, l = 0.6 with Â < 0): min picks the constant clipped term, so the
    step is exactly 0; (b) a mixture (beyond in the direction of Â / beyond against it /
    inside) moves θ by α × the central-difference gradient of L (no sample within 0.1 of a
    kink, FD step 1e-6 moves a log-ratio by < 1e-5)."""
    ctx, agent, batch = _ppo(SMALL, {"max_steps": 60, "normalize_advantages": False}, seed=12)
    A = _advantages(ctx, agent, batch, normalize=False)
    k, e = batch.samples()
    logpi = ctx.policy.log_prob(ctx.policy.dist(agent.theta), batch.x[k, e], batch.u[k, e])
    pos = A > 0
    w0 = agent.critic.w.copy() if agent.critic is not None else None

    def run(log_ratio: np.ndarray) -> tuple[np.ndarray, Batch]:
        old = batch.logp.copy()
        old[k, e] = logpi - log_ratio
        edited = dataclasses.replace(batch, logp=old)
        a = dataclasses.replace(agent, theta=agent.theta.copy(), actor=ctx.new_optimizer(),
                                critic=TableCritic(w0.copy()) if w0 is not None else None)
        ppo.improve(ctx, a, edited)
        return (a.theta - agent.theta) / 1e-3, edited

    with_a = np.log(np.where(pos, 1.5, 0.6))   # beyond, in Â's direction: no gradient
    against = np.log(np.where(pos, 0.6, 1.5))  # beyond, against Â: gradient l·Â
    inside = np.log(np.where(pos, 1.1, 0.9))
    step, _ = run(with_a)
    assert np.array_equal(step, np.zeros_like(step))
    group = np.random.default_rng(3).integers(0, 3, len(A))
    step, edited = run(np.stack([with_a, against, inside])[group, np.arange(len(A))])
    ref = fd(_surrogate(ctx, edited, A, 0.2), agent.theta, 1e-6)
    assert np.linalg.norm(ref) > 1e-3
    assert_close_fd(step, ref)


# --- 5. score functions and entropies ----------------------------------------------------------


def _softmax_case() -> tuple[SoftmaxPolicy, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(21)
    available = rng.random((5, 4)) < 0.7
    available[np.arange(5), rng.integers(0, 4, 5)] = True
    available[4] = False  # a terminal state: no input
    policy = SoftmaxPolicy(available, temperature=0.7)
    theta = rng.normal(size=policy.size) * 2
    x = rng.integers(0, 4, 40)
    u = np.array([rng.choice(np.flatnonzero(available[s])) for s in x])
    return policy, theta, x, u, rng.normal(size=40)


def _gaussian_case(learn_std: bool) -> tuple[LinearGaussian, np.ndarray, np.ndarray,
                                              np.ndarray, np.ndarray]:
    rng = np.random.default_rng(22)
    policy = LinearGaussian(3, 2, np.array([0.4, 1.3]), learn_std)
    theta = policy.initial(rng.normal(size=(2, 3)))
    x = rng.normal(size=(40, 3))
    u = policy.sample(theta, x, rng) + 0.3 * rng.normal(size=(40, 2))
    return policy, theta, x, u, rng.normal(size=40)


CASES = [pytest.param(_softmax_case, id="softmax"),
         pytest.param(lambda: _gaussian_case(True), id="gaussian-learned-std"),
         pytest.param(lambda: _gaussian_case(False), id="gaussian-fixed-std")]


@pytest.mark.parametrize("case", CASES)
def test_score_is_the_derivative_of_log_prob(case: Any) -> None:
    """Reference: central differences of Σ_i w_i ln π_θ(u_i | x_i) from log_prob (softmax with
    unavailable inputs and τ = 0.7; Gaussian in K and ln σ)."""
    policy, theta, x, u, w = case()
    got = policy.score(theta, x, u, w)
    ref = fd(lambda t: float(w @ policy.log_prob(policy.dist(t), x, u)), theta)
    assert_close_fd(got, ref)


@pytest.mark.parametrize("case", CASES)
def test_entropy_gradient_is_the_derivative_of_entropy(case: Any) -> None:
    """Reference: central differences of Σ_i w_i H(π_θ(· | x_i)) from entropy (softmax rows
    including a terminal one; for the Gaussian H depends on ln σ only, 0 in K)."""
    policy, theta, x, _, w = case()
    if isinstance(policy, SoftmaxPolicy):
        x = np.concatenate([x, [4]])  # the terminal row: H = 0, no gradient
        w = np.concatenate([w, [1.0]])
    got = policy.entropy_gradient(theta, x, w)
    ref = fd(lambda t: float(w @ policy.entropy(policy.dist(t), x)), theta)
    assert_close_fd(got, ref)
