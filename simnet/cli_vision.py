"""Commands of the image path (the ``vision`` extra): ``embedder``, ``features``, ``render``.

``simnet.cli`` registers :data:`COMMANDS`. This module imports without torch, OpenCV or
mediapipe: each command imports them when it runs and, if they are missing, fails with one
line (exit status 2) telling how to install the extra.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from simnet.errors import InputError

embedder_app = typer.Typer(
    help="Train and inspect re-ID embedders (needs the vision extra).", no_args_is_help=True
)
features_app = typer.Typer(
    help="Per-detection feature caches (needs the vision extra).", no_args_is_help=True
)


def _require_extra() -> None:
    """Raise the one-line InputError when a vision dependency is missing."""
    from simnet.vision import deps

    for name in ("cv2", "torch", "mediapipe"):
        if not deps.available(name):
            raise InputError(deps.MISSING_EXTRA)


def _sequence(path: Path) -> Path:
    """A sequence folder given as a path or relative to the data root (``mot15/TUD-Campus``)."""
    if path.exists():
        return path
    from simnet.datasets.root import default_data_root, resolve

    return resolve(default_data_root(), str(path), key="sequence")


def _size(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(f"expected WIDTHxHEIGHT, got {text!r}", key="--input-size") from None
    return (w, h)


@embedder_app.command("train")
def train_cmd(
    sequences: Annotated[list[Path], typer.Argument(help="sequence folders with gt and frames")],
    out: Annotated[Path, typer.Option("--out", "-o", help="checkpoint to write (.pt)")],
    steps: Annotated[int, typer.Option(min=1, help="optimiser steps")] = 1500,
    ids_per_batch: Annotated[int, typer.Option(min=2, help="identities per batch (P)")] = 8,
    per_id: Annotated[int, typer.Option(min=2, help="crops per identity (K)")] = 4,
    lr: Annotated[float, typer.Option(min=0.0, help="peak learning rate")] = 1e-3,
    width: Annotated[int, typer.Option(min=1, help="stem channels of the CNN")] = 24,
    dim: Annotated[int, typer.Option(min=1, help="embedding dimension")] = 128,
    input_size: Annotated[str, typer.Option(help="crop WIDTHxHEIGHT")] = "64x128",
    min_height: Annotated[float, typer.Option(help="skip boxes shorter than this, px")] = 30.0,
    frame_step: Annotated[int, typer.Option(min=1, help="use every n-th frame")] = 1,
    seed: Annotated[int, typer.Option(help="random seed")] = 0,
    threads: Annotated[int, typer.Option(min=1, help="torch CPU threads")] = 2,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an existing checkpoint at --out")
    ] = False,
) -> None:
    """Train the project's CNN on ground-truth crops with identity labels."""
    from simnet.targets import WEIGHTS, check

    if out.suffix not in WEIGHTS.suffixes:
        raise InputError("must end in .pt or .pth", file=out, key="--out")
    check(out, WEIGHTS, overwrite=overwrite)
    _require_extra()
    import numpy as np
    import torch
    from rich.console import Console

    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.embedders.weights import save_checkpoint
    from simnet.vision.training.bank import collect_crops
    from simnet.vision.training.loop import TrainConfig, train_embedder

    torch.set_num_threads(threads)
    console = Console(stderr=True)
    seqs = [_sequence(p) for p in sequences]
    net = CnnConfig(width=width, dim=dim, input_size=_size(input_size) or (64, 128))
    bank = collect_crops(seqs, net.input_size, frame_step=frame_step, min_height=min_height)
    if bank.n_classes < 2:
        raise InputError("need at least two identities to train", key="sequences")
    console.print(f"{len(bank)} crops of {bank.n_classes} identities from {len(seqs)} sequence(s)")
    cfg = TrainConfig(steps=steps, p=ids_per_batch, k=per_id, lr=lr)

    def log(step: int, losses: np.ndarray) -> None:
        if step % 100 == 0 or step == steps - 1:
            console.print(
                f"step {step:5d}  loss {losses[0]:.3f}  id {losses[1]:.3f}  tri {losses[2]:.3f}"
            )

    result = train_embedder(bank, net, cfg, np.random.default_rng(seed), log)
    meta = {
        "sequences": [p.name for p in seqs],
        "n_crops": len(bank),
        "train": cfg.to_dict(),
        "seed": seed,
        "seconds": round(result.seconds, 2),
        "final_loss": float(result.losses[-20:, 0].mean()),
    }
    save_checkpoint(out, result.module, result.config, meta)
    console.print(f"wrote {out} ({result.seconds:.0f} s)")


@embedder_app.command("reid")
def reid_cmd(
    features: Annotated[Path, typer.Argument(help="a gt feature file from `features extract`")],
    seed: Annotated[int, typer.Option(help="seed of the 80/20 split")] = 0,
) -> None:
    """Re-ID rank-1 / mAP of full, mean, random-2 and orientation-2..8 galleries."""
    from rich.console import Console

    from simnet.vision.cache import read_feature_table
    from simnet.vision.study import reid_table

    table = read_feature_table(features)
    if (table.ids < 0).all():
        raise InputError("needs identities: extract features from gt, not det", file=features)
    result = reid_table(table.features, table.s2t, table.ids, seed)
    Console().print(result.to_string(index=False, float_format=lambda v: f"{v:.4f}"))


@features_app.command("extract")
def extract_cmd(
    sequence: Annotated[Path, typer.Argument(help="sequence folder (or path under the data root)")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", "-o", help="feature file (default features/<seq>-<source>-<kind>.parquet)"
        ),
    ] = None,
    source: Annotated[str, typer.Option(help="boxes: gt or det")] = "gt",
    embedder: Annotated[str, typer.Option(help="color-hist or torch")] = "color-hist",
    weights: Annotated[Path | None, typer.Option(help="torch: weights file")] = None,
    pose: Annotated[bool, typer.Option("--pose/--no-pose", help="BlazePose keypoints")] = True,
    pose_margin: Annotated[float, typer.Option(help="context around boxes for pose")] = 0.25,
    force: Annotated[bool, typer.Option(help="recompute even on a cache hit")] = False,
    threads: Annotated[int, typer.Option(min=1, help="torch CPU threads")] = 2,
) -> None:
    """Run boxes through pose and embedder once; store features keyed by frame and row."""
    _require_extra()
    import torch
    from rich.console import Console

    from simnet.vision.embedders.factory import EmbedderConfig, build_embedder
    from simnet.vision.extract import extract_features
    from simnet.vision.pose import PoseEstimator

    torch.set_num_threads(threads)
    if source not in ("gt", "det"):
        raise InputError(f"must be gt or det, got {source!r}", key="--source")
    if embedder not in ("color-hist", "torch"):
        raise InputError(f"must be color-hist or torch, got {embedder!r}", key="--embedder")
    seq = _sequence(sequence)
    target = out or Path("features") / f"{seq.name}-{source}-{embedder}.parquet"
    from simnet.targets import FEATURES, check

    if target.suffix != ".parquet":
        raise InputError("must end in .parquet", file=target, key="--out")
    check(target, FEATURES, default=True)  # an earlier feature file is the cache
    cfg = EmbedderConfig(kind=embedder, weights=None if weights is None else str(weights))  # type: ignore[arg-type]
    model = build_embedder(cfg, Path.cwd())
    estimator = PoseEstimator(margin=pose_margin) if pose else None
    res = extract_features(seq, target, model, estimator, source, force)
    state = "cache hit" if res.cache_hit else f"computed in {res.seconds:.1f} s"
    Console().print(f"{res.path}: {res.n_boxes} boxes ({state})")
    if estimator is not None:
        estimator.close()


def render_cmd(
    run_dir: Annotated[Path, typer.Argument(help="a run folder written by simnet run")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="video folder (default RUN_DIR/video)")
    ] = None,
    camera: Annotated[list[str] | None, typer.Option(help="only this camera (repeatable)")] = None,
    truth: Annotated[bool, typer.Option(help="also draw ground-truth boxes")] = False,
    final_ids: Annotated[bool, typer.Option(help="colour by final_global_id")] = False,
    codec: Annotated[str, typer.Option(help="four-character video codec")] = "mp4v",
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace an earlier video folder at --out")
    ] = False,
) -> None:
    """Write an annotated video per camera of a run (boxes coloured by global id)."""
    from simnet.targets import VIDEO, check
    from simnet.vision import deps

    check(out or run_dir / "video", VIDEO, overwrite=overwrite, default=out is None)
    if not deps.available("cv2"):
        raise InputError(deps.MISSING_EXTRA)
    from rich.console import Console

    from simnet.vision.render.video import render_run

    suffix = ".avi" if codec.upper() == "MJPG" else ".mp4"
    written = render_run(run_dir, out, camera, truth, final_ids, codec, suffix)
    for cam, path in written.items():
        Console().print(f"{cam}: {path}")


COMMANDS = {"embedder": embedder_app, "features": features_app, "render": render_cmd}
