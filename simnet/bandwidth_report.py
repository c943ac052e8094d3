"""The report of ``simnet study bandwidth``, from its sweep stores alone (nothing rerun).

Reads ``OUT/plan.json`` (every test sweep's folder and run keys) and the stores it names,
and writes into ``OUT``:

- ``results.parquet`` / ``results.csv``: one row per finished test run: ``scenario``,
  ``fusion.policy``, every swept key, ``setting`` (the swept values as text), ``seed`` and
  every metric column of :mod:`simnet.sweep.summary`;
- ``summary.csv``: per (scenario, policy, setting) the mean and 95 % interval of every
  metric over seeds (:func:`simnet.sweep.aggregate.aggregate`);
- ``reach.csv``: bytes per node per second to reach ``fraction`` × the reference's IDF1,
  online and final (:func:`analysis.frontier.reach_table`), per scenario and policy, and
  ``reach_by_seed.csv`` the per-seed figures it summarises (NaN: not reached);
- ``own_setting.csv``: every policy at the scenario's own bins / precision / period
  (with the tuned values): online and final IDF1, IDP, IDR, bytes, agreement time;
- ``best_setting.csv``: every policy at its setting of highest mean online IDF1, with the
  time to a consistent global identity there;
- ``pareto_<scenario>.png`` / ``.pdf``: :func:`analysis.pareto_plot.plot_pareto`;
- ``report.md``: all of the above as Markdown.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.frontier import bytes_to_fraction_by_seed, reach_table
from analysis.report import markdown_table
from analysis.stats import mean_ci, unit_bounded
from simnet.errors import InputError

POLICY = "fusion.policy"
ONLINE, FINAL = "multicam_online_idf1", "multicam_idf1"
BYTES = "bytes_per_node_s"
AGREE, NEVER, PAIRS = (
    "fusion_agreement_time_mean", "fusion_agreement_never", "fusion_agreement_pairs"
)  # fmt: skip
METRICS = {ONLINE: "online IDF1", FINAL: "final IDF1"}


def load_record(out: Path) -> dict[str, Any]:
    """``OUT/plan.json``.

    Raises
    ------
    InputError
        The folder is not a bandwidth study folder.
    """
    path = Path(out) / "plan.json"
    if not path.is_file():
        raise InputError(f"{out}: not a bandwidth study folder (no plan.json); run the study")
    return json.loads(path.read_text(encoding="utf-8"))


def _label(params: dict[str, Any], axes: list[str]) -> str:
    if not axes:
        return "—"
    return ", ".join(f"{a.removeprefix('fusion.')}={params.get(a)}" for a in axes)


def load_study_table(out: Path, record: dict[str, Any]) -> pd.DataFrame:
    """One row per finished ok test run of the plan (module docstring)."""
    from simnet.sweep.store import STORE_NAME, ResultStore

    rows: list[dict[str, Any]] = []
    for entry in record["sweeps"].values():
        db = Path(out) / entry["folder"] / STORE_NAME
        if not db.is_file():
            continue
        keys = set(entry["keys"])
        with ResultStore(db, readonly=True) as store:
            for row in store.rows():
                if row["key"] not in keys or row["status"] != "ok":
                    continue
                rows.append({"scenario": entry["scenario"], POLICY: entry["policy"],
                             **row["params"], "setting": _label(row["params"], entry["axes"]),
                             "seed": row["seed"], "key": row["key"], **row["metrics"]})  # fmt: skip
    return pd.DataFrame(rows)


def own_values(record: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Scenario → swept key → the scenario's own value (with the study's overrides)."""
    from simnet.scenario import load_scenario, parse_key_path

    out: dict[str, dict[str, Any]] = {}
    axes = sorted({a for e in record["sweeps"].values() for a in e["axes"]})
    for name, file in record["scenarios"].items():
        entry = next(e for e in record["sweeps"].values() if e["scenario"] == name)
        sets = [f"{k}={json.dumps(v)}" for k, v in entry["set"].items() if k not in axes]
        data = load_scenario(file, sets).scenario.model_dump(mode="json")
        values = {}
        for key in axes:
            node: Any = data
            for part in parse_key_path(key):
                node = node[part] if isinstance(node, dict | list) else None
            values[key] = node
        out[name] = values
    return out


def _ci(values: np.ndarray, column: str, scale: float = 1.0, digits: int = 1) -> str:
    mean, lo, hi = mean_ci(np.asarray(values, dtype=np.float64), unit=unit_bounded(column))
    if not np.isfinite(mean):
        return ""
    if column == AGREE:
        lo = max(lo, 0.0)  # a time: the t interval is cut at zero
    return f"{scale * mean:.{digits}f} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def _never(part: pd.DataFrame) -> float:
    if NEVER not in part or PAIRS not in part:
        return float("nan")
    pairs = part[PAIRS].sum()
    return float(100.0 * part[NEVER].sum() / pairs) if pairs > 0 else float("nan")


def setting_row(part: pd.DataFrame) -> dict[str, Any]:
    """Seeds, online / final IDF1, IDP, IDR (%, mean [95 % CI]), bytes, agreement time."""
    row: dict[str, Any] = {"seeds": len(part)}
    for col, name in [(ONLINE, "online IDF1"), (FINAL, "final IDF1"),
                      ("multicam_idp", "IDP"), ("multicam_idr", "IDR")]:  # fmt: skip
        row[name] = _ci(part[col], col, 100.0) if col in part else ""
    row["B/node/s"] = float(part[BYTES].mean())
    row["agreement s"] = _ci(part[AGREE], AGREE) if AGREE in part else ""
    row["never agreed %"] = _never(part)
    return row


def _nearest(swept: list[Any], value: Any) -> Any:
    """The swept value standing for an own value that was not swept: the nearest on a log
    scale for positive numbers (ties: the smaller), else the first swept."""
    numbers = [v for v in swept if isinstance(v, int | float) and not isinstance(v, bool)]
    if len(numbers) == len(swept) and isinstance(value, int | float) and value > 0:
        if all(v > 0 for v in numbers):
            return min(sorted(numbers), key=lambda v: abs(np.log(v / value)))
    return swept[0]


def own_setting_table(table: pd.DataFrame, own: dict[str, dict[str, Any]]) -> pd.DataFrame:
    """Every (scenario, policy) at the scenario's own values of its swept keys; an own value
    that was not swept for that policy (fp16 where only int8 ran, a period between two
    swept ones) is replaced by the nearest swept value (:func:`_nearest`)."""
    records = []
    for (scenario, policy), part in table.groupby(["scenario", POLICY], sort=False):
        keep = np.ones(len(part), dtype=bool)
        for key, value in own[scenario].items():
            if key in part and part[key].notna().any():
                swept = list(dict.fromkeys(part[key].dropna().tolist()))
                if value not in swept:
                    value = _nearest(swept, value)
                keep &= (part[key] == value).to_numpy()
        if keep.any():
            sel = part[keep]
            records.append({"scenario": scenario, "policy": policy,
                            "setting": sel["setting"].iloc[0], **setting_row(sel)})  # fmt: skip
    return pd.DataFrame(records)


def best_setting_table(table: pd.DataFrame) -> pd.DataFrame:
    """Every (scenario, policy) at its setting of highest mean online IDF1."""
    metric = ONLINE if ONLINE in table else FINAL
    records = []
    for (scenario, policy), part in table.groupby(["scenario", POLICY], sort=False):
        means = part.groupby("setting", sort=False)[metric].mean()
        best = means.idxmax() if means.notna().any() else means.index[0]
        sel = part[part["setting"] == best]
        records.append({"scenario": scenario, "policy": policy, "setting": best,
                        **setting_row(sel)})  # fmt: skip
    return pd.DataFrame(records)


def _bytes(v: float) -> str:
    """Bytes per node per second, 3 significant digits at most (0.0124, 184, 2.73e+06)."""
    if v == 0 or 1 <= abs(v) < 1e5:
        return f"{v:.0f}" if abs(v) >= 100 or v == 0 else f"{v:.3g}"
    return f"{v:.3g}"


def reach_markdown(reach: pd.DataFrame) -> pd.DataFrame:
    """The bytes-to-reach table in the report's layout: one row per scenario and policy."""
    cells: dict[tuple[str, str], dict[str, str]] = {}
    for d in reach.to_dict("records"):
        key = (str(d["scenario"]), str(d[POLICY]))
        name = METRICS.get(d["metric"], d["metric"])
        if d["n_reached"] == 0:
            text = f"not reached (0/{d['n_seeds']})"
        else:
            text = (f"{_bytes(d['mean'])} [{_bytes(d['lo'])}, {_bytes(d['hi'])}] "
                    f"({d['n_reached']}/{d['n_seeds']})")  # fmt: skip
        cells.setdefault(key, {})[name] = text
        median = d["median"]
        cells[key][f"{name} median"] = "not reached" if not np.isfinite(median) else _bytes(median)
    rows = [{"scenario": s, "policy": p, **c} for (s, p), c in cells.items()]
    return pd.DataFrame(rows)


def _tuned_markdown(out: Path, record: dict[str, Any]) -> pd.DataFrame:
    from simnet.tune import load_tuned

    rows = []
    for name, rel in record.get("tuning", {}).items():
        path = Path(out) / rel
        if not path.is_file():
            continue
        tuned = load_tuned(path)
        scenario, policy = name.split("/", 1)
        for key, value in tuned.params.items():
            tried = [s.params[key] for s in tuned.settings]
            edge = " (edge of range)" if value in (tried[0], tried[-1]) and len(tried) > 2 else ""
            best = max((s.mean for s in tuned.settings if s.mean is not None), default=np.nan)
            rows.append({"scenario": scenario, "policy": policy, "key": key,
                         "chosen": f"{value}{edge}", "tried": ", ".join(map(str, tried)),
                         f"mean {tuned.metric} (%)": 100.0 * best})  # fmt: skip
    return pd.DataFrame(rows)


def write_report(out: Path) -> Path:
    """Write every table, figure and ``report.md`` from the stores (module docstring)."""
    from analysis.pareto_plot import plot_pareto
    from simnet.sweep.aggregate import aggregate
    from simnet.sweep.export import write_parquet

    out = Path(out)
    record = load_record(out)
    table = load_study_table(out, record)
    if len(table) == 0:
        raise InputError(f"{out}: no finished test runs in the study's stores yet")
    # axes of sweeps with finished runs only (mid-study, later sweeps have none yet)
    axes = sorted({a for e in record["sweeps"].values() for a in e["axes"]} & set(table))
    table = table.sort_values(["scenario", POLICY, *axes, "seed"], kind="stable",
                              ignore_index=True)  # fmt: skip
    write_parquet(table, out / "results.parquet")
    table.to_csv(out / "results.csv", index=False)
    aggregate(table.drop(columns=["key"]), ["scenario", POLICY, "setting"]).to_csv(
        out / "summary.csv", index=False
    )
    ref, fraction = record["reference"], float(record["fraction"])
    scores = tuple(m for m in METRICS if m in table)
    reach = reach_table(table, scores, reference=ref, fraction=fraction, by=["scenario"])
    reach.to_csv(out / "reach.csv", index=False)
    per_seed = [
        bytes_to_fraction_by_seed(table, reference=ref, score=m, fraction=fraction,
                                  by=["scenario"]).assign(metric=m)
        for m in scores
    ]  # fmt: skip
    pd.concat(per_seed, ignore_index=True).to_csv(out / "reach_by_seed.csv", index=False)
    own = own_setting_table(table, own_values(record))
    own.to_csv(out / "own_setting.csv", index=False)
    best = best_setting_table(table)
    best.to_csv(out / "best_setting.csv", index=False)
    figures = []
    for scenario, part in table.groupby("scenario", sort=False):
        frame = part.assign(policy=part[POLICY])
        plot_pareto(frame, out / f"pareto_{scenario}", references=(ref,), fraction=fraction,
                    metrics=[(m, METRICS[m]) for m in scores])  # fmt: skip
        figures.append(scenario)
    text = report_text(record, table, reach, own, best, _tuned_markdown(out, record), figures)
    (out / "report.md").write_text(text, encoding="utf-8")
    return out / "report.md"


def _runs_summary(record: dict[str, Any], table: pd.DataFrame) -> str:
    planned = sum(len(e["keys"]) for e in record["sweeps"].values())
    wall = sum(s.get("wall_s", 0.0) for s in record.get("sessions", []))
    per_run = table["key"].nunique()
    return (f"{per_run} of {planned} planned test runs finished; study wall time "
            f"{wall:.0f} s over {len(record.get('sessions', []))} invocation(s)")  # fmt: skip


def report_text(
    record: dict[str, Any], table: pd.DataFrame, reach: pd.DataFrame, own: pd.DataFrame,
    best: pd.DataFrame, tuned: pd.DataFrame, figures: list[str],
) -> str:  # fmt: skip
    """``report.md`` (module docstring)."""
    mode = "**quick** (a reduced grid: a smoke run, not results)" if record["quick"] else "full"
    seeds = record["seeds"]
    pct = f"{100 * record['fraction']:.0f} %"
    parts = [
        f"# simnet study bandwidth: {record['study']}",
        "",
        f"Mode: {mode}. Test seeds {seeds}; tuning seeds {record['tuning_seeds']} (tuned "
        f"metric `{record['tuning_metric']}`). Reference (100 %): `{record['reference']}`. "
        f"{_runs_summary(record, table)}.",
        "",
        *[f"- note: {n}" for n in record.get("notes", [])],
        "",
        "## Operating points chosen on the tuning seeds",
        "",
        markdown_table(tuned, index=False, digits=1) if len(tuned) else "(nothing tuned)",
        "",
        f"## Bytes per node per second to reach {pct} of `{record['reference']}`",
        "",
        f"Per seed, the policy's Pareto frontier (over its settings) against {pct} of the "
        "best IDF1 of the reference's settings at that seed, interpolated on log bytes; "
        "geometric mean [95 % CI on log bytes] over the seeds that reached it (count in "
        "brackets), and the median "
        "over all seeds with 'not reached' as infinitely many bytes.",
        "",
        markdown_table(reach_markdown(reach), index=False),
        "",
        "## Every policy at the scenario's own setting (tuned thresholds)",
        "",
        "IDF1, IDP, IDR in %, mean [95 % CI over seeds, logit-bounded]; agreement: time from "
        "a person's first sighting by a later camera to that camera's online label matching "
        "the earlier camera's final one (s, over the pairs that agreed; the interval cut at "
        "zero), and the share of pairs that never agreed. An own value the study did not sweep "
        "is replaced by the nearest swept one (log scale, ties to the smaller; fp16 by int8 "
        "where only int8 ran): the `setting` column names what was used.",
        "",
        markdown_table(own, index=False, digits=1) if len(own) else "(no run at the own setting)",
        "",
        "## Every policy at its best setting (highest mean online IDF1)",
        "",
        markdown_table(best, index=False, digits=1),
        "",
    ]
    for scenario in figures:
        parts += [f"### {scenario}", "", f"![{scenario}](pareto_{scenario}.png)", ""]
    return "\n".join(parts)
