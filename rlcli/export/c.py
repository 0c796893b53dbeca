"""``rlcli export --format c``: one self-contained C99 header — ``static const float`` tables, no
malloc, no libm beyond ``tanhf``, ``cosf``, ``sinf`` and ``fmodf`` — whose function computes
what ``rlcli simulate`` computes for the result, in float32:

    static inline void NAME(const float state[N], float input[M]);  /* an input box */
    static inline int NAME(const float state[N]);  /* discrete actions: the action's index */
    static inline int NAME(int state);             /* a finite MDP: state index -> action */
"""

from __future__ import annotations

import numpy as np

from ..errors import Issue, SpecError
from ..networks import NetworkPolicy
from .plan import Grid, Linear, Plan, Table, beyond_float32, header_lines


def _f(v: float) -> str:
    """A float32 literal that reads back as the same float32 (±INFINITY: math.h's)."""
    if np.isinf(v):
        return "INFINITY" if v > 0 else "-INFINITY"
    if np.isnan(v) or beyond_float32(v):  # NaN is refused before (plan._check_numbers)
        raise SpecError([Issue((), f"a number of the policy ({v:.3g}) is beyond float32's "
                                   "range: the C header cannot hold it")])
    text = f"{np.float32(v).item():.9g}"
    return f"{text}{'' if any(c in text for c in '.e') else '.0'}f"


def _floats(name: str, a: np.ndarray) -> str:
    """A ``static const float`` array of any rank."""
    a = np.asarray(a, float)
    dims = "".join(f"[{d}]" for d in a.shape)

    def nested(x: np.ndarray) -> str:
        if x.ndim == 1:
            return "{" + ", ".join(_f(v) for v in x) + "}"
        return "{" + ",\n ".join(nested(r) for r in x) + "}"

    return f"static const float {name}{dims} = {nested(a)};"


def _ints(name: str, a: np.ndarray) -> str:
    return f"static const int {name}[{len(a)}] = {{{', '.join(str(int(v)) for v in a)}}};"


# floor without libm, for the gain's angle wrapping and the grid's cells: a float of 2^23 or
# more is an integer already (and NaN stays NaN), the rest fit an int.
_HELPERS = """
static inline float {p}floor(float v) {{
    float t;
    if (!(v > -8388608.0f && v < 8388608.0f)) return v;
    t = (float)(int)v;
    return t > v ? t - 1.0f : t;
}}
"""


def render(plan: Plan, name: str, version: str) -> str:
    """The header's text."""
    guard = f"RLCLI_EXPORT_{name.upper()}_H"
    p = plan.policy
    out = ["/*", *(f" * {line}".rstrip() for line in header_lines(plan, name, version, "C99")),
           " */", f"#ifndef {guard}", f"#define {guard}", ""]
    if isinstance(p, Table):
        out += [f"#define {name.upper()}_STATES {len(plan.states)}",
                f"#define {name.upper()}_ACTIONS {len(plan.action_names)}",
                _ints(f"{name}_choice", p.choice)]
        if p.probabilities is not None:
            out += ["/* pi(u | x) of the stochastic policy the greedy choice is taken from */",
                    _floats(f"{name}_probabilities", np.nan_to_num(p.probabilities))]
        out += ["", f"static inline int {name}(int state) {{",
                f"    if (state < 0 || state >= {len(plan.states)}) return -1;",
                f"    return {name}_choice[state];", "}", "", f"#endif /* {guard} */", ""]
        return "\n".join(out)
    n, m = len(plan.states), len(plan.inputs)
    out += [f"#define {name.upper()}_STATES {n}", f"#define {name.upper()}_INPUTS {m}"]
    if plan.actions is not None:
        out.append(f"#define {name.upper()}_ACTIONS {len(plan.actions)}")
    out += ["", "#include <math.h>"]
    if not isinstance(p, NetworkPolicy):
        out.append(_HELPERS.format(p=f"{name}_"))
    if isinstance(p, Linear):
        out += _linear(p, name)
    elif isinstance(p, Grid):
        out += _grid(p, name)
    else:
        out += _network(p, name, n)
    out += _output(plan, name, m)
    out += ["", f"#endif /* {guard} */", ""]
    return "\n".join(out)


def _linear(p: Linear, name: str) -> list[str]:
    m, n = p.K.shape
    lines = [_floats(f"{name}_k", p.K), _floats(f"{name}_x_ref", p.x_ref),
             _floats(f"{name}_u_ref", p.u_ref), "",
             f"static inline void {name}_raw(const float state[{n}], float u[{m}]) {{",
             f"    float d[{n}];", "    int i, j;", f"    for (j = 0; j < {n}; j++) "
             f"d[j] = state[j] - {name}_x_ref[j];"]
    for j in np.flatnonzero(p.period):  # angles wrapped into [-p/2, p/2)
        period = _f(p.period[j])
        lines.append(f"    d[{j}] -= {period} * {name}_floor(d[{j}] / {period} + 0.5f);")
    lines += [f"    for (i = 0; i < {m}; i++) {{", f"        float s = {name}_u_ref[i];",
              f"        for (j = 0; j < {n}; j++) s -= {name}_k[i][j] * d[j];",
              "        u[i] = s;", "    }", "}"]
    return lines


def _grid(p: Grid, name: str) -> list[str]:
    n, k, m = len(p.points), p.q.shape[1], p.values.shape[1]
    lines = [_floats(f"{name}_low", p.low), _floats(f"{name}_high", p.high),
             _floats(f"{name}_spacing", p.spacing), _ints(f"{name}_points", np.array(p.points)),
             _ints(f"{name}_periodic", np.array(p.periodic, int)),
             "/* Q at each grid point (the last state's axis fastest), per action */",
             _floats(f"{name}_q", p.q), _floats(f"{name}_values", p.values), "",
             f"static inline void {name}_raw(const float state[{n}], float u[{m}]) {{",
             f"    int lower[{n}], upper[{n}], i, corner, a, best = 0;",
             f"    float frac[{n}], q[{k}] = {{0}};",
             f"    for (i = 0; i < {n}; i++) {{",
             "        float x = isfinite(state[i]) ? state[i] : 0.0f;  /* as rlcli reads them */",
             f"        float N = (float){name}_points[i], s, fl;",
             f"        if ({name}_periodic[i]) {{",
             f"            s = fmodf((x - {name}_low[i]) / {name}_spacing[i], N);",
             "            if (s < 0.0f) s += N;",
             "            if (!(s >= 0.0f && s <= N)) s = 0.0f;  /* (x − low)/h overflowed */",
             f"            fl = {name}_floor(s);",
             f"            lower[i] = (int)fl % {name}_points[i];",
             f"            upper[i] = (lower[i] + 1) % {name}_points[i];",
             "            frac[i] = s - fl;",
             "        } else {",
             f"            if (x < {name}_low[i]) x = {name}_low[i];",
             f"            if (x > {name}_high[i]) x = {name}_high[i];",
             f"            s = (x - {name}_low[i]) / {name}_spacing[i];",
             f"            fl = {name}_floor(s);",
             "            if (fl > N - 2.0f) fl = N - 2.0f;",
             "            lower[i] = (int)fl;", "            upper[i] = lower[i] + 1;",
             "            frac[i] = s - fl;", "        }", "    }",
             f"    for (corner = 0; corner < {2 ** n}; corner++) {{",
             "        long index = 0, stride = 1;", "        float w = 1.0f;",
             f"        for (i = {n - 1}; i >= 0; i--) {{",
             f"            int up = (corner >> ({n - 1} - i)) & 1;",
             "            index += (up ? upper[i] : lower[i]) * stride;",
             "            w *= up ? frac[i] : 1.0f - frac[i];",
             f"            stride *= {name}_points[i];", "        }",
             f"        for (a = 0; a < {k}; a++) q[a] += w * {name}_q[index][a];", "    }",
             f"    for (a = 1; a < {k}; a++) if (q[a] > q[best]) best = a;",
             f"    for (i = 0; i < {m}; i++) u[i] = {name}_values[best][i];", "}"]
    return lines


def _network(p: NetworkPolicy, name: str, n: int) -> list[str]:
    widths = [w.shape[0] for w, _ in p.layers] + [p.layers[-1][0].shape[1]]
    lines: list[str] = []
    for i, (w, b) in enumerate(p.layers):
        lines += [_floats(f"{name}_w{i}", np.asarray(w).T), _floats(f"{name}_b{i}", b)]
    m_out = widths[-1]
    lines += [_floats(f"{name}_net_low", np.asarray(p.low)),
              _floats(f"{name}_net_high", np.asarray(p.high))]
    if p.actions is not None:
        lines.append(_floats(f"{name}_net_actions", p.actions))
    m = len(p.low)
    lines += ["", f"static inline void {name}_raw(const float state[{n}], float u[{m}]) {{",
              f"    float z0[{widths[0]}];", "    int i, j;"]
    column = 0
    for i, angle in enumerate(p.periodic):  # angles seen as (cos, sin)
        if angle:
            lines += [f"    z0[{column}] = cosf(state[{i}]);",
                      f"    z0[{column + 1}] = sinf(state[{i}]);"]
            column += 2
        else:
            lines.append(f"    z0[{column}] = state[{i}];")
            column += 1
    for k in range(len(p.layers)):
        a, b = widths[k], widths[k + 1]
        lines += [f"    float z{k + 1}[{b}];", f"    for (i = 0; i < {b}; i++) {{",
                  f"        float s = {name}_b{k}[i];",
                  f"        for (j = 0; j < {a}; j++) s += {name}_w{k}[i][j] * z{k}[j];"]
        if k < len(p.layers) - 1:
            lines.append("        s = tanhf(s);" if p.activation == "tanh" else
                         "        if (s < 0.0f) s = 0.0f;")
        lines += [f"        z{k + 1}[i] = s;", "    }"]
    z = f"z{len(p.layers)}"
    if p.head in ("logits", "q"):
        lines += ["    {", "        int best = 0;",
                  f"        for (i = 1; i < {m_out}; i++) if ({z}[i] > {z}[best]) best = i;",
                  f"        for (i = 0; i < {m}; i++) u[i] = {name}_net_actions[best][i];",
                  "    }"]
    elif p.head == "tanh":
        lines.append(f"    for (i = 0; i < {m}; i++) u[i] = ({name}_net_high[i] + "
                     f"{name}_net_low[i]) / 2.0f + ({name}_net_high[i] - {name}_net_low[i]) "
                     f"/ 2.0f * tanhf({z}[i]);")
    else:
        lines += [f"    for (i = 0; i < {m}; i++) {{", f"        u[i] = {z}[i];",
                  f"        if (u[i] < {name}_net_low[i]) u[i] = {name}_net_low[i];",
                  f"        if (u[i] > {name}_net_high[i]) u[i] = {name}_net_high[i];", "    }"]
    lines.append("}")
    return lines


def _output(plan: Plan, name: str, m: int) -> list[str]:
    """The system's own step: clip into the input box, or choose the nearest action."""
    n = len(plan.states)
    if plan.actions is not None:
        k = len(plan.actions)
        return [_floats(f"{name}_actions", plan.actions), "",
                f"static inline int {name}(const float state[{n}]) {{",
                f"    float u[{m}];", "    int a, i, best = 0;", "    double best_gap = 0.0;",
                f"    {name}_raw(state, u);",
                f"    for (a = 0; a < {k}; a++) {{", "        double gap = 0.0;",
                f"        for (i = 0; i < {m}; i++) {{",
                f"            double e = (double)u[i] - {name}_actions[a][i];",
                "            gap += e * e;",
                "        }", "        if (a == 0 || gap < best_gap) { best = a; best_gap = gap; }",
                "    }", "    return best;", "}"]
    lines = ["", f"static inline void {name}(const float state[{n}], float input[{m}]) {{",
             f"    {name}_raw(state, input);"]
    if plan.low is not None and plan.high is not None:
        for i in range(m):
            if np.isfinite(plan.low[i]):
                lines.append(f"    if (input[{i}] < {_f(plan.low[i])}) input[{i}] = "
                             f"{_f(plan.low[i])};")
            if np.isfinite(plan.high[i]):
                lines.append(f"    if (input[{i}] > {_f(plan.high[i])}) input[{i}] = "
                             f"{_f(plan.high[i])};")
    lines.append("}")
    return lines
