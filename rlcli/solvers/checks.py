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


