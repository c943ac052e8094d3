"""``simnet validate``: check a scenario or a sweep file as ``run`` or ``sweep`` would.

A scenario is validated (schema, cross-references), its size checked
(:func:`simnet.preflight.check_budget`) and its engine built, which opens every
referenced file (:func:`simnet.preflight.build_simulation`). A sweep file (a mapping
with a ``base`` key) is expanded, every run validated and size-checked, and the engine
of the first run of each variant built.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from simnet.yamlsource import load_yaml

if TYPE_CHECKING:
    from simnet.sweep.expand import SweepPlan


def is_sweep(data: object) -> bool:
    """A sweep file's data: a mapping with ``base`` and no ``sensors``."""
    return isinstance(data, dict) and "base" in data and "sensors" not in data


def validate_file(file: str | Path, overrides: list[str] | None = None) -> str:
    """Validate ``file``; returns ``ok`` or ``ok (sweep of N runs)``.

    Raises
    ------
    InputError
        The first problem, located by file, line and key path.
    """
    src = load_yaml(file, what="scenario or sweep file")
    if is_sweep(src.data):
        from simnet.sweep.expand import expand_sweep

        plan = expand_sweep(file, overrides)
        _check_files(plan)
        n = len(plan.runs)
        return f"ok (sweep {plan.name} of {n} run{'s' if n != 1 else ''})"
    from simnet.preflight import build_simulation, check_budget
    from simnet.scenario import validate_source

    loaded = validate_source(src, overrides or [])
    check_budget(loaded)
    build_simulation(loaded)
    return "ok"


def _check_files(plan: SweepPlan) -> None:
    """Build the engine of the first run of each variant: its referenced files are opened."""
    from simnet.preflight import build_simulation
    from simnet.scenario import LoadedScenario

    seen: set[str | None] = set()
    for run in plan.runs:
        if run.variant not in seen:
            seen.add(run.variant)
            build_simulation(LoadedScenario(run.scenario, plan.file, plan.base_dir))
