"""An lqr ``Result`` for people: the gain(s) and P as matrices, closed-loop eigenvalues, the
expected cost (and, for a policy evaluation, the optimum beside it), the gains K_k over the stages
and their convergence to the stationary K, and the forward pass (states and inputs over time) as
terminal charts (``line_chart``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.columns import Columns
from rich.console import Console, Group, RenderableType
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from ..result import Result
from .chart import line_chart

MAX_MATRIX = 8  # rows/columns of a matrix shown in full; larger ones show their corner
MAX_SERIES = 6  # curves per chart (the palette has seven colours)
CRITERIA = {
    "total": "total expected cost",
    "discounted_total": "discounted total expected cost",
    "average_per_stage": "average expected cost per stage",
}


def fmt(v: float) -> str:
    return f"{v:.6g}" if abs(v) < 1e6 else f"{v:.4e}"


def _count(k: int, what: str) -> str:
    return f"{k} {what}" + ("" if k == 1 else "s")


def render(result: Result, console: Console) -> None:
    console.print(header(result))
    for part in body(result, min(console.width, 100)):
        console.print(part)


def header(result: Result) -> Panel:
    s, m = result.solution, result.lq
    horizon = "infinite" if m.horizon is None else f"N = {m.horizon}"
    info = Text()
    info.append(
        f"lqr: {_count(m.n_states, 'state')}, {_count(m.n_inputs, 'input')}, "
        f"γ = {m.discount:g}, horizon {horizon}"
    )
    if m.time_varying:
        info.append(", time-varying")
    if np.any(m.W):
        info.append(", stochastic (W ≠ 0)")
    info.append(f"\n{result.spec.solver.algorithm}: ", style="bold")
    info.append(s.message, style="green" if s.converged else "yellow")
    info.append(f"  ({result.wall_time_s:.3g} s)", style="dim")
    return Panel(info, title=result.spec.name or "lqr", title_align="left", expand=False)


def matrix_table(M: np.ndarray, title: str, row: str = "", col: str = "") -> Group:
    """A titled matrix (its top-left MAX_MATRIX × MAX_MATRIX corner when larger)."""
    M = np.atleast_2d(np.asarray(M, float))
    r, c = M.shape
    shown_r, shown_c = min(r, MAX_MATRIX), min(c, MAX_MATRIX)
    corner = "" if (r, c) == (shown_r, shown_c) else f" (top-left {shown_r}×{shown_c} of {r}×{c})"
    table = Table(show_edge=False)
    table.add_column("")
    for j in range(shown_c):
        table.add_column(f"{col}{j}", justify="right")
    for i in range(shown_r):
        table.add_row(f"{row}{i}", *[fmt(v) for v in M[i, :shown_c]])
    return Group(Text(title + corner, style="italic"), table)


def eigenvalue_text(pairs: list[list[float]], what: str) -> Text:
    shown = pairs[:MAX_MATRIX]
    items = [f"{re:.6g}" if im == 0 else f"{re:.6g}{im:+.6g}j" for re, im in shown]
    more = f" … ({len(pairs) - len(shown)} more)" if len(pairs) > len(shown) else ""
    rho = max((abs(complex(re, im)) for re, im in pairs), default=0.0)
    return Text(f"{what}: " + ", ".join(items) + more + f"   (spectral radius {rho:.6g})")


def cost_table(x: dict[str, Any]) -> Table:
    table = Table(
        title=CRITERIA[x["cost_criterion"]] + " from x0", title_justify="left", show_edge=False
    )
    for name in ("expected cost", "½x0ᵀP0x0", "disturbance term"):
        table.add_column(name, justify="right")
    row = [
        fmt(x["expected_cost"]),
        fmt(x["cost_terms"]["state"]),
        fmt(x["cost_terms"]["disturbance"]),
    ]
    if "optimal_expected_cost" in x:
        table.add_column("optimal", justify="right")
        table.add_column("gap", justify="right")
        row += [fmt(x["optimal_expected_cost"]), fmt(x["cost_gap"])]
    table.add_row(*row)
    return table


def body(result: Result, width: int = 100) -> list[RenderableType]:
    x = result.solution.extras
    finite = "gains" in x
    K = np.asarray(x["gains"] if finite else x["gain"], float)
    value_key = "value_matrix" if "value_matrix" in x else "riccati"
    P = np.asarray(x[value_key], float)
    which = "policy's" if value_key == "value_matrix" else "optimal"
    parts: list[RenderableType] = []
    matrices: list[RenderableType] = []
    if K.ndim == 3:
        matrices.append(matrix_table(K[0], f"{which} gain K_0 (u = −K_0x)", "u", "x"))
        matrices.append(matrix_table(P[0], "P_0 (value ½xᵀP_0x at stage 0)", "x", "x"))
    else:
        matrices.append(matrix_table(K, f"{which} gain K (u = −Kx)", "u", "x"))
        P0 = P[0] if P.ndim == 3 else P
        matrices.append(
            matrix_table(
                P0, "P (value ½xᵀPx)" if P.ndim == 2 else "P_0 (value ½xᵀP_0x at stage 0)", "x", "x"
            )
        )
    if x.get("stationary_gain") is not None:
        matrices.append(matrix_table(x["stationary_gain"], "stationary gain K (N → ∞)", "u", "x"))
    parts.append(Columns(matrices, padding=(0, 4)))
    stage0 = " at stage 0 (A_0 − B_0K_0)" if finite else " (A − BK)"
    parts.append(eigenvalue_text(x["closed_loop_eigenvalues"], "closed-loop eigenvalues" + stage0))
    parts.append(cost_table(x))
    if finite:
        parts.append(gain_chart(K, width))
        if "gain_convergence" in x:
            parts.append(
                Panel(
                    line_chart(
                        {"‖K_k − K‖/‖K‖": x["gain_convergence"]},
                        log_y=True,
                        width=width - 4,
                        height=8,
                        x_label="stage k",
                        x_values=np.arange(len(K)),
                    ),
                    title="convergence of K_k to the stationary gain",
                    title_align="left",
                    expand=False,
                )
            )
    parts.append(trajectory_chart(x["trajectory"], width, mean=bool(np.any(result.lq.W))))
    return parts


def _entries(shape: tuple[int, int]) -> list[tuple[int, int]]:
    return [(i, j) for i in range(shape[0]) for j in range(shape[1])][:MAX_SERIES]


def gain_chart(K: np.ndarray, width: int) -> Panel:
    """K_k over the stages k = 0..N−1, one curve per entry (the first MAX_SERIES)."""
    entries = _entries(K.shape[1:])
    series = {f"K[{i},{j}]": K[:, i, j] for i, j in entries}
    more = K.shape[1] * K.shape[2] - len(entries)
    title = "gains K_k by stage" + (f" (first {len(entries)} entries; {more} more)" if more else "")
    return Panel(
        line_chart(
            series, width=width - 4, height=10, x_label="stage k", x_values=np.arange(len(K))
        ),
        title=title,
        title_align="left",
        expand=False,
    )


def trajectory_chart(trajectory: dict[str, Any], width: int, mean: bool = False) -> Panel:
    """The forward pass: states x_k and inputs u_k over time (the mean path when W ≠ 0)."""
    X = np.asarray(trajectory["states"], float)
    U = np.asarray(trajectory["inputs"], float)
    xs = {f"x[{i}]": X[:, i] for i in range(min(X.shape[1], MAX_SERIES))}
    us = {f"u[{j}]": U[:, j] for j in range(min(U.shape[1], MAX_SERIES))}
    return Panel(
        Group(
            line_chart(
                xs,
                width=width - 4,
                height=10,
                x_label="k",
                y_label="states x_k",
                x_values=np.arange(len(X)),
            ),
            line_chart(
                us,
                width=width - 4,
                height=6,
                x_label="k",
                y_label="inputs u_k",
                x_values=np.arange(len(U)),
            ),
        ),
        title=f"forward pass from x0 ({len(U)} stages{'; the mean path, w = 0' if mean else ''})",
        title_align="left",
        expand=False,
    )
