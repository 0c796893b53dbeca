"""A policy-gradient ``Result`` for people (``rlcli.solvers.gradient``): what was learned,
measured exactly against the optimum; the learning curve with the exact objective J(θ) beside
the sampled returns and the optimum J* as a line; and the cosine between each gradient estimate
and the exact gradient."""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.columns import Columns
from rich.console import Console, Group, RenderableType
from rich.panel import Panel
from rich.table import Table

from ..result import Result
from .chart import line_chart


def is_gradient(result: Result) -> bool:
    """Whether the result is a policy-gradient learner's."""
    from ..solvers.registry import entry_of

    return result.spec.solver is not None and entry_of(result.spec.solver).learner == "gradient"


def render(result: Result, console: Console) -> None:
    width = min(console.width, 100)
    if result.model.family == "lq":
        from .lqr import eigenvalue_text, header, matrix_table

        x = result.solution.extras
        console.print(header(result))
        console.print(Columns([matrix_table(np.asarray(x["gain"]), "learned gain K (u = −Kx)",
                                            "u", "x"),
                               matrix_table(np.asarray(x["optimal_gain"]),
                                            "Riccati gain K*", "u", "x")], padding=(0, 4)))
        console.print(eigenvalue_text(x["closed_loop_eigenvalues"],
                                      "closed-loop eigenvalues of the learned gain (A − BK)"))
    else:
        from .result import body, header

        console.print(header(result))
        console.print(body(result, console.width))
    console.print(summary(result))
    console.print(learning_chart(result, width))
    chart = cosine_chart(result, width)
    if chart is not None:
        console.print(chart)


def summary(result: Result) -> Table:
    """Seed 0's measures beside their spread over the seeds."""
    from .result import seeds_table

    if result.model.family == "lq":
        rows = [("optimal cost (Riccati)", "optimal_cost", None),
                ("cost of u = −Kx", "policy_cost", "policy_cost"),
                ("optimal / learned cost", "optimality_ratio", "optimality_ratio"),
                ("‖K − K*‖/‖K*‖", "gain_error", "gain_error")]
    else:
        rows = [("V*(p(x0))", "optimal_value", None),
                ("π_θ's value", "policy_value", "policy_value"),
                ("V^π_θ / V*", "optimality_ratio", "optimality_ratio"),
                ("greedy policy's value", "greedy_value", "greedy_value"),
                ("share of states where greedy is optimal", "optimal_fraction",
                 "optimal_fraction")]
    return seeds_table(result.solution.extras, rows, "{:.6g}")


def learning_chart(result: Result, width: int) -> RenderableType:
    x = result.solution.extras
    curve = x["learning_curve"]
    if len(curve) < 2:
        return Group()
    episodes = np.array([row["episodes"] for row in curve], float)
    series: dict[str, Any] = {
        "exact J(θ)": [np.nan if r["objective"] is None else r["objective"] for r in curve],
        "sampled return": [r["return"] for r in curve],
    }
    optimum = x["optimal_objective"] if result.model.family == "lq" else x["optimal_value"]
    if optimum is not None:
        series["J*"] = np.full(len(curve), optimum)
    count = x["seeds"]["count"]
    title = "learning curve" + (f" (mean of {count} seeds)" if count > 1 else "")
    return Panel(line_chart(series, width=width - 4, height=10, x_label="episodes",
                            x_values=episodes), title=title, title_align="left", expand=False)


def cosine_chart(result: Result, width: int) -> RenderableType | None:
    trace = result.solution.trace or result.solution.extras.get("trace", [])
    cos = [np.nan if r["gradient_cosine"] is None else r["gradient_cosine"] for r in trace]
    if len(trace) < 2 or np.isnan(cos).all():
        return None
    return Panel(line_chart({"cos(ĝ, ∇J) (seed 0)": cos}, width=width - 4, height=6,
                            x_label="update", x_values=[r["iteration"] for r in trace]),
                 title="gradient estimate against the exact gradient", title_align="left",
                 expand=False)
