"""An evaluated stochastic policy is shown as itself, never as a made-up deterministic one
(issue 7 §5 D): ``policy`` holds an action only where π is deterministic (null elsewhere),
``policy_probabilities`` holds π, and the terminal shows the probabilities.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console
from typer.testing import CliRunner

import rlcli
from rlcli.cli import app
from rlcli.render.result import render

ROOT = Path(__file__).resolve().parent.parent
FROZEN_LAKE = ROOT / "specs" / "frozen_lake_4x4.yaml"
FOREST = ROOT / "specs" / "policy_evaluation.yaml"
RANDOM_WALK = ROOT / "specs" / "learn_random_walk.yaml"
MIXED = "policy={kind: stochastic, probabilities: {young: {wait: 0.5, cut: 0.5}, " \
        "middle: {cut: 1}, old: {wait: 1}}}"


def text_of(result: rlcli.Result) -> str:
    console = Console(record=True, width=110, force_terminal=False)
    render(result, console)
    return console.export_text()


def test_uniform_policy_evaluation_has_no_deterministic_policy() -> None:
    """Before: ``policy`` was the argmax of the probabilities — 'left' in every state."""
    r = rlcli.solve(FROZEN_LAKE, solver="policy_evaluation", overrides=["policy={kind: uniform}"])
    data = json.loads(r.to_json())
    assert data["policy"] == [None] * 16
    probs = np.array(data["policy_probabilities"])
    live = ~r.model.terminal
    assert np.allclose(probs[live], 0.25) and np.all(probs[~live] == 0.0)
    text = text_of(r)
    assert "←↓→↑" in text  # every action equally likely, in the grid picture
    assert "← 0.25" not in text


def test_a_mixed_policy_names_actions_only_where_it_is_deterministic() -> None:
    r = rlcli.solve(FOREST, overrides=[MIXED])
    data = json.loads(r.to_json())
    assert data["policy"] == [None, "cut", "wait"]
    assert data["policy_probabilities"] == [[0.5, 0.5], [0.0, 1.0], [1.0, 0.0]]
    rows = {line.split("│")[1].strip(): line for line in text_of(r).splitlines() if "│" in line}
    assert "stochastic" in rows["young"] and "0.500" in rows["young"]
    assert " cut " in rows["middle"] and " wait " in rows["old"]


def test_a_deterministic_policy_still_has_its_actions() -> None:
    data = json.loads(rlcli.solve(FOREST).to_json())
    assert data["policy"] == ["wait", "cut", "cut"]


@pytest.mark.parametrize("policy", ["policy={kind: uniform}", MIXED])
def test_the_result_loads_back_as_a_policy(tmp_path: Path, policy: str) -> None:
    """Written with null entries, the result still works as ``policy: {kind: result}`` and as
    ``simulate --policy``: both read ``policy_probabilities`` first."""
    first = rlcli.solve(FOREST, overrides=[policy])
    path = tmp_path / "evaluated.json"
    first.write(path)
    again = rlcli.solve(FOREST, overrides=[f"policy={{kind: result, path: {path}}}"])
    assert np.allclose(again.solution.values, first.solution.values, rtol=0, atol=1e-12)
    assert json.loads(again.to_json())["policy"] == json.loads(first.to_json())["policy"]
    result = CliRunner().invoke(app, ["simulate", str(FOREST), "--policy", str(path),
                                      "--episodes", "10", "--json"])
    assert result.exit_code == 0, result.output
    exact = json.loads(result.stdout)["exact_value"]
    assert exact == pytest.approx(float(first.model.initial @ first.solution.values), abs=1e-12)


def test_monte_carlo_prediction_has_no_deterministic_policy() -> None:
    r = rlcli.solve(RANDOM_WALK, overrides=["solver.episodes=50"])
    data = json.loads(r.to_json())
    assert data["policy"] == [None] * 7
    assert data["policy_probabilities"][3] == [0.5, 0.5]
