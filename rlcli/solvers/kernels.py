"""Numeric kernels shared by the exact solvers: Bellman backups, greedy policies, linear policy
evaluation, graph searches on the transition structure, the error certificates and their
rounding. Functions of a ``FiniteMDP`` and arrays, without state. (The loop and the ending the
iterative solvers share, with the words for why they stopped, are ``rlcli.solvers.iterative``.)

Certificates. For γ < 1 the Bellman operator B is a γ-contraction with B(V + c) = BV + γc, so
after a backup with Δ = BV − V, MacQueen's bounds hold componentwise (Puterman 1994,
Thm 6.6.3):  BV + κ·min Δ ≤ V* ≤ BV + κ·max Δ,  κ = γ/(1−γ).  We return the midpoint, whose
error is at most κ·span(Δ)/2 — far tighter than the usual κ·‖Δ‖∞ when γ is close to 1.

For γ = 1 (an infinite horizon where every policy reaches a terminal state), B is a
contraction in the h-weighted norm, h(x) = the longest expected time to termination over all
policies (Bertsekas & Tsitsiklis 1996, Prop. 2.2). From B(V ± εh) ≶ V ± εh with
ε = ‖Δ‖∞ one gets ‖BV − V*‖∞ ≤ (‖h‖∞ − 1)·‖Δ‖∞; so κ = ‖h‖∞ − 1 and the bound is symmetric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..models import CSR, FiniteMDP

# Actions whose Q-values are within this (relative) distance of the best are tied; the lowest
# index wins. It absorbs floating-point noise so that ties in exact arithmetic stay ties.
TIE_TOLERANCE = 1e-9
# Below this many states the linear solves use a dense LU; above, scipy's sparse solvers.
DENSE_SOLVE_STATES = 300
SPARSE_DIRECT_STATES = 30_000


class Bellman:
    """The Bellman operators of one model, with the work that can be done once done once."""

    def __init__(self, model: FiniteMDP):
        self.model = model
        self.gamma = model.discount
        self.m, self.n = model.n_actions, model.n_states
        # Unavailable actions must never win a max: add -inf to their Q-values.
        blocked = ~model.available
        self.penalty = np.where(blocked, -np.inf, 0.0) if blocked.any() else None
        self.live = ~model.terminal  # states whose value is not fixed at 0
        self.has_terminal = bool(model.terminal.any())

    def q(self, V: np.ndarray) -> np.ndarray:
        """Q(x, u) = r(x, u) + γ Σ p(x' | x, u) V(x'), shape (|U|, |X|); -inf where u ∉ U(x)."""
        Q = self.model.P.matvec(self.gamma * V).reshape(self.m, self.n)  # scale V: n ops, not m·n
        Q += self.model.R
        if self.penalty is not None:
            Q += self.penalty
        return Q

    def values_of(self, Q: np.ndarray) -> np.ndarray:
        """max_u Q(x, u), with terminal states at 0."""
        V = Q.max(axis=0)
        if self.has_terminal:
            V[~self.live] = 0.0
        return V

    def values_and_actions(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(max_u Q, the first maximizing u) per state; terminal states get value 0.

        ``argmax(axis=0)`` reduces along the strided axis and is several times slower than
        comparing each action's contiguous row with the maximum.
        """
        best = Q.max(axis=0)
        mu = np.zeros(self.n, np.int64)
        for u in range(self.m - 1, 0, -1):  # the lowest maximizing index is written last
            np.copyto(mu, u, where=Q[u] == best)
        np.copyto(mu, 0, where=Q[0] == best)
        if self.has_terminal:
            best[~self.live] = 0.0
        return best, mu

    def backup(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(BV, Q) — one sweep of (3.61)."""
        Q = self.q(V)
        return self.values_of(Q), Q

    def policy_system(self, policy: np.ndarray) -> tuple[CSR, np.ndarray]:
        """(P^μ, r^μ) of a deterministic policy (one action index per state; terminal rows empty)."""
        rows = self.model.policy_rows(np.where(self.live, policy, 0))
        return self.model.P.select_rows(rows), self.model.R.ravel()[rows]

    def stochastic_system(self, probs: np.ndarray) -> tuple[CSR, np.ndarray]:
        """(P^π, r^π) of a stochastic policy π(u | x), probs of shape (|X|, |U|)."""
        r_pi = (probs.T * self.model.R).sum(axis=0)
        mu = probs.argmax(axis=1)
        if np.array_equal(probs[np.arange(self.n), mu], self.live.astype(float)):  # deterministic
            return self.policy_system(mu)[0], r_pi
        P = self.model.P
        if P.use_scipy():  # Σ_u diag(π(u|·)) P^u, summed by scipy's sparse kernels
            import scipy.sparse as sp

            total = None
            for u in np.flatnonzero(probs.any(axis=0)):
                block = sp.diags(probs[:, u]) @ P.scipy()[u * self.n : (u + 1) * self.n]
                total = block if total is None else total + block
            total = sp.csr_matrix((self.n, self.n)) if total is None else total.tocsr()
            return CSR(total.shape, total.indptr, total.indices, total.data, {"scipy": total}), r_pi
        rows = P.row_ids()
        weight = probs.T.ravel()[rows]  # π(u | x) of each stored transition's row u·n + x
        keep = weight > 0
        P_pi = CSR.from_coo(
            rows[keep] % self.n, P.indices[keep], P.data[keep] * weight[keep], (self.n, self.n)
        )
        return P_pi, r_pi


def greedy(Q: np.ndarray, live: np.ndarray | None = None) -> np.ndarray:
    """argmax_u Q(x, u) per state, ties (within TIE_TOLERANCE) to the lowest action index.

    Terminal states (``live`` False) get -1: they have no action.
    """
    best = Q.max(axis=0)
    tied = best - TIE_TOLERANCE * np.maximum(1.0, np.abs(best)) <= Q
    policy = tied.argmax(axis=0)
    if live is not None:
        policy[~live] = -1
    return policy


@dataclass(frozen=True)
class Contraction:
    """How a residual turns into an error bound for this model: κ and whether it is symmetric."""

    kappa: float
    symmetric: bool
    negative: bool = False  # γ = 1 negative model: certified by bounds, not by κ (value iteration)
    # Relative rounding error of one backup, (longest row + 2)·ε: the bounds above hold in exact
    # arithmetic, so the reported bound adds (κ + 1)·rounding·‖BV‖∞ for the floating-point sums.
    rounding: float = 0.0


def rounding_of(P: CSR) -> float:
    """Relative rounding error of r + γ Σ p·V over the longest row of P (Higham 2002, §3.1)."""
    longest = int(np.diff(P.indptr).max(initial=0))
    return (longest + 2) * float(np.finfo(float).eps)


def rounding_floor(BV: np.ndarray, c: Contraction) -> float:
    """The rounding allowance that ``certify`` adds to every bound at BV: (κ + 1)·rounding·‖BV‖∞.

    No bound certified near BV can be smaller, so a tolerance below it can never be met."""
    return (c.kappa + 1.0) * c.rounding * float(np.abs(BV).max(initial=0.0))



def certify(
    V: np.ndarray, BV: np.ndarray, c: Contraction, live: np.ndarray
) -> tuple[np.ndarray, float]:
    """(estimate of V*, bound on its error) from one backup BV of V; see the module docstring."""
    delta = BV - V
    slack = rounding_floor(BV, c)
    if c.symmetric:
        return BV, c.kappa * float(np.abs(delta).max(initial=0.0)) + slack
    # Terminal states have Δ = 0, which the min/max include, as the bound requires; their
    # value is known exactly, so the midpoint shift applies to the other states only.
    lo, hi = float(delta.min()), float(delta.max())
    estimate = BV + np.where(live, c.kappa * (lo + hi) / 2.0, 0.0)
    return estimate, c.kappa * (hi - lo) / 2.0 + slack


def contraction(model: FiniteMDP, bellman: Bellman) -> Contraction:
    """κ for the certificates: γ/(1−γ), or ‖h‖∞ − 1 when γ = 1 and every policy terminates.

    γ = 1 problems where some policy never terminates are negative models (checked by
    ``ensure_well_posed``); they get ``negative=True`` and no κ.
    """
    rounding = rounding_of(model.P)
    if model.discount < 1.0:
        return Contraction(
            model.discount / (1.0 - model.discount), symmetric=False, rounding=rounding
        )
    if avoiding_states(model).any():
        return Contraction(np.inf, symmetric=True, negative=True, rounding=rounding)
    kappa = float(longest_expected_time(bellman).max(initial=1.0)) - 1.0
    return Contraction(kappa, symmetric=True, rounding=rounding)


def staying(model: FiniteMDP, inside: np.ndarray) -> np.ndarray:
    """(|U|, |X|) mask of available actions whose successors all lie in the set ``inside``."""
    P = model.P
    escapes = np.bincount(P.row_ids(), weights=~inside[P.indices], minlength=P.shape[0])
    nonempty = np.diff(P.indptr) > 0
    return ((escapes == 0) & nonempty).reshape(model.n_actions, model.n_states) & model.available


def avoiding_states(model: FiniteMDP) -> np.ndarray:
    """States from which some policy avoids every terminal state forever (a greatest fixed point).

    A state stays in the set while some available action keeps all its successors in the set.
    """
    alive = ~model.terminal
    while True:
        new_alive = alive & staying(model, alive).any(axis=0)
        if (new_alive == alive).all():
            return alive
        alive = new_alive


def reaching_terminal(P_pi: CSR, terminal: np.ndarray) -> np.ndarray:
    """States from which a policy's chain reaches a terminal state (backward search on P^π)."""
    reach = terminal.copy()
    rows = P_pi.row_ids()
    while True:
        new = reach | (np.bincount(rows, weights=reach[P_pi.indices], minlength=len(reach)) > 0)
        if (new == reach).all():
            return reach
        reach = new


def reachable(model: FiniteMDP, allowed: np.ndarray) -> np.ndarray:
    """States reachable from the support of p(x0) using the inputs ``allowed`` ((|U|, |X|) mask)."""
    P = model.P
    rows = P.row_ids()
    seen = model.initial > 0
    while True:
        frontier = seen[rows % model.n_states] & allowed.ravel()[rows]
        new = seen.copy()
        new[P.indices[frontier]] = True
        if (new == seen).all():
            return seen
        seen = new


def surely_terminating(model: FiniteMDP) -> np.ndarray:
    """States from which some policy reaches a terminal state with probability 1.

    The classic nested fixed point for almost-sure reachability (de Alfaro 1997): keep the
    states that can reach a terminal state with positive probability using only actions that
    never leave the kept set, until nothing changes.
    """
    P = model.P
    keep = np.ones(model.n_states, bool)
    while True:
        allowed = staying(model, keep) | (model.terminal[None, :] & keep[None, :])
        reach = model.terminal & keep
        while True:
            hits = np.bincount(P.row_ids(), weights=reach[P.indices], minlength=P.shape[0]) > 0
            new = reach | (hits.reshape(model.n_actions, model.n_states) & allowed).any(axis=0)
            if (new == reach).all():
                break
            reach = new
        if (reach == keep).all():
            return keep
        keep = reach


def longest_expected_time(bellman: Bellman) -> np.ndarray:
    """h = max over policies of the expected number of steps to termination (every policy proper).

    Policy iteration with exact evaluation on the reward-1-per-step problem: finitely many
    steps, each a linear solve of (I − P^μ) h = 1 (Bertsekas 2012, Vol. II §3.2).
    """
    model = bellman.model
    ones = np.where(bellman.live, 1.0, 0.0)
    mu = np.zeros(model.n_states, np.int64)
    mu[:] = np.where(model.available.any(axis=0), model.available.argmax(axis=0), 0)
    for _ in range(10 * model.n_states + 10):
        P_mu, _ = bellman.policy_system(mu)
        h, _ = solve_linear(P_mu, ones, 1.0)
        Q = model.P.matvec(h).reshape(model.n_actions, model.n_states) + ones
        if bellman.penalty is not None:
            Q += bellman.penalty
        better = Q.max(axis=0) > Q[mu, np.arange(model.n_states)] + 1e-9 * np.maximum(1.0, h)
        better &= bellman.live
        if not better.any():
            return h
        mu[better] = Q.argmax(axis=0)[better]
    raise SolverError("could not bound the time to termination (policy iteration did not settle)")


def solve_linear(P_pi: CSR, r: np.ndarray, gamma: float) -> tuple[np.ndarray, float]:
    """v solving (I − γP^π) v = r — the exact policy evaluation (3.65); also ‖residual‖∞."""
    n = len(r)
    if n <= DENSE_SOLVE_STATES:
        A = np.eye(n) - gamma * P_pi.dense()
        try:
            v = np.linalg.solve(A, r)
        except np.linalg.LinAlgError:
            raise SolverError("I − γP^π is singular: the policy never terminates") from None
    else:
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        A = (sp.identity(n, format="csr") - gamma * P_pi.scipy()).tocsc()
        if n <= SPARSE_DIRECT_STATES:
            v = spla.spsolve(A, r)
        else:  # direct factorization fills in badly on large random graphs; Krylov is cheap here
            v, info = spla.gmres(A, r, rtol=1e-13, atol=0.0, restart=60, maxiter=200)
            if info != 0:
                v = spla.spsolve(A, r)
    residual = r - (v - gamma * P_pi.matvec(v))
    res = float(np.abs(residual).max(initial=0.0))
    if not np.isfinite(res):
        raise SolverError("the policy evaluation diverged: I − γP^π is singular or ill conditioned")
    return v, res


def evaluate_partially(
    P_pi: CSR,
    r: np.ndarray,
    V: np.ndarray,
    c: Contraction,
    live: np.ndarray,
    max_sweeps: int,
    target: float,
) -> np.ndarray:
    """Approximate V^π by sweeps of T_π, extrapolated by MacQueen's lower bound (Porteus 1980).

    Plain sweeps shrink the error by only γ each, but its non-constant part shrinks with the
    chain's mixing; the extrapolation removes the constant part, so a fast-mixing chain is
    evaluated in a few sweeps. The *lower* bound L = T_πV + κ·min Δ keeps modified policy
    iteration monotone: T_π L ≥ L, hence BL ≥ L (Puterman 1994, Thm 6.5.5). Stops once the
    bound on ‖L − V^π‖∞ (κ·span Δ) is below ``target``.
    """
    gamma = 1.0 if c.symmetric else c.kappa / (1.0 + c.kappa)
    for _ in range(max_sweeps):
        TV = r + gamma * P_pi.matvec(V)
        delta = TV - V
        V = TV
        if not c.symmetric:
            lo = float(delta.min())
            if c.kappa * (float(delta.max()) - lo) <= target:
                return np.where(live, TV + c.kappa * lo, 0.0)
    return V


def iterate_policy(
    P_pi: CSR, r: np.ndarray, gamma: float, V: np.ndarray, sweeps: int
) -> np.ndarray:
    """``sweeps`` applications of T_π V = r^π + γ P^π V ((3.66))."""
    for _ in range(sweeps):
        V = r + gamma * P_pi.matvec(V)
    return V
