"""The exact objective J(θ) and its exact gradient ∇J(θ), because the model is known: what every
policy-gradient estimate and every learned policy is scored against.

Finite MDPs, softmax policies (infinite horizon): J(θ) = p(x0)ᵀV^{π_θ} by the linear solve (3.65),
and the policy-gradient theorem (Sutton et al. 2000; Sutton & Barto 2018 §13.2)
∇J = Σ_x d^π(x) Σ_u ∇π_θ(u | x) Q^π(x, u), with the discounted visitation
d^π = p(x0)ᵀ(I − γP^π)⁻¹ from a second linear solve. For the softmax (3.108)
∂π(u | x)/∂θ_{x,w} = π(u | x)(1[u = w] − π(w | x))/τ, so the gradient's row x is
d^π(x)·π(· | x)·(Q^π(x, ·) − V^π(x))/τ — the advantage, weighted by how often x is visited.
The sampled episodes are cut off at ``max_steps``; they estimate J to within
γ^T·max|r|/(1 − γ), which the specs keep negligible.

Linear-quadratic systems, u ~ N(−Kx, diag σ²): an LQ system never terminates, so its episodes are
the T = ``max_steps``-stage problems and J_T is the learners' objective, exactly:
J_T = −½Σ_{k<T} γ^k [tr((Q + KᵀRK)Σ_k) + tr(RS)], S = diag σ², with the second moments
Σ_0 = x0x0ᵀ, Σ_{k+1} = A_clΣ_kA_clᵀ + BSBᵀ + W, A_cl = A − BK (the recursion behind the
Lyapunov equation (3.80)). Its gradient comes from the adjoint recursion
Λ_{T−1} = ½γ^{T−1}M, Λ_k = ½γ^kM + A_clᵀΛ_{k+1}A_cl (M = Q + KᵀRK):
−∂J/∂K = Σ_k (γ^k RKΣ_k − 2BᵀΛ_{k+1}A_clΣ_k), the finite-horizon form of Fazel et al.'s
(2018) ∇C(K) = 2((R + BᵀP_KB)K − BᵀP_KA)Σ_K, to which it tends as T → ∞ with σ = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import SolverError
from ...models import CSR, FiniteMDP, LQModel
from ..evaluation import second_moments
from ..kernels import Bellman, solve_linear
from .policies import LinearGaussian, SoftmaxPolicy


@dataclass(frozen=True)
class Exact:
    """J(θ) and ∇J(θ) (None where J is not finite: a γ = 1 policy that may never terminate)."""

    objective: float | None
    gradient: np.ndarray | None


def softmax_objective(model: FiniteMDP, policy: SoftmaxPolicy, theta: np.ndarray) -> Exact:
    pi = policy.table(theta)
    B = Bellman(model)
    P_pi, r_pi = B.stochastic_system(pi)
    try:
        with np.errstate(all="ignore"):
            V, _ = solve_linear(P_pi, r_pi, model.discount)
            transposed = CSR.from_coo(P_pi.indices, P_pi.row_ids(), P_pi.data,
                                      (P_pi.shape[1], P_pi.shape[0]))
            d, _ = solve_linear(transposed, model.initial, model.discount)
    except SolverError:
        return Exact(None, None)
    if not (np.isfinite(V).all() and np.isfinite(d).all()):
        return Exact(None, None)
    Q = B.q(V).T  # (|X|, |U|)
    advantage = np.where(pi > 0, Q - V[:, None], 0.0)
    grad = d[:, None] * pi * advantage / policy.temperature
    return Exact(float(model.initial @ V), grad.ravel())


def gaussian_objective(model: LQModel, policy: LinearGaussian, theta: np.ndarray,
                       steps: int) -> Exact:
    """J_T and its gradient in θ = (vec K, ln σ) — or vec K when σ is fixed (0 for DPG's
    deterministic policy)."""
    return _lq_objective(model, policy.gain(theta), policy.sigma(theta), steps, policy.learn_std)


def linear_objective(model: LQModel, K: np.ndarray, steps: int) -> Exact:
    """J_T of the deterministic u = −Kx and its gradient in vec K."""
    return _lq_objective(model, K, np.zeros(model.n_inputs), steps, False)


def _lq_objective(model: LQModel, K: np.ndarray, sigma: np.ndarray, steps: int,
                  with_std: bool) -> Exact:
    A, B, Q, R, g = model.A, model.B, model.Q, model.R, model.discount
    S = np.diag(sigma**2)
    Acl = A - B @ K
    M = Q + K.T @ R @ K
    Sig = second_moments(model, K, S, steps - 1)
    with np.errstate(all="ignore"):
        weights = g ** np.arange(steps)
        cost = 0.5 * float(weights @ (np.einsum("ij,kij->k", M, Sig) + np.trace(R @ S)))
        Lam = 0.5 * weights[-1] * M
        grad_K = weights[-1] * R @ K @ Sig[-1]
        grad_S = 0.5 * weights[-1] * np.diag(R).copy()
        for k in range(steps - 2, -1, -1):  # Lam holds Λ_{k+1}
            grad_K += weights[k] * R @ K @ Sig[k] - 2.0 * B.T @ Lam @ Acl @ Sig[k]
            grad_S += 0.5 * weights[k] * np.diag(R) + np.diag(B.T @ Lam @ B)
            Lam = 0.5 * weights[k] * M + Acl.T @ Lam @ Acl
    if not (np.isfinite(cost) and np.isfinite(grad_K).all()):
        return Exact(None, None)
    parts = [-grad_K.ravel()]
    if with_std:
        parts.append(-grad_S * 2.0 * sigma**2)  # ∂/∂ ln σ_i = 2σ_i² ∂/∂σ_i²
    return Exact(-cost, np.concatenate(parts))
