"""A deep learner's result. On a system (continuous, or a Gymnasium simulator): the run, the
trained policy's episodes beside the references', the learning curve with the references as
lines, the losses, and for a two-state system (the pendulum, the mountain car) the policy's
phase portrait. On a finite MDP: its values and greedy policy as any finite result, scored
exactly, with the curve and the losses."""

from __future__ import annotations

from typing import Any

import numpy as np
from rich.console import Console, Group, RenderableType
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from ..continuous import ContinuousModel
from ..networks import network_from_json
from ..result import Result
from .chart import line_chart
from .system import evaluation_table

PORTRAIT_COLUMNS, PORTRAIT_ROWS = 48, 15
SHADES = "▁▂▃▄▅▆▇█"


def is_deep(result: Result) -> bool:
    return "network" in result.solution.extras


def render(result: Result, console: Console) -> None:
    if result.model.family == "finite":
        render_finite(result, console)
        return
    s, m, x = result.solution, result.model, result.solution.extras
    width = min(console.width, 100)
    info = Text()
    info.append(f"{result.spec.problem.kind}: {m.size}, γ = {m.discount:g}\n")
    info.append(f"{result.spec.solver.algorithm}: ", style="bold")
    info.append(s.message, style="green")
    timing = x["timing"]
    info.append(f"\ncompiled in {timing['compile_s']:.2f} s, trained in {timing['train_s']:.2f} s"
                f" ({timing['steps_per_second'] or 0:,.0f} steps/s); {result.wall_time_s:.3g} s "
                "in all", style="dim")
    console.print(Panel(info, title=result.spec.name or result.spec.problem.kind,
                        title_align="left", expand=False))
    console.print(evaluation_table(x["evaluation"], "the trained policy on the system"))
    console.print(references_table(x))
    if x["seeds"]["count"] > 1:
        console.print(seeds_table(x["seeds"]))
    console.print(learning_chart(x, width))
    console.print(losses_chart(x, width))
    portrait = phase_portrait(result)
    if portrait is not None:
        console.print(portrait)


def render_finite(result: Result, console: Console) -> None:
    """On a finite MDP: the values and greedy policy of the network, scored exactly."""
    from .result import body, header, seeds_table

    x = result.solution.extras
    console.print(header(result))
    console.print(body(result, console.width))
    console.print(seeds_table(x, [("V*(p(x0))", "optimal_value", None),
                                  ("the network's greedy policy", "policy_value",
                                   "policy_value"),
                                  ("its value / V*", "optimality_ratio", "optimality_ratio"),
                                  ("share of states where it is optimal", "optimal_fraction",
                                   "optimal_fraction")], "{:.6g}"))
    width = min(console.width, 100)
    console.print(learning_chart(x, width))
    console.print(losses_chart(x, width))


def references_table(x: dict[str, Any]) -> Table:
    """The trained policy and each reference on the same episodes."""
    table = Table(title="on the same episodes", title_justify="left")
    for column in ("policy", "discounted return", "undiscounted return", "did the task"):
        table.add_column(column, justify="left" if column == "policy" else "right")
    rows = [("trained network", x["evaluation"]),
            *((f"{name} (reference)", summary) for name, summary in x["references"].items())]
    for name, summary in rows:
        ok = summary["success_fraction"]
        table.add_row(name, _num(summary["mean_return"]),
                      _num(summary["mean_undiscounted_return"]),
                      "—" if ok is None else f"{ok:.0%}")
    return table


def seeds_table(seeds: dict[str, Any]) -> Table:
    table = Table(title=f"over {seeds['count']} seeds", title_justify="left")
    for column in ("", "mean", "std", "min", "max"):
        table.add_column(column, justify="left" if not column else "right")
    for label, key in (("discounted return", "evaluation_return"),
                       ("undiscounted return", "undiscounted_return"),
                       ("did the task", "success_fraction")):
        stats = seeds[key]
        table.add_row(label, *(_num(stats[k]) for k in ("mean", "std", "min", "max")))
    return table


def learning_chart(x: dict[str, Any], width: int) -> RenderableType:
    curve = x["learning_curve"]
    if len(curve) < 2:
        return Group()
    steps = [row["steps"] for row in curve]
    series: dict[str, Any] = {"training episodes": [
        np.nan if r["undiscounted_return"] is None else r["undiscounted_return"] for r in curve]}
    if "evaluation" in x:
        series["trained policy"] = np.full(len(curve), _nan(x["evaluation"]
                                                            ["mean_undiscounted_return"]))
    for name, summary in x.get("references", {}).items():
        series[name] = np.full(len(curve), _nan(summary["mean_undiscounted_return"]))
    count = x["seeds"]["count"]
    title = ("undiscounted return against environment steps"
             + (f" (mean of {count} seeds)" if count > 1 else ""))
    return Panel(line_chart(series, width=width - 4, height=10, x_label="steps",
                            x_values=steps), title=title, title_align="left", expand=False)


def losses_chart(x: dict[str, Any], width: int) -> RenderableType:
    losses = {k: [np.nan if v is None else v for v in values]
              for k, values in x["losses"].items() if len(values) > 1}
    if not losses:
        return Group()
    charts = [line_chart({name: values}, width=width - 4, height=4, x_label="logging point",
                         y_label=name)
              for name, values in losses.items()]
    return Panel(Group(*charts), title="losses (seed 0)", title_align="left", expand=False)


def phase_portrait(result: Result) -> RenderableType | None:
    """The trained policy's input over the state plane of a two-state system: one cell per
    point of a grid over the states' ranges, taller bars for larger inputs."""
    m = result.model
    if not isinstance(m, ContinuousModel) or m.n_states != 2 or m.n_inputs != 1:
        return None
    policy = network_from_json(result.solution.extras["network"])
    low = np.where(np.isfinite(m.state_low), m.state_low, -8.0)
    high = np.where(np.isfinite(m.state_high), m.state_high, 8.0)
    xs = np.linspace(low[0], high[0], PORTRAIT_COLUMNS)
    ys = np.linspace(high[1], low[1], PORTRAIT_ROWS)
    grid = np.array([(a, b) for b in ys for a in xs])
    u = policy(grid)[:, 0].reshape(PORTRAIT_ROWS, PORTRAIT_COLUMNS)
    span = float(m.input_high[0] - m.input_low[0]) or 1.0
    level = np.clip(((u - m.input_low[0]) / span * (len(SHADES) - 1)).round(), 0,
                    len(SHADES) - 1).astype(int)
    text = Text()
    for r, row in enumerate(level):
        text.append(f"{ys[r]:>8.3g} ", style="dim")
        for c, k in enumerate(row):
            text.append(SHADES[k], style="cyan" if u[r, c] >= 0 else "magenta")
        text.append("\n")
    text.append(f"{'':9}{xs[0]:<.3g}{'':>{PORTRAIT_COLUMNS - 10}}{xs[-1]:.3g}\n", style="dim")
    text.append(f"{'':9}x: {m.states[0]}, y: {m.states[1]}; bar height: {m.inputs[0]} from "
                f"{m.input_low[0]:g} to {m.input_high[0]:g} (cyan ≥ 0, magenta < 0)", style="dim")
    return Panel(text, title="the trained policy's phase portrait", title_align="left",
                 expand=False)


def _num(v: float | None) -> str:
    return "—" if v is None else f"{v:.4g}"


def _nan(v: float | None) -> float:
    return np.nan if v is None else float(v)
