"""Reading YAML with a safe loader while remembering the line of every key.

Errors found later (schema validation, cross-references) are reported as
``file:line: key.path: message``; this module supplies the ``line`` part.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from simnet.errors import InputError

KeyPath = tuple[str | int, ...]


def format_key(path: KeyPath) -> str:
    """``("sensors", 1, "camera", "fps")`` → ``sensors[1].camera.fps``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


@dataclass
class YamlSource:
    """Parsed YAML data with the 1-based line of every key path.

    Attributes
    ----------
    file : Path
        The file it came from.
    data : Any
        The plain Python data (dicts, lists, scalars).
    lines : dict
        Key path → line of the key (for mapping entries) or item (for list entries).
    """

    file: Path
    data: Any
    _lines: dict[KeyPath, int] | None = field(default=None, repr=False)
    _node: yaml.Node | None = field(default=None, repr=False, compare=False)

    @property
    def lines(self) -> dict[KeyPath, int]:
        """Key path → line, computed from the YAML node tree on first use (errors only)."""
        if self._lines is None:
            self._lines = {}
            if self._node is not None:
                self._lines[()] = self._node.start_mark.line + 1
                _walk(self._node, (), self._lines)
                self._node = None
        return self._lines

    def line_of(self, path: KeyPath) -> int | None:
        """Line of ``path``, or of its nearest ancestor that has one."""
        path = tuple(path)
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def error(self, path: KeyPath, message: str) -> InputError:
        """An :class:`InputError` located at ``path``."""
        return InputError(message, self.file, self.line_of(path), format_key(path) or None)


def _walk(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int]) -> None:
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            sub = (*path, key)
            lines[sub] = key_node.start_mark.line + 1
            _walk(value_node, sub, lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            sub = (*path, i)
            lines[sub] = item.start_mark.line + 1
            _walk(item, sub, lines)


_FAST_LOADER: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader when PyYAML was built with it (same data, ~10x faster)."""


def _compose_and_construct(text: str, loader_cls: type) -> tuple[yaml.Node | None, Any]:
    """Parse ``text`` once: its node tree (for key lines) and the data built from it."""
    loader = loader_cls(text)
    try:
        node = loader.get_single_node()
        data = None if node is None else loader.construct_document(node)
    finally:
        loader.dispose()
    return node, data


def load_yaml(file: str | Path, *, what: str = "file") -> YamlSource:
    """Read ``file`` with ``yaml.SafeLoader``, keeping key lines.

    Raises
    ------
    InputError
        Missing or unreadable file, YAML syntax error, or an empty document.
    """
    path = Path(file)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except IsADirectoryError:
        raise InputError(f"is a directory, expected a {what}", path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", path) from None
    try:
        node, data = _compose_and_construct(text, _FAST_LOADER)
    except yaml.YAMLError:
        node = data = None  # report with the pure-Python loader's messages, below
        fast_failed = True
    else:
        fast_failed = False
    try:
        if fast_failed:
            node, data = _compose_and_construct(text, yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = None if mark is None else mark.line + 1
        problem = exc.problem or exc.context or "invalid YAML"
        raise InputError(f"YAML syntax error: {problem}", path, line) from None
    except yaml.YAMLError as exc:
        raise InputError(f"YAML error: {exc}", path) from None
    if node is None or data is None:
        raise InputError(f"empty {what}", path)
    return YamlSource(path, data, None, node)
