"""The malformed-spec corpus: each file in ``tests/malformed`` must be refused, with located errors.

Each corpus file starts with one or more comment lines

    # expect: LINE:COL: dotted.path: message-substring

and ``rlcli validate FILE`` and ``rlcli solve FILE`` must both exit with code 2 and print, on
stderr, a line ``FILE:LINE:COL: dotted.path: ...message-substring...`` for every expectation
(FILE as passed on the command line). ``-`` as the path means an error about the whole document
(``FILE:LINE:COL: message``); ``*`` matches any line, column or path (used where the exact spot
is an implementation detail, e.g. where alias expansion gives up). The substring may be empty.
No traceback may appear, and ``solve --output`` of a malformed spec must leave no file behind.

Every test runs twice where PyYAML has libyaml: with its C composer (the default) and with the
pure-Python one, which must give the same errors at the same places.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from rlcli import loader
from rlcli.cli import app

CORPUS = Path(__file__).parent / "malformed"
FILES = sorted(CORPUS.glob("*.yaml"))

EXPECT = re.compile(
    r"^# expect: (?P<line>\d+|\*):(?P<col>\d+|\*): (?P<path>\S+):(?: (?P<msg>.*))?$"
)
LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): \S")


@dataclass(frozen=True)
class Expectation:
    line: str
    col: str
    path: str
    message: str

    def pattern(self, file: str) -> re.Pattern[str]:
        line = r"\d+" if self.line == "*" else self.line
        col = r"\d+" if self.col == "*" else self.col
        if self.path == "-":
            path = ""
        elif self.path == "*":
            path = r"\S+: "
        else:
            path = re.escape(self.path) + ": "
        return re.compile(f"^{re.escape(file)}:{line}:{col}: {path}.*{re.escape(self.message)}")

    def __str__(self) -> str:
        return f"{self.line}:{self.col}: {self.path}: {self.message}"


def expectations(path: Path) -> list[Expectation]:
    """The ``# expect:`` lines at the top of a corpus file (read as bytes: one is not UTF-8)."""
    out = []
    for raw in path.read_bytes().splitlines():
        if not raw.startswith(b"# expect:"):
            break
        m = EXPECT.match(raw.decode("utf-8"))
        assert m, f"{path.name}: malformed expectation line {raw!r}"
        out.append(Expectation(m["line"], m["col"], m["path"], m["msg"] or ""))
    return out


def no_traceback(result) -> None:
    """No Python traceback printed, and no exception escaped the command."""
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"unexpected {type(result.exception).__name__}: {result.exception}"
    )


def check_errors(result, file: str, expected: list[Expectation]) -> None:
    no_traceback(result)
    assert result.exit_code == 2, (
        f"exit code {result.exit_code}, expected 2\n"
        f"stdout:\n{result.stdout}\nstderr:\n{result.stderr}"
    )
    lines = result.stderr.splitlines()
    for e in expected:
        pattern = e.pattern(file)
        assert any(pattern.match(line) for line in lines), (
            f"expected a line {file}:{e}\nstderr was:\n{result.stderr}"
        )
    # Every diagnostic of an invalid spec is located: FILE:LINE:COL: ...
    for line in lines:
        m = LOCATED.match(line)
        assert m and m["file"] == file, f"error line without FILE:LINE:COL: {line!r}"


COMPOSERS = ["libyaml", "pure"] if yaml.__with_libyaml__ else ["pure"]


@pytest.fixture(params=COMPOSERS, autouse=True)
def composer(request, monkeypatch) -> str:
    """Each test with each YAML composer."""
    monkeypatch.setattr(loader, "USE_LIBYAML", request.param == "libyaml")
    return request.param


@pytest.fixture
def runner(monkeypatch) -> CliRunner:
    monkeypatch.delenv("RLCLI_DEBUG", raising=False)  # it would let tracebacks through
    return CliRunner()


def test_corpus_is_large_enough() -> None:
    assert len(FILES) >= 25, f"only {len(FILES)} malformed specs in {CORPUS}"


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_corpus_file_states_its_expectations(path: Path) -> None:
    assert expectations(path), f"{path.name} has no '# expect:' line"


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_validate_reports_every_error(path: Path, runner: CliRunner, monkeypatch) -> None:
    monkeypatch.chdir(CORPUS.parent)
    file = f"{CORPUS.name}/{path.name}"
    result = runner.invoke(app, ["validate", file])
    check_errors(result, file, expectations(path))
    assert result.stdout == "", f"validate printed on stdout for an invalid spec:\n{result.stdout}"


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_solve_reports_every_error_and_writes_nothing(
    path: Path, runner: CliRunner, monkeypatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(CORPUS.parent)
    file = f"{CORPUS.name}/{path.name}"
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "out.json"
    result = runner.invoke(app, ["solve", file, "--output", str(out)])
    check_errors(result, file, expectations(path))
    assert result.stdout == "", f"solve printed on stdout for an invalid spec:\n{result.stdout}"
    assert not out.exists(), "solve of a malformed spec wrote its --output file"
    assert list(out_dir.iterdir()) == [], f"files left behind: {list(out_dir.iterdir())}"


@pytest.mark.parametrize("command", ["validate", "solve"])
def test_zero_byte_file(command: str, runner: CliRunner, monkeypatch, tmp_path: Path) -> None:
    monkeypatch.chdir(tmp_path)
    Path("empty.yaml").write_bytes(b"")
    result = runner.invoke(app, [command, "empty.yaml"])
    check_errors(result, "empty.yaml", [Expectation("1", "1", "-", "empty")])


@pytest.mark.parametrize("command", ["validate", "solve"])
def test_problem_too_large_to_build_is_a_message_not_a_traceback(
    command: str, runner: CliRunner, monkeypatch, tmp_path: Path
) -> None:
    """A forest with 10^20 states cannot be built; the user gets a sentence, not numpy's error."""
    monkeypatch.chdir(tmp_path)
    Path("huge.yaml").write_text("problem: {kind: forest, states: 100000000000000000000}\n")
    result = runner.invoke(app, [command, "huge.yaml"])
    no_traceback(result)
    assert result.exit_code in (1, 2), result.output
    assert "memory" in result.stderr, result.stderr


# An unknown name is the error; the row it was in is not also "missing" or "not summing to 1".
FOLLOW_ON = {
    "unknown_state_in_transitions": ["sum to"],
    "transitions_unknown_action": ["no transition probabilities"],
    "outcomes_unknown_next": ["no transition probabilities"],
    "multi_semantic_errors": ["young.wait: probabilities sum to"],
}


@pytest.mark.parametrize("name", FOLLOW_ON)
def test_an_unknown_name_has_no_follow_on_errors(
    name: str, runner: CliRunner, monkeypatch
) -> None:
    monkeypatch.chdir(CORPUS.parent)
    file = f"{CORPUS.name}/{name}.yaml"
    result = runner.invoke(app, ["validate", file])
    check_errors(result, file, expectations(CORPUS / f"{name}.yaml"))
    for words in FOLLOW_ON[name]:
        assert words not in result.stderr, result.stderr
    assert len(result.stderr.splitlines()) == len(expectations(CORPUS / f"{name}.yaml"))


@pytest.mark.parametrize("command", ["validate", "solve"])
@pytest.mark.parametrize(
    "problem", ["{kind: forest, horizon: 1000000000000}", "{kind: tictactoe, horizon: 10000000}"]
)
def test_finite_horizon_too_long_for_memory_is_a_message(
    command: str, problem: str, runner: CliRunner, monkeypatch, tmp_path: Path
) -> None:
    """Found with the fuzzer's huge numbers: a horizon of 10^12 stages passed validate, then
    numpy failed allocating V_k per stage (MemoryError, or ValueError for N ≥ 2^63)."""
    monkeypatch.chdir(tmp_path)
    Path("long.yaml").write_text(f"problem: {problem}\n")
    result = runner.invoke(app, [command, "long.yaml"])
    no_traceback(result)
    assert result.exit_code == 1, result.output
    assert "horizon N = " in result.stderr and "memory" in result.stderr, result.stderr
    assert "error:" not in result.stderr, result.stderr


@pytest.mark.parametrize(
    "solver",
    [
        "{algorithm: monte_carlo, episodes: 1, max_steps: 1000000000000}",  # its episode buffers
        "{algorithm: q_learning, episodes: 1, seeds: 10000}",  # 10^4 Q tables of 10^5 × 4
    ],
)
def test_learner_too_large_for_memory_is_a_message(
    solver: str, runner: CliRunner, monkeypatch, tmp_path: Path
) -> None:
    """Found with the fuzzer's huge numbers: numpy's MemoryError reached the last-resort
    handler; now the memory check refuses the run before it allocates."""
    monkeypatch.chdir(tmp_path)
    Path("big.yaml").write_text("problem: {kind: random, states: 100000, actions: 4, successors: 2}\n"
                                f"solver: {solver}\n")
    result = runner.invoke(app, ["solve", "big.yaml"])
    no_traceback(result)
    assert result.exit_code == 1, result.output
    assert "learning with" in result.stderr and "memory" in result.stderr, result.stderr
    assert "error:" not in result.stderr, result.stderr


@pytest.mark.parametrize("command", ["validate", "solve"])
def test_tabular_numbered_states_too_many_are_refused_before_naming_them(
    command: str, runner: CliRunner, monkeypatch, tmp_path: Path
) -> None:
    """Found by benchmarks/fuzz.py: ``states: 2^63`` made 2^63 state names before the memory
    check (a hang); now the size is checked first."""
    monkeypatch.chdir(tmp_path)
    Path("huge.yaml").write_text(
        "problem: {kind: tabular, states: 1000000000000, actions: 2, discount: 0.9, "
        "transitions: {}}\n"
    )
    result = runner.invoke(app, [command, "huge.yaml"])
    no_traceback(result)
    assert result.exit_code == 1, result.output
    assert "a tabular MDP with 1000000000000 states" in result.stderr, result.stderr
    assert "memory" in result.stderr and "error:" not in result.stderr, result.stderr
