"""Choosing a policy's operating point on tuning seeds: the machinery of ``simnet tune``.

``simnet tune SOURCE --policy P --param key=v1,v2 … --seeds 1-5`` builds a sweep whose
grid is the ``--param`` values (product, last fastest), with ``fusion.policy`` set to
``P`` and the tuning seeds as its seeds, and runs it through the sweep driver and result
store (so it is resumable: rerunning skips the runs already recorded). ``SOURCE`` is a
scenario file or a sweep file; a sweep file contributes its base scenario, ``set``
overrides and its own axes and variants, and each tuned setting is then scored over every
run of the setting (all seeds × all of the sweep's other axes).

The generated sweep file is written beside the output (``<out>.sweep.yaml``, runnable with
``simnet sweep``), its runs into ``<out>.sweep/``. The chosen setting is the one with the
highest mean of the metric over its runs that produced it; a tie goes to the setting that
comes first in grid order (the ``--param`` order, values in the order given), so the
choice never depends on run order. Settings with no finite value are never chosen.

The result file (:class:`TunedParams`, :func:`load_tuned`) records the policy, the chosen
parameters, the metric, the tuning seeds and every setting's mean; a study turns it into
``--set`` overrides with :meth:`TunedParams.overrides`.
"""

from __future__ import annotations

import contextlib
import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import Field, StrictInt, StrictStr, ValidationError

from simnet.configbase import Section
from simnet.errors import InputError
from simnet.scenario import parse_key_path
from simnet.sweep.expand import SweepPlan, expand_sweep, yaml_value
from simnet.validation_errors import first_error
from simnet.yamlsource import load_yaml, parse_value

POLICY_KEY = "fusion.policy"
MAX_SEEDS = 10_000


class Setting(Section):
    """One tuned setting and its score over the tuning runs."""

    params: dict[str, Any] = Field(description="tuned key → value")
    mean: float | None = Field(description="mean metric over the runs (null: none finite)")
    n: StrictInt = Field(ge=0, description="runs with a finite metric")
    runs: StrictInt = Field(ge=0, description="runs of the setting")


class TunedParams(Section):
    """What ``simnet tune`` writes: the chosen parameters of one policy."""

    policy: StrictStr = Field(description="the fusion policy tuned")
    params: dict[str, Any] = Field(description="chosen value of every tuned key")
    metric: StrictStr = Field(description="results column maximised")
    seeds: list[StrictInt] = Field(description="tuning seeds (report on disjoint ones)")
    source: StrictStr = Field("", description="the scenario or sweep file tuned")
    set: list[StrictStr] = Field(default_factory=list, description="--set overrides of the runs")
    settings: list[Setting] = Field(default_factory=list, description="every setting's score")

    def overrides(self, include_policy: bool = True) -> list[str]:
        """``key=value`` strings for ``--set`` (the policy first, if included)."""
        out = [f"{POLICY_KEY}={yaml_value(self.policy)}"] if include_policy else []
        return out + [f"{k}={yaml_value(v)}" for k, v in self.params.items()]


def parse_param(text: str) -> tuple[str, list[Any]]:
    """``key=v1,v2,v3`` (or ``key=[v1, v2]``, a YAML list) → key and values.

    Raises
    ------
    InputError
        Not ``key=values``, a bad key path, a repeated or empty value list.
    """
    if "=" not in text:
        raise InputError(f"--param {text!r}: expected key.path=v1,v2,...")
    key, rest = (s.strip() for s in text.split("=", 1))
    try:
        parse_key_path(key)
    except ValueError as exc:
        raise InputError(f"--param {key}: {exc}") from None
    if key == POLICY_KEY or key.startswith(POLICY_KEY + "."):
        raise InputError(f"--param {key}: the policy is set by --policy")
    try:
        parsed = parse_value(rest) if rest.startswith("[") else None
        values = parsed if isinstance(parsed, list) else [parse_value(v) for v in rest.split(",")]
    except InputError as exc:
        raise InputError(f"--param {key}: {exc.message}") from None
    if not values or any(v is None for v in values):
        raise InputError(f"--param {key}: needs a comma-separated list of values")
    if len({yaml_value(v) for v in values}) != len(values):
        raise InputError(f"--param {key}: a value is repeated")
    return key, values


def parse_seeds(text: str) -> list[int]:
    """``1-5`` (inclusive range), ``1,3,7`` (a list) or ``4`` (one seed) → seeds.

    Raises
    ------
    InputError
        Not of these forms, a negative or repeated seed, an empty range.
    """
    try:
        if "-" in text and "," not in text:
            lo, hi = (int(p) for p in text.split("-", 1))
            seeds = list(range(lo, hi + 1))
        else:
            seeds = [int(p) for p in text.split(",")]
    except ValueError:
        raise InputError(f"--seeds {text!r}: expected a range 1-5 or a list 1,3,7") from None
    if not seeds or len(seeds) > MAX_SEEDS:
        raise InputError(f"--seeds {text!r}: needs 1 to {MAX_SEEDS} seeds")
    if min(seeds) < 0 or len(set(seeds)) != len(seeds):
        raise InputError(f"--seeds {text!r}: seeds must be unique and >= 0")
    return seeds


def _is_sweep_file(data: Any) -> bool:
    return isinstance(data, dict) and "base" in data and "sensors" not in data


def tune_sweep(
    source: Path,
    policy: str,
    params: dict[str, list[Any]],
    seeds: list[int],
    name: str,
    overrides: list[str] | None = None,
) -> dict[str, Any]:
    """The sweep mapping that tunes ``params`` of ``policy`` on ``seeds``.

    Parameters
    ----------
    source : Path
        A scenario file or a sweep file.
    policy : str
        Value of ``fusion.policy`` in every run.
    params : dict
        Tuned key → values (grid order).
    seeds : list of int
        Tuning seeds.
    name : str
        Name of the generated sweep.
    overrides : list of str, optional
        ``key=value`` (``--set``) added to the sweep's ``set``, so that the generated file
        alone reproduces the runs.

    Returns
    -------
    dict
        A sweep file's contents (relative paths made absolute).

    Raises
    ------
    InputError
        A tuned key or the policy is already swept by the sweep file, or a ``--set``
        override is malformed or touches a tuned key or the policy.
    """
    extra = _set_overrides(overrides or [], [POLICY_KEY, *params])
    src = load_yaml(source, what="scenario or sweep file")
    here = source.resolve().parent
    if not _is_sweep_file(src.data):
        return {"name": name, "base": str(source.resolve()), "set": {**extra, POLICY_KEY: policy},
                "grid": dict(params), "seeds": list(seeds)}  # fmt: skip
    data = dict(src.data)
    if isinstance(data["base"], str):
        data["base"] = str((here / data["base"]).resolve())
    swept = list(data.get("grid") or {}) + [k for g in data.get("zip") or [] for k in g]
    swept += [k for v in (data.get("variants") or {}).values() for k in v]
    for key in [POLICY_KEY, *params]:
        clash = [s for s in swept if overlap(s, key)]
        if clash:
            what = "--policy" if key == POLICY_KEY else f"--param {key}"
            raise InputError(f"{what}: {clash[0]!r} is already swept in {source}")
    data["name"] = name
    kept = {k: v for k, v in (data.get("set") or {}).items()
            if not overlap(k, POLICY_KEY) and not any(overlap(k, e) for e in extra)}  # fmt: skip
    data["set"] = {**kept, **extra, POLICY_KEY: policy}
    data["grid"] = {**(data.get("grid") or {}), **params}
    data["seeds"] = list(seeds)
    return data


def _set_overrides(assignments: list[str], tuned: list[str]) -> dict[str, Any]:
    """``--set key=value`` strings as a mapping; refused if they touch a tuned key."""
    out: dict[str, Any] = {}
    for text in assignments:
        if "=" not in text:
            raise InputError(f"--set {text!r}: expected key.path=value")
        key, value = (p.strip() for p in text.split("=", 1))
        try:
            parse_key_path(key)
        except ValueError as exc:
            raise InputError(f"--set {key}: {exc}") from None
        clash = next((t for t in tuned if overlap(key, t)), None)
        if clash is not None:
            what = "--policy" if clash == POLICY_KEY else f"--param {clash}"
            raise InputError(f"--set {key}: overlaps {what}")
        try:
            out[key] = parse_value(value)
        except InputError as exc:
            raise InputError(f"--set {key}: {exc.message}") from None
    return out


def overlap(a: str, b: str) -> bool:
    """Whether key paths ``a`` and ``b`` are equal or one contains the other."""
    pa, pb = parse_key_path(a), parse_key_path(b)
    n = min(len(pa), len(pb))
    return pa[:n] == pb[:n]


def write_tune_sweep(data: dict[str, Any], path: Path) -> SweepPlan:
    """Write the generated sweep file to ``path`` and expand it (every run validated).

    If expansion fails (a bad value of a tuned key, say) the file and any folders made
    for it are removed again before the error is raised: bad input writes nothing.
    """
    header = "# generated by simnet tune; run it with `simnet sweep` to extend the runs\n"
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)
    path = Path(path)
    made = [p for p in reversed(path.parents) if not p.exists()]
    existed = path.exists()
    for folder in made:
        folder.mkdir()
    path.write_text(header + text, encoding="utf-8")
    try:
        return expand_sweep(path)
    except InputError:
        if not existed:
            path.unlink(missing_ok=True)
        for folder in reversed(made):
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def settings_of(params: dict[str, list[Any]]) -> list[dict[str, Any]]:
    """Every combination of the tuned values, in grid order (last key fastest)."""
    keys = list(params)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*params.values())]


def score_settings(
    plan: SweepPlan, params: dict[str, list[Any]], metric_of: dict[str, float]
) -> list[Setting]:
    """Mean of the metric per tuned setting over the plan's runs.

    Parameters
    ----------
    plan : SweepPlan
        The expanded tuning sweep.
    params : dict
        Tuned key → values.
    metric_of : dict
        Run key → metric value (NaN or absent: the run failed or lacks the metric).

    Returns
    -------
    list of Setting
        In grid order.
    """
    settings = settings_of(params)
    index = {yaml_value(s): i for i, s in enumerate(settings)}
    values: list[list[float]] = [[] for _ in settings]
    for run in plan.runs:
        i = index[yaml_value({k: run.params[k] for k in params})]
        values[i].append(metric_of.get(run.key, math.nan))
    out = []
    for setting, vals in zip(settings, values, strict=True):
        v = np.asarray(vals, dtype=np.float64)
        finite = v[np.isfinite(v)]
        mean = float(finite.mean()) if len(finite) else None
        out.append(Setting(params=setting, mean=mean, n=len(finite), runs=len(v)))
    return out


def choose(settings: list[Setting]) -> int:
    """Index of the setting with the highest mean; ties → the first; -1 if none is finite."""
    best, best_mean = -1, -math.inf
    for i, s in enumerate(settings):
        if s.mean is not None and s.mean > best_mean:
            best, best_mean = i, s.mean
    return best


def tuned_text(result: TunedParams) -> str:
    """The result file's text (YAML, a comment line first)."""
    header = (
        f"# simnet tune: {result.policy} maximising mean {result.metric} over seeds "
        f"{result.seeds}\n"
    )
    return header + yaml.safe_dump(result.model_dump(mode="json"), sort_keys=False, width=100)


def load_tuned(path: str | Path) -> TunedParams:
    """Read a file written by ``simnet tune``.

    Raises
    ------
    InputError
        Located by file, line and key path.
    """
    src = load_yaml(path, what="tuned parameters file")
    if not isinstance(src.data, dict):
        raise src.error((), "a tuned parameters file must be a mapping of keys")
    try:
        return TunedParams.model_validate(src.data)
    except ValidationError as exc:
        where, message = first_error(exc, src.data, TunedParams)
        raise src.error(where, message) from None


def metric_values(sweep_dir: Path, plan: SweepPlan, metric: str) -> dict[str, float]:
    """Run key → ``metric`` for the plan's recorded runs (NaN for failed ones).

    Raises
    ------
    InputError
        No successful run has the metric (a misspelt name: the message lists close ones).
    """
    import difflib

    from simnet.sweep.store import STORE_NAME, ResultStore

    keys = {r.key for r in plan.runs}
    out: dict[str, float] = {}
    names: set[str] = set()
    with ResultStore(sweep_dir / STORE_NAME, readonly=True) as store:
        for row in store.rows():
            if row["key"] in keys and row["status"] == "ok":
                names.update(row["metrics"])
                value = row["metrics"].get(metric)
                out[row["key"]] = math.nan if value is None else float(value)
    if names and metric not in names:
        close = difflib.get_close_matches(metric, sorted(names), n=3)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise InputError(f"--metric {metric}: no such results column{hint}")
    return out


def run_tuning(
    plan: SweepPlan,
    params: dict[str, list[Any]],
    metric: str,
    sweep_dir: Path,
    executor: Any,
    *,
    policy: str,
    seeds: list[int],
    source: str = "",
    overrides: list[str] | None = None,
    progress: Any = None,
) -> TunedParams:
    """Run (or resume) the tuning sweep and choose the best setting.

    Parameters
    ----------
    plan : SweepPlan
        From :func:`write_tune_sweep`.
    params : dict
        Tuned key → values, grid order.
    metric : str
        Results column to maximise (:mod:`simnet.sweep.summary` names).
    sweep_dir : Path
        The tuning sweep folder.
    executor : simnet.sweep.executors.Executor
        Runs the pending runs.
    policy, seeds, source, overrides
        Recorded in the result (``overrides``: the ``--set`` strings).
    progress : simnet.sweep.progress.SweepProgress, optional
        Progress events.

    Returns
    -------
    TunedParams

    Raises
    ------
    InputError
        The metric is unknown, or no setting has a finite value of it.
    """
    from simnet.sweep.driver import run_sweep

    run_sweep(plan, sweep_dir, executor, progress=progress)
    scored = score_settings(plan, params, metric_values(sweep_dir, plan, metric))
    best = choose(scored)
    if best < 0:
        raise InputError(f"--metric {metric}: no finite value in any run of {sweep_dir}")
    return TunedParams(
        policy=policy, params=scored[best].params, metric=metric, seeds=seeds, source=source,
        set=list(overrides or []), settings=scored,
    )  # fmt: skip
