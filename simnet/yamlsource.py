"""Reading YAML with a safe loader while remembering the line of every key.

Errors found later (schema validation, cross-references) are reported as
``file:line: key.path: message``; this module supplies the ``line`` part.

Parsing is bounded: only regular files are read (a FIFO or a device is refused without
being opened for blocking reads), at most :data:`MAX_BYTES` bytes of UTF-8 text without
NUL bytes; nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_ALIASES` aliases,
a document that expands (through aliases) to more than :data:`MAX_NODES` nodes, and
duplicate keys in a mapping are each refused with one line naming file and line.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from simnet.errors import InputError

KeyPath = tuple[str | int, ...]

MAX_BYTES = 1024 * 1024
"""Largest YAML file read, bytes."""
MAX_DEPTH = 64
"""Deepest nesting of mappings and lists."""
MAX_ALIASES = 1000
"""Most ``*alias`` references in one document."""
MAX_NODES = 1_000_000
"""Most nodes of a document once every alias is expanded."""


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
        Key path → line of the key (for mapping entries) or item (for list entries);
        computed from the YAML node tree on first use (only errors need it).
    """

    file: Path
    data: Any
    _lines: dict[KeyPath, int] | None = field(default=None, repr=False)
    _node: yaml.Node | None = field(default=None, repr=False, compare=False)

    @property
    def lines(self) -> dict[KeyPath, int]:
        """Key path → line (see the class docstring)."""
        if self._lines is None:
            self._lines = {}
            if self._node is not None:
                self._lines[()] = self._node.start_mark.line + 1
                _walk(self._node, (), self._lines, [MAX_NODES])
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


class _Limit(yaml.MarkedYAMLError):
    """A bound of :class:`BoundedLoader` was exceeded at ``problem_mark``."""

    locate = True  # the key path at the mark can be found by a plain parse


class _TooDeep(_Limit):
    locate = False  # a plain parse of the text would recurse as deep


class BoundedLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` with bounded depth and aliases, and no duplicate keys."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _Limit(problem=f"more than {MAX_ALIASES} aliases", problem_mark=mark)
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise _TooDeep(problem=f"nested deeper than {MAX_DEPTH} levels", problem_mark=mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_mapping_node(self, anchor: Any) -> Any:
        node = super().compose_mapping_node(anchor)
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if not isinstance(key_node, yaml.ScalarNode) or key_node.value == "<<":
                continue
            key = (key_node.tag, key_node.value)
            if key in seen:
                raise _Limit(
                    problem=f"duplicate key {key_node.value!r}", problem_mark=key_node.start_mark
                )
            seen.add(key)
        return node


# YAML 1.1 (PyYAML) reads ``1e6`` and ``1.0e6`` as strings; read them as YAML 1.2 does.
BoundedLoader.yaml_implicit_resolvers = {
    k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
BoundedLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _expanded_size(node: yaml.Node, memo: dict[int, int]) -> int:
    """Nodes of ``node`` with every alias expanded (aliases share node objects)."""
    known = memo.get(id(node))
    if known is not None:
        return known
    memo[id(node)] = 1  # a recursive alias counts once (the constructor handles cycles)
    size = 1
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            size += _expanded_size(k, memo) + _expanded_size(v, memo)
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            size += _expanded_size(item, memo)
    memo[id(node)] = size
    return size


def _yaml_error(exc: yaml.YAMLError) -> tuple[str, int | None]:
    """A YAML error as (one-line problem, 1-based line or None)."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        line = None if mark is None else mark.line + 1
        problem = exc.problem or exc.context or "invalid YAML"
        if isinstance(exc, yaml.constructor.ConstructorError) and "tag" in problem:
            problem = problem.replace("could not determine a constructor for the tag", "tag")
            problem += " is not allowed (only plain YAML data)"
        return problem, line
    if isinstance(exc, yaml.reader.ReaderError):
        return f"unacceptable character #x{exc.character:04x}", None
    return str(exc), None


def parse_text(text: str, file: str | Path | None = None, what: str = "value") -> tuple[Any, Any]:
    """Parse ``text`` with :class:`BoundedLoader`: ``(composed node, data)``.

    Raises
    ------
    InputError
        Any YAML error or exceeded bound, as one line naming the file, the line and (where
        the rest of the text allows finding it) the key path.
    """
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise _located(
            f"NUL byte in the {what} (not a text file?)", file, line, text.replace("\x00", " ")
        )
    fast = _fast_parse(text)
    if fast is not None:
        return fast
    deep = _flow_too_deep(text)
    if deep is not None:
        raise InputError(f"nested deeper than {MAX_DEPTH} levels", file, deep)
    loader = BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None, None
        sizes: dict[int, int] = {}
        if _expanded_size(node, sizes) > MAX_NODES:
            line = _largest_entry_line(node, sizes)
            raise _located(f"aliases expand to more than {MAX_NODES} nodes", file, line, text)
        data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        problem, line = _yaml_error(exc)
        plain = isinstance(exc, _Limit | yaml.constructor.ConstructorError)
        prefix = "" if plain else "YAML syntax error: "
        message = " ".join(f"{prefix}{problem}".split())
        locate = plain and getattr(exc, "locate", True)
        raise _located(message, file, line, text if locate else None) from None
    except RecursionError:
        raise InputError(f"nested too deeply ({what})", file) from None
    finally:
        loader.dispose()
    return node, data


class _FastLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """libyaml's safe loader (~10x faster) with :class:`BoundedLoader`'s scalar resolution."""


_FastLoader.yaml_implicit_resolvers = BoundedLoader.yaml_implicit_resolvers

FAST_NESTING = 256
"""Indentation plus bracket depth up to which libyaml's (recursive, C) composer is used."""


def _fast_parse(text: str) -> tuple[Any, Any] | None:
    """Parse with libyaml when the text is plainly within every bound, else None.

    The C composer cannot be stopped mid-way, so it runs only on text whose indentation and
    bracket depth are small; its node tree is then checked for depth, aliases, expanded size
    and duplicate keys. Anything outside the bounds, and any YAML error, returns None: the
    pure-Python :class:`BoundedLoader` then parses the text again and reports the problem.
    """
    if not hasattr(yaml, "CSafeLoader") or _nesting_estimate(text) > FAST_NESTING:
        return None
    loader = _FastLoader(text)
    try:
        node = loader.get_single_node()
        if node is None or not _within_bounds(node):
            return None
        return node, loader.construct_document(node)
    except (yaml.YAMLError, RecursionError):
        return None
    finally:
        loader.dispose()


def _nesting_estimate(text: str) -> int:
    """An upper bound of the nesting depth: deepest indentation plus deepest bracket depth."""
    indent = max((len(ln) - len(ln.lstrip(" ")) for ln in text.splitlines()), default=0)
    raw = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    opens = (raw == ord("[")) | (raw == ord("{"))
    closes = (raw == ord("]")) | (raw == ord("}"))
    depth = np.cumsum(opens.astype(np.int64) - closes.astype(np.int64))
    return indent + (int(depth.max()) if len(depth) else 0)


def _within_bounds(root: yaml.Node) -> bool:
    """Depth, aliases (repeated nodes), expanded size and key uniqueness of a node tree."""
    seen: set[int] = set()
    aliases = 0
    stack: list[tuple[yaml.Node, int]] = [(root, 1)]
    while stack:
        node, depth = stack.pop()
        if id(node) in seen:
            aliases += 1
            if aliases > MAX_ALIASES:
                return False
            continue
        seen.add(id(node))
        if depth > MAX_DEPTH:
            return False
        if isinstance(node, yaml.MappingNode):
            keys = [(k.tag, k.value) for k, _ in node.value if isinstance(k, yaml.ScalarNode)]
            if len(set(keys)) != len(keys) or any(k[1] == "<<" for k in keys):
                return False  # duplicates (or merge keys): let the bounded loader decide
            stack.extend((v, depth + 1) for _, v in node.value)
            stack.extend((k, depth + 1) for k, _ in node.value)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, depth + 1) for item in node.value)
    return aliases == 0 or _expanded_size(root, {}) <= MAX_NODES


_BRACKETS = re.compile(r"[\[\]{}]")


def _flow_too_deep(text: str) -> int | None:
    """Line where ``[``/``{`` nesting first passes :data:`MAX_DEPTH`, or None.

    A fast pre-check: PyYAML's scanner reads a whole flow collection before the composer
    sees its depth, which takes seconds for thousands of brackets.
    """
    depth = 0
    for match in _BRACKETS.finditer(text):
        depth += 1 if match.group() in "[{" else -1
        if depth > MAX_DEPTH:
            return text.count("\n", 0, match.start()) + 1
        depth = max(depth, 0)
    return None


def _largest_entry_line(node: yaml.Node, sizes: dict[int, int]) -> int:
    """Line of the first top-level entry whose expansion is over the bound."""
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            if sizes.get(id(value_node), 0) > MAX_NODES:
                return key_node.start_mark.line + 1
    return node.start_mark.line + 1


def _located(
    message: str, file: str | Path | None, line: int | None, text: str | None
) -> InputError:
    """An InputError at ``line``, with the key path found there in ``text`` if it parses."""
    key = None if line is None or text is None else key_at_line(text, line)
    return InputError(message, file, line, key)


def key_at_line(text: str, line: int) -> str | None:
    """The deepest key path written on ``line`` of ``text`` (plain parse, bounded walk)."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except (yaml.YAMLError, RecursionError):
        return None
    if node is None:
        return None
    found: list[tuple[KeyPath, int]] = []
    _all_lines(node, (), found, [10_000])
    at = [p for p, n in found if n == line and p and isinstance(p[-1], str)]
    if not at:
        return None
    return format_key(max(at, key=len))


def _all_lines(
    node: yaml.Node, path: KeyPath, out: list[tuple[KeyPath, int]], budget: list[int]
) -> None:
    budget[0] -= 1
    if budget[0] < 0 or len(path) > MAX_DEPTH:
        return
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            out.append(((*path, key), key_node.start_mark.line + 1))
            _all_lines(value_node, (*path, key), out, budget)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out.append(((*path, i), item.start_mark.line + 1))
            _all_lines(item, (*path, i), out, budget)


def parse_value(text: str) -> Any:
    """One YAML value as ``--set key=VALUE`` takes it; errors are one-line InputErrors."""
    if not text.strip():
        return ""
    return parse_text(text, None, "value")[1]


def read_text_file(file: str | Path, what: str = "file", max_bytes: int = MAX_BYTES) -> str:
    """The UTF-8 text of a regular file, without blocking on FIFOs or devices.

    Raises
    ------
    InputError
        Missing, not a regular file, too large, unreadable, not UTF-8, or holding NUL bytes.
    """
    path = Path(file)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except IsADirectoryError:
        raise InputError(f"is a directory, expected a {what}", path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", path) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputError(f"is a directory, expected a {what}", path)
        if not stat.S_ISREG(info.st_mode):
            raise InputError(
                f"not a regular file ({file_type(info.st_mode)}), expected a {what}", path
            )
        if info.st_size > max_bytes:
            raise InputError(f"too large for a {what} ({info.st_size} bytes > {max_bytes})", path)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            raw = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", path) from None
    finally:
        os.close(fd)
    if len(raw) > max_bytes:
        raise InputError(f"too large for a {what} (> {max_bytes} bytes)", path)
    return decode_utf8(raw, path)


def decode_utf8(raw: bytes, path: str | Path) -> str:
    """``raw`` as UTF-8 text; a decoding error names its line, key (if YAML) and byte."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        message = f"not UTF-8 text (byte 0x{raw[exc.start]:02x})"
        if len(raw) > MAX_BYTES:
            raise InputError(message, path, line) from None
        raise _located(message, path, line, raw.decode("utf-8", errors="replace")) from None


def file_type(mode: int) -> str:
    """``a file``, ``a FIFO``, ``a character device``, … for messages."""
    for test, name in (
        (stat.S_ISREG, "a file"),
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISLNK, "a symbolic link"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "a special file"


def _walk(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int], budget: list[int]) -> None:
    budget[0] -= 1
    if budget[0] < 0:
        return
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            sub = (*path, key)
            lines.setdefault(sub, key_node.start_mark.line + 1)
            _walk(value_node, sub, lines, budget)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            sub = (*path, i)
            lines.setdefault(sub, item.start_mark.line + 1)
            _walk(item, sub, lines, budget)


def load_yaml(file: str | Path, *, what: str = "file") -> YamlSource:
    """Read ``file`` with a bounded safe loader, keeping key lines.

    Raises
    ------
    InputError
        Missing, unreadable or special file, YAML syntax error, an exceeded bound
        (depth, aliases, size), a duplicate key, or an empty document.
    """
    path = Path(file)
    text = read_text_file(path, what)
    node, data = parse_text(text, path, what)
    if node is None or data is None:
        raise InputError(f"empty {what}", path)
    return YamlSource(path, data, None, node)
