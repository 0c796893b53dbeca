"""Reading spec files: YAML with a map from every node to its line and column.

This is the only module that knows YAML. It builds plain Python data from the composed node
graph itself (rather than ``yaml.safe_load``) so that it can remember where every value came
from, refuse duplicate keys, and stop alias expansion before it blows up memory.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import yaml

from .errors import Issue, Path, SpecError, dotted, format_issue

# An alias re-uses a node; expanding aliases can turn a small file into a huge document
# ("billion laughs"). Beyond this many values constructed *through aliases* we refuse.
MAX_ALIAS_EXPANSION = 100_000
# Collections inside collections: the deepest spec format (time-varying LQR matrices, a tabular
# `outcomes` list) nests 5 levels, and every level costs a few Python frames in PyYAML's
# recursive composer, in our builder and in validation; 100 is 20 times what a spec needs and
# far below Python's recursion limit (1000 frames; the composer alone fails near 450 levels).
MAX_DEPTH = 100
# YAML 1.1 (PyYAML) reads `1e-8` as a string; YAML 1.2 and every user read it as a number.
_FLOAT_12 = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)")
_STR_TAG, _MAP_TAG, _SEQ_TAG = (f"tag:yaml.org,2002:{t}" for t in ("str", "map", "seq"))


@dataclass
class Source:
    """Where a document came from, and the position of each of its values."""

    name: str
    positions: dict[Path, tuple[int, int]] = field(default_factory=dict)
    key_positions: dict[Path, tuple[int, int]] = field(default_factory=dict)
    overrides: dict[Path, str] = field(default_factory=dict)

    def locate(self, path: Path, *, key: bool = False) -> str:
        """``FILE:LINE:COL`` of the deepest known node on ``path`` (the key itself if ``key``)."""
        for n in range(len(path), -1, -1):
            prefix = path[:n]
            if prefix in self.overrides:
                return self.overrides[prefix]
            table = self.key_positions if key and n == len(path) else self.positions
            if prefix in table:
                line, col = table[prefix]
                return f"{self.name}:{line}:{col}"
        return self.name

    def error(self, issues: list[Issue]) -> SpecError:
        """A ``SpecError`` whose lines carry this source's locations."""
        lines = [format_issue(i, self.locate(i.path, key=i.key)) for i in issues]
        return SpecError(issues, lines=lines)


def _too_deep(name: str, mark: Any, path: Path = ()) -> SpecError:
    """The error for a node nested inside more than ``MAX_DEPTH`` collections, at that node."""
    msg = f"nesting deeper than {MAX_DEPTH} levels; a spec needs only a few"
    return SpecError(
        [Issue(path, msg)], lines=[f"{name}:{mark.line + 1}:{mark.column + 1}: {msg}"]
    )


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing to compose nodes nested deeper than ``MAX_DEPTH`` (its
    composer is recursive: a document of 5000 nested ``[`` would raise ``RecursionError``)."""

    def __init__(self, text: str, name: str):
        super().__init__(text)
        self.name = name
        self.depth = 0  # collections enclosing the node being composed

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.depth > MAX_DEPTH:
            raise _too_deep(self.name, self.peek_event().start_mark)
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


def did_you_mean(name: str, choices: Any) -> str:
    """`` did you mean 'x'?`` when a close name exists, else an empty string."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


class _Builder:
    """Turns a composed YAML node graph into dicts/lists/scalars, recording positions."""

    def __init__(self, loader: yaml.SafeLoader, source: Source):
        self.loader = loader
        self.source = source
        self.seen: set[int] = set()
        self.expanded = 0

    def build(self, node: yaml.Node, path: Path) -> Any:
        if len(path) > MAX_DEPTH:  # nodes re-used through aliases can nest deeper than composed
            raise _too_deep(self.source.name, node.start_mark, path)
        self.source.positions[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if id(node) in self.seen:  # reached again through an alias
            self.expanded += 1
            if self.expanded > MAX_ALIAS_EXPANSION:
                raise self.source.error(
                    [
                        Issue(
                            path,
                            f"aliases expand into more than {MAX_ALIAS_EXPANSION} values; "
                            "write the document out instead",
                        )
                    ]
                )
        self.seen.add(id(node))
        if isinstance(node, yaml.MappingNode | yaml.SequenceNode):
            expected = _MAP_TAG if isinstance(node, yaml.MappingNode) else _SEQ_TAG
            if node.tag != expected:
                line, col = node.start_mark.line + 1, node.start_mark.column + 1
                msg = f"invalid YAML: unsupported tag {node.tag!r}"
                raise SpecError(
                    [Issue(path, msg)], lines=[f"{self.source.name}:{line}:{col}: {msg}"]
                )
            if isinstance(node, yaml.MappingNode):
                return self._mapping(node, path)
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        if node.tag == _STR_TAG and node.style is None and _FLOAT_12.fullmatch(node.value):
            return float(node.value)
        return self.loader.construct_object(node, deep=True)

    def _mapping(self, node: yaml.MappingNode, path: Path) -> dict[Any, Any]:
        self.loader.flatten_mapping(node)  # YAML merge keys (<<)
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = self.loader.construct_object(key_node, deep=True)
            if isinstance(key, (list, dict)):
                raise self.source.error([Issue(path, "mapping keys must be plain names")])
            key_path = (*path, key if isinstance(key, int | str) else str(key))
            pos = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
            if key in out:
                first = self.source.key_positions[key_path]
                raise SpecError(
                    [Issue(key_path, "duplicate key")],
                    lines=[
                        f"{self.source.name}:{pos[0]}:{pos[1]}: {dotted(key_path)}: "
                        f"duplicate key (first defined at line {first[0]})"
                    ],
                )
            self.source.key_positions[key_path] = pos
            out[key] = self.build(value_node, key_path)
        return out


def parse_yaml(text: str, name: str) -> tuple[Any, Source]:
    """Parse one YAML document, returning its data and a ``Source`` with positions."""
    source = Source(name)
    try:
        loader = _Loader(text, name)
    except yaml.reader.ReaderError as exc:  # the reader checks every character up front
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        msg = f"invalid YAML: unacceptable character U+{exc.character:04X} ({exc.reason})"
        raise SpecError([Issue((), msg)], lines=[f"{name}:{line}:{col}: {msg}"]) from None
    try:
        node = loader.get_single_node()
        if node is None:
            return None, source
        return _Builder(loader, source).build(node, ()), source
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        what = " ".join(str(p) for p in (exc.context, exc.problem) if p)
        raise SpecError(
            [Issue((), f"invalid YAML: {what}")], lines=[f"{where}: invalid YAML: {what}"]
        ) from None
    except yaml.YAMLError as exc:
        raise SpecError(
            [Issue((), f"invalid YAML: {exc}")], lines=[f"{name}: invalid YAML: {exc}"]
        ) from None
    finally:
        loader.dispose()


def read_text(path: FilePath) -> str:
    """The file's text; clear errors for missing, unreadable or non-UTF-8 files."""
    name = str(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SpecError([Issue((), "no such file")], lines=[f"{name}: no such file"]) from None
    except IsADirectoryError:
        raise SpecError(
            [Issue((), "is a directory, not a spec file")],
            lines=[f"{name}: is a directory, not a spec file"],
        ) from None
    except OSError as exc:
        raise SpecError(
            [Issue((), f"cannot read: {exc.strerror}")],
            lines=[f"{name}: cannot read: {exc.strerror}"],
        ) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        msg = f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the spec as UTF-8"
        raise SpecError([Issue((), msg)], lines=[f"{name}:{line}:{col}: {msg}"]) from None


def load_document(text: str, name: str) -> tuple[dict[str, Any], Source]:
    """A spec document: a non-empty YAML mapping."""
    data, source = parse_yaml(text, name)
    if data is None:
        msg = "the file is empty; a spec is a mapping with a 'problem' key"
        raise SpecError([Issue((), msg)], lines=[f"{name}:1:1: {msg}"])
    if not isinstance(data, dict):
        kind = type(data).__name__
        raise source.error(
            [Issue((), f"a spec must be a YAML mapping with a 'problem' key, not a {kind}")]
        )
    return data, source


def parse_override(text: str) -> tuple[Path, Any]:
    """``solver.tolerance=1e-10`` -> (("solver", "tolerance"), 1e-10); the value is YAML."""
    key, sep, raw = text.partition("=")
    path = tuple(p for p in key.strip().split("."))
    if not sep or not all(path):
        raise SpecError(
            [
                Issue(
                    (),
                    f"--set {text!r}: expected KEY=VALUE with a dotted KEY, "
                    "e.g. --set problem.discount=0.99",
                )
            ],
            lines=[
                f"--set {text}: expected KEY=VALUE with a dotted KEY, e.g. "
                "--set problem.discount=0.99"
            ],
        )
    try:
        value = parse_yaml(raw, f"--set {text}")[0] if raw.strip() else None
    except SpecError as exc:
        raise SpecError(exc.issues, lines=[f"--set {text}: value is not valid YAML"]) from None
    return path, value


def apply_overrides(data: dict[str, Any], source: Source, overrides: list[str]) -> None:
    """Set each dotted key (creating mappings on the way); positions point at the flag."""
    for text in overrides:
        path, value = parse_override(text)
        node: Any = data
        for i, part in enumerate(path[:-1]):
            child = node.get(part) if isinstance(node, dict) else None
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                raise SpecError(
                    [Issue(path, "cannot set a key inside a value that is not a mapping")],
                    lines=[f"--set {text}: {dotted(path[: i + 1])} is not a mapping"],
                )
            node = child
        node[path[-1]] = value
        source.overrides[path] = f"--set {text.strip()}"


def load_spec_file(
    path: str | FilePath, overrides: list[str] | None = None
) -> tuple[dict[str, Any], Source]:
    """Read, parse and override a spec file. Raises ``SpecError`` with located messages."""
    path = FilePath(path)
    data, source = load_document(read_text(path), str(path))
    apply_overrides(data, source, overrides or [])
    return data, source
