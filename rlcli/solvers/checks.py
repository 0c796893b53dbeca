"""What a solver needs of a model, checked before it runs: raised as located ``SpecError``s.

``rlcli.api.prepare`` calls these for ``validate`` and ``solve`` alike, so that validating a
spec finds everything solving it would refuse.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import Issue, SpecError
from ..models import FiniteMDP
from .kernels import Bellman, avoiding_states, reaching_terminal, staying, surely_terminating


def ensure_well_posed(
    model: FiniteMDP, probabilities: np.ndarray | None, negative_ok: bool
) -> None:
    """Refuse γ = 1 with an infinite horizon unless the values are finite and certifiable.

    Accepted: a given policy π that reaches a terminal state from everywhere (policy
    evaluation); every policy terminating (Bertsekas & Tsitsiklis 1996, Prop. 2.2); or — for
    solvers with ``negative_ok`` — a negative model: all rewards ≤ 0, every action that can
    repeat forever without termination costs something (< 0), and some policy terminates
    from every state (Bertsekas & Tsitsiklis 1991; Puterman 1994 §7.3).
    """
    if model.horizon is not None or model.discount < 1.0:
        return
    if probabilities is not None:
        P_pi, _ = Bellman(model).stochastic_system(probabilities)
        stuck = np.flatnonzero(~reaching_terminal(P_pi, model.terminal))
        if len(stuck):
            raise SpecError(
                [
                    Issue(
                        ("policy",),
                        "discount 1 with an infinite horizon needs the policy to reach a terminal state, "
                        f"but from state '{model.states[int(stuck[0])]}' ({len(stuck)} such states) it "
                        "never does; use a discount below 1 or a finite horizon",
                    )
                ]
            )
        return
    trapped = avoiding_states(model)
    if not trapped.any():
        return
    R = model.R[model.available]
    negative = bool((R <= 0).all()) and bool((model.R[staying(model, trapped)] < 0).all())
    reachable = surely_terminating(model) if negative else None
    if reachable is not None and not reachable.all():  # the one condition that fails
        x = int(np.flatnonzero(~reachable)[0])
        raise SpecError(
            [
                Issue(
                    ("problem", "discount"),
                    "discount 1 with an infinite horizon needs, when some policy never "
                    "terminates, all rewards ≤ 0, repeating moves that cost something, and a "
                    "policy that reaches a terminal state from every state; the first two hold, "
                    f"but from state '{model.states[x]}' ({int((~reachable).sum())} such states) "
                    "no policy reaches a terminal state with probability 1; use a discount below "
                    "1 or a finite horizon",
                )
            ]
        )
    if negative:
        if negative_ok:
            return
        raise SpecError(
            [
                Issue(
                    ("solver", "algorithm"),
                    "with discount 1, where some policy never terminates, only value_iteration "
                    "certifies its answer (from V = 0, against the exact value of its greedy policy); "
                    "use it, or a discount below 1",
                )
            ]
        )
    x = int(np.flatnonzero(trapped)[0])
    raise SpecError(
        [
            Issue(
                ("problem", "discount"),
                "discount 1 with an infinite horizon is well posed only if every policy reaches a "
                f"terminal state, or all rewards are ≤ 0 and repeating moves cost something; from state "
                f"'{model.states[x]}' ({int(trapped.sum())} such states) a policy can avoid the terminal "
                "states forever; use a discount below 1 or a finite horizon",
            )
        ]
    )


def initial_values(model: FiniteMDP, given: Any) -> np.ndarray:
    """V_0 from a config's ``initial_values``: a number, a list per state, or state -> value."""
    n = model.n_states
    if isinstance(given, dict):
        V = np.zeros(n)
        for name, value in given.items():
            if name not in model.states:
                raise SpecError(
                    [Issue(("solver", "initial_values", name), f"unknown state '{name}'")]
                )
            V[model.states.index(name)] = value
    elif isinstance(given, list):
        if len(given) != n:
            raise SpecError(
                [
                    Issue(
                        ("solver", "initial_values"),
                        f"has {len(given)} values, expected one per state ({n})",
                    )
                ]
            )
        V = np.asarray(given, float)
    else:
        V = np.full(n, float(given))
    V[model.terminal] = 0.0
    return V


# A finite-horizon answer holds V_k, μ_k and the state distribution d_k for every stage, and Q_k
# while that stays small (finite_horizon.MAX_STORED_Q numbers), as arrays and again as the
# result's JSON-ready lists and text: about 100 bytes a number (measured on Frozen Lake).
STAGE_NUMBER_BYTES = 100


def ensure_stages_fit(model: FiniteMDP) -> None:
    """Refuse, before solving, a finite horizon whose per-stage answer cannot fit in memory."""
    from ..problems import ensure_fits
    from .finite_horizon import MAX_STORED_Q

    if model.horizon is None:
        return
    N, n = model.horizon, model.n_states
    q = N * n * model.n_actions
    numbers = 3 * (N + 1) * n + (q if q <= MAX_STORED_Q else 0)
    ensure_fits(STAGE_NUMBER_BYTES * numbers,
                f"a finite-horizon problem with {n} state{'s' * (n != 1)} and horizon N = {N}")


def ensure_episodes_start(model: FiniteMDP, problem: Any = None) -> None:
    """A learner's episodes start from p(x0): refuse a start distribution with no mass on a
    non-terminal state, at ``problem.initial`` (or ``problem.terminal_states``) when the spec
    section ``problem`` says where it came from."""
    if (model.initial[~model.terminal] > 0).any():
        return
    if getattr(problem, "initial", None) is not None:
        path: tuple[str, ...] = ("problem", "initial")
    elif getattr(problem, "terminal_states", None):  # every state terminal, p(x0) uniform
        path = ("problem", "terminal_states")
    else:
        path = ("problem",)
    raise SpecError([Issue(path, "every initial state is terminal: episodes would have no "
                                 "steps to learn from")])
