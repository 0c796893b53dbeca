"""Tic-tac-toe pictures: a 3×3 board, and the short summary a ``tictactoe`` result prints.

rich and numpy are imported inside the functions so importing this module is free.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.console import RenderableType
    from rich.table import Table

    from ..result import Result

_MARK_STYLES = {"X": "bold cyan", "O": "bold magenta", ".": "dim"}
_HIGHLIGHT = "bold black on yellow"
MAX_START_BOARDS = 9  # an O agent starts from up to 9 boards (X's possible openings)


def board_picture(board: str, *, highlight: int | None = None) -> Table:
    """Draw a board given as 9 characters, row-major (``X``, ``O``, ``.`` for empty).

    ``highlight`` (a cell 0..8, i.e. 3·row + col) marks a move: the cell shows, in brackets and
    on a yellow background, the mark of the side to move (X when the marks are even) — or the
    mark already there. Raises ValueError on a malformed board or cell.
    """
    from rich import box
    from rich.table import Table
    from rich.text import Text

    if len(board) != 9 or set(board) - set("XO."):
        raise ValueError(f"a board is 9 characters of X, O and '.', got {board!r}")
    if highlight is not None and not 0 <= highlight < 9:
        raise ValueError(f"cell {highlight} is not on the board (0..8)")
    side = "X" if board.count("X") == board.count("O") else "O"
    # Brackets, not only colour, mark the move: exported text and monochrome terminals show it.
    table = Table(show_header=False, box=box.MINIMAL, show_lines=True, padding=0, show_edge=False)
    for _ in range(3):
        table.add_column(width=3, no_wrap=True, justify="center")
    for r in range(3):
        cells = []
        for c in range(3):
            i = 3 * r + c
            mark = board[i]
            if i == highlight:
                cells.append(Text(f"[{side if mark == '.' else mark}]", style=_HIGHLIGHT))
            else:
                cells.append(Text("·" if mark == "." else mark, style=_MARK_STYLES[mark]))
        table.add_row(*cells)
    return table


def game_summary(result: Result) -> RenderableType:
    """The start position(s) with the policy's move and value, and its outcome distribution.

    For a finite horizon the move and value are those of stage 0 (μ_0, V_0).
    """
    import numpy as np
    from rich.columns import Columns
    from rich.console import Group
    from rich.panel import Panel
    from rich.text import Text

    from ..problems.tictactoe import ACTIONS

    s, m = result.solution, result.finite
    V = s.values if s.values.ndim == 1 else s.values[0]
    mu = s.policy if s.policy.ndim == 1 else s.policy[0]
    starts = np.flatnonzero(m.initial > 0)
    order = starts[np.argsort(-m.initial[starts], kind="stable")][:MAX_START_BOARDS]
    boards = []
    for i in order:
        board, u = str(m.states[int(i)]), int(mu[i])
        move = ACTIONS[u] if u >= 0 else "—" if m.terminal[i] else "stochastic"
        caption = Text(f"{move}, V = {V[i]:.4g}")
        title = f"p = {m.initial[i]:.3g}" if len(starts) > 1 else "start"
        boards.append(
            Panel(
                Group(board_picture(board, highlight=u if u >= 0 else None), caption),
                title=title,
                expand=False,
            )
        )
    outcome = s.extras.get("outcome_probabilities")  # computed by rlcli.api.solve
    text = Text()
    text.append(f"V at p(x0) = {float(m.initial @ V):.6g}", style="bold")
    text.append(f" over {int((~m.terminal).sum())} positions with the agent to move.")
    if outcome is not None:
        text.append(
            "\nOutcomes under this policy: "
            + ", ".join(f"{name} {outcome[name]:.4%}" for name in ("win", "draw", "loss"))
        )
        if outcome["playing"] > 0:
            text.append(f", still playing at the horizon {outcome['playing']:.4%}")
    text.append("\n(all values, moves and outcome_probabilities: --output FILE.json)", style="dim")
    return Group(Columns(boards, equal=True), text)
