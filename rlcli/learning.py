"""Model-free tabular learning: the learners' shared settings and the driver that runs them.

The learners (``rlcli/solvers/{monte_carlo,sarsa,q_learning,...}.py``) treat a ``FiniteMDP`` as
a simulator (Sutton & Barto 2018 chs. 5–7, 12; reference chapter §3.4.1): each learns a Q table
from sampled episodes only. Since the model *is* known here, the result also says how good the
answer is, exactly: ‖Q − Q*‖∞ against the dynamic-programming solution, the exact value of the
learned greedy policy against V*, and the fraction of states where that policy is optimal.

This module is light (pydantic models and numpy); the compiled inner loops are in
``rlcli.solvers.td_kernels``, imported only when a learner runs.

Seeds. ``seeds: K`` runs K independent learners in one process. Their generators are
``rng.spawn(K)`` of the run's generator (itself made from the spec's seed), so seed i of a
K-seed run is the same learner for every K ≥ i + 1, and the JSON is the same for the same spec.
``q_values``, ``policy``, ``values`` and the top-level measures are seed 0's — a table one
learner actually learned — and ``seeds`` holds the spread of the measures over all K.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, Field, field_validator, model_validator

from .config import Real, Strict
from .errors import Issue, SpecError
from .models import FiniteMDP
from .problems import ensure_fits

if TYPE_CHECKING:
    from .solvers.solution import Solution

DEFAULT_EPISODES = 1000
MAX_SEEDS = 10_000
# Progress reports, trace rows and ‖Q − Q*‖∞ measurements per run.
CHECKPOINTS = 50
SYNCS = 5  # the other seeds catch up with seed 0 this many times per run
# Q* and V^π are computed to this certified accuracy.
EXACT_TOLERANCE = 1e-10
# An input is optimal in x when Q*(x, u) ≥ V*(x) − OPTIMAL_TOLERANCE·max(1, ‖V*‖∞): exact ties
# (e.g. Frozen Lake's symmetric moves) are ties, and Q* is known far better than this.
OPTIMAL_TOLERANCE = 1e-6


# --- settings ------------------------------------------------------------------------------


class ConstantSchedule(Strict):
    """A fixed value; a bare number means the same."""

    kind: Literal["constant"]
    value: Real


class LinearSchedule(Strict):
    """From ``start`` to ``end`` linearly over the first ``fraction`` of the budget, then
    ``end``."""

    kind: Literal["linear"]
    start: Real
    end: Real
    fraction: Annotated[Real, Field(gt=0.0, le=1.0)] = Field(
        1.0, description="Share of the budget (episodes or steps) over which the value moves.")


class ExponentialSchedule(Strict):
    """end + (start − end)·decay^k after k episodes (k steps with a ``steps`` budget)."""

    kind: Literal["exponential"]
    start: Real
    end: Real
    decay: Annotated[Real, Field(gt=0.0, lt=1.0)] = Field(description="Factor per episode (step).")


class VisitsSchedule(Strict):
    """α = 1/N(x, u)^power, N the visits of the pair being updated; power 1 is the running mean
    of (3.113); any power in (½, 1] meets the Robbins–Monro conditions."""

    kind: Literal["visits"]
    power: Annotated[Real, Field(gt=0.5, le=1.0)] = 1.0


def _bare_number(value: Any) -> Any:
    """``epsilon: 0.1`` is ``{kind: constant, value: 0.1}``."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return {"kind": "constant", "value": value}
    if not isinstance(value, dict):
        raise ValueError("expected a number or a schedule "
                         "{kind: constant | linear | exponential, ...}")
    return value


# A number or a schedule; the JSON Schema shows both, validation turns the number into a constant.
Schedule = Annotated[
    ConstantSchedule | LinearSchedule | ExponentialSchedule,
    Field(discriminator="kind"),
    BeforeValidator(_bare_number, json_schema_input_type=float | ConstantSchedule
                    | LinearSchedule | ExponentialSchedule),
]
RateSchedule = Annotated[
    ConstantSchedule | LinearSchedule | ExponentialSchedule | VisitsSchedule,
    Field(discriminator="kind"),
    BeforeValidator(_bare_number, json_schema_input_type=float | ConstantSchedule
                    | LinearSchedule | ExponentialSchedule | VisitsSchedule),
]


def _check_range(schedule: Any, low: float, high: float, *, open_low: bool, what: str) -> Any:
    """Every value a schedule takes lies between its start and end: check those."""
    values = {"constant": ("value",), "linear": ("start", "end"), "exponential": ("start", "end")}
    for name in values.get(schedule.kind, ()):
        v = getattr(schedule, name)
        if not (v > low if open_low else v >= low) or v > high:
            interval = f"{'(' if open_low else '['}{low:g}, {high:g}]".replace("inf]", "∞)")
            shown = f"{name} = {v:g}" if schedule.kind != "constant" else f"{v:g}"
            raise ValueError(f"{what} must lie in {interval}, got {shown}")
    return schedule


class EpsilonGreedy(Strict):
    """ε-greedy (3.107): a uniformly random available input with probability ε, else a greedy
    one (ties broken at random)."""

    kind: Literal["epsilon_greedy"]
    epsilon: Schedule = Field(ConstantSchedule(kind="constant", value=0.1),
                              description="ε ∈ [0, 1]: a number or a schedule.")

    @field_validator("epsilon")
    @classmethod
    def _epsilon_range(cls, v: Any) -> Any:
        return _check_range(v, 0.0, 1.0, open_low=False, what="epsilon")


class Softmax(Strict):
    """Softmax / Boltzmann (3.108): π(u | x) ∝ exp(Q(x, u)/temperature) over the available
    inputs."""

    kind: Literal["softmax"]
    temperature: Schedule = Field(ConstantSchedule(kind="constant", value=1.0),
                                  description="Temperature > 0: a number or a schedule.")

    @field_validator("temperature")
    @classmethod
    def _temperature_range(cls, v: Any) -> Any:
        return _check_range(v, 0.0, float("inf"), open_low=True, what="temperature")


class UpperConfidenceBound(Strict):
    """UCB (3.109): argmax Q(x, u) + c·sqrt(ln t / N(x, u)), t the visits of x; untried inputs
    first."""

    kind: Literal["ucb"]
    c: Annotated[Real, Field(ge=0.0)] = Field(2.0, description="Weight of the exploration bonus.")


Exploration = Annotated[EpsilonGreedy | Softmax | UpperConfidenceBound, Field(discriminator="kind")]
# Budgets are int64 counters in the compiled loops (2^63 and up cannot even be passed to them);
# 10^15 steps is years of learning.
MAX_COUNT = 10**15
Count = Annotated[int, Field(ge=1, le=MAX_COUNT, strict=True)]


class LearnerConfig(Strict):
    """Settings every model-free learner shares: the budget, seeds and the step size α."""

    episodes: Count | None = Field(
        None, description=f"Budget: episodes per seed (default {DEFAULT_EPISODES} unless `steps`).")
    steps: Count | None = Field(
        None, description="Budget: environment steps per seed, instead of `episodes`.")
    max_steps: Count = Field(
        1000,
        description="Time limit of an episode: a truncation (bootstrapped), not a termination.")
    seeds: Annotated[int, Field(ge=1, le=MAX_SEEDS, strict=True)] = Field(
        1, description="Independent learners run together; the result reports their spread.")
    alpha: RateSchedule = Field(ConstantSchedule(kind="constant", value=0.1),
                                description="Step size α ∈ (0, 1]: a number, a schedule, or "
                                            "{kind: visits} for 1/N(x, u).")
    initial_q: Real = Field(0.0, description="Q at the start (above the optimum: optimistic).")

    @field_validator("alpha")
    @classmethod
    def _alpha_range(cls, v: Any) -> Any:
        return _check_range(v, 0.0, 1.0, open_low=True, what="alpha")

    @model_validator(mode="after")
    def _one_budget(self) -> LearnerConfig:
        if self.episodes is not None and self.steps is not None:
            raise ValueError("give the budget as 'episodes' or as 'steps', not both")
        return self

    def budget(self) -> tuple[bool, int]:
        """(whether the budget counts steps, its size)."""
        if self.steps is not None:
            return True, self.steps
        return False, self.episodes if self.episodes is not None else DEFAULT_EPISODES


class ControlConfig(LearnerConfig):
    """A learner of Q* that explores as it learns."""

    exploration: Exploration = Field(
        EpsilonGreedy.model_validate({"kind": "epsilon_greedy"}),
        description="{kind: epsilon_greedy, epsilon}, {kind: softmax, temperature} or "
                    "{kind: ucb, c}; default ε-greedy with ε = 0.1.")


class TraceConfig(ControlConfig):
    """A learner with eligibility traces (Sutton & Barto 2018 ch. 12)."""

    trace_decay: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(
        0.9, description="λ ∈ [0, 1]: 0 is the one-step method, 1 approaches Monte Carlo.")
    traces: Literal["accumulating", "replacing"] = Field(
        "accumulating",
        description="e(x, u) += 1 on a visit (accumulating) or e(x, u) = 1 (replacing).")


# --- running -------------------------------------------------------------------------------


@dataclass
class _Seed:
    """One learner's state, carried from one kernel call to the next."""

    rng: np.random.Generator
    Q: np.ndarray  # (|X|, |U|)
    N: np.ndarray  # (|X|, |U|) inputs taken
    visits: np.ndarray  # (|X|,)
    Q2: np.ndarray | None = None  # double Q-learning's second table
    Qb: np.ndarray | None = None  # the table inputs are chosen on
    V: np.ndarray | None = None  # Monte Carlo's state values and return counts
    V_count: np.ndarray | None = None
    R_count: np.ndarray | None = None
    counters: np.ndarray = field(default_factory=lambda: np.zeros(2, np.int64))  # episodes, steps
    returns: list[np.ndarray] = field(default_factory=list)
    lengths: list[np.ndarray] = field(default_factory=list)


def _encode(schedule: Any) -> np.ndarray:
    """A schedule as the kernels' [kind, start, end, parameter]."""
    from .solvers import td_kernels as tk

    if schedule.kind == "constant":
        return np.array([tk.CONSTANT, schedule.value, schedule.value, 0.0])
    if schedule.kind == "linear":
        return np.array([tk.LINEAR, schedule.start, schedule.end, schedule.fraction])
    if schedule.kind == "exponential":
        return np.array([tk.EXPONENTIAL, schedule.start, schedule.end, schedule.decay])
    return np.array([tk.VISITS, 0.0, 0.0, schedule.power])


def _environment(model: FiniteMDP) -> dict[str, np.ndarray]:
    """The model as the kernels' arrays: ``Sampler``'s outcome table, U(x) as index lists, p(x0)."""
    from .simulation import Sampler

    sampler = Sampler(model)
    avail = model.available.T  # (|X|, |U|)
    n_avail = avail.sum(axis=1).astype(np.int64)
    order = np.argsort(~avail, axis=1, kind="stable")  # available inputs first, in index order
    return {
        "keys": np.ascontiguousarray(sampler.keys, float),
        "indptr": np.ascontiguousarray(sampler.indptr, np.int64),
        "next_state": np.ascontiguousarray(sampler.next_state, np.int64),
        "reward": np.ascontiguousarray(sampler.reward, float),
        "terminal": np.ascontiguousarray(model.terminal, np.bool_),
        "avail_idx": np.ascontiguousarray(order, np.int64),
        "n_avail": n_avail,
        "init_cdf": np.cumsum(model.initial),
    }


@dataclass(frozen=True)
class Method:
    """What a learner module asks the driver to run."""

    kernel: Literal["td", "mc"]
    method: int = 0  # td_kernels.SARSA ...
    traces: str | None = None  # "accumulating" / "replacing" for the λ methods
    trace_decay: float = 0.0


def learn(model: FiniteMDP, config: LearnerConfig, rng: np.random.Generator, progress: Any,
          method: Method, probabilities: np.ndarray | None = None) -> Solution:
    """Run ``config.seeds`` learners for the budget and compare what they learned with the exact
    answer; returns a ``Solution`` (extras: learning curve, seeds, optimal and policy values).

    With ``probabilities`` (π(u | x), shape (|X|, |U|)) the learner follows π and predicts V^π
    and Q^π (Monte Carlo prediction) instead of learning Q*.
    """
    from .solvers import td_kernels as tk

    if not (model.initial[~model.terminal] > 0).any():
        raise SpecError([Issue(("problem",), "every initial state is terminal: episodes would "
                                             "have no steps to learn from")])
    n, m = model.n_states, model.n_actions
    mc = method.kernel == "mc"  # Q, N and up to two more tables per seed; MC's episode buffers
    ensure_fits(config.seeds * 8 * (4 * n * m + 3 * n) + (24 * config.max_steps if mc else 0),
                f"learning with {config.seeds} seed{'s' * (config.seeds != 1)} on {n} states × "
                f"{m} actions" + (f", episodes of up to {config.max_steps} steps" if mc else ""))
    predicting = probabilities is not None
    reference = _exact_reference(model, rng, probabilities)
    env = _environment(model)
    by_steps, total = config.budget()
    explore_kind, explore, ucb_c = _exploration(config, predicting)
    alpha = _encode(config.alpha)
    policy_cdf = np.ones((1, 1)) if probabilities is None else np.cumsum(probabilities, axis=1)
    seeds = [_new_seed(g, n, m, config.initial_q, method) for g in rng.spawn(config.seeds)]
    buffers = [np.zeros(config.max_steps, np.int64), np.zeros(config.max_steps, np.int64),
               np.zeros(config.max_steps)] if method.kernel == "mc" else []
    lam = method.trace_decay
    traces = {None: tk.NO_TRACES, "accumulating": tk.ACCUMULATING, "replacing": tk.REPLACING}[
        method.traces]

    big = np.iinfo(np.int64).max
    common = (env["keys"], env["indptr"], env["next_state"], env["reward"], env["terminal"],
              env["avail_idx"], env["n_avail"], env["init_cdf"])

    def advance(s: _Seed, stop: int) -> None:
        """Run seed ``s`` until ``stop`` episodes (steps) are done; the kernel keeps its state
        in ``s``, so where the runs are cut into calls never changes what is learned."""
        stop_episodes, stop_steps, hard = (big, stop, total) if by_steps else (stop, big, big)
        while s.counters[0] < stop_episodes and s.counters[1] < stop_steps:
            room = stop_steps - s.counters[1] + 1 if by_steps else stop_episodes - s.counters[0]
            out_return = np.zeros(int(min(room, 1 << 16)))
            out_length = np.zeros(len(out_return), np.int64)
            if method.kernel == "td":
                got = tk.td_episodes(
                    s.rng, s.Q, s.Q2, s.Qb, s.N, s.visits, *common, method.method, traces, lam,
                    model.discount, config.max_steps, explore_kind, explore, ucb_c, alpha,
                    by_steps, float(total), s.counters, stop_episodes, stop_steps, hard,
                    out_return, out_length)
            else:
                got = tk.mc_episodes(
                    s.rng, s.Q, s.N, s.visits, s.R_count, s.V, s.V_count, *common, policy_cdf,
                    model.discount, config.max_steps, explore_kind, explore, ucb_c, alpha,
                    by_steps, float(total), s.counters, stop_episodes, stop_steps, hard,
                    out_return, out_length, *buffers)
            s.returns.append(out_return[:got])
            s.lengths.append(out_length[:got])

    # Seed 0 stops at every checkpoint (its trace row: ‖Q − Q*‖∞ so far); the others at a few
    # of them only, since each kernel call costs some microseconds of dispatch.
    chunks = min(CHECKPOINTS, total)
    stops = [-(-total * i // chunks) for i in range(1, chunks + 1)]  # ceil(total·i/chunks)
    sync = set(stops[len(stops) - 1::-max(1, chunks // SYNCS)])
    trace: list[dict[str, float]] = []
    previous = _estimate(seeds[0], predicting)
    for stop in stops:
        for s in seeds if stop in sync else seeds[:1]:
            advance(s, stop)
        now = _estimate(seeds[0], predicting)
        error = _error(model, now, reference, predicting)
        trace.append({"iteration": int(seeds[0].counters[0]), "steps": int(seeds[0].counters[1]),
                      "residual": float(np.abs(now[reference.mask] - previous[reference.mask]).max(
                          initial=0.0)),
                      "error_bound": error})
        previous = now
        if progress:
            progress(int(seeds[0].counters[0]), error)
    return _solution(model, config, seeds, reference, trace, probabilities)


def _exploration(config: LearnerConfig, predicting: bool) -> tuple[int, np.ndarray, float]:
    from .solvers import td_kernels as tk

    if predicting or not isinstance(config, ControlConfig):
        return tk.FIXED, np.zeros(4), 0.0
    e = config.exploration
    if isinstance(e, EpsilonGreedy):
        return tk.EPSILON_GREEDY, _encode(e.epsilon), 0.0
    if isinstance(e, Softmax):
        return tk.SOFTMAX, _encode(e.temperature), 0.0
    return tk.UCB, np.zeros(4), float(e.c)


def _new_seed(rng: np.random.Generator, n: int, m: int, q0: float, method: Method) -> _Seed:
    from .solvers import td_kernels as tk

    Q = np.full((n, m), float(q0))
    s = _Seed(rng, Q, np.zeros((n, m), np.int64), np.zeros(n, np.int64))
    if method.kernel == "mc":
        s.V, s.V_count = np.full(n, float(q0)), np.zeros(n, np.int64)
        s.R_count = np.zeros((n, m), np.int64)
    elif method.method == tk.DOUBLE_Q:
        s.Q2, s.Qb = Q.copy(), Q.copy()
    else:  # the kernel's signature needs a second table; a 1×1 placeholder is never read
        s.Q2, s.Qb = np.zeros((1, 1)), Q
    return s


def _estimate(s: _Seed, predicting: bool) -> np.ndarray:
    """What the learner reports, action-major like the exact solvers: Q (|U|, |X|) or V (|X|,)."""
    if predicting:
        assert s.V is not None
        return s.V.copy()
    table = s.Q if s.Qb is None else s.Qb  # double Q-learning: (Q1 + Q2)/2; else Qb is Q
    return table.T.copy()


# --- the exact answer ----------------------------------------------------------------------


@dataclass(frozen=True)
class _Reference:
    """The exact answer the learners are measured against."""

    values: np.ndarray  # V* (control) or V^π (prediction), (|X|,)
    q_values: np.ndarray  # Q* or Q^π, (|U|, |X|); -inf where u ∉ U(x)
    reachable: np.ndarray  # states reachable from p(x0) (under any policy; under π if predicting)
    mask: np.ndarray  # where errors are measured: (|U|, |X|) pairs, or (|X|,) states
    certified: float  # the exact solver's error bound


def _exact_reference(model: FiniteMDP, rng: np.random.Generator,
                     probabilities: np.ndarray | None) -> _Reference:
    """Q* from the exact solvers (value iteration for γ = 1, which certifies negative models;
    else modified policy iteration), or V^π from the exact linear solve (3.65)."""
    from .solvers import modified_policy_iteration, value_iteration
    from .solvers.kernels import Bellman, solve_linear

    B = Bellman(model)
    if probabilities is not None:
        P_pi, r_pi = B.stochastic_system(probabilities)
        V, residual = solve_linear(P_pi, r_pi, model.discount)
        V = np.where(B.live, V, 0.0)
        reach = _reachable(model, probabilities.T > 0)
        return _Reference(V, B.q(V), reach, reach & B.live, residual)
    solver = value_iteration if model.discount == 1.0 else modified_policy_iteration
    config = solver.Config.model_validate({"algorithm": solver.ENTRY.name,
                                           "tolerance": EXACT_TOLERANCE})
    exact = solver.solve(model, config, rng)
    assert exact.q_values is not None  # the infinite-horizon exact solvers always return Q
    reach = _reachable(model, model.available)
    return _Reference(exact.values, exact.q_values, reach,
                      model.available & (reach & B.live)[None, :], float(exact.error_bound))


def _reachable(model: FiniteMDP, allowed: np.ndarray) -> np.ndarray:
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


def _error(model: FiniteMDP, estimate: np.ndarray, ref: _Reference, predicting: bool) -> float:
    """‖Q − Q*‖∞ over the available pairs of reachable states (‖V − V^π‖∞ when predicting)."""
    target = ref.values if predicting else ref.q_values
    return float(np.abs(estimate[ref.mask] - target[ref.mask]).max(initial=0.0))


def _policy_values(model: FiniteMDP, mu: np.ndarray) -> np.ndarray:
    """V^μ of a deterministic policy by the exact solve (3.65); NaN where γ = 1 and μ can reach
    a state from which it never terminates (its value is not a finite sum)."""
    from .models import CSR
    from .solvers.kernels import Bellman, reaching_terminal, solve_linear

    B = Bellman(model)
    P_mu, r_mu = B.policy_system(mu)
    if model.discount < 1.0:
        return solve_linear(P_mu, r_mu, model.discount)[0]
    endless = ~reaching_terminal(P_mu, model.terminal)
    doomed = reaching_terminal(P_mu, endless) if endless.any() else endless
    if doomed.any():  # solve on the rest: their successors avoid the doomed states
        rows = P_mu.row_ids()
        keep = ~doomed[rows]
        P_mu = CSR.from_coo(rows[keep], P_mu.indices[keep], P_mu.data[keep], P_mu.shape)
        r_mu = np.where(doomed, 0.0, r_mu)
    V = solve_linear(P_mu, r_mu, 1.0)[0]
    return np.where(doomed, np.nan, V)


def _control_measures(model: FiniteMDP, Q: np.ndarray, ref: _Reference) -> dict[str, Any]:
    """The greedy policy of Q (|U|, |X|) and how good it is, exactly."""
    from .solvers.kernels import greedy

    live = ~model.terminal
    mu = greedy(Q, live)
    V_mu = _policy_values(model, mu)
    start = model.initial > 0
    value = None if np.isnan(V_mu[start]).any() else float(model.initial[start] @ V_mu[start])
    states = np.flatnonzero(ref.reachable & live)
    scale = max(1.0, float(np.abs(ref.values).max(initial=0.0)))
    best = ref.q_values[mu[states], states] >= ref.values[states] - OPTIMAL_TOLERANCE * scale
    return {"policy": mu, "policy_value": value, "q_error": _error(model, Q, ref, False),
            "optimal_fraction": float(best.mean()) if len(states) else 1.0}


def _stats(values: list[float | None]) -> dict[str, Any]:
    """Mean, standard deviation (over the seeds, not of the mean), min and max of the values
    that exist; ``undefined`` counts the seeds without one (a greedy policy that never ends)."""
    known = np.array([v for v in values if v is not None], float)
    out: dict[str, Any] = {"mean": None, "std": None, "min": None, "max": None}
    if len(known):
        out = {"mean": float(known.mean()), "std": float(known.std()),
               "min": float(known.min()), "max": float(known.max())}
    out["undefined"] = len(values) - len(known)
    return out


def _curve(seeds: list[_Seed]) -> list[dict[str, Any]]:
    """Per episode: mean steps, mean return and its standard deviation across seeds, over the
    episodes every seed completed (a step budget ends the seeds after different episodes)."""
    returns = [np.concatenate(s.returns) for s in seeds]
    lengths = [np.concatenate(s.lengths) for s in seeds]
    count = min(len(r) for r in returns)
    R = np.stack([r[:count] for r in returns])
    L = np.stack([v[:count] for v in lengths])
    mean_steps: list[Any] = L[0].tolist() if len(seeds) == 1 else L.mean(axis=0).tolist()
    return [{"episode": i + 1, "steps": st, "return": r, "return_std": sd}
            for i, (st, r, sd) in enumerate(zip(mean_steps, R.mean(axis=0).tolist(),
                                                R.std(axis=0).tolist(), strict=True))]


def _solution(model: FiniteMDP, config: LearnerConfig, seeds: list[_Seed], ref: _Reference,
              trace: list[dict[str, float]], probabilities: np.ndarray | None) -> Solution:
    from .solvers.solution import Solution

    live = ~model.terminal
    blocked = ~model.available
    episodes, steps = int(seeds[0].counters[0]), int(seeds[0].counters[1])
    curve = _curve(seeds)
    budget = f"{episodes:,} episodes ({steps:,} steps)"
    who = "seed 0 of " if len(seeds) > 1 else ""
    runs: list[dict[str, Any]] = []
    if probabilities is not None:
        for i, s in enumerate(seeds):
            V = _estimate(s, True)
            runs.append({"seed": i, "episodes": int(s.counters[0]), "steps": int(s.counters[1]),
                         "value_error": _error(model, V, ref, True)})
        V = _estimate(seeds[0], True)
        Q = np.where(blocked | (probabilities.T <= 0), np.nan, seeds[0].Q.T)
        error = runs[0]["value_error"]
        diff = (V - ref.values)[ref.mask]
        rms = float(np.sqrt(np.mean(diff**2))) if len(diff) else 0.0
        estimated = float(model.initial @ V)
        exact = float(model.initial @ ref.values)
        extras: dict[str, Any] = {
            "learning_curve": curve,
            "seeds": {"count": len(seeds), "value_error": _stats([r["value_error"] for r in runs]),
                      "runs": runs},
            "estimated_value": estimated, "policy_value": exact, "value_error": error,
            "value_rms_error": rms, "exact_values": ref.values.tolist(),
            "episodes": episodes, "steps": steps,
        }
        message = (f"{budget}, {who}{len(seeds)} seed{'s' * (len(seeds) > 1)}; "
                   f"‖V−V^π‖∞ = {error:.3g} (RMS {rms:.3g}) against the exact V^π; "
                   f"V(p(x0)) ≈ {estimated:.6g}, exactly {exact:.6g}")
        return Solution(values=np.where(live, V, 0.0), q_values=Q,
                        policy=np.where(live, probabilities.argmax(axis=1), -1),
                        policy_probabilities=probabilities, converged=True, iterations=episodes,
                        error_bound=error, trace=trace, message=message, extras=extras)
    measures = []
    for i, s in enumerate(seeds):
        Q_s = np.where(blocked, -np.inf, _estimate(s, False))
        got = _control_measures(model, Q_s, ref)
        measures.append((Q_s, got))
        runs.append({"seed": i, "episodes": int(s.counters[0]), "steps": int(s.counters[1]),
                     "policy_value": got["policy_value"], "q_error": got["q_error"],
                     "optimal_fraction": got["optimal_fraction"]})
    Q, best = measures[0]
    optimal = float(model.initial @ ref.values)
    extras = {
        "learning_curve": curve,
        "seeds": {"count": len(seeds),
                  **{k: _stats([r[k] for r in runs])
                     for k in ("policy_value", "q_error", "optimal_fraction")},
                  "runs": runs},
        "optimal_value": optimal, "policy_value": best["policy_value"], "q_error": best["q_error"],
        "optimal_fraction": best["optimal_fraction"], "episodes": episodes, "steps": steps,
    }
    value = ("never terminates from p(x0)" if best["policy_value"] is None
             else f"{best['policy_value']:.6g}")
    spread = ""
    if len(seeds) > 1:
        pv = extras["seeds"]["policy_value"]
        if pv["mean"] is not None:
            spread = f"; over {len(seeds)} seeds {pv['mean']:.6g} ± {pv['std']:.2g}"
        if pv["undefined"]:
            spread += f" ({pv['undefined']} never terminate)"
    message = (f"{budget}, {who}{len(seeds)} seed{'s' * (len(seeds) > 1)}: greedy policy worth "
               f"{value} vs V* {optimal:.6g} at p(x0){spread}; ‖Q−Q*‖∞ = {best['q_error']:.3g}; "
               f"optimal in {best['optimal_fraction']:.0%} of reachable states")
    V = np.where(live, np.where(model.available, Q, -np.inf).max(axis=0), 0.0)
    return Solution(values=V, q_values=Q, policy=best["policy"], converged=True,
                    iterations=episodes, error_bound=best["q_error"], trace=trace,
                    message=message, extras=extras)
