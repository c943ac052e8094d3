"""Expanding a sweep file into its runs: variants × grid × zip groups × seeds.

Each run is the base scenario with, in this order, the sweep's ``set`` overrides, the
command line's ``--set`` overrides, the variant's overrides, one value of every grid
axis, one position of every zip group and the seed. Every run is validated in full
here, before anything is run, so a bad axis key or value fails at once with the sweep
file's line (``loss.yaml:9: network.link.los.p: network.link.los: unknown key (did you
mean 'loss'?)``).

Order: variants in file order, then grid axes as a product (the last axis changes
fastest), then zip groups (likewise), then seeds innermost.
"""

from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import yaml

from simnet.errors import InputError
from simnet.preflight import budget_problem
from simnet.scenario import (
    LoadedScenario,
    Scenario,
    apply_override,
    parse_key_path,
    validate_source,
)
from simnet.sweep.keys import key_of_data
from simnet.sweep.spec import SweepFile, load_sweep_file
from simnet.yamlsource import KeyPath, YamlSource, format_key, load_yaml, parse_value


@dataclass(frozen=True)
class Override:
    """One ``key=value`` applied to the base scenario, and where the sweep file says so.

    Attributes
    ----------
    key : str
        Dotted key path as written (``network.link.loss.p``).
    value : Any
        The value (plain YAML data).
    where : tuple
        Key path of the entry in the sweep file (``("grid", "network.link.loss.p")``),
        or ``()`` for a command-line ``--set``.
    value_where : tuple
        Key path of the value itself (the list item for grid and zip axes).
    """

    key: str
    value: Any
    where: KeyPath
    value_where: KeyPath

    @cached_property
    def assignment(self) -> str:
        """``key=value`` with the value as one line of YAML (what ``--set`` takes)."""
        return f"{self.key}={yaml_value(self.value)}"


@dataclass(frozen=True)
class PlannedRun:
    """One run of a sweep.

    Attributes
    ----------
    index : int
        Position in the expansion (0-based).
    key : str
        Run key (:mod:`simnet.sweep.keys`).
    variant : str or None
        Variant name, None if the sweep has no variants.
    params : dict
        Swept key → value for every grid and zip axis, in file order.
    seed : int
        The run's seed.
    scenario : Scenario
        The validated scenario (``scenario_yaml`` is its resolved YAML text, made on
        first use: only the runs that are executed need it).
    """

    index: int
    key: str
    variant: str | None
    params: dict[str, Any]
    seed: int
    scenario: Scenario = field(repr=False, compare=False)

    @cached_property
    def scenario_yaml(self) -> str:
        """The fully resolved scenario as YAML text (``Scenario.resolved_yaml()``)."""
        return self.scenario.resolved_yaml()

    def label(self) -> str:
        """``variant, key=value, …, seed=s`` for listings and messages."""
        parts = [] if self.variant is None else [self.variant]
        parts += [f"{k}={_short(v)}" for k, v in self.params.items()]
        return ", ".join([*parts, f"seed={self.seed}"])


@dataclass(frozen=True)
class SweepPlan:
    """Every run of a sweep file, validated.

    Attributes
    ----------
    name : str
        Sweep name (default folder ``sweeps/<name>``).
    file : Path
        The sweep file.
    base_dir : Path
        Folder the scenario's relative paths resolve against (absolute).
    axes : list of str
        Swept keys (grid, then zip), as written.
    variants : list of str
        Variant names (empty if none).
    runs : list of PlannedRun
        In expansion order.
    """

    name: str
    file: Path
    base_dir: Path
    axes: list[str]
    variants: list[str]
    runs: list[PlannedRun] = field(default_factory=list)


def yaml_value(value: Any) -> str:
    """``value`` as one line of YAML that reads back to an equal value (floats exactly)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**9, allow_unicode=True)
    return text.removesuffix("\n...\n").rstrip("\n")


def _short(value: Any) -> str:
    return yaml_value(value) if not isinstance(value, str) else value


def expand_sweep(file: str | Path, overrides: list[str] | None = None) -> SweepPlan:
    """Read, expand and validate a sweep file.

    Parameters
    ----------
    file : str or Path
        The sweep YAML.
    overrides : list of str, optional
        ``key.path=value`` applied to every run (command-line ``--set``); they must not
        touch a swept key.

    Returns
    -------
    SweepPlan

    Raises
    ------
    InputError
        Located in the sweep file (or the base scenario, for errors of its own).
    """
    spec, src = load_sweep_file(file)
    base_src, base_dir = _base_source(spec, src)
    sources = (src, base_src)
    common = [Override(k, v, ("set", k), ("set", k)) for k, v in spec.set.items()]
    common += _command_line(overrides or [], spec, src)
    axes = list(spec.grid) + [k for group in spec.zip for k in group]
    variants: list[str | None] = list(spec.variants) or [None]
    plan = SweepPlan(spec.name or Path(file).stem, Path(file), base_dir, axes, list(spec.variants))
    seen: dict[str, PlannedRun] = {}
    for variant in variants:
        var = [] if variant is None else _variant_overrides(spec, variant)
        for point in _points(spec):
            for seed in spec.seed_list() or [None]:
                run = _plan_run(len(plan.runs), sources, variant, [*common, *var], point, seed)
                if run.key in seen:
                    raise src.error(
                        (),
                        f"runs [{seen[run.key].label()}] and [{run.label()}] resolve to the "
                        "same scenario",
                    )
                seen[run.key] = run
                plan.runs.append(run)
    return plan


def _base_source(spec: SweepFile, src: YamlSource) -> tuple[YamlSource, Path]:
    """The base scenario as a YamlSource, and the folder its relative paths resolve against."""
    here = src.file.resolve().parent
    if isinstance(spec.base, dict):
        lines = {k[1:]: v for k, v in src.lines.items() if k[:1] == ("base",)}
        return YamlSource(src.file, copy.deepcopy(src.data["base"]), lines), here
    path = here / spec.base
    if not path.exists():
        raise src.error(("base",), f"base scenario not found: {path}")
    if not path.is_file():
        raise src.error(("base",), f"base scenario is not a regular file: {path}")
    base = load_yaml(path, what="scenario")
    return base, path.resolve().parent


def _command_line(assignments: list[str], spec: SweepFile, src: YamlSource) -> list[Override]:
    out = []
    swept = [(k, ("grid", k)) for k in spec.grid]
    swept += [(k, ("zip", i, k)) for i, g in enumerate(spec.zip) for k in g]
    swept += [(k, ("variants", n, k)) for n, v in spec.variants.items() for k in v]
    for text in assignments:
        if "=" not in text:
            raise InputError(f"--set {text!r}: expected key.path=value")
        key, value_text = (s.strip() for s in text.split("=", 1))
        try:
            path = parse_key_path(key)
        except ValueError as exc:
            raise InputError(f"--set {text!r}: {exc}") from None
        try:
            value = parse_value(value_text)
        except InputError as exc:
            raise InputError(f"--set {key}: {exc.message}") from None
        for other, where in swept:
            o = parse_key_path(other)
            n = min(len(o), len(path))
            if o[:n] == path[:n]:
                raise InputError(
                    f"--set {key}: overlaps {other!r}, swept in {format_key(where[:-1])} "
                    f"({src.file.name}:{src.line_of(where)})"
                )
        out.append(Override(key, value, (), ()))
    return out


def _variant_overrides(spec: SweepFile, name: str) -> list[Override]:
    items = spec.variants[name].items()
    return [Override(k, v, ("variants", name, k), ("variants", name, k)) for k, v in items]


def _points(spec: SweepFile) -> list[list[Override]]:
    """Every combination of grid values and zip positions, as override lists."""
    dims: list[list[list[Override]]] = []
    for key, values in spec.grid.items():
        dims.append(
            [[Override(key, v, ("grid", key), ("grid", key, i))] for i, v in enumerate(values)]
        )
    for g, group in enumerate(spec.zip):
        n = len(next(iter(group.values())))
        dims.append(
            [
                [Override(k, vs[i], ("zip", g, k), ("zip", g, k, i)) for k, vs in group.items()]
                for i in range(n)
            ]
        )
    return [[o for part in combo for o in part] for combo in itertools.product(*dims)]


def _plan_run(
    index: int,
    sources: tuple[YamlSource, YamlSource],
    variant: str | None,
    fixed: list[Override],
    point: list[Override],
    seed: int | None,
) -> PlannedRun:
    overrides = [*fixed, *point]
    if seed is not None:
        overrides.append(Override("seed", seed, ("seeds",), ("seeds",)))
    loaded = _validate(sources, overrides)
    problem = budget_problem(loaded.scenario)
    if problem is not None:
        raise _budget_error(sources, overrides, *problem)
    scenario = loaded.scenario
    return PlannedRun(
        index=index,
        key=key_of_data(scenario.model_dump(mode="json")),
        variant=variant,
        params={o.key: o.value for o in point},
        seed=scenario.seed,
        scenario=scenario,
    )


def _validate(sources: tuple[YamlSource, YamlSource], overrides: list[Override]) -> LoadedScenario:
    """Validate the base with ``overrides``; errors caused by an override point at it.

    ``sources`` is (sweep file, base scenario).
    """
    sweep_src, base_src = sources
    scratch = copy.deepcopy(base_src.data)
    for o in overrides:  # structural errors (no such list item, not a mapping), one by one
        try:
            apply_override(scratch, o.assignment, base_src.file)
        except InputError as exc:
            raise _at(sweep_src, o, exc.message.split(": ", 1)[-1], exact=False) from None
    try:
        return validate_source(base_src, [o.assignment for o in overrides])
    except InputError as exc:
        if exc.key is None:
            raise
        try:
            path = parse_key_path(exc.key.removeprefix("--set "))
        except ValueError:
            raise exc from None
        culprit = _culprit(path, overrides)
        if culprit is None:
            raise
        exact = parse_key_path(culprit.key) == path
        message = exc.message if exact else f"{format_key(path)}: {exc.message}"
        raise _at(sweep_src, culprit, message, exact) from None


def _budget_error(
    sources: tuple[YamlSource, YamlSource], overrides: list[Override], path: KeyPath, message: str
) -> InputError:
    """A size over its bound, at the override that set it, else in the base scenario."""
    sweep_src, base_src = sources
    culprit = _culprit(path, overrides)
    if culprit is None:
        return base_src.error(path, message)
    return _at(sweep_src, culprit, message, parse_key_path(culprit.key) == path)


def _culprit(path: KeyPath, overrides: list[Override]) -> Override | None:
    """The last override whose key path contains, or lies inside, ``path``."""
    for o in reversed(overrides):
        p = parse_key_path(o.key)
        n = min(len(p), len(path))
        if p[:n] == path[:n]:
            return o
    return None


def _at(sweep_src: YamlSource, o: Override, message: str, exact: bool) -> InputError:
    """An error located at override ``o``: its value's line for a bad value, else its key's."""
    if not o.where:
        return InputError(message, None, None, f"--set {o.key}")
    line = sweep_src.line_of(o.value_where if exact else o.where)
    return InputError(message, sweep_src.file, line, o.key)
