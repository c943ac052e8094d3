"""``simnet eval`` (score MOTChallenge result files) and ``simnet report`` (Markdown reports).

Registered by :mod:`simnet.cli` through :data:`COMMANDS`. Bad input raises
:class:`simnet.errors.InputError`, which the CLI prints as one line with exit status 2.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from simnet.errors import InputError

SHOWN = (
    "HOTA",
    "MOTA",
    "MOTP",
    "IDF1",
    "IDP",
    "IDR",
    "Recall",
    "Precision",
    "FP",
    "FN",
    "IDSW",
    "Frag",
    "MT",
    "PT",
    "ML",
    "GT_IDs",
)
"""Columns of the printed table (all metrics go to ``--output``)."""

_RATES = {"HOTA", "MOTA", "MOTP", "IDF1", "IDP", "IDR", "Recall", "Precision"}


def _input_error(exc: ValueError) -> InputError:
    """An analysis-side error as the CLI's InputError (file, line, field carried over)."""
    file = getattr(exc, "file", None)
    line = getattr(exc, "line", None)
    reason = getattr(exc, "reason", None) or str(exc)
    if file is None:
        return InputError(str(exc))
    return InputError(reason, file=file, line=line)


def _print_table(table, title: str) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if not console.is_terminal:  # piped or captured: do not squeeze the table to 80 columns
        console = Console(width=200)
    out = Table(title=title, header_style="bold")
    out.add_column("sequence")
    for col in SHOWN:
        out.add_column(col, justify="right")
    for name, row in table.iterrows():
        cells = [f"{100 * row[c]:.2f}" if c in _RATES else f"{int(row[c])}" for c in SHOWN]
        out.add_row(str(name), *cells, style="bold" if name == "COMBINED" else None)
    console.print(out)


def eval_cmd(
    gt_dir: Annotated[Path, typer.Argument(help="MOTChallenge ground truth: <seq>/gt/gt.txt")],
    results_dir: Annotated[Path, typer.Argument(help="tracker results: <seq>.txt")],
    iou: Annotated[float, typer.Option("--iou", help="IoU threshold of a match")] = 0.5,
    seq: Annotated[
        list[str] | None, typer.Option("--seq", help="score only this sequence (repeatable)")
    ] = None,
    allow_missing: Annotated[
        bool, typer.Option(help="score a sequence without result file as empty output")
    ] = False,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="also write all metrics (.csv or .json)")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an existing --output file")
    ] = False,
) -> None:
    """Score MOTChallenge result files: CLEAR (MOTA...), identity (IDF1...) and HOTA.

    Values match TrackEval's MOT15 evaluation (rates printed in %).
    """
    from analysis.mot_eval import evaluate_mot_dirs

    if not 0.0 < iou <= 1.0:
        raise InputError(f"must be in (0, 1], got {iou}", key="--iou")
    if output is not None:
        from simnet.targets import TABLE, check

        if output.suffix not in TABLE.suffixes:
            raise InputError("must end in .csv or .json", file=output, key="--output")
        check(output, TABLE, overwrite=overwrite, key="--output")
    try:
        table = evaluate_mot_dirs(
            gt_dir, results_dir, iou_threshold=iou, sequences=seq, allow_missing=allow_missing
        )
    except ValueError as exc:
        raise _input_error(exc) from exc
    _print_table(table, f"{results_dir} vs {gt_dir} (IoU >= {iou})")
    if output is not None:
        if output.suffix == ".json":
            output.write_text(json.dumps(table.to_dict(orient="index"), indent=2) + "\n")
        elif output.suffix == ".csv":
            table.to_csv(output)
        else:
            raise InputError("must end in .csv or .json", file=output, key="--output")


def report_cmd(
    run_or_sweep_dir: Annotated[Path, typer.Argument(help="a run folder or a sweep folder")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="report folder (default <dir>/report)")
    ] = None,
    animate: Annotated[
        bool, typer.Option(help="also render the top-down animation (GIF) of a run")
    ] = False,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an earlier report folder at --out")
    ] = False,
) -> None:
    """Write a Markdown report with metric tables and figures.

    --out must be absent or an earlier report folder (replaced with --overwrite); the
    default RUN_OR_SWEEP_DIR/report is regenerated.
    """
    from analysis.report import write_report
    from simnet.targets import REPORT, check

    if not run_or_sweep_dir.is_dir():
        raise InputError("not a folder (a run or sweep folder expected)", file=run_or_sweep_dir)
    check(out or run_or_sweep_dir / "report", REPORT, overwrite=overwrite, default=out is None)

    try:
        path = write_report(run_or_sweep_dir, out, animate=animate)
    except (ValueError, FileNotFoundError) as exc:
        raise _input_error(exc) from exc
    typer.echo(str(path))


COMMANDS = {"eval": eval_cmd, "report": report_cmd}
"""Commands for :mod:`simnet.cli` to register, by name."""
