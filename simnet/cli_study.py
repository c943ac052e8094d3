"""``simnet study``: the reference paper's experiments (see :mod:`simnet.study`).

``simnet.cli`` registers :data:`COMMANDS` (add ``"simnet.cli_study"`` to its
``_COMMAND_MODULES``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

study_app = typer.Typer(help="Regenerate the reference paper's tables and figures.")


@study_app.callback()
def _group() -> None:
    """Studies that regenerate published tables and figures."""


@study_app.command("paper")
def paper_cmd(
    out: Annotated[Path, typer.Option("--out", help="report folder")] = Path("study-paper"),
    quick: Annotated[bool, typer.Option("--quick", help="shortened runs (smoke test)")] = False,
    seed: Annotated[int, typer.Option("--seed", help="first seed")] = 1,
    seeds: Annotated[
        int, typer.Option("--seeds", min=1, help="number of seeds (seed, seed+1, …)")
    ] = 3,
    data: Annotated[
        Path | None, typer.Option("--data", help="data root (default $SIMNET_DATA)")
    ] = None,
) -> None:
    """Re-ID, single-camera (Table I) and multi-camera (Table II) studies → OUT/report.md."""
    from simnet.datasets.root import default_data_root
    from simnet.study import StudyOptions, write_paper_report
    from simnet.targets import STUDY, check

    check(out, STUDY)  # absent, or an earlier study folder (continued); else refused
    root = data if data is not None else default_data_root()
    if not (root / "mot15").is_dir():
        typer.echo(f"error: no mot15/ under the data root {root} (set SIMNET_DATA)", err=True)
        raise typer.Exit(2)
    opts = StudyOptions(
        quick=quick, seed=seed, n_seeds=seeds, log=lambda msg: typer.echo(msg, err=True)
    )
    report = write_paper_report(out, root, opts)
    typer.echo(f"wrote {report}")


COMMANDS = {"study": study_app}
