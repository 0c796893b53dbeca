"""Terminal charts: braille line charts and block-bar histograms.

numpy and rich are imported inside the functions so that importing this module
(e.g. while building the CLI for ``--help``) costs nothing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from itertools import groupby
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from rich.table import Table
    from rich.text import Text

_PALETTE = ("cyan", "magenta", "green", "yellow", "blue", "red", "bright_white")
# Bit of each braille dot, indexed [dot row][dot col] within one 2x4 cell;
# Unicode numbers the dots column-first with the bottom row added last.
_DOT_BITS = ((0x01, 0x08), (0x02, 0x10), (0x04, 0x20), (0x40, 0x80))
_EIGHTHS = " ▏▎▍▌▋▊▉"


def _fmt(v: float) -> str:
    """Compact axis number: integers as such (iteration counts), else 3 significant digits."""
    if float(v).is_integer() and abs(v) < 1e6:
        return str(int(v))
    return f"{v:.3g}"


def _segment(pix: np.ndarray, c0: int, y0: float, c1: int, y1: float) -> None:
    """Draw a line from pixel column c0 to c1 > c0; each column spans half a step either side."""
    slope = (y1 - y0) / (c1 - c0)
    top = pix.shape[0] - 1
    for k in range(c0, c1 + 1):
        ya = y0 + slope * (max(k - 0.5, c0) - c0)
        yb = y0 + slope * (min(k + 0.5, c1) - c0)
        a, b = sorted((min(max(round(ya), 0), top), min(max(round(yb), 0), top)))
        pix[a : b + 1, k] = True


def _rasterize(px: np.ndarray, py: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Boolean dot image of one series; px must be sorted ints, py float pixel rows.

    Points sharing a pixel column collapse to that column's min..max span, so the
    Python loop runs once per column (not per point) and spikes survive downsampling.
    """
    import numpy as np

    pix = np.zeros(shape, dtype=bool)
    starts = np.concatenate(([0], np.flatnonzero(np.diff(px)) + 1))
    ends = np.append(starts[1:], px.size) - 1
    cols = px[starts].tolist()
    lows = np.minimum.reduceat(py, starts).tolist()
    highs = np.maximum.reduceat(py, starts).tolist()
    firsts, lasts = py[starts].tolist(), py[ends].tolist()
    top = shape[0] - 1
    prev: tuple[int, float] | None = None
    for c, lo, hi, first, last in zip(cols, lows, highs, firsts, lasts, strict=True):
        pix[max(round(lo), 0) : min(round(hi), top) + 1, c] = True
        if prev is not None:
            _segment(pix, prev[0], prev[1], c, first)
        prev = (c, last)
    return pix


def line_chart(
    series: Mapping[str, Sequence[float] | np.ndarray],
    *,
    width: int = 60,
    height: int = 12,
    log_y: bool = False,
    x_label: str = "iteration",
    y_label: str = "",
    x_values: Sequence[float] | np.ndarray | None = None,
    bands: Mapping[str, tuple[Sequence[float] | np.ndarray, Sequence[float] | np.ndarray]]
    | None = None,
) -> Text:
    """Render series as a braille line chart (2x4 dots per character cell).

    ``width`` is the total line width including the y-axis labels; ``height`` the
    number of plot rows. ``x_values`` (shared by all series, assumed the same order
    as the points) replaces the point index on the x axis. NaN/inf are skipped.
    With ``log_y`` negatives are dropped and exact zeros are drawn at the smallest
    positive value present, noted by a "0 shown at floor" footnote. ``bands`` maps a series'
    name to its (low, high) curves, drawn dim in the series' colour beneath it.
    """
    import numpy as np
    from rich.text import Text

    floor: float | None = None
    prepared: list[tuple[int, np.ndarray, np.ndarray]] = []
    # Each drawn line's style: the series' colours, then their bands' (drawn first, beneath).
    styles = [_PALETTE[i % len(_PALETTE)] for i in range(len(series))]
    lines_y: list[tuple[int, Sequence[float] | np.ndarray]] = []
    for i, name in enumerate(series):
        for edge in (bands or {}).get(name, ()):
            styles.append(f"dim {styles[i]}")
            lines_y.append((len(styles) - 1, edge))
    lines_y += list(enumerate(series.values()))
    for i, ys in lines_y:
        y = np.asarray(ys, dtype=float).ravel()
        x = np.arange(y.size, dtype=float) if x_values is None else np.asarray(x_values, float)
        n = min(x.size, y.size)
        x, y = x[:n], y[:n]
        keep = np.isfinite(x) & np.isfinite(y)
        if log_y:
            keep &= y >= 0
        x, y = x[keep], y[keep]
        if log_y and np.any(y > 0):
            smallest = float(y[y > 0].min())
            floor = smallest if floor is None else min(floor, smallest)
        prepared.append((i, x, y))

    zero_clamped = False
    if log_y:
        for k, (i, x, y) in enumerate(prepared):
            zeros = y == 0
            if floor is None:  # only zeros: nothing to anchor them to on a log scale
                x, y = x[~zeros], y[~zeros]
            elif zeros.any():
                zero_clamped = True
                y = np.where(zeros, floor, y)
            prepared[k] = (i, x, np.log10(y))
    prepared = [p for p in prepared if p[1].size]
    if not prepared:
        return Text(f"{y_label or 'chart'}: no data to plot", style="dim")

    xmin = min(float(x.min()) for _, x, _ in prepared)
    xmax = max(float(x.max()) for _, x, _ in prepared)
    ylo = min(float(y.min()) for _, _, y in prepared)
    yhi = max(float(y.max()) for _, _, y in prepared)
    if log_y:
        # Whole decades at the ends so the top/bottom labels read 1e-08, 1e+00.
        ylo, yhi = float(math.floor(ylo)), float(math.ceil(yhi))
        if ylo == yhi:
            ylo, yhi = ylo - 1, yhi + 1
    elif ylo == yhi:
        spread = abs(ylo) * 0.5 or 1.0
        ylo, yhi = ylo - spread, yhi + spread

    height = max(height, 2)
    dots_h = height * 4
    mid = height // 2
    label_rows = {0: yhi, height - 1: ylo}
    if log_y:
        # A whole decade near the middle, on the row where that value is drawn.
        mid_value = float(round((ylo + yhi) / 2))
        mid = round((yhi - mid_value) / (yhi - ylo) * (dots_h - 1)) // 4
    else:
        mid_value = yhi - (mid * 4 + 1.5) / (dots_h - 1) * (yhi - ylo)
    if 0 < mid < height - 1:
        label_rows[mid] = mid_value
    labels = {r: f"{10**v:.0e}" if log_y else _fmt(v) for r, v in label_rows.items()}
    lw = max(len(s) for s in labels.values())
    cols = max(width - lw - 2, 4)
    dots_w = cols * 2

    weights = np.array(_DOT_BITS)
    cell_bits = np.zeros((height, cols), dtype=int)
    owner = np.full((height, cols), -1, dtype=int)
    for i, x, y in prepared:
        if xmax > xmin:
            px = np.rint((x - xmin) / (xmax - xmin) * (dots_w - 1)).astype(int)
        else:
            px = np.full(x.size, (dots_w - 1) // 2)
        py = (yhi - y) / (yhi - ylo) * (dots_h - 1)
        if px.size > 1 and np.any(np.diff(px) < 0):
            order = np.argsort(px, kind="stable")
            px, py = px[order], py[order]
        pix = _rasterize(px, py, (dots_h, dots_w))
        bits = (pix.reshape(height, 4, cols, 2) * weights[None, :, None, :]).sum(axis=(1, 3))
        cell_bits |= bits
        owner[bits > 0] = i  # overlapping cells take the colour of the last series drawn

    lines: list[Text] = []
    if y_label:
        lines.append(Text(y_label, style="bold"))
    for r in range(height):
        line = Text(f"{labels.get(r, ''):>{lw}} " + ("┤" if r in labels else "│"), style="dim")
        for o, run in groupby(
            zip(owner[r].tolist(), cell_bits[r].tolist(), strict=True), key=lambda t: t[0]
        ):
            chars = "".join(chr(0x2800 + b) if b else " " for _, b in run)
            line.append(chars, style=styles[o] if o >= 0 else "")
        lines.append(line)
    lines.append(Text(" " * lw + " └" + "─" * cols, style="dim"))

    pad = " " * (lw + 2)
    left, right = _fmt(xmin), _fmt(xmax)
    gap = cols - len(left) - len(right)
    if xmax == xmin:
        lines.append(Text(pad + f"{left} {x_label}".strip().center(cols)))
    elif gap >= len(x_label) + 2:
        lines.append(Text(pad + left + x_label.center(gap) + right))
    else:
        lines.append(Text(pad + left + " " * max(gap, 1) + right))
        if x_label:
            lines.append(Text(pad + x_label.center(cols)))

    if len(series) > 1:
        legend = Text(pad)
        for i, name in enumerate(series):
            legend.append("━━ ", style=_PALETTE[i % len(_PALETTE)])
            legend.append(f"{name}  ")
        lines.append(legend)
    if zero_clamped:
        lines.append(Text(f"{pad}0 shown at floor ({floor:.1e})", style="dim italic"))
    return Text("\n").join(lines)


def histogram(values: np.ndarray, *, bins: int = 10, width: int = 40) -> Table:
    """Summarize values (any shape) as a table of bin range, count and a block bar.

    O(n) via ``np.histogram``; non-finite values are skipped and counted in the
    caption. Bars are scaled so the largest count spans ``width`` characters.
    """
    import numpy as np
    from rich.table import Table
    from rich.text import Text

    flat = np.asarray(values, dtype=float).ravel()
    finite = flat[np.isfinite(flat)]
    skipped = flat.size - finite.size
    caption = f"n={finite.size}" + (f", {skipped} non-finite skipped" if skipped else "")
    table = Table(caption=caption, header_style="bold")
    table.add_column("range")
    table.add_column("count", justify="right")
    table.add_column("", no_wrap=True, style="cyan")
    if finite.size == 0:
        table.add_row("(no data)", "0", "")
        return table

    counts, edges = np.histogram(finite, bins=max(int(bins), 1))
    # Narrow ranges need more digits before neighbouring edges stop printing the same.
    digits = 3
    while digits < 12 and len({f"{e:.{digits}g}" for e in edges}) < len(edges):
        digits += 1
    names = [f"{e:.{digits}g}" for e in edges]
    peak = int(counts.max())
    for k, count in enumerate(counts.tolist()):
        eighths = round(count / peak * width * 8) if peak else 0
        bar = "█" * (eighths // 8) + _EIGHTHS[eighths % 8].strip()
        if count and not bar:
            bar = _EIGHTHS[1]  # a non-empty bin should never look empty
        close = "]" if k == len(counts) - 1 else ")"
        # Text, not a str: a "[...]" range must never be parsed as rich markup.
        table.add_row(Text(f"[{names[k]}, {names[k + 1]}{close}"), str(count), bar)
    return table
