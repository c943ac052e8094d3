"""Run the benchmarks and write their figures as JSON.

Usage::

    python benchmarks/run.py                 # every benchmarks/bench_*.py
    python benchmarks/run.py engine network  # only these
    python benchmarks/run.py --out results.json
    python benchmarks/run.py scale --quick   # short durations (benchmarks that offer them)

Each ``bench_<name>.py`` exposes ``run() -> dict``; figures are ratios against a
baseline measured in the same process wherever possible, so they compare across
machines.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy loads: small products, no BLAS threads

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import inspect  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from datetime import UTC, datetime  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def available() -> list[str]:
    """Names of the benchmark scripts (``bench_<name>.py``)."""
    return sorted(p.stem.removeprefix("bench_") for p in HERE.glob("bench_*.py"))


def run_one(name: str, quick: bool = False) -> dict:
    """Import ``bench_<name>.py`` and call its ``run()`` (with ``quick`` if it takes one)."""
    path = HERE / f"bench_{name}.py"
    spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"no benchmark {name!r} (available: {', '.join(available())})")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    start = time.perf_counter()
    takes_quick = "quick" in inspect.signature(module.run).parameters
    figures = module.run(quick=quick) if takes_quick else module.run()
    figures["_wall_s"] = round(time.perf_counter() - start, 3)
    return figures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help=f"benchmarks to run ({', '.join(available())})")
    parser.add_argument("--out", type=Path, default=HERE / "results.json")
    parser.add_argument("--quick", action="store_true", help="short durations where offered")
    args = parser.parse_args(argv)
    names = args.names or available()
    unknown = sorted(set(names) - set(available()))
    if unknown:
        print(f"unknown benchmark(s): {', '.join(unknown)}", file=sys.stderr)
        return 2
    previous = json.loads(args.out.read_text()) if args.out.exists() else {}
    results = dict(previous.get("results", {}))
    for name in names:
        print(f"== {name}", flush=True)
        results[name] = run_one(name, quick=args.quick)
        print(json.dumps(results[name], indent=2), flush=True)
    doc = {
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
        "updated": datetime.now(UTC).isoformat(timespec="seconds"),
        "results": results,
    }
    args.out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
