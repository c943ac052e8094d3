"""The ``simnet`` command.

Exit status: 0 success, 2 bad input (one line on stderr, no traceback), 1 internal error.
"""

from __future__ import annotations

import os
import signal

INTERRUPTED = "simnet: interrupted; nothing written"


def _interrupted_while_starting(signum: int, frame: object) -> None:
    """Ctrl-C while this module imports: one line, exit 130 (no import traceback)."""
    os.write(2, (INTERRUPTED + "\n").encode())
    os._exit(130)


_PREVIOUS_SIGINT = signal.getsignal(signal.SIGINT)
if _PREVIOUS_SIGINT is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_while_starting)

# The simulator's linear algebra is many small products: BLAS threads only add overhead
# (and on 2 cores, contention with sweep workers). Set before numpy loads; users may override.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import functools  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import traceback  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Annotated, Any  # noqa: E402

import typer  # noqa: E402

from simnet.errors import InputError  # noqa: E402

app = typer.Typer(
    name="simnet",
    help="Discrete-event simulator of camera sensor networks for multi-camera tracking.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.command()
def run(
    file: Annotated[Path, typer.Argument(help="scenario YAML")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="run folder (default runs/<name>-s<seed>)")
    ] = None,
    seed: Annotated[int | None, typer.Option(help="override the scenario's seed")] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="override a key: --set sensors[0].camera.fps=5 (repeatable)"),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar or table")] = False,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an earlier run folder at --out")
    ] = False,
) -> None:
    """Run a scenario and write its run folder.

    --out must be absent (or an empty folder), or an earlier simnet run folder, which is
    replaced only with --overwrite; anything else is refused before anything runs.
    """
    from simnet.scenario import load_scenario

    overrides = list(set_ or [])
    if seed is not None:
        overrides.append(f"seed={seed}")
    loaded = load_scenario(file, overrides)  # bad input fails here, before any work

    from simnet.runner import run_loaded

    run_loaded(loaded, out, quiet=quiet, overwrite=overwrite)


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(help="scenario or sweep YAML files")],
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="override a key as run/sweep would (repeatable)"),
    ] = None,
) -> None:
    """Check scenario and sweep files as `run` and `sweep` would, referenced files included.

    Prints one line per file; exit 2 if any is invalid.
    """
    from simnet.validate import validate_file

    bad = 0
    for f in files:
        try:
            print(f"{f}: {validate_file(f, list(set_ or []))}")
        except InputError as exc:
            print(exc.one_line(), file=sys.stderr)
            bad += 1
    if bad:
        raise typer.Exit(2)


@app.command()
def schema() -> None:
    """Print the JSON Schema of the scenario format (for editors)."""
    from simnet.scenario import Scenario

    print(json.dumps(Scenario.model_json_schema(), indent=2))


def _register_optional() -> None:
    """Commands contributed by other modules.

    Each module in ``_COMMAND_MODULES`` exposes ``COMMANDS``: a mapping of command
    name to a function (a command) or a ``typer.Typer`` (a command group).
    """
    import importlib

    for module_name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:  # optional extras not installed
            if exc.name != module_name:
                raise
            continue
        commands = getattr(module, "COMMANDS", None)
        if commands is None:  # older style: *_cmd functions
            commands = {
                name: getattr(module, attr)
                for name, attr in (("eval", "eval_cmd"), ("report", "report_cmd"))
                if hasattr(module, attr)
            }
        for name, obj in commands.items():
            if isinstance(obj, typer.Typer):
                app.add_typer(obj, name=name)
            else:
                app.command(name)(obj)


_COMMAND_MODULES = (
    "simnet.cli_eval",
    "simnet.cli_sweep",
    "simnet.cli_vision",
    "simnet.cli_study",
    "simnet.cli_tune",
)
_register_optional()


if signal.getsignal(signal.SIGINT) is _interrupted_while_starting:
    signal.signal(signal.SIGINT, _PREVIOUS_SIGINT)

_OWN_INTERRUPT_MESSAGE = ("sweep",)
"""Commands that report an interruption themselves (a sweep keeps its finished runs)."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status.

    Ctrl-C ends any command with one line, ``simnet: interrupted; nothing written``, and
    exit status 130 (typer turns the KeyboardInterrupt into that status; a run's
    temporary folder is removed on the way out).
    """
    args = list(sys.argv[1:] if argv is None else argv)
    interrupted: list[bool] = []

    def on_sigint(signum: int, frame: object) -> None:
        interrupted.append(True)
        raise KeyboardInterrupt

    previous = signal.getsignal(signal.SIGINT)
    own = previous is signal.default_int_handler
    if own:
        signal.signal(signal.SIGINT, on_sigint)
    try:
        rv = _main(args)
    finally:
        if own:
            signal.signal(signal.SIGINT, previous)
    first = next((a for a in args if not a.startswith("-")), "")
    if rv == 130 and interrupted and first not in _OWN_INTERRUPT_MESSAGE:
        print(INTERRUPTED, file=sys.stderr)
    return rv


@functools.cache
def _command() -> Any:
    """The click command of ``app`` (built once: typer's conversion costs ~0.1 s)."""
    return typer.main.get_command(app)


def _main(args: list[str]) -> int:
    command = _command()
    try:
        rv = command.main(args=args, prog_name="simnet", standalone_mode=False)
    except InputError as exc:
        print(exc.one_line(), file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return int(exc.exit_code)
    except typer.TyperException as exc:  # command-line usage errors
        print(f"simnet: {exc.format_message()}", file=sys.stderr)
        return 2
    except (typer.Abort, KeyboardInterrupt):
        print(INTERRUPTED, file=sys.stderr)
        return 130
    except Exception:
        traceback.print_exc()
        print(
            "simnet: internal error (the traceback above is a bug; please report it)",
            file=sys.stderr,
        )
        return 1
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
