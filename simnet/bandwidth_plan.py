"""The bandwidth study file and its plan: which tuning and test sweeps ``simnet study
bandwidth`` runs.

A study file (``scenarios/studies/bandwidth.yaml``) names the scenarios, the sharing
policies, the axes each policy is swept over (bins, precision, period …), the test seeds,
and what is tuned on which tuning seeds. :func:`study_plan` turns it into one
:class:`SweepJob` per (scenario, policy) for tuning (the scenario's own setting, every
tuned value × tuning seed) and one per (scenario, policy) for testing (the policy's axes as
a product × test seeds, with the tuned values in ``set``). Every job is an ordinary sweep
file, run through the sweep driver and store, so the study resumes where it stopped.

``quick`` (the file's ``quick`` section) restricts the scenarios and policies, replaces the
seeds, adds overrides (a shorter ``duration``; a scenario's ``quick_set`` after it) and
keeps only the first and last value of every axis and tuned parameter (``corners``): a
smoke run of the whole pipeline.

A policy that this build of simnet does not know (``central`` before it exists) is left
out, and the reference falls back to ``fallback_reference``; the plan says so in
:attr:`StudyPlan.notes`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import Field, StrictInt, StrictStr, ValidationError, model_validator

from simnet.configbase import SafeName, Section
from simnet.errors import InputError
from simnet.fusion.config import POLICIES
from simnet.validation_errors import first_error
from simnet.yamlsource import load_yaml

POLICY_KEY = "fusion.policy"


class Axis(Section):
    """One swept scenario key and its values."""

    key: StrictStr = Field(description="dotted key path (as --set takes it)")
    values: list[Any] = Field(min_length=1, description="values, in the order swept")


class ScenarioEntry(Section):
    """One scenario of the study."""

    file: StrictStr = Field(description="scenario file, relative to the study file")
    set: dict[str, Any] = Field(default_factory=dict, description="overrides of every run")
    axes: dict[str, list[Any]] = Field(
        default_factory=dict, description="axis name → values replacing the study's values"
    )
    skip: list[StrictStr] = Field(default_factory=list, description="policies not run here")
    quick_set: dict[str, Any] = Field(
        default_factory=dict, description="overrides of this scenario's runs with --quick"
    )


class Tuning(Section):
    """What is tuned, on which seeds, maximising what."""

    seeds: list[StrictInt] = Field(min_length=1, description="tuning seeds")
    metric: StrictStr = Field("multicam_online_idf1", description="results column maximised")
    params: dict[str, dict[str, list[Any]]] = Field(
        default_factory=dict,
        description="policy (or 'default') → tuned key → values; 'none' is never tuned",
    )


class Quick(Section):
    """The ``--quick`` subset."""

    scenarios: list[StrictStr] | None = Field(None, description="scenarios kept (None: all)")
    policies: list[StrictStr] | None = Field(None, description="policies kept (None: all)")
    seeds: list[StrictInt] = Field(min_length=1, description="test seeds")
    tuning_seeds: list[StrictInt] = Field(min_length=1, description="tuning seeds")
    tuning_params: dict[str, dict[str, list[Any]]] | None = Field(
        None, description="tuned values replacing tuning.params (None: those, at corners)"
    )
    set: dict[str, Any] = Field(default_factory=dict, description="extra overrides (duration)")
    axes: dict[str, list[Any]] = Field(
        default_factory=dict, description="axis name → values replacing every other value"
    )
    corners: bool = Field(True, description="keep only the first and last value of each axis")


class StudyFile(Section):
    """A bandwidth study (module docstring)."""

    name: SafeName = Field(description="study name")
    description: StrictStr = Field("", description="free text")
    reference: StrictStr = Field("central", description="the centralized bound's policy")
    fallback_reference: StrictStr = Field(
        "detections", description="reference used while `reference` is not available"
    )
    fraction: float = Field(0.95, gt=0, le=1, description="fraction of the reference to reach")
    seeds: list[StrictInt] = Field(min_length=1, description="test seeds (disjoint from tuning)")
    tuning: Tuning
    axes: dict[str, Axis] = Field(description="axis name → key and values")
    policies: dict[str, list[StrictStr]] = Field(description="policy → names of its axes")
    scenarios: dict[SafeName, ScenarioEntry] = Field(min_length=1)
    quick: Quick | None = None

    @model_validator(mode="after")
    def _consistent(self) -> StudyFile:
        for policy, names in self.policies.items():
            for n in names:
                if n not in self.axes:
                    raise ValueError(f"policies.{policy}: unknown axis {n!r}")
            keys = [self.axes[n].key for n in names]
            if len(set(keys)) != len(keys):
                raise ValueError(f"policies.{policy}: two axes sweep the same key")
        for name, entry in self.scenarios.items():
            for n in entry.axes:
                if n not in self.axes:
                    raise ValueError(f"scenarios.{name}.axes: unknown axis {n!r}")
        if set(self.seeds) & set(self.tuning.seeds):
            raise ValueError("seeds and tuning.seeds must be disjoint (report on unseen seeds)")
        if self.quick is not None:
            if set(self.quick.seeds) & set(self.quick.tuning_seeds):
                raise ValueError("quick: seeds and tuning_seeds must be disjoint")
            for s in self.quick.scenarios or []:
                if s not in self.scenarios:
                    raise ValueError(f"quick.scenarios: unknown scenario {s!r}")
            for p in self.quick.policies or []:
                if p not in self.policies:
                    raise ValueError(f"quick.policies: unknown policy {p!r}")
            for n in self.quick.axes:
                if n not in self.axes:
                    raise ValueError(f"quick.axes: unknown axis {n!r}")
        return self


@dataclass(frozen=True)
class SweepJob:
    """One sweep of the study.

    Attributes
    ----------
    stage : str
        ``tune`` or ``test``.
    scenario, policy : str
    sweep : dict
        The sweep file's contents (absolute base path).
    file : Path
        Where the sweep file is written (its runs go to ``file`` without ``.yaml``).
    tuned : dict
        Tuned key → values (tuning jobs only).
    """

    stage: str
    scenario: str
    policy: str
    sweep: dict[str, Any]
    file: Path
    tuned: dict[str, list[Any]] = field(default_factory=dict)

    @property
    def folder(self) -> Path:
        """The sweep folder (results store and run folders)."""
        return self.file.with_suffix("")

    @property
    def n_runs(self) -> int:
        """Runs of the sweep (product of the grid × seeds)."""
        n = len(self.sweep["seeds"])
        for values in self.sweep.get("grid", {}).values():
            n *= len(values)
        return n


@dataclass
class StudyPlan:
    """Every sweep of a study, and what was left out."""

    spec: StudyFile
    source: Path
    quick: bool
    reference: str
    seeds: list[int]
    tuning_seeds: list[int]
    scenarios: dict[str, Path]
    tune: list[SweepJob] = field(default_factory=list)
    test: list[SweepJob] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def policies(self, scenario: str) -> list[str]:
        """Policies tested on ``scenario``, in study-file order."""
        return [j.policy for j in self.test if j.scenario == scenario]


def load_study_file(path: str | Path) -> StudyFile:
    """Read and validate a study file.

    Raises
    ------
    InputError
        Located by file, line and key path.
    """
    src = load_yaml(path, what="study file")
    if not isinstance(src.data, dict):
        raise src.error((), "a study file must be a mapping of keys")
    try:
        spec = StudyFile.model_validate(src.data)
    except ValidationError as exc:
        where, message = first_error(exc, src.data, StudyFile)
        raise src.error(where, message) from None
    for policy in spec.policies:
        if policy not in POLICIES and policy != spec.reference:
            raise src.error(("policies", policy), f"unknown policy (known: {', '.join(POLICIES)})")
    return spec


def _corners(values: list[Any]) -> list[Any]:
    return list(values) if len(values) <= 2 else [values[0], values[-1]]


def tuned_grid(spec: StudyFile, policy: str, quick: Quick | None = None) -> dict[str, list[Any]]:
    """Tuned key → values of ``policy`` (its own entry, else ``default``; none for ``none``).

    With ``quick``: its ``tuning_params`` if given, else the study's values at corners (if
    ``quick.corners``).
    """
    if policy == "none":
        return {}
    if quick is not None and quick.tuning_params is not None:
        table = quick.tuning_params
        return {k: list(v) for k, v in table.get(policy, table.get("default", {})).items()}
    grid = spec.tuning.params.get(policy, spec.tuning.params.get("default", {}))
    corners = bool(quick and quick.corners)
    return {k: _corners(v) if corners else list(v) for k, v in grid.items()}


def test_grid(
    spec: StudyFile, entry: ScenarioEntry, policy: str, quick: Quick | None = None
) -> dict[str, list[Any]]:
    """Swept key → values of ``policy`` on one scenario.

    The values are the quick subset's (if given and it names the axis), else the scenario's,
    else the study's; with ``quick.corners`` only the first and last are kept.
    """
    corners = bool(quick and quick.corners)
    grid = {}
    for name in spec.policies[policy]:
        values = entry.axes.get(name, spec.axes[name].values)
        if quick is not None and name in quick.axes:
            values = quick.axes[name]
        grid[spec.axes[name].key] = _corners(values) if corners else list(values)
    return grid


def study_plan(
    path: str | Path,
    out: Path,
    quick: bool = False,
    tuned: dict[str, dict[str, dict[str, Any]]] | None = None,
    reference: str | None = None,
) -> StudyPlan:
    """The tuning and test sweeps of the study file at ``path``.

    Parameters
    ----------
    path : str or Path
        The study file.
    out : Path
        The study folder: tuning sweeps go to ``out/tune/<scenario>/<policy>.yaml``, test
        sweeps to ``out/test/<scenario>/<policy>.yaml``.
    quick : bool
        Use the file's ``quick`` subset.
    tuned : dict, optional
        Scenario → policy → chosen key → value, put into every test sweep's ``set``; a
        policy absent here is tested with the scenario's own values.
    reference : str, optional
        The reference policy instead of the file's ``reference`` (it must be one of the
        file's policies).

    Returns
    -------
    StudyPlan
    """
    path = Path(path)
    spec = load_study_file(path)
    if quick and spec.quick is None:
        raise InputError(f"--quick: the study file {path} has no quick section")
    q = spec.quick if quick else None
    names = list(spec.scenarios) if q is None or q.scenarios is None else list(q.scenarios)
    notes = []
    available = [p for p in spec.policies if p in POLICIES]
    for p in spec.policies:
        if p not in POLICIES:
            notes.append(f"policy {p!r} is not available in this build: left out")
    if reference is not None and reference not in spec.policies:
        raise InputError(f"--reference {reference}: not a policy of the study file {path}")
    reference = spec.reference if reference is None else reference
    if reference not in POLICIES:
        fallback = spec.fallback_reference
        notes.append(f"reference {reference!r} unavailable: {fallback!r} is the 100 %")
        reference = fallback
    plan = StudyPlan(
        spec, path, quick, reference, list(q.seeds if q else spec.seeds),
        list(q.tuning_seeds if q else spec.tuning.seeds),
        {n: (path.parent / spec.scenarios[n].file).resolve() for n in names}, notes=notes,
    )  # fmt: skip
    extra = dict(q.set) if q else {}
    for name in names:
        entry = spec.scenarios[name]
        common = {**entry.set, **extra, **(entry.quick_set if q else {})}
        kept = available if q is None or q.policies is None else q.policies
        for policy in (p for p in available if p not in entry.skip and p in kept):
            params = tuned_grid(spec, policy, q)
            base = str(plan.scenarios[name])
            if params:
                sweep = {"name": f"tune_{name}_{policy}", "base": base,
                         "set": {**common, POLICY_KEY: policy}, "grid": params,
                         "seeds": plan.tuning_seeds}  # fmt: skip
                file = out / "tune" / name / f"{policy}.yaml"
                plan.tune.append(SweepJob("tune", name, policy, sweep, file, params))
            chosen = (tuned or {}).get(name, {}).get(policy, {})
            grid = test_grid(spec, entry, policy, q)
            sweep = {"name": f"{spec.name}_{name}_{policy}", "base": base,
                     "set": {**common, **chosen, POLICY_KEY: policy}, "grid": grid,
                     "seeds": plan.seeds}  # fmt: skip
            file = out / "test" / name / f"{policy}.yaml"
            plan.test.append(SweepJob("test", name, policy, sweep, file))
    return plan
