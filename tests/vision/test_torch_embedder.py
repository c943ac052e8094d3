"""The project's CNN: training lowers the loss, weights reload bit-identically, unsafe files
are refused, and the three accepted weight formats load."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from simnet.errors import InputError

SMALL = {"width": 8, "dim": 32, "input_size": (32, 64)}


@pytest.fixture(scope="module")
def trained(tud_bank, torch_mod):
    """A tiny network trained for 40 steps of 4 x 4 TUD-Campus crops (a few seconds)."""
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.training.augment import AugmentConfig
    from simnet.vision.training.loop import TrainConfig, train_embedder

    torch_mod.set_num_threads(1)  # a CLI test may have changed it
    cfg = TrainConfig(steps=40, p=4, k=4, lr=3e-3, warmup=5, augment=AugmentConfig(erase_p=0.2))
    return train_embedder(tud_bank, CnnConfig(**SMALL), cfg, np.random.default_rng(0))


def test_training_lowers_the_loss(trained) -> None:
    first, last = trained.losses[:8, 0].mean(), trained.losses[-8:, 0].mean()
    assert np.isfinite(trained.losses).all()
    assert last < 0.8 * first, (first, last)


def test_training_is_reproducible(tud_bank, torch_mod) -> None:
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.training.loop import TrainConfig, train_embedder

    cfg = TrainConfig(steps=3, p=4, k=2, warmup=1)
    a = train_embedder(tud_bank, CnnConfig(**SMALL), cfg, np.random.default_rng(5))
    b = train_embedder(tud_bank, CnnConfig(**SMALL), cfg, np.random.default_rng(5))
    np.testing.assert_array_equal(a.losses, b.losses)


def test_checkpoint_reloads_bit_identically(trained, tud_bank, tmp_path: Path, torch_mod) -> None:
    from simnet.vision.embedders.torch_embedder import TorchEmbedder
    from simnet.vision.embedders.weights import load_weights, save_checkpoint

    path = save_checkpoint(tmp_path / "w.pt", trained.module, trained.config, {"note": "test"})
    loaded = load_weights(path)
    assert loaded.kind == "checkpoint" and loaded.config == trained.config
    assert loaded.meta == {"note": "test"}
    saved = trained.module.state_dict()
    for key, value in loaded.module.state_dict().items():
        assert torch_mod.equal(value, saved[key]), key
    emb = TorchEmbedder.from_file(path)
    direct = TorchEmbedder(trained.module, (32, 64), {})
    crops = tud_bank.crops[:20]
    np.testing.assert_array_equal(emb.embed(crops), direct.embed(crops))
    np.testing.assert_allclose(np.linalg.norm(emb.embed(crops), axis=1), 1.0, rtol=1e-5)


class Payload:
    """Any class instance: unpickling it would run arbitrary code paths."""

    def __reduce__(self):
        return (print, ("unsafe code ran",))


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")
def test_pickled_object_is_refused(trained, tmp_path: Path, torch_mod, capsys) -> None:
    from simnet.vision.embedders.weights import load_weights

    path = tmp_path / "evil.pt"
    torch_mod.save({"state_dict": trained.module.state_dict(), "extra": Payload()}, path)
    with pytest.raises(InputError, match=r"evil\.pt: refusing to load: the file contains pickled"):
        load_weights(path)
    assert "unsafe code ran" not in capsys.readouterr().out
    plain = tmp_path / "plain.pkl"
    plain.write_bytes(pickle.dumps(Payload()))
    with pytest.raises(InputError, match=r"plain\.pkl: (refusing|not a readable)"):
        load_weights(plain)


def test_bare_state_dict_and_torchscript_load(trained, tud_bank, tmp_path: Path, torch_mod) -> None:
    import warnings

    from simnet.vision.embedders.torch_embedder import TorchEmbedder

    crops = tud_bank.crops[:8]
    reference = TorchEmbedder(trained.module, (32, 64), {}).embed(crops)
    sd = tmp_path / "bare.pt"
    torch_mod.save(trained.module.state_dict(), sd)
    bare = TorchEmbedder.from_file(sd, input_size=(32, 64))
    np.testing.assert_array_equal(bare.embed(crops), reference)
    ts = tmp_path / "net.ts"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        torch_mod.jit.script(trained.module).save(str(ts))
    scripted = TorchEmbedder.from_file(ts, input_size=(32, 64))
    np.testing.assert_allclose(scripted.embed(crops), reference, atol=1e-5)


def test_mismatched_weights_name_the_file(trained, tmp_path: Path, torch_mod) -> None:
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.embedders.weights import load_weights

    sd = tmp_path / "bare.pt"
    torch_mod.save(trained.module.state_dict(), sd)
    with pytest.raises(InputError, match=r"bare\.pt: weights do not fit the network"):
        load_weights(sd, config=CnnConfig(width=16, dim=32, input_size=(32, 64), n_classes=8))
    with pytest.raises(InputError, match=r"missing\.pt: weights file not found"):
        load_weights(tmp_path / "missing.pt")


def test_cli_train_then_extract_with_the_weights(
    mot15_dir: Path, tmp_path: Path, capsys, torch_mod, mediapipe_mod
) -> None:
    from simnet.cli import main
    from simnet.vision.cache import read_feature_table
    from simnet.vision.embedders.weights import load_weights

    seq = str(mot15_dir / "TUD-Campus")
    weights = tmp_path / "w.pt"
    small = ["--width", "8", "--dim", "16", "--input-size", "32x64", "--threads", "1"]
    argv = ["embedder", "train", seq, "--out", str(weights), "--steps", "3", *small]
    assert main(argv) == 0
    loaded = load_weights(weights)
    assert loaded.config.dim == 16 and loaded.meta["sequences"] == ["TUD-Campus"]
    out = tmp_path / "f.parquet"
    argv = ["features", "extract", seq, "--out", str(out), "--embedder", "torch"]
    assert main([*argv, "--weights", str(weights), "--no-pose", "--threads", "1"]) == 0
    table = read_feature_table(out)
    assert table.features.shape == (359, 16)
    assert table.meta["inputs"]["embedder"]["weights_sha256"] == loaded.sha256
    capsys.readouterr()
    assert main(["embedder", "train", seq, "--out", "x.pt", "--input-size", "32by64"]) == 2
    assert "--input-size: expected WIDTHxHEIGHT, got '32by64'" in capsys.readouterr().err
    assert main([*argv, "--no-pose"]) == 2
    assert "embedder.weights: the torch embedder needs a weights file" in capsys.readouterr().err
