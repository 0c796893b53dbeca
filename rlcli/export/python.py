"""``rlcli export --format python``: one module that needs numpy only, whose function computes
what ``rlcli simulate`` computes for the result, with the same numpy operations in the same
order (float64, so its answers are rlcli's to the last bit)."""

from __future__ import annotations

import numpy as np

from ..networks import NetworkPolicy
from .plan import Grid, Linear, Plan, Table, header_lines, safe


def _array(a: np.ndarray, dtype: str = "float") -> str:
    """An array literal: floats as Python writes them (round-trip exact), ±inf as such."""
    values = np.asarray(a).tolist()
    text = repr(values).replace("inf", "np.inf").replace("nan", "np.nan")
    return f"np.array({text}, {dtype})"


_BODY = {
    "table": '''
def {name}(state):
    """The action index for a state index (or an array of them); -1 in a terminal state and
    for an index that is not a state's."""
    i = np.asarray(state, np.int64)
    inside = (i >= 0) & (i < len(CHOICE))
    return np.where(inside, CHOICE[np.where(inside, i, 0)], -1)
''',
    "linear": '''
def _raw(x):
    d = x - X_REF
    for i in np.flatnonzero(PERIOD):  # angles: x − x_ref wrapped into [−p/2, p/2)
        d[..., i] = d[..., i] - PERIOD[i] * np.floor(d[..., i] / PERIOD[i] + 0.5)
    return U_REF - d @ K.T
''',
    "grid": '''
def _raw(x):
    """Q(x, ·) interpolated over the 2^n corners of x's cell, the first argmax's input."""
    x = np.where(np.isfinite(x), x, 0.0)
    b, n = x.shape
    bits = (np.arange(2**n)[:, None] >> np.arange(n)[None, ::-1]) & 1
    index = np.zeros((b, 2**n), np.int64)
    weight = np.ones((b, 2**n))
    stride = 1
    for i in range(n - 1, -1, -1):
        N, lo, h = POINTS[i], LOW[i], SPACING[i]
        if PERIODIC[i]:
            s = np.mod((x[:, i] - lo) / h, N)
            floor = np.floor(s)
            j = floor.astype(np.int64) % N
            j1, f = (j + 1) % N, s - floor
        else:
            s = (np.clip(x[:, i], lo, HIGH[i]) - lo) / h
            j = np.minimum(np.floor(s), N - 2).astype(np.int64)
            j1, f = j + 1, s - j
        up = bits[:, i].astype(bool)[None, :]
        index += np.where(up, j1[:, None], j[:, None]) * stride
        weight *= np.where(up, f[:, None], 1.0 - f[:, None])
        stride *= POINTS[i]
    q = np.einsum("bk,bkc->bc", weight, Q[index])
    return VALUES[q.argmax(axis=1)]
''',
    "network": '''
def _raw(x):
    if PERIODIC.any():  # angles seen as (cos, sin)
        columns = []
        for i, angle in enumerate(PERIODIC):
            columns += [np.cos(x[:, i]), np.sin(x[:, i])] if angle else [x[:, i]]
        x = np.stack(columns, axis=1)
    z = x
    for k, (w, b) in enumerate(LAYERS):
        z = z @ w + b
        if k < len(LAYERS) - 1:
            z = {activation}
    {head}
''',
}

_HEADS = {
    "logits": "return NET_ACTIONS[np.argmax(z, axis=1)]",
    "q": "return NET_ACTIONS[np.argmax(z, axis=1)]",
    "mean": "return np.clip(z, NET_LOW, NET_HIGH)",
    "tanh": "return (NET_HIGH + NET_LOW) / 2 + (NET_HIGH - NET_LOW) / 2 * np.tanh(z)",
}

# The system's input: {raw} is _raw's, or clipped into the box.
_INPUT = '''

def {name}(state):
    """The input ({inputs}) for a state ({states}); or inputs (b, m) for states (b, n)."""
    x = np.asarray(state, float)
    u = {raw}
    return u[0] if x.ndim == 1 else u
'''
_RAW = "_raw(np.atleast_2d(x).copy())"
_OUTPUT = {
    "box": _INPUT.replace("{raw}", f"np.clip({_RAW}, INPUT_LOW, INPUT_HIGH)"),
    "free": _INPUT.replace("{raw}", _RAW),
    "actions": '''

def {name}(state):
    """The index of the action ({actions}) for a state ({states}); or indices (b,) for
    states (b, n). ACTIONS[i] is the i-th action's input ({inputs})."""
    x = np.asarray(state, float)
    u = _raw(np.atleast_2d(x).copy())
    i = ((u[:, None, :] - ACTIONS[None, :, :]) ** 2).sum(axis=-1).argmin(axis=1)
    return i[0] if x.ndim == 1 else i
''',
}


def render(plan: Plan, name: str, version: str) -> str:
    """The module's text."""
    lines = ['"""' + "\n".join(header_lines(plan, name, version, "numpy")) + '\n"""', "",
             "import numpy as np", "",
             f"STATES = {plan.states!r}", f"INPUTS = {plan.inputs!r}",
             f"ACTION_NAMES = {plan.action_names!r}"]
    p = plan.policy
    if isinstance(p, Table):
        lines.append(f"CHOICE = {_array(p.choice, 'np.int64')}")
        if p.probabilities is not None:
            lines.append("# π(u | x) of the stochastic policy the greedy CHOICE is taken from")
            lines.append(f"PROBABILITIES = {_array(p.probabilities)}")
        return "\n".join(lines) + "\n" + _BODY["table"].format(name=name)
    if isinstance(p, Linear):
        lines += [f"K = {_array(p.K)}", f"X_REF = {_array(p.x_ref)}",
                  f"U_REF = {_array(p.u_ref)}", f"PERIOD = {_array(p.period)}"]
        body = _BODY["linear"]
    elif isinstance(p, Grid):
        lines += [f"LOW = {_array(p.low)}", f"HIGH = {_array(p.high)}",
                  f"POINTS = {list(p.points)!r}", f"PERIODIC = {list(p.periodic)!r}",
                  f"SPACING = {_array(p.spacing)}", f"Q = {_array(p.q)}",
                  f"VALUES = {_array(p.values)}"]
        body = _BODY["grid"]
    else:
        lines += _network(p)
        activation = "np.tanh(z)" if p.activation == "tanh" else "np.maximum(z, 0.0)"
        body = _BODY["network"].format(activation=activation, head=_HEADS[p.head])
    if plan.actions is not None:
        lines.append(f"ACTIONS = {_array(plan.actions)}")
        output = "actions"
    elif plan.low is not None and plan.high is not None:
        lines += [f"INPUT_LOW = {_array(plan.low)}", f"INPUT_HIGH = {_array(plan.high)}"]
        output = "box"
    else:
        output = "free"
    return "\n".join(lines) + "\n" + body + _OUTPUT[output].format(
        name=name, states=", ".join(map(safe, plan.states)),
        inputs=", ".join(map(safe, plan.inputs)), actions=", ".join(map(safe, plan.action_names)))


def _network(p: NetworkPolicy) -> list[str]:
    layers = ", ".join(f"({_array(w)}, {_array(b)})" for w, b in p.layers)
    lines = [f"PERIODIC = np.array({list(p.periodic)!r}, bool)", f"LAYERS = [{layers}]",
             f"NET_LOW = {_array(p.low)}", f"NET_HIGH = {_array(p.high)}"]
    if p.actions is not None:
        lines.append(f"NET_ACTIONS = {_array(p.actions)}")
    return lines
