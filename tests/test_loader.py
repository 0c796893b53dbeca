"""The YAML loader: libyaml's C composer and the pure-Python one read every document alike.

Same data, same FILE:LINE:COL for every value and key, same errors, for every shipped example
and every file of the malformed corpus; PyYAML's resolver and constructors give what the
loader's faster paths give; positions are found on demand.
"""

from __future__ import annotations

import gc
from pathlib import Path
from typing import Any

import pytest
import yaml

from rlcli import loader
from rlcli.errors import SpecError

ROOT = Path(__file__).resolve().parent.parent
def _utf8(path: Path) -> bool:
    try:
        path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError:  # refused before parsing (tests/malformed/not_utf8.yaml)
        return False
    return True


DOCUMENTS = [p for p in sorted((ROOT / "specs").glob("*.yaml"))
             + sorted((ROOT / "tests" / "malformed").glob("*.yaml")) if _utf8(p)]
libyaml = pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML without libyaml")


def parse(text: str, c: bool) -> tuple[Any, Any]:
    """(data, source), or the SpecError's lines."""
    try:
        return loader.parse_yaml(text, "doc.yaml", libyaml=c)
    except SpecError as exc:
        return exc.lines, None


def paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += paths(v, (*prefix, k if isinstance(k, int | str) else str(k)))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += paths(v, (*prefix, i))
    return out


@libyaml
@pytest.mark.parametrize("path", DOCUMENTS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_both_composers_read_a_document_alike(path: Path) -> None:
    text = path.read_bytes().decode("utf-8-sig")
    c_data, c_source = parse(text, True)
    py_data, py_source = parse(text, False)
    assert c_data == py_data
    if c_source is None:
        return
    for p in paths(c_data):
        for key in (False, True):
            assert c_source.locate(p, key=key) == py_source.locate(p, key=key), (p, key)


def test_positions_of_values_keys_and_missing_keys() -> None:
    text = "problem:\n  kind: forest\n  rates: [0.5, 1e-8]\n  mapping: {a: 1}\n"
    data, source = loader.parse_yaml(text, "doc.yaml")
    assert data == {"problem": {"kind": "forest", "rates": [0.5, 1e-8], "mapping": {"a": 1}}}
    assert source.locate(("problem", "kind")) == "doc.yaml:2:9"
    assert source.locate(("problem", "kind"), key=True) == "doc.yaml:2:3"
    assert source.locate(("problem", "rates", 1)) == "doc.yaml:3:16"
    assert source.locate(("problem", "rates", 1), key=True) == "doc.yaml:3:10"  # no key: the list
    assert source.locate(("problem", "mapping", "a")) == "doc.yaml:4:16"
    assert source.locate(("problem", "missing", "deeper")) == "doc.yaml:2:3"  # the deepest known
    assert source.locate(()) == "doc.yaml:1:1"
    source.overrides[("problem", "kind")] = "--set problem.kind=forest"
    assert source.locate(("problem", "kind", "x")) == "--set problem.kind=forest"


def test_positions_are_found_only_when_asked() -> None:
    _, source = loader.parse_yaml("a: {b: [1, 2]}\n", "doc.yaml")
    assert source._nodes is None  # nothing kept but the text
    assert source.locate(("a", "b", 1)) == "doc.yaml:1:12"
    assert source._nodes is not None
    assert loader.Source("<spec>").locate(("a",)) == "<spec>"  # a dict spec has no positions


@pytest.mark.parametrize("c", [pytest.param(True, marks=libyaml), False], ids=["libyaml", "pure"])
def test_the_garbage_collector_is_running_again_after_a_load(c: bool) -> None:
    assert gc.isenabled()
    loader.parse_yaml("a: [1, 2, {b: c}]\n", "doc.yaml", libyaml=c)
    assert gc.isenabled()
    with pytest.raises(SpecError):
        loader.parse_yaml("a: [1, 2\n", "doc.yaml", libyaml=c)
    assert gc.isenabled()


SCALARS = [
    "",
    "0",
    "00",
    "012",
    "0x1f",
    "0b11",
    "0o17",
    "1_000",
    "1:30",
    "190:20:30",
    "-1",
    "+1",
    "1.5",
    ".5",
    "-.5",
    "+.5",
    "0.",
    "1.",
    "1.2.3",
    "1_0.5",
    ".1_0",
    "-0.0",
    ".inf",
    "-.Inf",
    "+.INF",
    ".NaN",
    "nan",
    "inf",
    "1e5",
    "1e-8",
    "-2.5E+3",
    "1.0e+5",
    "1.0E-5",
    "yes",
    "No",
    "on",
    "OFF",
    "true",
    "False",
    "y",
    "n",
    "~",
    "null",
    "Null",
    "NULL",
    "2001-12-14",
    "2001-12-14t21:59:43.10-05:00",
    "<<",
    "=",
    "abc",
    "s3_17",
    "é",
    "1 2",
]


@pytest.mark.parametrize("value", SCALARS)
def test_the_faster_resolver_and_constructors_agree_with_pyyaml(value: str) -> None:
    """Each plain scalar gets PyYAML's tag and PyYAML's value (or error)."""
    for implicit in [(True, False), (False, True), (False, False)]:
        expected = yaml.SafeLoader("").resolve(yaml.ScalarNode, value, implicit)
        assert loader._PureLoader("").resolve(yaml.ScalarNode, value, implicit) == expected
        if loader._CLoader is not None:
            assert loader._CLoader("").resolve(yaml.ScalarNode, value, implicit) == expected
    node = yaml.ScalarNode(
        yaml.SafeLoader("").resolve(yaml.ScalarNode, value, (True, False)), value
    )
    try:
        expected_value = yaml.SafeLoader("").construct_object(node, deep=True)
    except Exception as exc:  # e.g. ValueError for 1.2.3 is not a number
        with pytest.raises(type(exc)):
            loader._scalar(loader._PureLoader(""), node)
        return
    got = loader._scalar(loader._PureLoader(""), node)
    assert type(got) is type(expected_value)
    assert got == expected_value or (got != got and expected_value != expected_value)  # NaN


BROKEN = [
    "problem:\n  kind: tabular\n  states: [a, b\n  actions: [go]\n",
    "a: 1\n b: 2\n",
    "a:\n\t- 1\n",
    "a: [1, *x]\n",
    'a: "\\q"\n',
    "a: 'x\n",
    "a: 1\n---\nb: 2\n",
    "a: !!python/object:os.system x\n",
    "a: !foo [1]\n",
    "a: 1\na: 2\n",
    "? [1, 2]\n: 3\n",
]


@libyaml
@pytest.mark.parametrize("text", BROKEN)
def test_yaml_errors_read_the_same_with_libyaml(text: str) -> None:
    """libyaml's errors in a small document are worded by PyYAML's parser, as before."""
    assert parse(text, True)[0] == parse(text, False)[0]


@libyaml
def test_a_big_document_keeps_libyamls_located_error(monkeypatch) -> None:
    monkeypatch.setattr(loader, "_REPARSE_ERRORS_BELOW", 0)  # as for a document of megabytes
    lines, _ = parse(BROKEN[0], True)
    assert len(lines) == 1 and lines[0].startswith("doc.yaml:4:10: invalid YAML: "), lines


@pytest.mark.parametrize("c", [pytest.param(True, marks=libyaml), False], ids=["libyaml", "pure"])
def test_duplicate_key_names_the_first(c: bool) -> None:
    lines, _ = parse("a: 1\nb:\n  x: 1\n  y: 2\n  x: 3\n", c)
    assert lines == ["doc.yaml:5:3: b.x: duplicate key (first defined at line 3)"]


@pytest.mark.parametrize("c", [pytest.param(True, marks=libyaml), False], ids=["libyaml", "pure"])
def test_recursion_is_a_message(c: bool) -> None:
    lines, _ = parse("a: &a [1, *a]\n", c)
    assert lines == [
        "doc.yaml:1:4: a[1]: a recursive alias (a value that contains itself) is not supported"
    ]
    lines, _ = parse("a: " + "[" * 3000 + "]" * 3000 + "\n", c)  # both composers: located
    assert lines == ["doc.yaml:1:104: nesting deeper than 100 levels; a spec needs only a few"]


def test_aliases_still_work_and_count() -> None:
    data, _ = loader.parse_yaml("x: &a {p: 1}\ny: *a\nz: [*a, *a]\n", "doc.yaml")
    assert data == {"x": {"p": 1}, "y": {"p": 1}, "z": [{"p": 1}, {"p": 1}]}
    assert data["y"] is not data["x"]  # built again, not shared
    bomb = "a: &a [" + ", ".join(["x"] * 400) + "]\nb: [" + ", ".join(["*a"] * 400) + "]\n"
    lines, _ = parse(bomb, loader.USE_LIBYAML)
    assert "aliases expand into more than 100000 values" in lines[0]


def test_the_pure_composer_can_be_chosen(monkeypatch) -> None:
    monkeypatch.setattr(loader, "USE_LIBYAML", False)
    _, source = loader.parse_yaml("a: 1\n", "doc.yaml")
    assert source.libyaml is False


@pytest.mark.parametrize("where", ["seed: {n}\nproblem: {{kind: forest}}",
                                   "problem: {{kind: forest, states: {n}}}",
                                   "problem: {{kind: forest, discount: -{n}}}"])
def test_an_integer_of_thousands_of_digits_is_a_located_error(tmp_path, where: str) -> None:
    """Python refuses to read an integer of more than 4300 digits (a ValueError that reached
    the last-resort line); past 1000 digits rlcli reads it as ±infinity, which the field's own
    bound refuses at its place."""
    from typer.testing import CliRunner

    from rlcli.cli import app

    spec = tmp_path / "spec.yaml"
    spec.write_text(where.format(n="1" + "0" * 5000) + "\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(spec)])
    assert result.exit_code == 2, result.output
    assert "error:" not in result.stderr and "Traceback" not in result.output
    assert result.stderr.startswith(f"{spec}:1:"), result.stderr
