"""A finite MDP written out in a spec (contract §1.1), in any of its four input forms.

The forms are reduced to one: a list of (x, u, x', probability) entries plus expected rewards
r(x, u) — three-argument rewards r(x, u, x') and outcome lists p(x', r | x, u) are averaged
over x' by (3.18) of the reference chapter.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..loader import did_you_mean
from ..models import CSR, FiniteMDP, Outcomes
from ..spec import TabularProblem, dynamics_forms
from . import IssueList, ensure_fits

SUM_TOLERANCE = 1e-9


def names(given: list[str] | int) -> tuple[str, ...]:
    return tuple(str(i) for i in range(given)) if isinstance(given, int) else tuple(given)


class Names:
    """Name -> index lookup that records an issue (with a suggestion) for unknown names."""

    def __init__(self, what: str, items: Sequence[str], issues: IssueList, path: tuple[Any, ...]):
        self.what, self.items, self.issues = what, items, issues
        self.index: dict[str, int] = {}
        for i, name in enumerate(items):
            if self.index.setdefault(name, i) != i:
                issues.add((*path, i), f"duplicate {what} name '{name}'")

    def get(self, name: str, path: tuple[Any, ...]) -> int | None:
        i = self.index.get(name)
        if i is None:
            # A name used as a mapping key is located at the key, not at its value.
            self.issues.add(
                path,
                f"unknown {self.what} '{name}'{did_you_mean(name, self.items)}",
                key=path[-1] == name,
            )
        return i


def build(spec: TabularProblem, seed: int = 0) -> FiniteMDP:
    issues = IssueList()
    # ``states: N`` names N states: check the size before making the names (~130 bytes each
    # with their index), or a huge N hangs here.
    n, m = (len(x) if isinstance(x, list) else x for x in (spec.states, spec.actions))
    ensure_fits(8 * 6 * n * m + 130 * (n + m), f"a tabular MDP with {n} states and {m} actions")
    S = names(spec.states)
    A = names(spec.actions)
    X = Names("state", S, issues, ("states",))
    U = Names("action", A, issues, ("actions",))
    issues.raise_if_any()  # everything below is about names; duplicates would only confuse it

    terminal = np.zeros(n, bool)
    for i, name in enumerate(spec.terminal_states):
        x = X.get(name, ("terminal_states", i))
        if x is not None:
            terminal[x] = True

    available = np.ones((m, n), bool)
    if spec.available_actions is not None:
        available[:] = False
        for name, acts in spec.available_actions.items():
            x = X.get(name, ("available_actions", name))
            for j, act in enumerate(acts):
                u = U.get(act, ("available_actions", name, j))
                if x is not None and u is not None:
                    available[u, x] = True
        for x in np.flatnonzero(~terminal & ~available.any(axis=0)):
            issues.add(
                ("available_actions",),
                f"state '{S[x]}' has no available action (make it terminal or give it an action)",
            )
    available[:, terminal] = False
    if not dynamics_forms(spec) and not terminal.all():  # only an all-terminal MDP needs none
        issues.add(
            (),
            "give the dynamics in exactly one of 'transitions', 'transition_matrices' "
            "or 'outcomes' (found none)",
        )
        issues.raise_if_any()

    P: dict[tuple[int, int], dict[int, float]] = defaultdict(lambda: defaultdict(float))
    R = np.zeros((m, n))
    where: dict[tuple[int, int], tuple[Any, ...]] = {}  # spec path of each (x, u) row
    next_rewards: list[tuple[int, int, int, float]] = []
    reported = _read_dynamics(spec, X, U, P, R, where, issues)
    _read_rewards(spec, X, U, R, next_rewards)
    for x, u, y, r in next_rewards:
        R[u, x] += P.get((x, u), {}).get(y, 0.0) * r

    rows, cols, vals = [], [], []
    for x in range(n):
        if terminal[x]:
            continue
        for u in np.flatnonzero(available[:, x]):
            row = P.get((x, int(u)))
            path = where.get((x, int(u)), _row_path(spec, S[x], A[u]))
            if int(u) in reported:
                continue  # this action's rows were already reported as malformed
            if not row:
                issues.add(
                    path[:-1] if spec.transitions is not None else path,
                    f"no transition probabilities for action '{A[u]}' in state '{S[x]}'",
                )
                continue
            total = sum(row.values())
            if abs(total - 1.0) > SUM_TOLERANCE:
                issues.add(path, f"probabilities sum to {total:.12g}, expected 1")
            for y, p in row.items():
                rows.append(int(u) * n + x)
                cols.append(y)
                vals.append(p)
    R[~available] = 0.0

    initial = _initial(spec, X, terminal, issues)
    terminal_reward = np.zeros(n)
    for name, value in spec.terminal_rewards.items():
        x = X.get(name, ("terminal_rewards", name))
        if x is not None:
            terminal_reward[x] = value
    issues.raise_if_any()
    outcomes = _outcome_table(spec, X, U, P, R, available, next_rewards, m * n)
    return FiniteMDP(
        outcomes=outcomes,
        states=S,
        actions=A,
        P=CSR.from_coo(
            np.array(rows, np.int64), np.array(cols, np.int64), np.array(vals), (m * n, n)
        ),
        R=R,
        available=available,
        terminal=terminal,
        initial=initial,
        terminal_reward=terminal_reward,
        discount=spec.discount,
        horizon=None if spec.horizon == "infinite" else spec.horizon,
        kind="tabular",
    )


def _outcome_table(
    spec: TabularProblem,
    X: Names,
    U: Names,
    P: Any,
    R: np.ndarray,
    available: np.ndarray,
    next_rewards: list[tuple[int, int, int, float]],
    n_rows: int,
) -> Outcomes | None:
    """Outcome lists for simulation when rewards depend on the outcome (``outcomes`` or
    r(x, u, x')); each outcome's reward is its own part plus the (x, u) part, so that the
    outcome rewards average to r(x, u)."""
    n = len(X.items)
    raw: list[tuple[int, int, int, float, float]] = []  # x, u, x', p, outcome-specific reward
    if spec.outcomes is not None:
        for o in spec.outcomes:
            raw.append(
                (X.index[o.state], U.index[o.action], X.index[o.next], o.probability, o.reward)
            )
    elif next_rewards:
        specific: dict[tuple[int, int, int], float] = defaultdict(float)
        for x, u, y, r in next_rewards:
            specific[x, u, y] += r
        for (x, u), row in P.items():
            raw.extend((x, u, y, p, specific.get((x, u, y), 0.0)) for y, p in row.items())
    raw = [o for o in raw if available[o[1], o[0]] and o[3] > 0]
    if not any(o[4] for o in raw):
        return None
    x, u, y, p, r = (np.array(c) for c in zip(*raw, strict=True))
    expected = np.zeros(R.shape)
    np.add.at(expected, (u, x), p * r)
    reward = r + (R - expected)[u, x]
    return Outcomes.from_lists(u * n + x, y, p, reward, n_rows)


def _row_path(spec: TabularProblem, state: str, action: str) -> tuple[Any, ...]:
    if spec.transitions is not None:
        return ("transitions", state, action)
    if spec.transition_matrices is not None:
        return ("transition_matrices", action)
    return ("outcomes",)


def _read_dynamics(
    spec: TabularProblem,
    X: Names,
    U: Names,
    P: Any,
    R: np.ndarray,
    where: dict[Any, Any],
    issues: IssueList,
) -> set[int]:
    """Collect the dynamics into P, R and ``where``; returns actions already reported as malformed."""
    reported: set[int] = set()

    def add(x: int | None, u: int | None, y: int | None, p: float, path: tuple[Any, ...]) -> None:
        if p < 0:
            issues.add(path, f"probability {p} is negative")
        if x is not None and u is not None and y is not None:
            P[x, u][y] += p
            where.setdefault((x, u), path[:3] if spec.transitions is not None else path)

    if spec.transitions is not None:
        for sname, by_action in spec.transitions.items():
            x = X.get(sname, ("transitions", sname))
            for aname, row in by_action.items():
                u = U.get(aname, ("transitions", sname, aname))
                for yname, p in row.items():
                    y = X.get(yname, ("transitions", sname, aname, yname))
                    add(x, u, y, p, ("transitions", sname, aname, yname))
    elif spec.transition_matrices is not None:
        n = len(X.items)
        for aname, matrix in spec.transition_matrices.items():
            u = U.get(aname, ("transition_matrices", aname))
            if len(matrix) != n or any(len(r) != n for r in matrix):
                shape = f"{len(matrix)}×{len(matrix[0]) if matrix else 0}"
                issues.add(
                    ("transition_matrices", aname),
                    f"matrix is {shape}, expected {n}×{n} (one row and column per state)",
                )
                if u is not None:
                    reported.add(u)
                continue
            for x, row in enumerate(matrix):
                for y, p in enumerate(row):
                    if p != 0.0:
                        add(x, u, y, p, ("transition_matrices", aname, x))
                if u is not None:
                    where[x, u] = ("transition_matrices", aname, x)
    else:
        counted: dict[tuple[int, int], float] = defaultdict(float)
        for i, o in enumerate(spec.outcomes or []):
            x = X.get(o.state, ("outcomes", i, "state"))
            u = U.get(o.action, ("outcomes", i, "action"))
            y = X.get(o.next, ("outcomes", i, "next"))
            add(x, u, y, o.probability, ("outcomes", i))
            if x is not None and u is not None:
                counted[x, u] += o.probability * o.reward
        for (x, u), r in counted.items():
            R[u, x] += r
    return reported


def _read_rewards(
    spec: TabularProblem,
    X: Names,
    U: Names,
    R: np.ndarray,
    next_rewards: list[tuple[int, int, int, float]],
) -> None:
    for sname, by_action in spec.rewards.items():
        x = X.get(sname, ("rewards", sname))
        for aname, value in by_action.items():
            u = U.get(aname, ("rewards", sname, aname))
            if isinstance(value, dict):  # r(x, u, x'): averaged over x' by (3.18)
                for yname, r in value.items():
                    y = X.get(yname, ("rewards", sname, aname, yname))
                    if x is not None and u is not None and y is not None:
                        next_rewards.append((x, u, y, r))
            elif x is not None and u is not None:
                R[u, x] += value


def _initial(spec: TabularProblem, X: Names, terminal: np.ndarray, issues: IssueList) -> np.ndarray:
    n = len(X.items)
    if spec.initial is None:
        if terminal.all():
            return np.full(n, 1.0 / n)
        return (~terminal) / (~terminal).sum()
    initial = np.zeros(n)
    for name, p in spec.initial.items():
        x = X.get(name, ("initial", name))
        if p < 0:
            issues.add(("initial", name), f"probability {p} is negative")
        if x is not None:
            initial[x] += p
    total = initial.sum()
    if abs(total - 1.0) > SUM_TOLERANCE:
        issues.add(("initial",), f"probabilities sum to {total:.12g}, expected 1")
    return initial
