"""Saving and loading network weights, safely: ``torch.load(..., weights_only=True)`` only.

Three kinds of file are accepted:

- a **simnet checkpoint** written by :func:`save_checkpoint`: a mapping ``{"format":
  "simnet.reid-cnn", "version": 1, "config": {...}, "state_dict": {...}, "meta": {...}}`` of
  tensors and plain containers only;
- a **bare state dict** of the project's architecture (:class:`~.cnn.CnnConfig` given by the
  caller, or inferred from the tensor shapes);
- a **TorchScript** archive (``torch.jit.save``): any module mapping ``(n, 3, H, W)`` images in
  [0, 1] to ``(n, D)`` features; its input size must be given by the caller.

A file that holds any other pickled Python object is refused: ``weights_only=True`` rejects
it, and the error says so instead of falling back to an unsafe load.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
import warnings
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from simnet.errors import InputError
from simnet.vision import deps
from simnet.vision.embedders.cnn import CnnConfig, build_network

WEIGHTS_FORMAT = "simnet.reid-cnn"
FORMAT_VERSION = 1


class WeightsError(InputError):
    """A weights file that cannot be (safely) loaded."""


@dataclass
class LoadedWeights:
    """A network ready for inference.

    Attributes
    ----------
    module : torch.nn.Module
        In eval mode, on the CPU; ``module(images)`` returns unit-norm ``(n, D)`` features
        for the project's network (TorchScript modules: whatever they return, normalized by
        the caller).
    kind : str
        ``checkpoint``, ``state_dict`` or ``torchscript``.
    config : CnnConfig or None
        The architecture (None for TorchScript).
    meta : dict
        Training metadata stored with a checkpoint (empty otherwise).
    sha256 : str
        Digest of the file (identifies the weights in cache keys).
    """

    module: Any
    kind: str
    config: CnnConfig | None
    meta: dict[str, Any] = field(default_factory=dict)
    sha256: str = ""


def file_sha256(path: str | Path, chunk: int = 1 << 20) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


def save_checkpoint(
    path: str | Path, module: Any, config: CnnConfig, meta: dict[str, Any] | None = None
) -> Path:
    """Write ``module``'s weights with their config (atomically: temp file, then rename).

    ``meta`` must hold only plain values (str, int, float, bool, None, lists, dicts), so the
    file loads with ``weights_only=True``.
    """
    torch = deps.torch()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": WEIGHTS_FORMAT,
        "version": FORMAT_VERSION,
        "config": config.to_dict(),
        "state_dict": {k: v.detach().cpu().clone() for k, v in module.state_dict().items()},
        "meta": dict(meta or {}),
    }
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _is_torchscript(path: Path) -> bool:
    if not zipfile.is_zipfile(path):
        return False
    with zipfile.ZipFile(path) as zf:
        return any("/code/" in name for name in zf.namelist())


def _safe_load(path: Path) -> Any:
    torch = deps.torch()
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise WeightsError(
            "refusing to load: the file contains pickled Python objects besides tensors and "
            f"plain containers (loaded with weights_only=True; {first[:160]})",
            file=path,
        ) from None
    except (RuntimeError, EOFError, OSError, ValueError) as exc:
        raise WeightsError(f"not a readable torch weights file ({exc})", file=path) from None


def infer_config(
    state: dict[str, Any], input_size: tuple[int, int] | None = None, file: Path | None = None
) -> CnnConfig:
    """The :class:`CnnConfig` that a bare state dict of the project's network was made with."""
    try:
        width = int(state["stem.0.weight"].shape[0])
        dim = int(state["fc.weight"].shape[0])
        n_classes = int(state["classifier.weight"].shape[0]) if "classifier.weight" in state else 0
    except (KeyError, AttributeError, IndexError) as exc:
        raise WeightsError(
            f"not a state dict of the project's network (missing {exc})", file=file
        ) from None
    kwargs: dict[str, Any] = {"width": width, "dim": dim, "n_classes": n_classes}
    if input_size is not None:
        kwargs["input_size"] = input_size
    return CnnConfig(**kwargs)


def _load_state(path: Path, config: CnnConfig, state: dict[str, Any]) -> Any:
    module = build_network(config)
    try:
        module.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        msg = " ".join(str(exc).split())
        raise WeightsError(
            f"weights do not fit the network {config}: {msg[:300]}", file=path
        ) from None
    module.has_classifier = config.n_classes > 0
    return module.eval()


def load_weights(
    path: str | Path, config: CnnConfig | None = None, input_size: tuple[int, int] | None = None
) -> LoadedWeights:
    """Load a checkpoint, a bare state dict or a TorchScript module (see the module doc).

    Parameters
    ----------
    path : str or Path
        The weights file.
    config : CnnConfig, optional
        Architecture of a bare state dict (default: inferred from its shapes).
    input_size : tuple of int, optional
        ``(width, height)`` crops for a bare state dict or TorchScript module.

    Raises
    ------
    WeightsError
        Missing file, unsafe content (pickled objects), a foreign format, or weights that do
        not fit the architecture; the message names the file.
    """
    torch = deps.torch()
    path = Path(path)
    if not path.is_file():
        raise WeightsError("weights file not found", file=path)
    digest = file_sha256(path)
    if _is_torchscript(path):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # torch's own warnings would add lines
            try:
                module = torch.jit.load(str(path), map_location="cpu")
            except (RuntimeError, ValueError, OSError) as exc:
                first = " ".join(str(exc).split())[:200]
                raise WeightsError(
                    f"cannot load the TorchScript module ({first})", file=path
                ) from None
        return LoadedWeights(module.eval(), "torchscript", None, {}, digest)
    data = _safe_load(path)
    if isinstance(data, dict) and data.get("format") == WEIGHTS_FORMAT:
        if data.get("version") != FORMAT_VERSION:
            raise WeightsError(f"unsupported checkpoint version {data.get('version')}", file=path)
        stored = CnnConfig.from_dict(dict(data.get("config", {})), file=str(path))
        module = _load_state(path, stored, data.get("state_dict", {}))
        return LoadedWeights(module, "checkpoint", stored, dict(data.get("meta", {})), digest)
    if isinstance(data, dict) and data and all(isinstance(v, torch.Tensor) for v in data.values()):
        cfg = config if config is not None else infer_config(data, input_size, path)
        return LoadedWeights(_load_state(path, cfg, data), "state_dict", cfg, {}, digest)
    raise WeightsError(
        "not a weights file: expected a simnet checkpoint, a state dict of tensors or a "
        "TorchScript archive",
        file=path,
    )


def _umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0)
    os.umask(mask)
    return mask
