"""Turning pydantic validation errors into one readable line with a key path."""

from __future__ import annotations

import difflib
import re
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from simnet.yamlsource import KeyPath

_SHOULD = re.compile(r"^(Input|Value|List|String|Dictionary|Tuple|Set|Data) should")


def data_path(loc: tuple[Any, ...], data: Any) -> KeyPath:
    """Map a pydantic ``loc`` onto the user's data, dropping union tags and validator names.

    Each element is kept when it indexes the data at that point; the last element is
    always kept (a missing or unknown key).
    """
    path: list[str | int] = []
    node = data
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(node, dict) and part in node:
            path.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            path.append(part)
            node = node[part]
        elif last and isinstance(part, str | int) and isinstance(node, dict):
            path.append(part)
    return tuple(path)


def _describe(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return repr(value)
    return repr(value)


def _strip_optional(tp: Any) -> list[Any]:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _strip_optional(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        out: list[Any] = []
        for arg in typing.get_args(tp):
            out += _strip_optional(arg)
        return out
    return [tp]


def _model_at(model: type[BaseModel], path: KeyPath, data: Any) -> type[BaseModel] | None:
    """The model class whose fields are the keys allowed at ``path`` (a mapping)."""
    current: Any = model
    node = data
    for part in path:
        if isinstance(part, int):
            node = node[part] if isinstance(node, list) and part < len(node) else None
            args = typing.get_args(current)
            current = args[0] if args else None
        else:
            if not (isinstance(current, type) and issubclass(current, BaseModel)):
                return None
            field = current.model_fields.get(part)
            if field is None:
                return None
            node = node.get(part) if isinstance(node, dict) else None
            current = field.annotation
        current = _pick_union_member(current, node)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _pick_union_member(tp: Any, node: Any) -> Any:
    members = _strip_optional(tp)
    if len(members) == 1:
        return members[0]
    models = [m for m in members if isinstance(m, type) and issubclass(m, BaseModel)]
    kind = node.get("kind") if isinstance(node, dict) else None
    for m in models:
        field = m.model_fields.get("kind")
        if field is not None and kind in typing.get_args(field.annotation):
            return m
    if models and kind is None:
        for m in models:  # the member whose kind default applies
            field = m.model_fields.get("kind")
            if field is not None and not field.is_required():
                return m
    return models[0] if models else members[0]


def _message(err: dict[str, Any], path: KeyPath, data: Any, model: type[BaseModel]) -> str:
    etype = err["type"]
    value = err.get("input")
    if etype == "extra_forbidden":
        parent = _model_at(model, path[:-1], data)
        allowed = list(parent.model_fields) if parent is not None else []
        close = difflib.get_close_matches(str(path[-1]), allowed, n=1, cutoff=0.5)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        if allowed and not close:
            hint = f" (allowed: {', '.join(allowed)})"
        return f"unknown key{hint}"
    if etype == "missing":
        return "required key is missing"
    if etype in ("model_type", "dict_type", "model_attributes_type"):
        return f"must be a mapping (got {_describe(value)})"
    if etype == "list_type":
        return f"must be a list (got {_describe(value)})"
    if etype in ("union_tag_invalid", "union_tag_not_found"):
        from simnet.kinds import kinds_at

        ctx = err.get("ctx", {})
        expected = ", ".join(kinds_at(model, path, data)) or ctx.get("expected_tags", "")
        tag = ctx.get("tag", value)
        if etype == "union_tag_not_found" or isinstance(tag, dict):
            return f"needs a kind: one of {expected}"
        return f"unknown kind {tag!r} (expected one of {expected})"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    msg = _SHOULD.sub("must", msg).split(", unable to")[0].strip()
    msg = msg.replace(" after validation", "")
    if etype == "value_error" or isinstance(value, dict | list):
        return msg
    return f"{msg} (got {_describe(value)})"


def first_error(exc: ValidationError, data: Any, model: type[BaseModel]) -> tuple[KeyPath, str]:
    """The first error of ``exc`` as ``(key path in data, message)``; more errors are counted."""
    errors = exc.errors(include_url=False)
    err = errors[0]
    loc = tuple(err["loc"])
    if err["type"] == "not_a_number":  # raised by a model validator: the key is in ctx
        loc = (*loc, *err["ctx"]["key"])
    path = data_path(loc, data)
    message = _message(err, path, data, model)
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more error{'s' if len(errors) > 2 else ''})"
    return path, message
