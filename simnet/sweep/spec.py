"""The sweep file format: a validated pydantic model of a sweep YAML file.

A sweep file names a base scenario and the keys to vary::

    name: quickstart_loss          # optional; default: the file name without .yaml
    base: ../quickstart.yaml       # a scenario file (relative to this file) or an inline mapping
    set:                           # overrides applied to every run
      duration: 5
    grid:                          # every combination of these (product, last fastest)
      network.link.loss.p: [0.0, 0.1, 0.3]
      fusion.policy: [mean, orientation]
    zip:                           # groups whose lists advance together (equal lengths)
      - network.link.latency: [0.01, 0.2]
        fusion.period_frames: [5, 20]
    seeds: 3                       # a count >= 1 (0, 1, 2), a list [4, 9] or {start: 10, count: 3}
    variants:                      # named sets of overrides, one sweep per variant
      ring: {network.topology.kind: ring}
      full: {network.topology: {kind: full}}

Keys are dotted key paths as ``simnet run --set`` takes them (``sensors[0].camera.fps``);
values are any YAML value (numbers, strings, mappings). The runs are the product
variants × grid × zip groups × seeds; see :mod:`simnet.sweep.expand`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, StrictInt, StrictStr, ValidationError

from simnet.configbase import SafeName, Section
from simnet.scenario import parse_key_path
from simnet.validation_errors import first_error
from simnet.yamlsource import KeyPath, YamlSource, format_key, load_yaml


class SeedRange(Section):
    """``count`` consecutive seeds from ``start``."""

    start: StrictInt = Field(0, ge=0, description="first seed")
    count: StrictInt = Field(gt=0, description="number of seeds")


MAX_RUNS = 100_000
"""Most runs one sweep file may expand to."""


class SweepFile(Section):
    """A sweep: a base scenario, the axes to vary and the seeds to repeat each setting with."""

    name: SafeName | None = Field(
        None, min_length=1, description="sweep name (its folder; a safe file name)"
    )
    description: StrictStr = Field("", description="free text")
    base: StrictStr | dict[str, Any] = Field(
        description="scenario file (relative to the sweep file) or an inline scenario mapping"
    )
    set: dict[str, Any] = Field(default_factory=dict, description="overrides for every run")
    grid: dict[str, list[Any]] = Field(
        default_factory=dict, description="axes combined as a product (key path → values)"
    )
    zip: list[dict[str, list[Any]]] = Field(
        default_factory=list, description="groups of axes advanced together (equal lengths)"
    )
    seeds: StrictInt | list[StrictInt] | SeedRange | None = Field(
        None, description="a count (0..count-1), a list, or {start, count}; default: base seed"
    )
    variants: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="named override sets, each swept in full"
    )

    def n_runs(self) -> int:
        """Runs the sweep expands to, computed from the sizes alone (nothing materialised)."""
        n = max(len(self.variants), 1)
        for values in self.grid.values():
            n *= len(values)
        for group in self.zip:
            n *= len(next(iter(group.values()), []))
        if isinstance(self.seeds, int):
            n *= max(self.seeds, 0)
        elif isinstance(self.seeds, SeedRange):
            n *= self.seeds.count
        elif isinstance(self.seeds, list):
            n *= len(self.seeds)
        return n

    def seed_list(self) -> list[int] | None:
        """The seeds to run, or None to keep the base scenario's seed."""
        if self.seeds is None:
            return None
        if isinstance(self.seeds, int):
            return list(range(self.seeds))
        if isinstance(self.seeds, SeedRange):
            return list(range(self.seeds.start, self.seeds.start + self.seeds.count))
        return list(self.seeds)


def load_sweep_file(file: str | Path) -> tuple[SweepFile, YamlSource]:
    """Read and validate a sweep file (structure only; scenario keys are checked on expansion).

    Raises
    ------
    InputError
        Located by file, line and key path.
    """
    src = load_yaml(file, what="sweep file")
    if not isinstance(src.data, dict):
        raise src.error((), "a sweep file must be a mapping of keys")
    try:
        spec = SweepFile.model_validate(src.data)
    except ValidationError as exc:
        path, message = first_error(exc, src.data, SweepFile)
        raise src.error(path, message) from None
    _check(spec, src)
    n = spec.n_runs()
    if n > MAX_RUNS:
        where = ("grid",) if spec.grid else ("seeds",) if spec.seeds else ()
        raise src.error(where, f"expands to {n:.3g} runs; at most {MAX_RUNS} per sweep file")
    return spec, src


def _check(spec: SweepFile, src: YamlSource) -> None:
    """Key paths parse, lists are non-empty, zip groups are even, seeds are unique."""
    owner: dict[str, KeyPath] = {}
    sections: list[tuple[KeyPath, dict[str, Any]]] = [(("set",), spec.set)]
    sections += [(("grid",), spec.grid)]
    sections += [(("zip", i), group) for i, group in enumerate(spec.zip)]
    for name, overrides in spec.variants.items():
        sections.append((("variants", name), overrides))
    for where, mapping in sections:
        for key, values in mapping.items():
            _check_key(src, (*where, key), key)
            if where[0] in ("grid", "zip") and not values:
                raise src.error((*where, key), "needs at least one value")
            if where[0] != "variants":
                _claim(src, owner, key, (*where, key))
        if where[0] == "zip":
            lengths = {len(v) for v in mapping.values()}
            if len(lengths) > 1:
                sizes = ", ".join(f"{k}: {len(v)}" for k, v in mapping.items())
                raise src.error(where, f"zip lists must have equal lengths (got {sizes})")
            if not mapping:
                raise src.error(where, "empty zip group")
    for name, overrides in spec.variants.items():
        for key in overrides:
            _clash(src, owner, key, ("variants", name, key))
    if isinstance(spec.seeds, int) and spec.seeds < 1:
        raise src.error(("seeds",), f"a count of seeds must be at least 1 (got {spec.seeds})")
    if isinstance(spec.seeds, list) and not spec.seeds:
        raise src.error(("seeds",), "needs at least one seed")
    seeds = spec.seed_list()
    if seeds is not None:
        if len(set(seeds)) != len(seeds):
            raise src.error(("seeds",), "seeds must be unique")
        if any(s < 0 for s in seeds):
            raise src.error(("seeds",), "seeds must be >= 0")
        for key in owner:
            if parse_key_path(key) == ("seed",):
                raise src.error(owner[key], "'seed' is set by 'seeds'; remove one of them")


def _check_key(src: YamlSource, where: KeyPath, key: str) -> None:
    try:
        parse_key_path(key)
    except ValueError as exc:
        raise src.error(where, f"not a key path ({exc})") from None


def _clash(src: YamlSource, owner: dict[str, KeyPath], key: str, where: KeyPath) -> None:
    """Reject ``key`` if it equals or contains (or is contained in) a key already owned."""
    path = parse_key_path(key)
    for other, other_where in owner.items():
        o = parse_key_path(other)
        n = min(len(o), len(path))
        if o[:n] == path[:n]:
            section = format_key(other_where[:-1])
            line = src.line_of(other_where)
            at = f"{section}, line {line}" if line is not None else section
            raise src.error(where, f"overlaps {other!r} (already set in {at})")


def _claim(src: YamlSource, owner: dict[str, KeyPath], key: str, where: KeyPath) -> None:
    _clash(src, owner, key, where)
    owner[key] = where
