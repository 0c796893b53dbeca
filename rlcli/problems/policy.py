"""The spec's ``policy:`` (contract §1.5) as a matrix π(u | x) of shape (|X|, |U|)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import Issue, SpecError
from ..loader import did_you_mean
from ..models import FiniteMDP
from ..spec import DeterministicPolicy, ResultPolicy, StochasticPolicy
from . import IssueList

SUM_TOLERANCE = 1e-9


def uniform(model: FiniteMDP) -> np.ndarray:
    """π(u | x) uniform over U(x); all zeros for terminal states."""
    avail = model.available.T.astype(float)
    counts = avail.sum(axis=1, keepdims=True)
    return avail / np.where(counts > 0, counts, 1.0)


def probabilities(policy: Any, model: FiniteMDP, spec_dir: Path | None = None) -> np.ndarray:
    """π(u | x) of a validated policy spec for this model; issues are raised together."""
    if policy.kind == "uniform":
        return uniform(model)
    issues = IssueList(("policy",))
    if isinstance(policy, ResultPolicy):
        table, default = _from_result(policy, model, spec_dir, issues), None
    elif isinstance(policy, DeterministicPolicy):
        table = {s: ({a: 1.0}, ("actions", s)) for s, a in policy.actions.items()}
        default = policy.default
    else:
        assert isinstance(policy, StochasticPolicy)
        table = {s: (row, ("probabilities", s)) for s, row in policy.probabilities.items()}
        default = policy.default
    pi = uniform(model) if default == "uniform" else np.zeros((model.n_states, model.n_actions))
    state_index = {name: i for i, name in enumerate(model.states)}
    action_index = {name: j for j, name in enumerate(model.actions)}
    named = np.zeros(model.n_states, bool)
    for state, (row, path) in table.items():
        x = state_index.get(state)
        if x is None:
            issues.add(
                path,
                f"unknown state '{state}'{did_you_mean(state, model.states)}",
                key=path[-1] == state,
            )
            continue
        named[x] = True
        pi[x] = 0.0
        row_ok = True
        for action, p in row.items():
            u = action_index.get(action)
            if u is None:
                deterministic = isinstance(policy, DeterministicPolicy)
                issues.add(
                    path if deterministic else (*path, action),
                    f"unknown action '{action}'{did_you_mean(action, model.actions)}",
                    key=not deterministic,
                )
                row_ok = False
            elif not model.available[u, x] and not model.terminal[x]:
                issues.add(path, f"action '{action}' is not available in state '{state}'")
                row_ok = False
            else:
                pi[x, u] = p
        total = pi[x].sum()
        if row_ok and not model.terminal[x] and abs(total - 1.0) > SUM_TOLERANCE:
            issues.add(path, f"probabilities sum to {total:.12g}, expected 1")
    pi[model.terminal] = 0.0
    missing = np.flatnonzero(~named & ~model.terminal)
    if default is None and len(missing):
        listed = ", ".join(f"'{model.states[int(x)]}'" for x in missing[:5])
        more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        issues.add(
            (),
            f"no action for states {listed}{more}; name every non-terminal state "
            "or add 'default: uniform'",
        )
    issues.raise_if_any()
    return pi


def _from_result(
    policy: ResultPolicy, model: FiniteMDP, spec_dir: Path | None, issues: IssueList
) -> dict[str, tuple[dict[str, float], tuple[Any, ...]]]:
    path = Path(policy.path)
    if not path.is_absolute() and spec_dir is not None:
        path = spec_dir / path
    not_a_result = f"{str(path)!r} is not a result JSON written by rlcli solve"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        states, actions = data["states"], data["policy"]
        probs = data.get("policy_probabilities")
        # A finite-horizon result has one policy row per stage (N of them, not |X|): say so
        # before the length check below, which it would fail.
        staged = isinstance(actions, list) and bool(actions) and isinstance(actions[0], list)
        if not staged and not (isinstance(states, list) and isinstance(actions, list)
                and len(states) == len(actions) and (probs is None or len(probs) == len(states))):
            raise ValueError(not_a_result)
    except FileNotFoundError:
        raise SpecError([Issue(("policy", "path"), f"no such result file {str(path)!r}")]) from None
    except (OSError, ValueError, KeyError, TypeError):
        raise SpecError([Issue(("policy", "path"), not_a_result)]) from None
    if staged:
        issues.add(
            ("path",),
            "the result holds a time-varying (finite-horizon) policy; "
            "a stationary policy is needed here",
        )
        issues.raise_if_any()
    table: dict[str, tuple[dict[str, float], tuple[Any, ...]]] = {}
    for i, state in enumerate(states):
        if probs is not None and probs[i] is not None:
            row = {a: p for a, p in zip(data["actions"], probs[i], strict=False) if p > 0}
        elif actions[i] is None:
            continue  # terminal in the result
        else:
            row = {actions[i]: 1.0}
        table[state] = (row, ("path",))
    return table
