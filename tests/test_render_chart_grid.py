"""Tests for the braille line chart, the histogram table and the grid-world picture."""

from __future__ import annotations

import io
import math
import re

import numpy as np
import pytest
from rich.console import Console

from rlcli.render.chart import histogram, line_chart
from rlcli.render.grid import grid_picture

FROZEN_LAKE_4X4 = ["SFFF", "FHFH", "FFFH", "HFFG"]
# Optimal policy for the slippery 4x4 lake (0 left, 1 down, 2 right, 3 up).
FROZEN_LAKE_POLICY = np.array([0, 3, 3, 3, 0, 0, 0, 0, 3, 1, 0, 0, 0, 2, 1, 0])
ARROWS = set("←↓→↑")


def render(renderable: object) -> str:
    # A StringIO file keeps pytest's output clean; export_text reads the recording.
    console = Console(record=True, width=100, color_system=None, file=io.StringIO())
    console.print(renderable)
    return console.export_text()


def braille(text: str) -> list[str]:
    """Non-blank braille characters in the text."""
    return [ch for ch in text if 0x2801 <= ord(ch) <= 0x28FF]


def plot_rows(text: str) -> list[str]:
    """Lines of the plot area (those carrying the y axis)."""
    return [line for line in text.splitlines() if "┤" in line or "│" in line]


# --- line chart -------------------------------------------------------------------------


def test_chart_has_braille_axes_and_labels() -> None:
    ys = [math.sin(i / 10) for i in range(200)]
    text = render(line_chart({"loss": ys}, y_label="loss", x_label="iteration"))
    assert braille(text)
    assert "loss" in text and "iteration" in text
    assert "└" in text and "┤" in text
    x_axis_labels = text.splitlines()[-1].split()
    assert x_axis_labels[0] == "0" and x_axis_labels[-1] == "199"
    assert all(len(line) <= 60 for line in text.splitlines())


def test_chart_log_mode_shows_exponent_labels() -> None:
    text = render(line_chart({"residual": [10.0**-i for i in range(9)]}, log_y=True))
    assert "1e+00" in text and "1e-08" in text
    assert "0 shown at floor" not in text


def test_chart_log_zero_residual_is_clamped_with_footnote() -> None:
    text = render(line_chart({"residual": [1.0, 1e-3, 1e-6, 0.0, -1.0]}, log_y=True))
    assert "0 shown at floor" in text
    assert braille(text)
    assert "1e-06" in text  # the floor is the smallest positive value, not lower


def test_chart_downsampling_keeps_single_spike() -> None:
    ys = np.zeros(10_000)
    ys[5_123] = 1.0
    rows = plot_rows(render(line_chart({"s": ys}, width=60, height=8)))
    assert braille(rows[0]), "the spike must reach the top row"
    assert len(braille(rows[0])) <= 2, "a one-point spike stays narrow"


def test_chart_single_point_draws_one_dot() -> None:
    text = render(line_chart({"a": [3.0]}))
    dots = braille(text)
    assert len(dots) == 1
    assert bin(ord(dots[0]) - 0x2800).count("1") == 1


@pytest.mark.parametrize(
    "series",
    [{}, {"a": []}, {"a": [math.nan, math.inf]}, {"a": [0.0, -1.0]}],
)
@pytest.mark.parametrize("log_y", [False, True])
def test_chart_empty_input_does_not_crash(series: dict[str, list[float]], log_y: bool) -> None:
    text = render(line_chart(series, log_y=log_y))
    assert "no data" in text or braille(text)


def test_chart_skips_nan_and_shows_legend_and_x_values() -> None:
    series = {"value iteration": [1.0, math.nan, 0.5, 0.25], "policy iteration": [1.0, 0.1]}
    text = render(line_chart(series, x_values=[10, 20, 30, 40], x_label="sweep"))
    assert "value iteration" in text and "policy iteration" in text
    assert "10" in text and "40" in text and "sweep" in text
    assert braille(text)


# --- histogram --------------------------------------------------------------------------


def histogram_counts(text: str) -> list[int]:
    counts = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("│")]
        if len(cells) >= 3 and cells[1].startswith("["):
            counts.append(int(cells[2]))
    return counts


def test_histogram_counts_sum_to_n() -> None:
    values = np.random.default_rng(0).normal(size=100_000)
    text = render(histogram(values, bins=12))
    counts = histogram_counts(text)
    assert len(counts) == 12
    assert sum(counts) == values.size
    assert "█" in text


def test_histogram_skips_non_finite_and_handles_constant_and_empty() -> None:
    values = np.array([1.0, 1.0, np.nan, np.inf, 1.0])
    text = render(histogram(values, bins=4))
    assert sum(histogram_counts(text)) == 3
    assert "2 non-finite skipped" in text
    assert "no data" in render(histogram(np.array([])))


def test_histogram_of_a_million_values_is_fast() -> None:
    import time

    values = np.random.default_rng(1).random(1_000_000)
    start = time.perf_counter()
    table = histogram(values)
    assert time.perf_counter() - start < 1.0
    assert sum(histogram_counts(render(table))) == values.size


# --- grid picture -----------------------------------------------------------------------


def grid_cells(text: str) -> list[list[str]]:
    """Cell contents (lines joined by spaces) from a boxed table, row by row."""
    rows: list[list[str]] = []
    current: list[list[str]] = []
    for line in text.splitlines():
        if line.startswith("│"):
            current.append([c.strip() for c in line.strip("│").split("│")])
        elif current:
            rows.append([" ".join(parts).strip() for parts in zip(*current, strict=True)])
            current = []
    return rows


def test_grid_draws_policy_arrows_in_the_right_cells() -> None:
    text = render(grid_picture(FROZEN_LAKE_4X4, None, FROZEN_LAKE_POLICY))
    cells = grid_cells(text)
    assert len(cells) == 4 and all(len(row) == 4 for row in cells)
    assert "←" in cells[0][0] and "S" in cells[0][0]  # state 0, action 0
    assert "↑" in cells[0][1]  # state 1, action 3
    assert "↓" in cells[2][1]  # state 9, action 1
    assert "→" in cells[3][1]  # state 13, action 2
    assert "↓" in cells[3][2]  # state 14, action 1
    for s, tile in enumerate("".join(FROZEN_LAKE_4X4)):
        cell = cells[s // 4][s % 4]
        if tile in "HG":
            assert not ARROWS & set(cell), f"no arrow on {tile} at state {s}"
            assert tile in cell


def test_grid_shows_compact_values() -> None:
    values = np.zeros(16)
    values[[0, 2, 4, 6]] = [0.542, -13.0, 1234.0, 3e-5]
    cells = grid_cells(render(grid_picture(FROZEN_LAKE_4X4, values, None)))
    assert "0.542" in cells[0][0]
    assert "-13.0" in cells[0][2]
    assert "1.2e+03" in cells[1][0]
    assert "3.0e-05" in cells[1][2]
    assert not ARROWS & set("".join(cell for row in cells for cell in row))


def test_grid_policy_probabilities_show_most_likely_arrow() -> None:
    probs = np.full((16, 4), 0.1)
    probs[np.arange(16), FROZEN_LAKE_POLICY] = 0.7
    cells = grid_cells(
        render(grid_picture(FROZEN_LAKE_4X4, None, None, policy_probabilities=probs))
    )
    assert re.search(r"← 0\.70", cells[0][0])
    assert re.search(r"↑ 0\.70", cells[0][1])
    assert not ARROWS & set(cells[1][1])  # hole


def test_grid_cliff_walls_and_size_check() -> None:
    tiles = ["SFW", "CCG"]
    cells = grid_cells(render(grid_picture(tiles, np.arange(6.0), np.full(6, 2))))
    assert "→" in cells[0][0] and "→" in cells[0][1]
    assert not ARROWS & set(cells[0][2] + cells[1][0] + cells[1][1] + cells[1][2])
    with pytest.raises(ValueError):
        grid_picture(tiles, np.zeros(5), None)


def test_grid_accepts_2d_policy_shapes() -> None:
    as_grid = grid_cells(
        render(grid_picture(FROZEN_LAKE_4X4, None, FROZEN_LAKE_POLICY.reshape(4, 4)))
    )
    assert "←" in as_grid[0][0] and "↑" in as_grid[0][1]
    onehot = np.eye(4)[FROZEN_LAKE_POLICY]  # float states x actions: a stochastic policy
    stochastic = grid_cells(render(grid_picture(FROZEN_LAKE_4X4, None, onehot)))
    assert "← 1.00" in stochastic[0][0] and "→ 1.00" in stochastic[3][1]


# --- the finite-horizon table -----------------------------------------------------------------


@pytest.mark.parametrize("width", [60, 80, 120])
def test_finite_horizon_table_fits_without_truncated_headers(width: int) -> None:
    """N = 20 stages of the inventory problem: the table used to squeeze 11 stage columns into
    80 columns, cutting headers to 'k=…' and values to '96.…'. Now it shows the stages that fit."""
    from pathlib import Path

    import rlcli
    from rlcli.render.result import finite_horizon

    spec = Path(__file__).resolve().parents[1] / "specs" / "finite_horizon.yaml"
    result = rlcli.solve(spec, overrides=["problem.horizon=20"])
    console = Console(record=True, width=width, color_system=None, file=io.StringIO())
    console.print(finite_horizon(result, width))
    text = console.export_text()
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= width
    header = next(line for line in lines if "k=0" in line)
    assert "k=20" in header and "k=…" not in header and "sta…" not in header
    assert "96.25" in text and "order2" in text
    shown = re.findall(r"k=(\d+)", header)
    assert len(shown) >= (4 if width >= 80 else 3)
