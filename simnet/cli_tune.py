"""``simnet tune``: choose a policy's parameters on tuning seeds (see :mod:`simnet.tune`).

Registered by :mod:`simnet.cli` through :data:`COMMANDS`.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from simnet.errors import InputError
from simnet.targets import Kind

if TYPE_CHECKING:
    from rich.console import Console

    from simnet.sweep.executors import Executor
    from simnet.sweep.progress import SweepProgress
    from simnet.tune import TunedParams

TUNED = Kind("tuned parameters file", folder=False, suffixes=(".yaml", ".yml"))
TUNE_SWEEP = Kind("generated sweep file", folder=False, suffixes=(".yaml",))
DEFAULT_METRIC = "multicam_online_idf1"


def tune_cmd(
    source: Annotated[Path, typer.Argument(help="scenario or sweep YAML")],
    policy: Annotated[str, typer.Option("--policy", help="fusion.policy to tune")],
    param: Annotated[
        list[str],
        typer.Option("--param", help="key=v1,v2,... values to try (repeatable; grid product)"),
    ],
    seeds: Annotated[str, typer.Option("--seeds", help="tuning seeds: 1-5 or 1,3,7")],
    out: Annotated[Path, typer.Option("--out", "-o", help="result file (.yaml)")],
    metric: Annotated[
        str, typer.Option("--metric", help="results column to maximise (mean over runs)")
    ] = DEFAULT_METRIC,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", "-w", help="Dask worker processes (default one per core); 0 = serial"
        ),
    ] = None,
    address: Annotated[
        str | None, typer.Option("--address", help="Dask scheduler, e.g. tcp://host:8786")
    ] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="override a key in every run (repeatable)")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an earlier result file at --out")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
) -> None:
    """Pick POLICY's parameters maximising the mean METRIC over the tuning seeds.

    Runs every combination of the --param values × seeds as a resumable sweep
    (generated file OUT.sweep.yaml, runs in OUT.sweep/), then writes OUT: the policy,
    the chosen values, the metric, the seeds and every setting's mean. Ties go to the
    first setting in grid order. Report results on seeds disjoint from the tuning ones.
    """
    from simnet import tune
    from simnet.targets import SWEEP, check

    if out.suffix not in TUNED.suffixes:
        raise InputError(f"--out {out}: the result file must end in .yaml or .yml")
    params: dict[str, list[Any]] = {}
    for text in param:
        key, values = tune.parse_param(text)
        if any(tune.overlap(key, k) for k in params):
            raise InputError(f"--param {key}: overlaps another --param")
        params[key] = values
    seed_list = tune.parse_seeds(seeds)
    sweep_file = out.with_name(out.stem + ".sweep.yaml")
    sweep_dir = out.with_name(out.stem + ".sweep")
    check(out, TUNED, overwrite=overwrite)
    check(sweep_file, TUNE_SWEEP, default=True)
    check(sweep_dir, SWEEP)
    _refuse_foreign(sweep_file)
    name = "tune_" + re.sub(r"[^A-Za-z0-9_.-]", "_", out.stem)[:120]
    data = tune.tune_sweep(source, policy, params, seed_list, name, list(set_ or []))
    plan = tune.write_tune_sweep(data, sweep_file)
    executor, progress, err = _executor(workers, address, quiet)
    try:
        result = tune.run_tuning(
            plan, params, metric, sweep_dir, executor, policy=policy, seeds=seed_list,
            source=str(source), overrides=list(set_ or []), progress=progress,
        )  # fmt: skip
    except KeyboardInterrupt:
        err.print(f"interrupted: finished runs are recorded in {sweep_dir}; rerun to resume")
        raise typer.Exit(130) from None
    _write(out, tune.tuned_text(result), overwrite)
    _print(result, out)


def _executor(
    workers: int | None, address: str | None, quiet: bool
) -> tuple[Executor, SweepProgress, Console]:
    """The executor, progress display and error console, chosen as ``simnet sweep`` does."""
    from rich.console import Console
    from rich.markup import escape

    from simnet.cli_sweep import ADDRESS_ENV
    from simnet.sweep.executors import choose_executor
    from simnet.sweep.progress import RichSweepProgress, SweepProgress

    if address is None and workers != 0:
        address = os.environ.get(ADDRESS_ENV) or None
    executor, notice = choose_executor(workers, address)
    err = Console(stderr=True, soft_wrap=True, highlight=False)
    if notice:
        err.print(escape(notice), style="yellow")
    progress = SweepProgress() if quiet else RichSweepProgress(err)
    return executor, progress, err


def _refuse_foreign(sweep_file: Path) -> None:
    """Refuse to replace a ``.sweep.yaml`` file that ``simnet tune`` did not write."""
    from simnet.tune import GENERATED_HEADER

    if sweep_file.is_file():
        with sweep_file.open(encoding="utf-8", errors="replace") as fh:
            first = fh.readline()
        if first != GENERATED_HEADER:
            raise InputError(
                f"--out: {sweep_file} exists and was not written by simnet tune; "
                "it is left untouched (give another --out)"
            )


def _write(out: Path, text: str, overwrite: bool) -> None:
    """Write ``out`` atomically under the target's lock."""
    from simnet.targets import claim

    with claim(out, TUNED, overwrite=overwrite):
        tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)


def _print(result: TunedParams, out: Path) -> None:
    for s in result.settings:
        mean = "n/a" if s.mean is None else f"{s.mean:.4f}"
        chosen = "  <- chosen" if s.params == result.params else ""
        values = ", ".join(f"{k}={v}" for k, v in s.params.items())
        print(f"{values}: mean {result.metric} {mean} over {s.n}/{s.runs} runs{chosen}")
    print(f"wrote {out}")


COMMANDS = {"tune": tune_cmd}
