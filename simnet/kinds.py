"""Sections with alternatives (``kind:``) under command-line overrides.

Many scenario sections are unions discriminated by ``kind`` (``network.link.loss``,
``network.topology``, ``world``, …). Two helpers make ``--set`` behave as a user expects:

- :func:`infer_kind` — a dotted ``--set network.link.loss.p=0.1`` on a scenario without a
  ``loss`` section creates ``{p: 0.1}``; the kind is filled in when exactly one kind accepts
  the keys given (all of them known, none of its required keys missing);
- :func:`switch_kind` — ``--set network.topology.kind=full`` on a ``range`` topology drops
  the keys that belong to the old kind and not to the new one (``range_m``).

:func:`kinds_at` lists the kinds allowed at a key path, for error messages.
"""

from __future__ import annotations

import types
import typing
from typing import Any

from pydantic import BaseModel

from simnet.yamlsource import KeyPath


def _members(tp: Any) -> list[Any]:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _members(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        return [m for arg in typing.get_args(tp) for m in _members(arg)]
    return [tp]


def _models(tp: Any) -> list[type[BaseModel]]:
    return [m for m in _members(tp) if isinstance(m, type) and issubclass(m, BaseModel)]


def _kind_of(model: type[BaseModel]) -> str | None:
    field = model.model_fields.get("kind")
    if field is None:
        return None
    args = typing.get_args(field.annotation)
    return args[0] if len(args) == 1 and isinstance(args[0], str) else None


def _annotation_at(root: type[BaseModel], path: KeyPath, data: Any) -> Any:
    """The annotation of the value at ``path`` (None if the path leaves the schema)."""
    current: Any = root
    node = data
    for part in path:
        if isinstance(part, int):
            node = node[part] if isinstance(node, list) and -len(node) <= part < len(node) else None
            origin = typing.get_origin(current)
            args = [a for a in typing.get_args(current) if a is not Ellipsis]
            if origin not in (list, tuple) or not args:
                return None
            current = args[0]
            continue
        model = _pick(current, node)
        if model is None or part not in model.model_fields:
            return None
        current = model.model_fields[part].annotation
        node = node.get(part) if isinstance(node, dict) else None
    return current


def _pick(tp: Any, node: Any) -> type[BaseModel] | None:
    models = _models(tp)
    if len(models) == 1:
        return models[0]
    kind = node.get("kind") if isinstance(node, dict) else None
    for m in models:
        if _kind_of(m) == kind:
            return m
    return None


def kinds_at(root: type[BaseModel], path: KeyPath, data: Any) -> list[str]:
    """The kinds allowed at ``path`` (empty if it is not a kinded section)."""
    models = _models(_annotation_at(root, path, data))
    kinds = [k for k in (_kind_of(m) for m in models) if k is not None]
    return kinds if len(kinds) > 1 else []


def value_at(data: Any, path: KeyPath) -> Any:
    """The value at ``path`` in plain YAML data, or None where the path does not exist."""
    node = data
    for part in path:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and -len(node) <= part < len(node):
            node = node[part]
        else:
            return None
    return node


def _accepting(models: list[type[BaseModel]], keys: set[str]) -> list[type[BaseModel]]:
    out = []
    for m in models:
        fields = m.model_fields
        required = {n for n, f in fields.items() if f.is_required()}
        if keys <= set(fields) and required <= keys:
            out.append(m)
    return out


def infer_kind(root: type[BaseModel], data: dict[str, Any], created: list[KeyPath]) -> None:
    """Fill in ``kind`` of each mapping in ``created`` that lacks one, where unambiguous.

    ``created`` are the key paths of mappings an override created; ``data`` is edited in
    place. A mapping that fits several kinds (or none) is left for validation to report.
    """
    for path in created:
        node = value_at(data, path)
        if not isinstance(node, dict) or "kind" in node:
            continue
        models = [m for m in _models(_annotation_at(root, path, data)) if _kind_of(m)]
        if len(models) < 2:
            continue
        fits = _accepting(models, set(node) - {"kind"})
        if len(fits) == 1:
            node["kind"] = _kind_of(fits[0])


def switch_kind(root: type[BaseModel], data: dict[str, Any], path: KeyPath, old: Any) -> None:
    """After ``path`` (ending in ``kind``) changed from ``old``, drop the old kind's keys.

    Keys that the old kind has and the new one lacks are removed; unknown keys stay, so a
    typo is still reported.
    """
    parent_path = path[:-1]
    node = value_at(data, parent_path)
    if not isinstance(node, dict) or old == node.get("kind"):
        return
    models = _models(_annotation_at(root, parent_path, data))
    by_kind = {_kind_of(m): m for m in models}
    new_model, old_model = by_kind.get(node.get("kind")), by_kind.get(old)
    if new_model is None or old_model is None:
        return
    for key in list(node):
        if key in old_model.model_fields and key not in new_model.model_fields:
            del node[key]
