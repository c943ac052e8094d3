"""The generated scenario reference is committed and up to date."""

from __future__ import annotations

from pathlib import Path

from simnet.docs_gen import scenario_reference, schema_rows

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_scenario_reference_is_up_to_date() -> None:
    committed = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    assert committed == scenario_reference(), "run: python -m simnet.docs_gen docs/scenarios.md"


def test_schema_rows_on_a_hand_built_schema() -> None:
    schema = {
        "properties": {
            "n": {"type": "integer", "default": 3, "description": "count"},
            "loss": {"$ref": "#/$defs/Loss"},
            "tags": {"type": "array", "items": {"type": "string"}},
        },
        "required": ["loss"],
        "$defs": {
            "Loss": {"oneOf": [{"$ref": "#/$defs/A"}, {"$ref": "#/$defs/B"}]},
            "A": {"properties": {"kind": {"const": "a", "default": "a"}}},
            "B": {
                "properties": {
                    "kind": {"const": "b", "default": "b"},
                    "p": {"type": "number", "description": "prob"},
                },
                "required": ["p"],
            },
        },
    }
    assert schema_rows(schema) == [
        ("n", "integer", "`3`", "count"),
        ("loss", "section", "required", ""),
        ("loss<kind=a>.kind", '"a"', '`"a"`', ""),
        ("loss<kind=b>.kind", '"b"', '`"b"`', ""),
        ("loss<kind=b>.p", "number", "required", "prob"),
        ("tags", "list of string", "(section defaults)", ""),
    ]
