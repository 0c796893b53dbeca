"""Arrays beside the spec: ``transition_matrices: {file: ...}`` and ``rewards: {file: ...}``.

Good .npy, .npz and .csv files give exactly the model of the same numbers written inline; every
bad file is refused with exit code 2 and a message located at its ``file:`` key that names what
is wrong (shape expected and found; the action, state and next state of a bad entry; the sum of
a bad row).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from rlcli.api import build_model, load
from rlcli.cli import app

STATES = ["young", "middle", "old"]
ACTIONS = ["wait", "cut"]
# The forest MDP: P[u, x, y] and r(x, u).
P = np.array(
    [
        [[0.1, 0.9, 0.0], [0.1, 0.0, 0.9], [0.1, 0.0, 0.9]],
        [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
    ]
)
R = np.array([[0.0, 0.0], [0.0, 1.0], [4.0, 2.0]])


def random_mdp(seed: int) -> dict[str, Any]:
    """A random MDP with some unavailable actions and terminal states, as arrays."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 7)), int(rng.integers(1, 4))
    terminal = rng.random(n) < 0.2
    available = rng.random((m, n)) < 0.8
    available[rng.integers(0, m, n), np.arange(n)] = True  # every state has an action
    P = np.zeros((m, n, n))
    for u in range(m):
        for x in range(n):
            if available[u, x] and not terminal[x]:
                support = rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False)
                w = rng.integers(1, 6, len(support)).astype(float)
                P[u, x, support] = w / w.sum()
            else:
                P[u, x, x] = 1.0  # ignored: unavailable or terminal
    R = rng.uniform(-1, 1, (n, m)).round(3)
    R3 = np.where(P > 0, rng.uniform(-1, 1, (m, n, n)).round(3), 0.0)
    states, actions = [f"s{i}" for i in range(n)], [f"a{j}" for j in range(m)]
    problem: dict[str, Any] = {
        "kind": "tabular",
        "states": states,
        "actions": actions,
        "discount": 0.9,
        "terminal_states": [states[x] for x in np.flatnonzero(terminal)],
        "available_actions": {
            states[x]: [actions[u] for u in np.flatnonzero(available[:, x])]
            for x in np.flatnonzero(~terminal)
        },
    }
    return {"problem": problem, "P": P, "R": R, "R3": R3}


def inline(mdp: dict[str, Any], three: bool = False) -> dict[str, Any]:
    S, A = mdp["problem"]["states"], mdp["problem"]["actions"]
    P = mdp["P"]
    if three:
        rewards = {
            S[x]: {
                A[u]: {S[y]: float(mdp["R3"][u, x, y]) for y in np.flatnonzero(P[u, x])}
                for u in range(len(A))
            }
            for x in range(len(S))
        }
    else:
        rewards = {
            S[x]: {A[u]: float(mdp["R"][x, u]) for u in range(len(A))} for x in range(len(S))
        }
    return {
        **mdp["problem"],
        "transition_matrices": {A[u]: P[u].tolist() for u in range(len(A))},
        "rewards": rewards,
    }


def model_of(problem: dict[str, Any]) -> Any:
    return build_model(load({"problem": problem, "solver": {"algorithm": "value_iteration"}}))


def same_model(a: Any, b: Any) -> None:
    np.testing.assert_array_equal(a.P.dense(), b.P.dense())
    np.testing.assert_array_equal(a.R, b.R)
    for key in ("available", "terminal", "initial", "terminal_reward"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    assert (a.outcomes is None) == (b.outcomes is None)
    if a.outcomes is not None:
        for key in ("indptr", "next_state", "probability", "reward"):
            np.testing.assert_allclose(
                getattr(a.outcomes, key), getattr(b.outcomes, key), rtol=0, atol=1e-15
            )


@pytest.mark.parametrize("seed", range(8))
def test_file_forms_give_the_inline_model(seed: int, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # a dict spec's files are relative to the current directory
    mdp = random_mdp(seed)
    A = mdp["problem"]["actions"]
    expected = model_of(inline(mdp))
    np.save("P.npy", mdp["P"])
    np.savez("P.npz", **{a: mdp["P"][u] for u, a in enumerate(A)})
    np.save("R.npy", mdp["R"])
    np.savez("R.npz", **{a: mdp["R"][:, u] for u, a in enumerate(A)})
    np.savetxt("R.csv", mdp["R"], delimiter=",")
    P_files = ["P.npy", "P.npz"]
    if len(A) == 1:
        np.savetxt("P.csv", mdp["P"][0], delimiter=",", fmt="%.17g")
        P_files.append("P.csv")
    for p_file in P_files:
        for r_file in ["R.npy", "R.npz", "R.csv", None]:
            problem = {**inline(mdp), "transition_matrices": {"file": p_file}}
            if r_file is not None:
                problem["rewards"] = {"file": r_file}
            same_model(model_of(problem), expected)


@pytest.mark.parametrize("seed", range(8))
def test_three_argument_rewards_from_a_file(seed: int, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    mdp = random_mdp(seed)
    A = mdp["problem"]["actions"]
    expected = model_of(inline(mdp, three=True))
    np.save("P.npy", mdp["P"])
    np.save("R3.npy", mdp["R3"])
    np.savez("R3.npz", **{a: mdp["R3"][u] for u, a in enumerate(A)})
    for r_file in ["R3.npy", "R3.npz"]:
        problem = {
            **inline(mdp),
            "transition_matrices": {"file": "P.npy"},
            "rewards": {"file": r_file},
        }
        model = model_of(problem)
        np.testing.assert_allclose(model.R, expected.R, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(model.P.dense(), expected.P.dense())
        assert (model.outcomes is None) == (expected.outcomes is None)


def forest_spec(
    tmp_path: Path, matrices: str = "{file: P.npy}", rewards: str = "{file: R.npy}"
) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(
        "problem:\n"
        "  kind: tabular\n"
        "  states: [young, middle, old]\n"
        "  actions: [wait, cut]\n"
        "  discount: 0.96\n"
        f"  transition_matrices: {matrices}\n"
        f"  rewards: {rewards}\n",
        encoding="utf-8",
    )
    return path


@pytest.fixture
def runner(monkeypatch) -> CliRunner:
    monkeypatch.delenv("RLCLI_DEBUG", raising=False)
    return CliRunner()


def test_paths_are_relative_to_the_spec_file(
    tmp_path: Path, runner: CliRunner, monkeypatch
) -> None:
    (tmp_path / "data").mkdir()
    np.save(tmp_path / "data" / "P.npy", P)
    np.savetxt(tmp_path / "R.csv", R, delimiter=",")
    spec = forest_spec(tmp_path, "{file: data/P.npy}", "{file: R.csv}")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    result = runner.invoke(app, ["solve", str(spec), "--json"])
    assert result.exit_code == 0, result.output
    values = json.loads(result.stdout)["values"]
    np.testing.assert_allclose(values, [74.6496, 78.1056, 82.1056], atol=1e-8)
    (tmp_path / "abs").mkdir()
    np.save(tmp_path / "abs" / "P.npy", P)
    spec = forest_spec(tmp_path, f"{{file: {tmp_path / 'abs' / 'P.npy'}}}", "{file: R.csv}")
    assert runner.invoke(app, ["validate", str(spec)]).exit_code == 0


def write(tmp_path: Path, name: str, content: Any) -> None:
    path = tmp_path / name
    if isinstance(content, str) and content == "dir":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    elif name.endswith(".npz"):
        np.savez(path, **content)
    elif name.endswith(".csv"):
        np.savetxt(path, content, delimiter=",")
    else:
        np.save(path, content, allow_pickle=True)


def with_entry(array: np.ndarray, index: tuple[int, ...], row: Any) -> np.ndarray:
    out = array.copy()
    out[index] = row
    return out


M_KEY = "6:25: problem.transition_matrices.file"  # where `file` is on the line of each key
R_KEY = "7:13: problem.rewards.file"
# (files, transition_matrices, rewards, expected "LINE:COL: path: message" lines)
CASES: dict[str, tuple[dict[str, Any], str, str, list[str]]] = {
    "missing file": (
        {"R.npy": R},
        "{file: nope.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: nope.npy: no such file"],
    ),
    "missing rewards file": (
        {"P.npy": P},
        "{file: P.npy}",
        "{file: R/none.csv}",
        [f"{R_KEY}: R/none.csv: no such file"],
    ),
    "unreadable": (
        {"P.npy": b"not an array", "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: cannot read it as .npy"],
    ),
    "pickled objects": (
        {"P.npy": np.array([{}], dtype=object), "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: holds Python objects; expected real numbers"],
    ),
    "booleans": (
        {"P.npy": P > 0, "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: holds bool values; expected real numbers"],
    ),
    "a directory": (
        {"P.npy": "dir", "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: is a directory"],
    ),
    "wrong shape": (
        {"P.npy": P[0], "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: array is 3×3, expected 2×3×3 (actions × states × next states)"],
    ),
    "not finite": (
        {"P.npy": with_entry(P, (1, 2, 0), np.nan), "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [
            f"{M_KEY}: P.npy: action 'cut', state 'old', next state 'young' is nan; entries must be finite numbers"
        ],
    ),
    "negative": (
        {"P.npy": with_entry(P, (0, 0), [1.2, -0.2, 0.0]), "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [
            f"{M_KEY}: P.npy: action 'wait', state 'young', next state 'middle': probability -0.2 is negative"
        ],
    ),
    "row sum": (
        {"P.npy": with_entry(P, (0, 1), [0.1, 0.0, 0.87]), "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npy: action 'wait', state 'middle': probabilities sum to 0.97, expected 1"],
    ),
    "zero row": (
        {"P.npy": with_entry(P, (1, 2), 0.0), "R.npy": R},
        "{file: P.npy}",
        "{file: R.npy}",
        [
            f"{M_KEY}: P.npy: action 'cut', state 'old': no transition probabilities (the row is all zeros)"
        ],
    ),
    "npz unknown action": (
        {"P.npz": {"wait": P[0], "cutt": P[1]}, "R.npy": R},
        "{file: P.npz}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npz: array 'cutt' is not an action; did you mean 'cut'?"],
    ),
    "npz missing action": (
        {"P.npz": {"wait": P[0]}, "R.npy": R},
        "{file: P.npz}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npz: no array for action 'cut'"],
    ),
    "npz wrong shape": (
        {"P.npz": {"wait": P[0][:2, :2], "cut": P[1]}, "R.npy": R},
        "{file: P.npz}",
        "{file: R.npy}",
        [f"{M_KEY}: P.npz: array 'wait': array is 2×2, expected 3×3 (states × next states)"],
    ),
    "csv for two actions": (
        {"P.csv": P[0], "R.npy": R},
        "{file: P.csv}",
        "{file: R.npy}",
        [f"{M_KEY}: P.csv: a CSV file holds one matrix, and there are 2 actions"],
    ),
    "csv not numbers": (
        {"P.npy": P, "R.csv": "0, 0\n0, one\n4, 2\n"},
        "{file: P.npy}",
        "{file: R.csv}",
        [f"{R_KEY}: R.csv: line 2, column 2: expected a number"],
    ),
    "rewards wrong shape": (
        {"P.npy": P, "R.npy": R.T},
        "{file: P.npy}",
        "{file: R.npy}",
        [
            f"{R_KEY}: R.npy: array is 2×3, expected 3×2 (r(x, u): states × actions) or 2×3×3 (r(x, u, x'): actions × states × next states)"
        ],
    ),
    "rewards not finite": (
        {"P.npy": P, "R.csv": "0, 0\n0, 1\n4, inf\n"},
        "{file: P.npy}",
        "{file: R.csv}",
        [f"{R_KEY}: R.csv: state 'old', action 'cut' is inf; entries must be finite numbers"],
    ),
    "rewards npz mixed forms": (
        {"P.npy": P, "R.npz": {"wait": R[:, 0], "cut": np.zeros((3, 3))}},
        "{file: P.npy}",
        "{file: R.npz}",
        [f"{R_KEY}: R.npz: give every action's rewards in the same form"],
    ),
    "both files at once": (
        {"P.npy": with_entry(P, (0, 1), [0.5, 0.0, 0.4]), "R.npy": R[:2]},
        "{file: P.npy}",
        "{file: R.npy}",
        [
            f"{M_KEY}: P.npy: action 'wait', state 'middle': probabilities sum to 0.9, expected 1",
            f"{R_KEY}: R.npy: array is 2×2, expected 3×2",
        ],
    ),
    "unknown key": (
        {},
        "{file: P.npy, shape: 3}",
        "{}",
        ["6:38: problem.transition_matrices.shape: unknown key 'shape' (expected one of: file)"],
    ),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
@pytest.mark.parametrize("command", ["validate", "solve"])
def test_a_bad_file_is_a_located_error(
    case: str, command: str, tmp_path: Path, runner: CliRunner, monkeypatch
) -> None:
    files, matrices, rewards, expected = CASES[case]
    for name, content in files.items():
        write(tmp_path, name, content)
    forest_spec(tmp_path, matrices, rewards)
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, [command, "spec.yaml"])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.splitlines()
    for want in expected:
        assert any(line.startswith(f"spec.yaml:{want}") for line in lines), (want, result.stderr)
    for line in lines:
        assert re.match(r"spec\.yaml:\d+:\d+: problem\.", line), line


def test_many_bad_rows_are_counted_not_all_listed(
    tmp_path: Path, runner: CliRunner, monkeypatch
) -> None:
    n = 40
    P_bad = np.full((1, n, n), 0.5 / n)  # every row sums to 0.5
    np.save(tmp_path / "P.npy", P_bad)
    (tmp_path / "spec.yaml").write_text(
        f"problem: {{kind: tabular, states: {n}, actions: 1, discount: 0.9,\n"
        "          transition_matrices: {file: P.npy}}\n",
        encoding="utf-8",
    )
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["validate", "spec.yaml"])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 11, result.stderr
    assert lines[-1].endswith("P.npy: ... and 30 more rows that do not sum to 1"), lines[-1]
    assert all(
        line.startswith("spec.yaml:2:33: problem.transition_matrices.file: ") for line in lines
    )


def test_a_state_or_action_named_file_is_still_inline(tmp_path: Path) -> None:
    problem = {
        "kind": "tabular",
        "states": ["file", "other"],
        "actions": ["go"],
        "discount": 0.9,
        "transitions": {"file": {"go": {"other": 1.0}}, "other": {"go": {"file": 1.0}}},
        "rewards": {"file": {"go": 1.0}},
    }
    model = model_of(problem)
    np.testing.assert_array_equal(model.R, [[1.0, 0.0]])
    matrices = {**problem, "actions": ["file"], "transitions": None, "rewards": {}}
    matrices["transition_matrices"] = {"file": [[0.0, 1.0], [1.0, 0.0]]}
    del matrices["transitions"]
    np.testing.assert_array_equal(model_of(matrices).P.dense(), model.P.dense())


def test_the_schema_shows_the_file_form(runner: CliRunner) -> None:
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    defs = schema["$defs"]
    props = defs["TabularProblem"]["properties"]
    assert defs["ArrayFile"]["required"] == ["file"]
    assert {"$ref": "#/$defs/ArrayFile"} in props["rewards"]["oneOf"]
    (matrices,) = [b for b in props["transition_matrices"]["anyOf"] if "oneOf" in b]
    assert {"$ref": "#/$defs/ArrayFile"} in matrices["oneOf"]


def test_the_shipped_example_reads_its_files() -> None:
    root = Path(__file__).resolve().parent.parent / "specs"
    spec = root / "tabular_files.yaml"
    text = yaml.safe_load(spec.read_text(encoding="utf-8"))
    assert text["problem"]["transition_matrices"] == {"file": "tabular_files_P.npz"}
    same_model(build_model(load(spec)), build_model(load(root / "tabular_matrices.yaml")))


# --- files from whoever wrote the spec: read bounded, never echoed -----------------------------


def hostile(tmp_path: Path, runner: CliRunner, monkeypatch, name: str) -> list[str]:
    """``validate`` of the forest spec whose transitions are the file ``name``: exit 2, no
    traceback, every line located; the stderr lines."""
    np.save(tmp_path / "R.npy", R)
    forest_spec(tmp_path, f"{{file: {name}}}", "{file: R.npy}")
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["validate", "spec.yaml"])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and "error:" not in result.stderr
    lines = result.stderr.splitlines()
    assert lines and all(line.startswith("spec.yaml:6:25: problem.") for line in lines), lines
    return lines


def test_a_file_s_contents_never_appear_in_an_error(tmp_path: Path, runner: CliRunner,
                                                     monkeypatch) -> None:
    """A .csv that is some other text file (a symlink to /proc/self/environ leaked a CI
    secret through numpy's "could not convert string ..."): the message says where and what,
    never the bytes."""
    (tmp_path / "P.csv").write_text("0.5, 0.5\nGITHUB_TOKEN=ghp_secret, 1\n", encoding="utf-8")
    lines = hostile(tmp_path, runner, monkeypatch, "P.csv")
    assert all("secret" not in line and "GITHUB" not in line for line in lines), lines
    assert any("line 2, column 1: expected a number" in line for line in lines), lines


def test_a_device_is_refused_without_reading_it(tmp_path: Path, runner: CliRunner,
                                                monkeypatch) -> None:
    """/dev/zero behind a .csv or .npy name would be read until memory runs out."""
    for name in ("P.csv", "P.npy"):
        (tmp_path / name).unlink(missing_ok=True)
        (tmp_path / name).symlink_to("/dev/zero")
        lines = hostile(tmp_path, runner, monkeypatch, name)
        assert any("is not a regular file" in line for line in lines), lines


def test_sizes_are_checked_before_the_data_is_read(tmp_path: Path, runner: CliRunner,
                                                   monkeypatch) -> None:
    """A .npy header claiming 2×10⁵×10⁵ entries, a .npz member that decompresses to 3.2 GB (here
    a 2000×2000 zero matrix, 20 kB compressed) and a long .csv are refused from their headers,
    the zip directory and a bounded read: more entries than 2 actions × 3² states can use."""
    with (tmp_path / "P.npy").open("wb") as f:
        np.lib.format.write_array_header_1_0(
            f, {"descr": "<f8", "fortran_order": False, "shape": (2, 10**5, 10**5)})
    lines = hostile(tmp_path, runner, monkeypatch, "P.npy")
    assert any("array is 2×100000×100000, more entries" in line for line in lines), lines

    np.savez_compressed(tmp_path / "P.npz", wait=np.zeros((2000, 2000)), cut=P[1])
    lines = hostile(tmp_path, runner, monkeypatch, "P.npz")
    assert any("the archive, decompressed, is larger than" in line for line in lines), lines

    (tmp_path / "P.csv").write_text("0.5, 0.5, 0\n" * 100_000, encoding="utf-8")
    lines = hostile(tmp_path, runner, monkeypatch, "P.csv")
    assert any("the file is larger than" in line for line in lines), lines


@pytest.mark.parametrize("content", [b"PK\x03\x04 truncated", b"not a zip at all"])
def test_a_broken_npz_is_a_located_error(tmp_path: Path, runner: CliRunner, monkeypatch,
                                         content: bytes) -> None:
    (tmp_path / "P.npz").write_bytes(content)
    lines = hostile(tmp_path, runner, monkeypatch, "P.npz")
    assert any("cannot read it as .npz (BadZipFile)" in line for line in lines), lines


def test_an_npz_member_that_is_not_an_npy_is_a_located_error(tmp_path: Path, runner: CliRunner,
                                                             monkeypatch) -> None:
    import zipfile

    with zipfile.ZipFile(tmp_path / "P.npz", "w") as archive:
        archive.writestr("wait.npy", b"GITHUB_TOKEN=ghp_secret")
        archive.writestr("cut.npy", b"x")
    lines = hostile(tmp_path, runner, monkeypatch, "P.npz")
    assert any("cannot read it as .npz (ValueError)" in line for line in lines), lines
    assert all("secret" not in line for line in lines), lines


@pytest.mark.parametrize(("content", "message"), [
    ("# only a comment\n\n", "holds no numbers"),
    ("0.5, 0.5\n0.5\n", "line 2 has 1 numbers, the first row 2"),
    (b"0.5, \xff\n", "is not UTF-8 text (byte 6)"),
])
def test_a_csv_without_a_matrix_says_why(tmp_path: Path, runner: CliRunner, monkeypatch,
                                         content: str | bytes, message: str) -> None:
    path = tmp_path / "P.csv"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    lines = hostile(tmp_path, runner, monkeypatch, "P.csv")
    assert any(message in line for line in lines), lines
    assert not any("Warning" in line for line in lines), lines


def test_an_encrypted_npz_member_is_a_located_error(tmp_path: Path, runner: CliRunner,
                                                    monkeypatch) -> None:
    """zipfile raises RuntimeError for an encrypted member (NotImplementedError for an unknown
    compression method), neither of which is a BadZipFile."""
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name, matrix in zip(ACTIONS, P, strict=True):
            member = io.BytesIO()
            np.save(member, matrix)
            archive.writestr(f"{name}.npy", member.getvalue())
    data = bytearray(buffer.getvalue())
    data[6] |= 1  # the "encrypted" flag, in the first local header and in its directory entry
    data[data.find(b"PK\x01\x02") + 8] |= 1
    (tmp_path / "P.npz").write_bytes(bytes(data))
    lines = hostile(tmp_path, runner, monkeypatch, "P.npz")
    assert any("cannot read it as .npz (RuntimeError)" in line for line in lines), lines
