"""Base class of every scenario section, and the shared constrained types.

Every :class:`Section` is strict about what a number is, in one place:

- unknown keys are errors;
- floats must be finite (``.inf`` and ``.nan`` are refused everywhere, also inside lists);
- a field typed as a number (int or float, possibly optional or in a list or tuple) refuses
  booleans and strings: ``duration: true`` and ``duration: '5'`` are errors, not 1.0 and 5.0.

:data:`SafeName` is the type of every name that becomes a file or folder name (scenario
names, sensor ids, sweep names).
"""

from __future__ import annotations

import re
import types
import typing
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, ConfigDict, model_validator
from pydantic_core import PydanticCustomError

SAFE_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,127}")
"""Letters, digits, ``_``, ``-`` and ``.`` (not first), at most 128 characters."""


def check_safe_name(value: str) -> str:
    """``value`` if it is safe as one file name component; else ValueError saying why."""
    if SAFE_NAME.fullmatch(value):
        return value
    if "/" in value or "\\" in value:
        why = "no '/' or '\\' (it becomes a file name)"
    elif value.startswith("."):
        why = "must not start with '.'"
    elif len(value) > 128:
        why = "at most 128 characters"
    elif not value:
        why = "must not be empty"
    else:
        why = "only letters, digits, '_', '-' and '.'"
    raise ValueError(f"not a safe name {value!r}: {why}")


SafeName = Annotated[str, AfterValidator(check_safe_name)]
"""A name that becomes a file or folder name: see :data:`SAFE_NAME`."""

_NUMBER_TYPES = (int, float)


def _members(tp: Any) -> list[Any]:
    """The types a value of annotation ``tp`` may have (Optional/Annotated/unions unwrapped)."""
    origin = typing.get_origin(tp)
    if origin is Annotated:
        return _members(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        return [m for arg in typing.get_args(tp) for m in _members(arg)]
    return [tp]


def _not_a_number(tp: Any, value: Any) -> tuple[Any, ...] | None:
    """Where ``value`` holds a bool or str that ``tp`` only admits as a number.

    Returns the path inside ``value`` (``()`` for ``value`` itself), or None if it is fine.
    """
    members = [m for m in _members(tp) if m is not type(None)]
    if not members:
        return None
    if isinstance(value, bool | str):
        return () if all(m in _NUMBER_TYPES for m in members) else None
    for m in members:
        origin, args = typing.get_origin(m), typing.get_args(m)
        if isinstance(value, list | tuple) and origin in (list, tuple):
            homogeneous = origin is list or (len(args) == 2 and args[1] is Ellipsis)
            types_ = [args[0]] * len(value) if homogeneous and args else list(args)
            if len(types_) != len(value):
                continue
            for i, (a, v) in enumerate(zip(types_, value, strict=True)):
                inner = _not_a_number(a, v)
                if inner is not None:
                    return (i, *inner)
        elif isinstance(value, dict) and origin is dict and len(args) == 2:
            for k, v in value.items():
                inner = _not_a_number(args[1], v)
                if inner is not None:
                    return (k, *inner)
    return None
    if isinstance(value, bool | str):
        return all(m in _NUMBER_TYPES for m in members)
    if isinstance(value, list | tuple):
        for m in members:
            origin = typing.get_origin(m)
            if origin not in (list, tuple):
                continue
            args = [a for a in typing.get_args(m) if a is not Ellipsis]
            if origin is list or (
                origin is tuple
                and len(typing.get_args(m)) == 2
                and typing.get_args(m)[1] is Ellipsis
            ):
                if args and any(_not_a_number(args[0], v) for v in value):
                    return True
            elif len(args) == len(value) and any(
                _not_a_number(a, v) for a, v in zip(args, value, strict=True)
            ):
                return True
    if isinstance(value, dict):
        for m in members:
            args = typing.get_args(m)
            if typing.get_origin(m) is dict and len(args) == 2:
                if any(_not_a_number(args[1], v) for v in value.values()):
                    return True
    return False


class Section(BaseModel):
    """A strict scenario section (unknown keys are errors, values validated on assignment)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _numbers_are_numbers(cls, data: Any) -> Any:
        """Refuse booleans and strings for number fields (pydantic would coerce them)."""
        if isinstance(data, dict):
            for name, value in data.items():
                if not isinstance(value, bool | str | list | tuple | dict):
                    continue
                field = cls.model_fields.get(name) if isinstance(name, str) else None
                where = None if field is None else _not_a_number(field.annotation, value)
                if where is not None:
                    bad = value
                    for part in where:
                        bad = bad[part]
                    raise PydanticCustomError(
                        "not_a_number",
                        "must be a valid number (got {what})",
                        {"key": (name, *where), "what": _describe(bad)},
                    )
        return data


def _describe(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else repr(value)
