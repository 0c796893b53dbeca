"""Compiled inner loops of the model-free learners: episodes of temporal-difference and Monte
Carlo learning on a ``FiniteMDP`` used as a simulator.

Only the learners' ``solve`` functions import this module (through ``rlcli.solvers.tabular.driver``), so the
CLI's start-up never pays for numba. Every function here is plain Python that numba compiles
(``@njit(cache=True)``: once per machine, then loaded from ``__pycache__``); without numba the
same code runs uncompiled, slowly but with identical results.

Threads. The episode loops release the GIL (``nogil``): the driver runs several seeds at once
on the machine's cores, each seed's state (tables, counters, generator) its own.

Randomness. The kernels draw from a ``numpy.random.Generator`` passed in, through its
``random()`` (numba calls the generator's own bit generator, so compiled and uncompiled code
see the same stream and leave the generator in the same state). Each seed has its own
generator, spawned from the run's generator (``rlcli.solvers.tabular.driver``).

Layout. Q tables here are (|X|, |U|) — one contiguous row per state, which the per-step argmax
scans — and the driver transposes them to the exact solvers' action-major (|U|, |X|) at the end.
Transitions come from ``rlcli.sampler.Sampler``'s cumulative outcome table: row
``u*|X| + x`` holds keys ``row + F(outcome)``, so the first key above ``row + U[0, 1)`` is the
sampled outcome, exactly as ``Sampler.step`` draws it.
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is a dependency; this keeps the code usable

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


# Methods of ``td_episodes`` (one-step targets; with traces, SARSA(λ) and Watkins's Q(λ)).
SARSA, Q_LEARNING, EXPECTED_SARSA, DOUBLE_Q = 0, 1, 2, 3
# Eligibility traces (Sutton & Barto 2018 §12.5, §12.10): none, accumulating (e += 1), replacing
# (e = 1).
NO_TRACES, ACCUMULATING, REPLACING = 0, 1, 2
# Exploration: ε-greedy (3.107), softmax with temperature (3.108), UCB (3.109); FIXED follows π.
EPSILON_GREEDY, SOFTMAX, UCB, FIXED = 0, 1, 2, 3
# Schedules, encoded as float arrays [kind, start, end, parameter].
CONSTANT, LINEAR, EXPONENTIAL, VISITS = 0, 1, 2, 3


@njit(cache=True, inline="always")
def schedule(s, k, total):
    """The value of schedule ``s`` after ``k`` of ``total`` budget units (episodes or steps).

    linear: from start to end over the first ``fraction`` (s[3]) of the budget, then end;
    exponential: end + (start − end)·decay^k. VISITS is handled by ``step_size``.
    """
    kind = s[0]
    if kind == LINEAR:
        span = s[3] * total
        frac = 1.0 if span <= 0.0 else min(1.0, k / span)
        return s[1] + (s[2] - s[1]) * frac
    if kind == EXPONENTIAL:
        return s[2] + (s[1] - s[2]) * s[3] ** k
    return s[1]


@njit(cache=True, inline="always")
def step_size(s, count, k, total):
    """α for a pair visited ``count`` times: 1/N(x, u)^ω for VISITS (ω = s[3]), else the
    schedule."""
    if s[0] == VISITS:
        return 1.0 / count ** s[3]
    return schedule(s, k, total)


@njit(cache=True, inline="always")
def sample_initial(rng, cdf):
    """x0 ~ p(x0), as ``rlcli.sampler.sample_initial`` draws it."""
    i = np.searchsorted(cdf, rng.random() * cdf[-1], side="right")
    return min(i, len(cdf) - 1)


@njit(cache=True, inline="always")
def sample_next(rng, keys, indptr, next_state, reward, row):
    """(x', r) ~ p(x', r | x, u) for ``row = u*|X| + x``, as ``Sampler.step`` draws it."""
    threshold = row + rng.random()
    pos = indptr[row]
    last = indptr[row + 1] - 1
    while pos < last and keys[pos] <= threshold:
        pos += 1
    return next_state[pos], reward[pos]


@njit(cache=True, inline="always")
def max_available(Q, avail_idx, n_avail, x):
    """max over u ∈ U(x) of Q(x, u)."""
    best = -np.inf
    for j in range(n_avail[x]):
        q = Q[x, avail_idx[x, j]]
        if q > best:
            best = q
    return best


@njit(cache=True, inline="always")
def greedy_action(rng, Q, avail_idx, n_avail, x):
    """argmax over u ∈ U(x) of Q(x, u), exact ties broken uniformly at random (reservoir draw).

    Random tie-breaking matters at the start, when every Q-value is the initial one: a
    lowest-index rule would walk into the first wall for ever.
    """
    best = -np.inf
    u = avail_idx[x, 0]
    ties = 0
    for j in range(n_avail[x]):
        a = avail_idx[x, j]
        q = Q[x, a]
        if q > best:
            best = q
            u = a
            ties = 1
        elif q == best:
            ties += 1
            if rng.random() * ties < 1.0:
                u = a
    return u


@njit(cache=True, inline="always")
def ucb_score(Q, N, visits, x, a, c):
    """Q(x, u) + c·sqrt(ln t / N(x, u)) (3.109), t = visits of x; +inf for an untried u."""
    if N[x, a] == 0:
        return np.inf
    return Q[x, a] + c * math.sqrt(math.log(max(visits[x], 1)) / N[x, a])


@njit(cache=True, inline="always")
def choose(rng, Q, N, visits, avail_idx, n_avail, x, kind, param, c):
    """An input u ∈ U(x) by the exploration rule: ε-greedy (3.107) with ε = param, softmax
    (3.108) with temperature param, or UCB (3.109) with exploration weight c."""
    count = n_avail[x]
    if kind == EPSILON_GREEDY:
        if rng.random() < param:  # any available input, the greedy one included
            return avail_idx[x, min(int(rng.random() * count), count - 1)]
        return greedy_action(rng, Q, avail_idx, n_avail, x)
    if kind == SOFTMAX:
        best = max_available(Q, avail_idx, n_avail, x)
        total = 0.0
        for j in range(count):
            total += math.exp((Q[x, avail_idx[x, j]] - best) / param)
        draw = rng.random() * total
        acc = 0.0
        for j in range(count):
            acc += math.exp((Q[x, avail_idx[x, j]] - best) / param)
            if draw < acc:
                return avail_idx[x, j]
        return avail_idx[x, count - 1]
    # UCB: the highest score; untried inputs first, ties at random
    best = -np.inf
    u = avail_idx[x, 0]
    ties = 0
    for j in range(count):
        a = avail_idx[x, j]
        score = ucb_score(Q, N, visits, x, a, c)
        if score > best:
            best = score
            u = a
            ties = 1
        elif score == best:
            ties += 1
            if rng.random() * ties < 1.0:
                u = a
    return u


@njit(cache=True, inline="always")
def expected_value(Q, N, visits, avail_idx, n_avail, x, kind, param, c):
    """Σ_u π(u | x) Q(x, u) under the exploration policy (the expected SARSA target,
    Sutton & Barto 2018 (6.9)); for UCB, π is uniform over the inputs of highest score."""
    count = n_avail[x]
    if kind == EPSILON_GREEDY:
        best = max_available(Q, avail_idx, n_avail, x)
        mean = 0.0
        for j in range(count):
            mean += Q[x, avail_idx[x, j]]
        return param * mean / count + (1.0 - param) * best
    if kind == SOFTMAX:
        best = max_available(Q, avail_idx, n_avail, x)
        total = 0.0
        weighted = 0.0
        for j in range(count):
            q = Q[x, avail_idx[x, j]]
            w = math.exp((q - best) / param)
            total += w
            weighted += w * q
        return weighted / total
    best = -np.inf
    for j in range(count):
        best = max(best, ucb_score(Q, N, visits, x, avail_idx[x, j], c))
    mean = 0.0
    ties = 0
    for j in range(count):
        a = avail_idx[x, j]
        if ucb_score(Q, N, visits, x, a, c) == best:
            mean += Q[x, a]
            ties += 1
    return mean / ties


@njit(cache=True, nogil=True)
def td_episodes(
    rng,
    Q,
    Q2,
    Qb,
    N,
    visits,
    keys,
    indptr,
    next_state,
    reward,
    terminal,
    avail_idx,
    n_avail,
    init_cdf,
    method,
    traces,
    lam,
    gamma,
    max_steps,
    explore_kind,
    explore,
    ucb_c,
    alpha,
    by_steps,
    total,
    counters,
    stop_episodes,
    stop_steps,
    hard_steps,
    out_return,
    out_length,
):
    """Run episodes of a TD control method until ``counters`` = [episodes, steps] reach
    ``stop_episodes`` or ``stop_steps`` (checked between episodes), the step budget
    ``hard_steps`` runs out (mid-episode: that episode is not recorded), or the output is full.

    One-step methods (Sutton & Barto 2018 ch. 6):
      SARSA (3.116)            Q(x,u) += α[r + γ Q(x',u') − Q(x,u)],   u' chosen first;
      Q-learning (3.120)       Q(x,u) += α[r + γ max_w Q(x',w) − Q(x,u)];
      expected SARSA (6.9)     Q(x,u) += α[r + γ Σ_w π(w|x') Q(x',w) − Q(x,u)];
      double Q-learning (6.10) with probability ½ Q1(x,u) += α[r + γ Q2(x', argmax_w Q1(x',w))
                               − Q1(x,u)], else the same with Q1 and Q2 swapped; the inputs are
                               chosen on (Q1 + Q2)/2, kept in ``Qb``.
    With ``traces`` (ch. 12), SARSA is SARSA(λ) and Q-learning is Watkins's Q(λ): every pair
    with a trace e moves by α·δ·e, then e ← γλe; Watkins's version cuts all traces after an
    exploratory (non-greedy) input. Only the pairs visited this episode carry traces, so a
    step costs O(pairs visited), not O(|X||U|).

    ``terminal[x']`` ends an episode with target r; reaching ``max_steps`` also ends it but is
    a truncation, so its last update bootstraps from x' like any other. Returns the number of
    complete episodes written to ``out_return`` (sum of rewards) and ``out_length``.
    """
    n, m = Q.shape
    traced = traces != NO_TRACES
    size = n * m if traced else 1
    e = np.zeros(size)
    in_list = np.zeros(size, np.bool_)
    active = np.zeros(size, np.int64)
    n_active = 0
    decay = gamma * lam
    double = method == DOUBLE_Q
    choose_first = traced or method == SARSA  # u' is needed for (or before) the update
    recorded = 0
    capacity = len(out_return)
    episodes, steps = counters[0], counters[1]  # locals: the array would be reloaded every step
    while episodes < stop_episodes and steps < stop_steps and recorded < capacity:
        x = sample_initial(rng, init_cdf)
        G = 0.0
        t = 0
        complete = True
        if not terminal[x]:
            k = steps if by_steps else episodes
            u = choose(
                rng,
                Qb,
                N,
                visits,
                avail_idx,
                n_avail,
                x,
                explore_kind,
                schedule(explore, k, total),
                ucb_c,
            )
            while True:
                if steps >= hard_steps:
                    complete = False
                    break
                N[x, u] += 1
                visits[x] += 1
                y, r = sample_next(rng, keys, indptr, next_state, reward, u * n + x)
                steps += 1
                t += 1
                G += r
                done = terminal[y]
                end = done or t >= max_steps
                k = steps if by_steps else episodes
                param = schedule(explore, k, total)
                a = step_size(alpha, N[x, u], k, total)
                u_next = u
                if choose_first:
                    greedy_next = True
                    if done:
                        target = r
                    else:
                        u_next = choose(
                            rng, Q, N, visits, avail_idx, n_avail, y, explore_kind, param, ucb_c
                        )
                        if method == SARSA:
                            target = r + gamma * Q[y, u_next]
                        else:  # Watkins's Q(λ): bootstrap from the greedy value
                            best = max_available(Q, avail_idx, n_avail, y)
                            target = r + gamma * best
                            greedy_next = Q[y, u_next] == best
                    delta = target - Q[x, u]
                    if not traced:
                        Q[x, u] += a * delta
                    else:
                        idx = x * m + u
                        if traces == ACCUMULATING:
                            e[idx] += 1.0
                        else:
                            e[idx] = 1.0
                        if not in_list[idx]:
                            in_list[idx] = True
                            active[n_active] = idx
                            n_active += 1
                        for j in range(n_active):
                            p = active[j]
                            xp = p // m
                            up = p - xp * m
                            Q[xp, up] += step_size(alpha, N[xp, up], k, total) * delta * e[p]
                            e[p] *= decay
                        if decay == 0.0 or not greedy_next:  # traces gone, or cut (Watkins)
                            for j in range(n_active):
                                e[active[j]] = 0.0
                                in_list[active[j]] = False
                            n_active = 0
                elif method == Q_LEARNING:
                    target = r if done else r + gamma * max_available(Q, avail_idx, n_avail, y)
                    Q[x, u] += a * (target - Q[x, u])
                elif method == EXPECTED_SARSA:
                    target = (
                        r
                        if done
                        else r
                        + gamma
                        * expected_value(
                            Q, N, visits, avail_idx, n_avail, y, explore_kind, param, ucb_c
                        )
                    )
                    Q[x, u] += a * (target - Q[x, u])
                else:  # double Q-learning
                    if rng.random() < 0.5:
                        target = (
                            r
                            if done
                            else r + gamma * Q2[y, greedy_action(rng, Q, avail_idx, n_avail, y)]
                        )
                        Q[x, u] += a * (target - Q[x, u])
                    else:
                        target = (
                            r
                            if done
                            else r + gamma * Q[y, greedy_action(rng, Q2, avail_idx, n_avail, y)]
                        )
                        Q2[x, u] += a * (target - Q2[x, u])
                    Qb[x, u] = 0.5 * (Q[x, u] + Q2[x, u])
                if end:
                    break
                if not choose_first:  # off-policy one-step methods choose with the updated Q
                    u_next = choose(
                        rng,
                        Qb if double else Q,
                        N,
                        visits,
                        avail_idx,
                        n_avail,
                        y,
                        explore_kind,
                        param,
                        ucb_c,
                    )
                x = y
                u = u_next
            for j in range(n_active):
                e[active[j]] = 0.0
                in_list[active[j]] = False
            n_active = 0
        if complete:
            out_return[recorded] = G
            out_length[recorded] = t
            recorded += 1
            episodes += 1
    counters[0] = episodes
    counters[1] = steps
    return recorded


@njit(cache=True, nogil=True)
def mc_episodes(
    rng,
    Q,
    N,
    visits,
    R_count,
    V,
    V_count,
    keys,
    indptr,
    next_state,
    reward,
    terminal,
    avail_idx,
    n_avail,
    init_cdf,
    policy_cdf,
    gamma,
    max_steps,
    explore_kind,
    explore,
    ucb_c,
    alpha,
    by_steps,
    total,
    counters,
    stop_episodes,
    stop_steps,
    hard_steps,
    out_return,
    out_length,
    buf_x,
    buf_u,
    buf_r,
    first_visit=False,
):
    """Monte Carlo, (3.111)–(3.113): run an episode, then walk it backwards with
    R_k = r_k + γR_{k+1} and move Q(x_k, u_k) — and V(x_k) — towards R_k with step size α
    (α = 1/N(x, u) is the running mean of (3.113)). Every-visit by default, as in (3.113); with
    ``first_visit`` only the first visit of a pair (of a state, for V) in an episode counts
    (Sutton & Barto 2018 §5.1): N(x, u) then counts episodes, and one episode that keeps
    returning to a pair contributes one return, not many correlated ones.

    ``explore_kind`` FIXED follows the policy π whose cumulative rows are ``policy_cdf``
    (prediction of V^π and Q^π); otherwise the inputs come from the exploration rule on Q
    (control). An episode cut off by ``max_steps`` (or by the end of the step budget) is a
    truncation: its tail is completed by the current estimate of the state it stopped in — V(x)
    for prediction, Σ_u π(u | x) Q(x, u) under the exploring policy for control (the policy
    whose values on-policy Monte Carlo estimates). Stopping rules and outputs are those of
    ``td_episodes``; ``buf_*`` hold one episode (length ``max_steps``).
    """
    n = len(terminal)
    recorded = 0
    capacity = len(out_return)
    # first visits: a pair (state) is new in this episode if its stamp is not the episode's
    size = n if first_visit else 1
    stamp_q = np.zeros((size, Q.shape[1] if first_visit else 1), np.int64)
    stamp_v = np.zeros(size, np.int64)
    first_q = np.ones(len(buf_x), np.bool_)
    first_v = np.ones(len(buf_x), np.bool_)
    episode = 0
    while counters[0] < stop_episodes and counters[1] < stop_steps and recorded < capacity:
        x = sample_initial(rng, init_cdf)
        G = 0.0
        t = 0
        complete = True
        done = bool(terminal[x])
        episode += 1
        while not done and t < max_steps:
            if counters[1] >= hard_steps:
                complete = False
                break
            k = counters[1] if by_steps else counters[0]
            if explore_kind == FIXED:
                draw = rng.random() * policy_cdf[x, -1]
                u = 0
                while u < policy_cdf.shape[1] - 1 and policy_cdf[x, u] <= draw:
                    u += 1
            else:
                u = choose(
                    rng,
                    Q,
                    N,
                    visits,
                    avail_idx,
                    n_avail,
                    x,
                    explore_kind,
                    schedule(explore, k, total),
                    ucb_c,
                )
            N[x, u] += 1
            visits[x] += 1
            y, r = sample_next(rng, keys, indptr, next_state, reward, u * n + x)
            buf_x[t] = x
            buf_u[t] = u
            buf_r[t] = r
            if first_visit:
                first_q[t] = stamp_q[x, u] != episode
                first_v[t] = stamp_v[x] != episode
                stamp_q[x, u] = episode
                stamp_v[x] = episode
            counters[1] += 1
            t += 1
            G += r
            x = y
            done = bool(terminal[x])
        k = counters[1] if by_steps else counters[0]
        if done:
            ret = 0.0
        elif explore_kind == FIXED:
            ret = V[x]
        else:
            ret = expected_value(
                Q,
                N,
                visits,
                avail_idx,
                n_avail,
                x,
                explore_kind,
                schedule(explore, k, total),
                ucb_c,
            )
        for j in range(t - 1, -1, -1):
            xj = buf_x[j]
            uj = buf_u[j]
            ret = buf_r[j] + gamma * ret
            if first_q[j]:
                R_count[xj, uj] += 1
                Q[xj, uj] += step_size(alpha, R_count[xj, uj], k, total) * (ret - Q[xj, uj])
            if first_v[j]:
                V_count[xj] += 1
                V[xj] += step_size(alpha, V_count[xj], k, total) * (ret - V[xj])
        if complete:
            out_return[recorded] = G
            out_length[recorded] = t
            recorded += 1
            counters[0] += 1
    return recorded
