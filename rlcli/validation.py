"""Pydantic's validation errors as ``Issue``s at paths into the user's document.

Pydantic's ``loc`` paths also hold union tags and branch names (``problem.tabular.states.int``);
we keep only the steps that exist in the document, phrase the common errors in the user's
terms, and add "did you mean" for unknown keys, kinds, algorithms and literal values.
"""

from __future__ import annotations

import re
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from .errors import Issue, did_you_mean

TAGS = ("kind", "algorithm")


def issues_from(error: ValidationError, data: Any, root: type[BaseModel]) -> list[Issue]:
    issues: dict[tuple[Any, ...], list[str]] = {}
    about_keys: set[tuple[Any, ...]] = set()
    for e in error.errors(include_url=False):
        path = _document_path(e["loc"], data, keep_last=e["type"] == "missing")
        if e["type"] in ("union_tag_invalid", "union_tag_not_found"):  # point at the tag itself
            path = (*path, str((e.get("ctx") or {}).get("discriminator", "")).strip("'"))
        message = _message(e, path, data, root)
        seen = issues.setdefault(path, [])
        if message not in seen:
            seen.append(message)
        if e["loc"][-1:] == ("[key]",) or e["type"] == "extra_forbidden":  # about the key
            about_keys.add(path)
    return [
        Issue(
            path,
            " or ".join(msgs) if len(msgs) > 1 else msgs[0],
            key=msgs[0].startswith("unknown key") or path in about_keys,
        )
        for path, msgs in issues.items()
    ]


def _document_path(loc: tuple[Any, ...], data: Any, keep_last: bool) -> tuple[Any, ...]:
    path: list[Any] = []
    node = data
    for i, step in enumerate(loc):
        last = i == len(loc) - 1
        if (isinstance(node, dict) and step in node) or (
            isinstance(node, list) and isinstance(step, int) and 0 <= step < len(node)
        ):
            path.append(step)
            node = node[step]
        elif last and keep_last:
            path.append(step)
        # else: a union tag or branch name pydantic inserted; not part of the document
    return tuple(path)


def _message(e: Any, path: tuple[Any, ...], data: Any, root: type[BaseModel]) -> str:
    kind, ctx, value = e["type"], e.get("ctx") or {}, e.get("input")
    if kind == "missing":
        return "required key is missing"
    if kind == "extra_forbidden":
        misplaced = getattr(model_at(root, path[:-1], data), "misplaced_keys", {})
        if path[-1] in misplaced:  # a key of another form of this section, and what to do
            return str(misplaced[path[-1]])
        known = fields_at(root, path[:-1], data)
        return f"unknown key '{path[-1]}'{did_you_mean(path[-1], known)}" + (
            f" (expected one of: {', '.join(known)})"
            if known and not did_you_mean(path[-1], known)
            else ""
        )
    if kind == "union_tag_invalid":
        tags = re.findall(r"'([^']+)'", ctx.get("expected_tags", ""))
        return (
            f"unknown {ctx.get('discriminator', '').strip(chr(39))} '{ctx.get('tag')}'"
            f"{did_you_mean(ctx.get('tag'), tags)} (one of: {', '.join(tags)})"
        )
    if kind == "union_tag_not_found":
        tag = ctx.get("discriminator", "").strip("'")
        return f"'{tag}' is required"
    if kind == "literal_error":
        options = re.findall(r"'([^']+)'", ctx.get("expected", ""))
        return (
            f"{value!r} is not allowed{did_you_mean(value, options)} (one of: {', '.join(options)})"
        )
    if kind == "value_error":
        return str(ctx.get("error", e["msg"]))
    msg = str(e["msg"])
    return msg[0].lower() + msg[1:]


def fields_at(root: type[BaseModel], path: tuple[Any, ...], data: Any) -> list[str]:
    """The keys the model at ``path`` accepts (for "did you mean" on an unknown key)."""
    model = model_at(root, path, data)
    return [] if model is None else list(model.model_fields)


def model_at(root: type[BaseModel], path: tuple[Any, ...], data: Any) -> type[BaseModel] | None:
    """The model that validates the mapping at ``path`` (None: not a model there). A model's
    ``misplaced_keys`` (key -> message) words the keys that belong to another form of it."""
    tp: Any = root
    node = data
    for step in (*path, None):
        tp = _resolve(tp, node)
        if step is None:
            break
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            field = tp.model_fields.get(step)
            if field is None:
                return None
            tp = field.annotation
        else:
            origin, args = typing.get_origin(tp), typing.get_args(tp)
            if origin is dict:
                tp = args[1]
            elif origin is list:
                tp = args[0]
            else:
                return None
        node = (
            node.get(step)
            if isinstance(node, dict)
            else (
                node[step]
                if isinstance(node, list) and isinstance(step, int) and step < len(node)
                else None
            )
        )
    return tp if isinstance(tp, type) and issubclass(tp, BaseModel) else None


def _unannotated(tp: Any) -> Any:
    while typing.get_origin(tp) is typing.Annotated:  # e.g. a tagged union member
        tp = typing.get_args(tp)[0]
    return tp


def _members(tp: Any) -> list[Any]:
    """The types of a union other than None, nested unions and Annotated members flattened."""
    out = []
    for a in map(_unannotated, typing.get_args(tp)):
        if typing.get_origin(a) in (typing.Union, types.UnionType):
            out += _members(a)
        elif a is not type(None):
            out.append(a)
    return out


def _resolve(tp: Any, node: Any) -> Any:
    """Unwrap Annotated and Optional; pick a discriminated union's branch by the node's tag."""
    while typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        members = _members(tp)
        models = [a for a in members if isinstance(a, type) and issubclass(a, BaseModel)]
        if isinstance(node, dict):
            for model in models:
                for tag in TAGS:
                    field = model.model_fields.get(tag)
                    if field is not None and node.get(tag) in typing.get_args(field.annotation):
                        return model
            if len(models) == 1:
                return models[0]
            for a in members:
                if typing.get_origin(a) is dict:
                    return a
        if isinstance(node, list):
            for a in members:
                if typing.get_origin(a) is list:
                    return a
        return members[0] if len(members) == 1 else tp
    return tp
