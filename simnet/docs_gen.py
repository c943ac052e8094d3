"""Generate ``docs/scenarios.md``, the scenario reference, from the scenario's JSON Schema.

``python -m simnet.docs_gen [OUT]`` walks ``Scenario.model_json_schema()`` and writes one
Markdown table row per key: dotted key path (``[]`` for list items, ``{}`` for mapping
values, ``<kind=…>`` for the alternatives of a discriminated union), type, default and
description. ``tests/studies/test_docs.py`` checks the committed file is up to date.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

Row = tuple[str, str, str, str]

HEADER = """# Scenario reference

Generated from the scenario schema by `python -m simnet.docs_gen docs/scenarios.md`; do not
edit by hand (`simnet schema` prints the same schema as JSON Schema, for editors). Keys are the
dotted paths `simnet run --set` takes: `[]` marks a list item, `{}` a mapping value, and
`<kind=x>` the keys that exist when the section's `kind` is `x`. Units are in the
descriptions (seconds, metres, degrees, pixels, bits per second, bytes).

Every number must be a finite number: `.inf`, `.nan`, `true` and quoted strings such as `'5'`
are errors (`1e6` and `1.0e6` read as numbers). Names that become file names (`name`,
`sensors[].id`, a sweep's `name`) are letters, digits, `_`, `-` and `.` (not first), at most
128 characters. A run whose size would exhaust time or memory (more than 2·10⁷ camera frames,
10⁵ people, 2·10⁹ walker updates or 10⁸ world-table rows) is refused with the number it
would need. YAML files are read as plain data: no tags, no duplicate keys, at most 64 levels
of nesting and 1000 aliases.

**Many similar sensors.** Instead of a list, `sensors` may be a template that expands to
`count` sensors before validation:

```yaml
sensors:
  count: 1000
  id_format: "drone{index:04d}"      # default "s{index}"; index runs 0 .. count-1
  template:                         # one sensor without its id: every sensors[] key below
    platform:
      kind: drone
      pose: {z: 30, pitch: -55}
      mobility: {kind: random_waypoint, box: [0, 0, 2000, 2000], vmin: 2, vmax: 10}
    camera: {fps: 10}
  placement: {box: [0, 0, 2000, 2000]}   # optional: start x, y uniform in the box
```

Start positions come from the scenario's seed (the same seed gives the same swarm); each
platform's own motion stream is separate, as for listed sensors. Errors inside the template
are reported at the template's keys (`sensors.template.camera.fps`); `--set` reaches the
template as `sensors.template.…`. The run folder's `scenario.yaml` lists every generated
sensor. A 1000-sensor scenario, listed or templated, loads and validates in well under a
second.

| key | type | default | description |
|---|---|---|---|
"""


def _resolve(node: dict[str, Any], defs: dict[str, Any]) -> dict[str, Any]:
    ref = node.get("$ref")
    if ref is None:
        return node
    return _resolve(defs[ref.rsplit("/", 1)[-1]], defs)


def _alternatives(node: dict[str, Any]) -> list[dict[str, Any]]:
    return list(node.get("oneOf") or node.get("anyOf") or [])


def _type(node: dict[str, Any], defs: dict[str, Any]) -> str:
    """A short type name: ``number``, ``list of string``, ``a | b``…"""
    if "$ref" in node:
        target = _resolve(node, defs)
        return "section" if "properties" in target or _alternatives(target) else _type(target, defs)
    if "const" in node:
        return json.dumps(node["const"])
    if "enum" in node:
        return " \\| ".join(json.dumps(v) for v in node["enum"])
    alts = _alternatives(node)
    if alts:
        return " \\| ".join(dict.fromkeys(_type(a, defs) for a in alts))
    kind = node.get("type", "any")
    if kind == "array":
        if "prefixItems" in node:
            return "[" + ", ".join(_type(i, defs) for i in node["prefixItems"]) + "]"
        return f"list of {_type(node.get('items', {}), defs)}"
    if kind == "object" and isinstance(node.get("additionalProperties"), dict):
        return f"mapping to {_type(node['additionalProperties'], defs)}"
    return str(kind)


def _default(node: dict[str, Any]) -> str:
    if "default" not in node:
        return "(section defaults)"
    text = json.dumps(node["default"])
    return f"`{text}`" if len(text) <= 40 else f"`{text[:37]}…`"


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _walk(path: str, node: dict[str, Any], defs: dict[str, Any], out: list[Row]) -> None:
    """Rows of the keys below ``node`` (already a row itself, or the root)."""
    target = _resolve(node, defs)
    alts = [a for a in _alternatives(target) if _resolve(a, defs).get("properties")]
    if alts and len(alts) > 1:
        for alt in alts:
            sub = _resolve(alt, defs)
            kind = sub["properties"].get("kind", {}).get("const", sub.get("title", "?"))
            _fields(f"{path}<kind={kind}>", sub, defs, out)
        return
    if alts:
        target = _resolve(alts[0], defs)
    if target.get("type") == "array" and "items" in target:
        _walk(f"{path}[]", target["items"], defs, out)
        return
    if isinstance(target.get("additionalProperties"), dict):
        _walk(f"{path}{{}}", target["additionalProperties"], defs, out)
        return
    if "properties" in target:
        _fields(path, target, defs, out)


def _fields(path: str, section: dict[str, Any], defs: dict[str, Any], out: list[Row]) -> None:
    required = set(section.get("required", []))
    for name, prop in section["properties"].items():
        key = f"{path}.{name}" if path else name
        target = _resolve(prop, defs)
        desc = prop.get("description") or target.get("description", "")
        default = _default(prop) if name not in required else "required"
        out.append((key, _type(prop, defs), default, desc))
        _walk(key, prop, defs, out)


def schema_rows(schema: dict[str, Any]) -> list[Row]:
    """``(key path, type, default, description)`` of every key of a JSON Schema."""
    rows: list[Row] = []
    _walk("", schema, schema.get("$defs", {}), rows)
    return rows


def scenario_reference() -> str:
    """The Markdown text of ``docs/scenarios.md``."""
    from simnet.scenario import Scenario

    rows = schema_rows(Scenario.model_json_schema())
    lines = [
        f"| `{key}` | {_cell(kind)} | {_cell(default)} | {_cell(desc)} |"
        for key, kind, default, desc in rows
    ]
    return HEADER + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the reference to ``argv[0]`` (default ``docs/scenarios.md``)."""
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0]) if args else Path("docs/scenarios.md")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(scenario_reference(), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
