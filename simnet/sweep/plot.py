"""Figures of a sweep: any metric against a swept key or another metric, and named figures.

``plot_xy`` draws ``y`` against ``x`` with one curve per value of ``hue``: each point is
the mean over the seeds of one setting with its 95 % t-interval (a shaded band, and a
horizontal bar when ``x`` is itself a metric). When ``x`` is a swept key, the swept keys
other than ``x`` and ``hue`` split the curves further; when ``x`` is a metric (e.g.
``bytes_per_node_s``), they vary along each curve and label its points.

Named figures (:data:`FIGURES`) are drawn by :mod:`analysis.plots` from the results:

``accuracy-vs-bandwidth``
    multi-camera IDF1 against bytes per node per second (log x), one curve per sharing
    policy (``fusion.policy``, or ``--hue``), points labelled by their setting.
``dropout-topology``
    multi-camera IDF1 against the swept loss key (a swept key containing ``loss``), one
    curve per topology (a swept key containing ``topology``, else the variants, or ``--hue``).
``latency``
    the same against the swept latency key (containing ``latency``), in ms, log x.
``pareto``
    per sharing policy (``fusion.policy``, or ``--hue``) the Pareto frontier of IDF1 against
    bytes per node per second (log x) with 95 % seed bands, one panel for the online and
    one for the final multi-camera IDF1 (``--y`` draws one panel), and a line at 95 % of
    the ``central`` (else ``detections``) policy's best IDF1 (:mod:`analysis.pareto_plot`).

Every figure is written as PNG and PDF (``<out>.png``, ``<out>.pdf``).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml
from matplotlib.axes import Axes
from matplotlib.ticker import FuncFormatter, LogLocator

from analysis import plots
from analysis.plots import new_figure, save_figure
from simnet.errors import InputError
from simnet.sweep.aggregate import aggregate
from simnet.sweep.export import load_results

FIGURES = ("accuracy-vs-bandwidth", "dropout-topology", "latency", "pareto")
DEFAULT_Y = "multicam_idf1"


@dataclass
class Curve:
    """One curve: points sorted by x, with intervals (arrays of shape (n,))."""

    label: str
    x: np.ndarray
    x_lo: np.ndarray
    x_hi: np.ndarray
    y: np.ndarray
    y_lo: np.ndarray
    y_hi: np.ndarray
    point_labels: list[str]
    connected: bool = True


# --- loading and checking ------------------------------------------------------------------


def _hint(name: str, choices: list[str]) -> str:
    close = difflib.get_close_matches(name, choices, n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _require_column(table: pd.DataFrame, name: str, what: str) -> None:
    if name not in table.columns:
        choices = [str(c) for c in table.columns]
        raise InputError(f"{what} {name!r}: no such column{_hint(name, choices)}")


def _filter(table: pd.DataFrame, where: list[str]) -> pd.DataFrame:
    """Rows whose ``column`` equals ``value`` for every ``column=value`` (value as YAML)."""
    for item in where:
        column, sep, text = item.partition("=")
        if not sep:
            raise InputError(f"--where {item!r}: expected column=value")
        column = column.strip()
        _require_column(table, column, "--where")
        value = yaml.safe_load(text)
        col = table[column]
        if pd.api.types.is_numeric_dtype(col) and isinstance(value, int | float):
            mask = np.isclose(col.to_numpy(np.float64), float(value), rtol=0, atol=1e-12)
        else:
            mask = col.astype(str).to_numpy() == str(text.strip())
        table = table[mask]
    return table


def _load(sweep_dir: Path, where: list[str]) -> tuple[pd.DataFrame, list[str]]:
    table, settings = load_results(sweep_dir)
    table = _filter(table[table["status"] == "ok"], where)
    if len(table) == 0:
        raise InputError("no finished runs to plot (after --where)", sweep_dir)
    return table, settings


def _short(key: str) -> str:
    """``network.link.loss.p`` → ``p``, ``fusion.period_frames`` → ``period_frames``."""
    return key.rsplit(".", 1)[-1]


def _label(row: pd.Series, keys: list[str]) -> str:
    return ", ".join(f"{_short(k)}={_fmt(row[k])}" for k in keys)


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


# --- the generic plot ----------------------------------------------------------------------


def curves(
    table: pd.DataFrame, settings: list[str], x: str, y: str, hue: str | None
) -> list[Curve]:
    """Aggregate ``table`` over seeds and split it into curves (see the module docstring).

    Parameters
    ----------
    table : pandas.DataFrame
        Results of ok runs.
    settings : list of str
        The setting columns (variant and swept keys).
    x, y : str
        Columns; ``x`` a setting or a metric, ``y`` a metric.
    hue : str, optional
        A setting column giving one curve per value.

    Returns
    -------
    list of Curve
        Sorted by label.
    """
    x_is_setting = x in settings
    metrics = [y] if x_is_setting else [y, x]
    agg = aggregate(table, settings, metrics)
    rest = [s for s in settings if s not in (x, hue)]
    by = ([hue] if hue else []) + (rest if x_is_setting else [])
    along = [] if x_is_setting else rest
    out = []
    groups = agg.groupby(by, sort=True, dropna=False) if by else [((), agg)]
    for key, part in groups:
        key = key if isinstance(key, tuple) else (key,)
        label = ", ".join(
            _fmt(v) if k == hue else f"{_short(k)}={_fmt(v)}" for k, v in zip(by, key, strict=True)
        )
        if x_is_setting:
            xs = part[x].to_numpy()
            x_lo = x_hi = xs
        else:
            xs, x_lo, x_hi = (part[f"{x}_{s}"].to_numpy() for s in ("mean", "lo", "hi"))
        order = np.argsort(xs, kind="stable") if _numeric(xs) else np.arange(len(xs))
        out.append(
            Curve(
                label=label or y,
                x=xs[order],
                x_lo=x_lo[order],
                x_hi=x_hi[order],
                y=part[f"{y}_mean"].to_numpy()[order],
                y_lo=part[f"{y}_lo"].to_numpy()[order],
                y_hi=part[f"{y}_hi"].to_numpy()[order],
                point_labels=[_label(part.iloc[i], along) for i in order] if along else [],
                connected=len(along) <= 1,
            )
        )
    return out


def _numeric(values: np.ndarray) -> bool:
    return bool(len(values)) and all(
        isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
        for v in values
    )


def draw_curves(ax: Axes, items: list[Curve], categorical: list[Any] | None) -> None:
    """Mean lines with markers, shaded y intervals, x error bars and point labels."""
    for k, c in enumerate(items):
        color = f"C{k % 10}"
        xs = np.array([categorical.index(v) for v in c.x], float) if categorical else c.x
        xs = np.asarray(xs, dtype=np.float64)
        if c.connected:  # a line through the settings, the y interval as a band
            ax.plot(xs, c.y, marker="o", color=color, label=c.label)
            ax.fill_between(xs, c.y_lo, c.y_hi, color=color, alpha=0.2, linewidth=0)
        else:  # settings that differ in several keys: points with y error bars
            yerr = np.vstack([c.y - c.y_lo, c.y_hi - c.y])
            ax.errorbar(xs, c.y, yerr=yerr, fmt="o", color=color, label=c.label, capsize=2)
        if not categorical and np.any(c.x_hi > c.x_lo):
            xerr = np.vstack([c.x - c.x_lo, c.x_hi - c.x])
            ax.errorbar(xs, c.y, xerr=xerr, fmt="none", ecolor=color, alpha=0.6, capsize=2)
        for xi, yi, text in zip(xs, c.y, c.point_labels, strict=False):
            note = ax.annotate(text, (xi, yi), textcoords="offset points", xytext=(4, 4),
                               fontsize=6, color=color, annotation_clip=True)  # fmt: skip
            note.set_in_layout(False)
    if categorical:
        ax.set_xticks(range(len(categorical)), [_fmt(v) for v in categorical])


def plot_xy(
    sweep_dir: str | Path,
    x: str,
    y: str = DEFAULT_Y,
    hue: str | None = None,
    *,
    out: str | Path | None = None,
    where: list[str] | None = None,
    logx: bool | None = None,
) -> list[Path]:
    """``y`` against ``x``, one curve per ``hue`` value, mean ± 95 % interval over seeds.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep folder.
    x, y : str
        Columns of the results table (:mod:`simnet.sweep.export`, metric names in
        :mod:`simnet.sweep.summary`).
    hue : str, optional
        A setting column (``fusion.policy``, ``variant``).
    out : str or Path, optional
        Output path (suffix replaced by .png and .pdf); default
        ``<sweep_dir>/plots/<y>_vs_<x>[_by_<hue>]``.
    where : list of str, optional
        ``column=value`` filters.
    logx : bool, optional
        Log x axis; default: log for byte counts when every x is positive.

    Returns
    -------
    list of Path
        The PNG and the PDF.
    """
    sweep_dir = Path(sweep_dir)
    table, settings = _load(sweep_dir, where or [])
    for name, what in ((x, "--x"), (y, "--y")):
        _require_column(table, name, what)
    if hue is not None:
        _require_column(table, hue, "--hue")
        if hue not in settings:
            raise InputError(f"--hue {hue!r}: not a swept key (swept: {', '.join(settings)})")
    if not pd.api.types.is_numeric_dtype(table[y]):
        raise InputError(f"--y {y!r}: not a numeric column")
    items = curves(table, settings, x, y, hue)
    categorical = None
    if x in settings and not pd.api.types.is_numeric_dtype(table[x]):
        categorical = list(dict.fromkeys(v for c in items for v in c.x))
    fig, ax = new_figure()
    draw_curves(ax, items, categorical)
    positive = (
        all(np.all(np.asarray(c.x, dtype=object) > 0) for c in items) if not categorical else False
    )
    if logx if logx is not None else ("bytes" in x and positive):
        ax.set_xscale("log")
        ax.xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        for axis_formatter in (ax.xaxis.set_major_formatter, ax.xaxis.set_minor_formatter):
            axis_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    ax.set_title(f"{y} against {x} (mean ± 95 % CI over seeds)", fontsize=9)
    if hue or len(items) > 1:
        ax.legend(title=hue, fontsize=7)
    name = (f"{y}_vs_{x}" + (f"_by_{hue}" if hue else "")).replace(".", "-")
    return save_figure(fig, Path(out) if out else sweep_dir / "plots" / name)


_UNITS = {
    "bytes_per_node_s": "bytes per node per second (B/s)",
    "multicam_idf1": "multi-camera IDF1",
    "mean_mota": "MOTA (mean over cameras)",
    "mean_idf1": "IDF1 (mean over cameras)",
    "network.link.loss.p": "packet loss probability",
    "network.link.latency": "link latency (s)",
}


def axis_label(column: str) -> str:
    """A readable axis label (with units) for a results column."""
    return _UNITS.get(column, column)


# --- named figures -------------------------------------------------------------------------


def _swept(settings: list[str]) -> str:
    return ", ".join(settings) if settings else "nothing"


def _find(
    settings: list[str], word: str, given: str | None, what: str, figure: str = "this figure"
) -> str:
    """``given`` if set, else the first setting whose key contains ``word``."""
    if given is not None:
        if given not in settings:
            raise InputError(f"{what} {given!r}: not a swept key (swept: {_swept(settings)})")
        return given
    for s in settings:
        if word in s:
            return s
    raise InputError(
        f"--figure {figure} needs a swept key containing {word!r} for {what} "
        f"(this sweep varies: {_swept(settings)}); name one with {what}"
    )


def _group_column(
    settings: list[str], word: str, given: str | None, figure: str = "this figure"
) -> str:
    if given is None and "variant" in settings and not any(word in s for s in settings):
        return "variant"
    return _find(settings, word, given, "--hue", figure)


def _joined(table: pd.DataFrame, keys: list[str], first: str) -> pd.Series:
    """Labels ``first-value[, key=value …]`` for each row (curves that are not pooled)."""
    out = table[first].map(_fmt)
    for k in keys:
        out = out + ", " + _short(k) + "=" + table[k].map(_fmt)
    return out


def _metric_frame(table: pd.DataFrame, y: str) -> tuple[pd.DataFrame, str]:
    """``table`` with the y column under the short name the figures print (IDF1 …)."""
    name = {"multicam_idf1": "IDF1", "multicam_idp": "IDP", "multicam_idr": "IDR"}.get(y, y)
    return table.assign(**{name: table[y].to_numpy()}), name


def plot_figure(
    sweep_dir: str | Path,
    figure: str,
    *,
    out: str | Path | None = None,
    x: str | None = None,
    y: str | None = None,
    hue: str | None = None,
    where: list[str] | None = None,
) -> list[Path]:
    """Draw a named figure (:data:`FIGURES`) of a sweep.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep folder.
    figure : str
        One of :data:`FIGURES`.
    out : str or Path, optional
        Output path; default ``<sweep_dir>/plots/<figure>``.
    x : str, optional
        The swept factor (dropout and latency figures); default found by name.
    y : str, optional
        Metric; default ``multicam_idf1``.
    hue : str, optional
        Curve column; default ``fusion.policy`` (bandwidth) or the topology key.
    where : list of str, optional
        ``column=value`` filters.

    Returns
    -------
    list of Path
        The PNG and the PDF.
    """
    if figure not in FIGURES:
        raise InputError(f"--figure {figure!r}: unknown{_hint(figure, list(FIGURES))} "
                         f"(available: {', '.join(FIGURES)})")  # fmt: skip
    sweep_dir = Path(sweep_dir)
    table, settings = _load(sweep_dir, where or [])
    y_given = y is not None
    y = y or DEFAULT_Y
    _require_column(table, y, "--y")
    frame, metric = _metric_frame(table, y)
    target = Path(out) if out else sweep_dir / "plots" / figure
    if figure == "pareto":
        return _pareto(table, settings, target, y if y_given else None, hue)
    if figure == "accuracy-vs-bandwidth":
        group = _group_column(settings, "policy", hue, figure)
        rest = [s for s in settings if s != group]
        setting = frame.apply(lambda r: _label(r, rest), axis=1) if rest else "all"
        frame = frame.assign(policy=frame[group].map(_fmt), setting=setting)
        return plots.plot_accuracy_vs_bandwidth(frame, target, metric=metric)
    word = "loss" if figure == "dropout-topology" else "latency"
    factor = _find(settings, word, x, "--x", figure)
    rest = [s for s in settings if s != factor]
    if figure == "latency" and not rest and hue is None:
        legend = "sweep"  # a one-axis latency sweep: one curve
        frame = frame.assign(sweep="all runs")
    else:
        group = _group_column(rest, "topology", hue, figure)
        others = [s for s in settings if s not in (factor, group)]
        legend = group.removeprefix("network.").removesuffix(".kind")  # the legend title
        frame = frame.assign(**{legend: _joined(frame, others, group)})
    if figure == "dropout-topology":
        frame = frame.assign(loss=frame[factor].astype(float))
        return plots.plot_metric_vs_factor(
            frame, target, factor="loss", xlabel="packet loss rate (fraction)", group=legend,
            metric=metric, title=f"{metric} against packet loss",
        )  # fmt: skip
    frame = frame.assign(latency_s=frame[factor].astype(float))
    return plots.plot_metric_vs_factor(
        frame, target, factor="latency_s", xlabel="link latency (ms)", group=legend,
        metric=metric, x_scale=1000.0, log_x=True, title=f"{metric} against link latency",
    )  # fmt: skip


_PARETO_METRICS = (("multicam_online_idf1", "online IDF1"), ("multicam_idf1", "final IDF1"))


def _pareto(
    table: pd.DataFrame, settings: list[str], target: Path, y: str | None, hue: str | None
) -> list[Path]:
    """The ``pareto`` figure: online and final IDF1 panels (those present), or ``--y``."""
    from analysis.pareto_plot import plot_pareto

    group = _group_column(settings, "policy", hue, "pareto")
    rest = [s for s in settings if s != group]
    setting = table.apply(lambda r: _label(r, rest), axis=1) if rest else "all"
    frame = table.assign(policy=table[group].map(_fmt), setting=setting)
    if y is not None:
        metrics = [(y, axis_label(y))]
    else:
        metrics = [(m, t) for m, t in _PARETO_METRICS if np.isfinite(table.get(m, [np.nan])).any()]
    return plot_pareto(frame, target, metrics=metrics)
