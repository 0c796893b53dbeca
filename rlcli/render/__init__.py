"""Rich rendering of results: tables, grid pictures, terminal charts. Solvers never print."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.console import Console

    from ..result import Result


def render(result: Result, console: Console) -> None:
    """Draw a result: a deep learner's on a continuous system (``render.deep``); a
    policy-gradient learner's (either family) with its exact diagnostics,
    else by model family (``render.result`` for finite MDPs, ``render.lqr`` for lqr)."""
    from .deep import is_deep
    from .gradient import is_gradient

    if is_deep(result):
        from .deep import render as draw_deep

        draw_deep(result, console)
        return
    if is_gradient(result):
        from .gradient import render as draw_gradient

        draw_gradient(result, console)
        return
    from .result import render as draw

    draw(result, console)
