"""``simnet study``: the reference paper's experiments (see :mod:`simnet.study`).

``simnet.cli`` registers :data:`COMMANDS` (add ``"simnet.cli_study"`` to its
``_COMMAND_MODULES``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from simnet.targets import Kind

BANDWIDTH_STUDY = Kind(
    "bandwidth study folder", markers=("plan.json",), resumable=True, alt_markers=("tune", "test")
)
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


@study_app.command("multicam")
def multicam_cmd(
    out: Annotated[Path, typer.Option("--out", help="report folder")] = Path("study-multicam"),
    quick: Annotated[bool, typer.Option("--quick", help="shortened runs (smoke test)")] = False,
    seed: Annotated[int, typer.Option("--seed", help="first seed")] = 1,
    seeds: Annotated[int, typer.Option("--seeds", min=1, help="number of seeds")] = 5,
    trackers: Annotated[
        str, typer.Option("--trackers", help="comma-separated tracker ids (sort, pos-ori)")
    ] = "sort,pos-ori",
    policies: Annotated[
        str | None, typer.Option("--policies", help="comma-separated policies (default all)")
    ] = None,
    scenarios: Annotated[
        str, typer.Option("--scenarios", help="comma-separated scenario files under scenarios/")
    ] = "walkway3.yaml,campus.yaml",
    tuned: Annotated[
        Path | None,
        typer.Option("--tuned", help="tuned.yaml of simnet study bandwidth (chosen thresholds)"),
    ] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="override a key in every run (repeatable)")
    ] = None,
) -> None:
    """Table II alone: every policy × per-node tracker on the multi-camera scenarios → OUT."""
    from simnet.errors import InputError
    from simnet.fusion.config import POLICIES
    from simnet.study import MULTICAM_TRACKERS, StudyOptions, write_multicam_report
    from simnet.targets import STUDY, check

    check(out, STUDY)
    ids = [t.strip() for t in trackers.split(",") if t.strip()]
    labels = {t: MULTICAM_TRACKERS.get(t, t) for t in ids}
    names = None if policies is None else [p.strip() for p in policies.split(",") if p.strip()]
    for p in names or []:
        if p not in POLICIES:
            raise InputError(f"--policies {p}: unknown policy (known: {', '.join(POLICIES)})")
    files = [f.strip() for f in scenarios.split(",") if f.strip()]
    opts = StudyOptions(
        quick=quick, seed=seed, n_seeds=seeds, log=lambda msg: typer.echo(msg, err=True)
    )
    from simnet.study_bandwidth import load_tuned_file

    chosen = load_tuned_file(tuned) if tuned is not None else None
    typer.echo(
        f"wrote {write_multicam_report(out, opts, names, labels, files, chosen, set_ or [])}"
    )


DEFAULT_STUDY = Path(__file__).resolve().parent.parent / "scenarios" / "studies" / "bandwidth.yaml"


@study_app.command("bandwidth")
def bandwidth_cmd(
    out: Annotated[Path, typer.Option("--out", help="study folder")] = Path("study-bandwidth"),
    study: Annotated[Path, typer.Option("--study", help="study file")] = DEFAULT_STUDY,
    quick: Annotated[
        bool, typer.Option("--quick", help="the study file's reduced grid (smoke run)")
    ] = False,
    from_store: Annotated[
        bool, typer.Option("--from-store", help="only regenerate the report from the stores")
    ] = False,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="print the sweeps and their run counts; run nothing")
    ] = False,
    tuned: Annotated[
        Path | None, typer.Option("--tuned", help="chosen values (tuned.yaml) instead of tuning")
    ] = None,
    reference: Annotated[
        str | None, typer.Option("--reference", help="reference policy (default: the file's)")
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option("--workers", "-w", help="Dask workers (default one per core); 0 = serial"),
    ] = None,
    address: Annotated[
        str | None, typer.Option("--address", help="Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
) -> None:
    """Tune every policy on the tuning seeds, sweep it on the test seeds, report → OUT.

    Resumable: every run is recorded in a sweep store under OUT as it ends; a rerun skips
    what is recorded. --from-store rewrites OUT/report.md, its tables and figures without
    running anything.
    """
    from simnet.targets import check

    if from_store:
        from simnet.bandwidth_report import write_report

        typer.echo(f"wrote {write_report(out)}")
        return
    if dry_run:
        _print_plan(study, out, quick, reference)
        return
    from simnet.cli_tune import _executor
    from simnet.study_bandwidth import run_study
    from simnet.sweep.executors import SharedExecutor

    check(out, BANDWIDTH_STUDY)
    shared = SharedExecutor(_executor(workers, address, True)[0])  # one cluster, every sweep
    try:
        report = run_study(
            study, out, lambda: shared, quick=quick, tuned_file=tuned,
            reference=reference, log=lambda msg: typer.echo(msg, err=True),
            progress=None if quiet else _executor(workers, address, quiet)[1],
        )  # fmt: skip
    finally:
        shared.shutdown()
    typer.echo(f"wrote {report}")


def _print_plan(study: Path, out: Path, quick: bool, reference: str | None) -> None:
    from simnet.bandwidth_plan import study_plan

    plan = study_plan(study, out, quick, reference=reference)
    for note in plan.notes:
        typer.echo(f"note: {note}")
    total = 0
    for scenario in plan.scenarios:
        tune = sum(j.n_runs for j in plan.tune if j.scenario == scenario)
        test = sum(j.n_runs for j in plan.test if j.scenario == scenario)
        per = ", ".join(f"{j.policy} {j.n_runs}" for j in plan.test if j.scenario == scenario)
        typer.echo(f"{scenario}: tuning {tune} runs; test {test} runs ({per})")
        total += tune + test
    typer.echo(f"total {total} runs; reference {plan.reference}; test seeds {plan.seeds}")


COMMANDS = {"study": study_app}
