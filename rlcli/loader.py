"""Reading spec files: YAML with a map from every node to its line and column.

This is the only module that knows YAML. It builds plain Python data from the composed node
graph itself (rather than ``yaml.safe_load``) so that it can remember where every value came
from, refuse duplicate keys, and stop alias expansion before it blows up memory.
"""

from __future__ import annotations

import gc
import os
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import yaml

from .errors import CONTROL, Issue, Path, SpecError, dotted, format_issue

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
# Scalar tags built by calling their constructor directly (construct_object would also cache
# every node it builds, which costs memory on a spec with millions of entries).
_SCALAR_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in ("int", "float", "bool", "null"))
_INT_TAG, _FLOAT_TAG = "tag:yaml.org,2002:int", "tag:yaml.org,2002:float"

# libyaml's composer (PyYAML's C extension) builds the same node graph, with the same marks, as
# PyYAML's pure-Python one, ~10x faster. RLCLI_PURE_YAML=1 (or setting this False) forces the
# pure-Python composer, for comparison and tests.
USE_LIBYAML = bool(getattr(yaml, "__with_libyaml__", False)) and not os.environ.get(
    "RLCLI_PURE_YAML"
)
# A YAML error found by libyaml is reported with PyYAML's own (more precise) wording when the
# document is small enough to parse again quickly with the pure-Python parser.
_REPARSE_ERRORS_BELOW = 1_000_000


@contextmanager
def _no_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: a spec with millions of entries creates millions of
    nodes that all stay alive, and each collection would walk all of them again (4x the time
    of composing with libyaml). Nothing built here is cyclic garbage."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


class _Resolve:
    """PyYAML's resolver for the safe loader, without its per-node overhead: the implicit
    resolvers by first character are joined once, and the path resolvers, which the safe loader
    has none of, are skipped (every node of a big spec goes through these three methods)."""

    _by_first: dict[str, tuple[tuple[str, re.Pattern[str]], ...]]
    _wildcard: tuple[tuple[str, re.Pattern[str]], ...]

    def __init_subclass__(cls) -> None:
        resolvers = cls.yaml_implicit_resolvers  # type: ignore[attr-defined]
        assert not cls.yaml_path_resolvers  # type: ignore[attr-defined]
        cls._wildcard = tuple(resolvers.get(None, []))
        cls._by_first = {c: (*r, *cls._wildcard) for c, r in resolvers.items() if c is not None}

    def resolve(self, kind: Any, value: Any, implicit: Any) -> Any:
        if kind is yaml.ScalarNode:
            if implicit[0]:
                for tag, regexp in self._by_first.get(value[:1], self._wildcard):
                    if regexp.match(value):
                        return tag
            return _STR_TAG
        return super().resolve(kind, value, implicit)  # type: ignore[misc]

    def descend_resolver(self, current_node: Any, current_index: Any) -> None:
        pass

    def ascend_resolver(self) -> None:
        pass


class _PureLoader(_Resolve, yaml.SafeLoader):
    """PyYAML's pure-Python loader, refusing to compose nodes nested deeper than ``MAX_DEPTH``
    (its composer is recursive: 5000 nested ``[`` would raise ``RecursionError``)."""

    depth = 0  # collections enclosing the node being composed

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.depth > MAX_DEPTH:
            raise _TooDeep(self.peek_event().start_mark)
        self.depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


class _TooDeep(Exception):
    """A node nested inside more than ``MAX_DEPTH`` collections, at ``mark``."""

    def __init__(self, mark: Any, path: Path = ()):
        super().__init__()
        self.mark, self.path = mark, path

    def error(self, name: str) -> SpecError:
        msg = f"nesting deeper than {MAX_DEPTH} levels; a spec needs only a few"
        where = f"{name}:{self.mark.line + 1}:{self.mark.column + 1}"
        return SpecError([Issue(self.path, msg)], lines=[f"{where}: {msg}"])


_CLoader: Any = (
    type("_CLoader", (_Resolve, yaml.CSafeLoader), {}) if hasattr(yaml, "CSafeLoader") else None
)


def _loader(text: str, libyaml: bool) -> Any:
    return (_CLoader if libyaml else _PureLoader)(text)


def _mark(node: yaml.Node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


@dataclass
class Source:
    """Where a document came from, and the position of each of its values.

    Positions are found on demand — only when an error is reported — by composing the text
    again and walking down the path, so loading a spec keeps no table of positions.
    """

    name: str
    text: str | None = None  # the YAML text, to find positions in
    libyaml: bool = field(default_factory=lambda: USE_LIBYAML)  # which composer read it
    overrides: dict[Path, str] = field(default_factory=dict)
    _nodes: _NodeIndex | None = field(default=None, init=False, repr=False, compare=False)

    def _positions(self, path: Path) -> list[tuple[tuple[int, int], tuple[int, int] | None]]:
        """(value position, key position) of each prefix of ``path`` present in the document."""
        if self.text is None:
            return []
        if self._nodes is None:
            self._nodes = _NodeIndex(self.text, self.libyaml)
        return self._nodes.walk(path)

    def locate(self, path: Path, *, key: bool = False) -> str:
        """``FILE:LINE:COL`` of the deepest known node on ``path`` (the key itself if ``key``)."""
        found = self._positions(path)
        for n in range(len(path), -1, -1):
            prefix = path[:n]
            if prefix in self.overrides:
                return self.overrides[prefix]
            if n < len(found):
                value_pos, key_pos = found[n]
                pos = key_pos if key and n == len(path) else value_pos
                if pos is not None:
                    return f"{self.name}:{pos[0]}:{pos[1]}"
                if key and n == len(path):  # no key at the end (a list index): try the parent
                    continue
        return self.name

    def error(self, issues: list[Issue]) -> SpecError:
        """A ``SpecError`` whose lines carry this source's locations."""
        lines = [format_issue(i, self.locate(i.path, key=i.key)) for i in issues]
        return SpecError(issues, lines=lines)


class _NodeIndex:
    """The composed node graph of a document, searched by paths of constructed keys."""

    def __init__(self, text: str, libyaml: bool):
        self.loader = _loader(text, libyaml)
        try:
            with _no_gc():
                self.root = self.loader.get_single_node()
        finally:
            self.loader.dispose()
        self.keys: dict[int, dict[Any, tuple[yaml.Node, yaml.Node]]] = {}

    def walk(self, path: Path) -> list[tuple[tuple[int, int], tuple[int, int] | None]]:
        node = self.root
        if node is None:
            return []
        found: list[tuple[tuple[int, int], tuple[int, int] | None]] = [(_mark(node), None)]
        for step in path:
            if isinstance(node, yaml.MappingNode):
                pair = self._mapping(node).get(step)
                if pair is None:
                    break
                key_node, node = pair
                found.append((_mark(node), _mark(key_node)))
            elif isinstance(node, yaml.SequenceNode) and isinstance(step, int):
                if not 0 <= step < len(node.value):
                    break
                node = node.value[step]
                found.append((_mark(node), None))
            else:
                break
        return found

    def _mapping(self, node: yaml.MappingNode) -> dict[Any, tuple[yaml.Node, yaml.Node]]:
        index = self.keys.get(id(node))
        if index is None:
            self.loader.flatten_mapping(node)
            index = {}
            for key_node, value_node in node.value:
                if isinstance(key_node, yaml.ScalarNode):
                    index.setdefault(
                        _path_key(_scalar(self.loader, key_node)), (key_node, value_node)
                    )
            self.keys[id(node)] = index
        return index


def _path_key(key: Any) -> str | int:
    return key if isinstance(key, int | str) else str(key)


# An integer written with more digits than this is read as ±infinity, which every bound of the
# spec then refuses at its place (Python refuses to convert past 4300 digits at all).
_MAX_INT_DIGITS = 1000


def _scalar(loader: Any, node: yaml.ScalarNode) -> Any:
    """A scalar node's value, as PyYAML's safe constructor builds it (a mapping key, say)."""
    tag, value = node.tag, node.value
    if tag == _STR_TAG:
        return value
    if tag == _INT_TAG and len(value) > _MAX_INT_DIGITS:
        return float("-inf") if value.startswith("-") else float("inf")
    # Fast paths for the plain decimal forms, where Python reads the text exactly as PyYAML's
    # constructors do (which also handle 1_000, 0x1f, 017, 1:30, .inf and .nan).
    if tag == _FLOAT_TAG and "_" not in value and ":" not in value:
        try:
            return float(value)
        except ValueError:
            pass
    elif tag == _INT_TAG and value.isascii() and value.isdigit() and value[0] != "0":
        return int(value)
    if tag in _SCALAR_TAGS:
        return loader.yaml_constructors[tag](loader, node)
    return loader.construct_object(node, deep=True)  # timestamps, binary; refuses unknown tags


def _value(loader: Any, node: yaml.ScalarNode) -> Any:
    """A scalar node's value where a value stands: also reads YAML 1.2 numbers like ``1e-8``."""
    if node.tag == _STR_TAG and not node.style and _FLOAT_12.fullmatch(node.value):
        return float(node.value)  # plain style is None in PyYAML, '' in libyaml
    return _scalar(loader, node)


class _Builder:
    """Turns a composed YAML node graph into dicts/lists/scalars.

    Refuses duplicate keys, tags other than the standard ones on mappings and sequences, and
    alias expansion beyond ``MAX_ALIAS_EXPANSION`` values.
    """

    def __init__(self, loader: Any, source: Source):
        self.loader = loader
        self.source = source
        self.seen: set[int] = set()  # mappings and sequences built so far
        self.building: set[int] = set()  # those being built now (a recursive alias)
        self.expanded = 0
        self.duplicates: list[tuple[Issue, str]] = []  # every duplicate key, with its line

    def build(self, node: yaml.Node, path: Path, repeated: bool = False) -> Any:
        if isinstance(node, yaml.ScalarNode):
            if repeated:
                self._count_expansion(path)
            return _value(self.loader, node)
        # A mapping or sequence reached again through an alias: it and everything under it are
        # values constructed through aliases.
        if len(path) > MAX_DEPTH:  # nodes re-used through aliases can nest deeper than composed
            raise _TooDeep(node.start_mark, path)
        if id(node) in self.building:
            raise self.source.error(
                [Issue(path, "a recursive alias (a value that contains itself) is not supported")]
            )
        if id(node) in self.seen:
            repeated = True
        if repeated:
            self._count_expansion(path)
        self.seen.add(id(node))
        self.building.add(id(node))
        try:
            return self._container(node, path, repeated)
        finally:
            self.building.discard(id(node))

    def _container(self, node: yaml.Node, path: Path, repeated: bool) -> Any:
        if isinstance(node, yaml.MappingNode | yaml.SequenceNode):
            expected = _MAP_TAG if isinstance(node, yaml.MappingNode) else _SEQ_TAG
            if node.tag != expected:
                line, col = _mark(node)
                msg = f"invalid YAML: unsupported tag {node.tag!r}"
                raise SpecError(
                    [Issue(path, msg)], lines=[f"{self.source.name}:{line}:{col}: {msg}"]
                )
            if isinstance(node, yaml.MappingNode):
                return self._mapping(node, path, repeated)
            loader, scalar = self.loader, yaml.ScalarNode
            return [
                _value(loader, item)
                if type(item) is scalar and not repeated
                else self.build(item, (*path, i), repeated)
                for i, item in enumerate(node.value)
            ]
        return self.loader.construct_object(node, deep=True)

    def _count_expansion(self, path: Path) -> None:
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

    def _mapping(self, node: yaml.MappingNode, path: Path, repeated: bool) -> dict[Any, Any]:
        self.loader.flatten_mapping(node)  # YAML merge keys (<<)
        out: dict[Any, Any] = {}
        loader, scalar, intern = self.loader, yaml.ScalarNode, sys.intern
        for key_node, value_node in node.value:
            if type(key_node) is scalar:
                key = _scalar(loader, key_node)
                if type(key) is str:
                    key = intern(key)  # state and action names repeat thousands of times
            else:
                key = loader.construct_object(key_node, deep=True)
                if isinstance(key, list | dict):
                    raise self.source.error([Issue(path, "mapping keys must be plain names")])
            if key in out:  # reported (all of them, see parse_yaml); the first value is kept
                key_path = (*path, _path_key(key))
                first = next(k for k, _ in node.value if _scalar(loader, k) == key)
                line, col = _mark(key_node)
                self.duplicates.append((
                    Issue(key_path, "duplicate key"),
                    f"{self.source.name}:{line}:{col}: {dotted(key_path)}: "
                    f"duplicate key (first defined at line {_mark(first)[0]})",
                ))
                self.build(value_node, key_path, repeated)  # its own duplicates, if any
                continue
            if type(value_node) is scalar and not repeated:  # most values: no path needed
                out[key] = _value(loader, value_node)
            else:
                out[key] = self.build(value_node, (*path, _path_key(key)), repeated)
        return out


def _control_characters(data: Any, path: Path = ()) -> Iterator[Issue]:
    """An issue for each key or string value of ``data`` holding a control character, named by
    its code point (the text itself is not echoed): a spec's names, labels and descriptions are
    printed to terminals."""
    items = data.items() if isinstance(data, dict) else enumerate(data) \
        if isinstance(data, list) else ()
    for key, value in items:
        here = (*path, _path_key(key))
        for text, is_key in ((key, True), (value, False)):
            found = CONTROL.search(text) if isinstance(text, str) else None
            if found is not None:
                yield Issue(here, f"holds the control character U+{ord(found.group()):04X}; "
                                  "a spec's text must be printable", key=is_key)
        if isinstance(value, dict | list):
            yield from _control_characters(value, here)


def parse_yaml(text: str, name: str, *, libyaml: bool | None = None) -> tuple[Any, Source]:
    """Parse one YAML document, returning its data and a ``Source`` that can locate its values."""
    libyaml = USE_LIBYAML if libyaml is None else libyaml
    source = Source(name, text, libyaml=libyaml)
    try:
        loader = _loader(text, libyaml)
    except yaml.reader.ReaderError as exc:  # the pure reader checks every character up front
        raise _yaml_error(exc, name, text) from None
    try:
        with _no_gc():
            node = loader.get_single_node()
            builder = _Builder(loader, source)
            data = None if node is None else builder.build(node, ())
            del node  # free the node graph before the collector runs again
        if builder.duplicates:
            issues, lines = zip(*builder.duplicates, strict=True)
            raise SpecError(list(issues), lines=list(lines))
        # the reader refuses raw control characters; only a double-quoted escape makes one
        controls = list(_control_characters(data)) if "\\" in text else []
        if controls:
            raise source.error(controls)
        return data, source
    except _TooDeep as exc:
        raise exc.error(name) from None
    except RecursionError:
        msg = "invalid YAML: nested too deeply"
        raise SpecError([Issue((), msg)], lines=[f"{name}: {msg}"]) from None
    except yaml.YAMLError as exc:
        loader.dispose()
        if libyaml and len(text) < _REPARSE_ERRORS_BELOW:
            try:  # the same error as the pure-Python parser words it
                parse_yaml(text, name, libyaml=False)
            except SpecError as pure:
                raise pure from None
        raise _yaml_error(exc, name, text) from None
    finally:
        loader.dispose()


def _yaml_error(exc: yaml.YAMLError, name: str, text: str) -> SpecError:
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML forbids, e.g. U+001A
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        msg = f"invalid YAML: unacceptable character U+{exc.character:04X} ({exc.reason})"
        return SpecError([Issue((), msg)], lines=[f"{name}:{line}:{col}: {msg}"])
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f"{name}:{mark.line + 1}:{mark.column + 1}" if mark else name
        what = " ".join(str(p) for p in (exc.context, exc.problem) if p)
        return SpecError(
            [Issue((), f"invalid YAML: {what}")], lines=[f"{where}: invalid YAML: {what}"]
        )
    return SpecError([Issue((), f"invalid YAML: {exc}")], lines=[f"{name}: invalid YAML: {exc}"])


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
