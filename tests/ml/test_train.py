"""ml.train: run folder layout, reproducibility, no leakage from the test split, refusals."""

from __future__ import annotations

import json

import pytest
import torch

from datagen.errors import ParameterError
from ml.data import Normalization, SpectrogramTransform, dataset_hash, open_data
from ml.model import SeverityCNN
from ml.train import Hyperparameters, predict, train
from tests.ml.conftest import TIME, TRAIN_EPOCHS, make_dataset

TWO_EPOCHS = Hyperparameters(epochs=TRAIN_EPOCHS)


def load_model(run) -> SeverityCNN:
    info = json.loads((run / "run.json").read_text())
    model = SeverityCNN(
        n_freq_bins=info["input_shape"][0],
        n_classes=len(info["class_names"]),
        width=info["model"]["width"],
        seed=0,
    )
    model.load_state_dict(torch.load(run / "model.pt", weights_only=True))
    return model


def test_run_folder_layout(trained_run, dataset):
    for name in ("run.json", "model.pt", "normalization.json", "history.json", "curves.png"):
        assert (trained_run / name).is_file(), name
    info = json.loads((trained_run / "run.json").read_text())
    assert info["dataset_hash"] == dataset_hash(dataset)
    assert info["split_sizes"] == {"train": 32, "validation": 12, "test": 16}
    assert info["transform"]["channel"] == "accel_pinion_y"
    assert info["hyperparameters"]["epochs"] == TRAIN_EPOCHS
    assert {"torch", "numpy", "python"} <= set(info["versions"])
    history = json.loads((trained_run / "history.json").read_text())
    assert [r["epoch"] for r in history["epochs"]] == list(range(1, TRAIN_EPOCHS + 1))
    best = min(history["epochs"], key=lambda r: (-r["validation_accuracy"], r["validation_loss"]))
    assert history["best_epoch"] == best["epoch"] == info["best_epoch"]
    assert history["selected_on"] == "validation_accuracy"
    # the records' inputs and those of each noisy copy
    copies = info["hyperparameters"]["noise_copies"]
    assert copies == Hyperparameters().noise_copies > 0
    assert len(list((trained_run / "cache").glob("*/spectrograms.npy"))) == 1 + copies


def test_model_loads_with_weights_only(trained_run):
    model = load_model(trained_run).eval()
    info = json.loads((trained_run / "run.json").read_text())
    assert model(torch.zeros(2, *info["input_shape"])).shape == (2, 3)


def test_training_twice_gives_identical_history(dataset, trained_run, tmp_path):
    train(dataset, tmp_path / "again", transform=TIME, hyperparameters=TWO_EPOCHS, progress=False)
    again = tmp_path / "again"
    assert (again / "history.json").read_bytes() == (trained_run / "history.json").read_bytes()
    for key, value in load_model(trained_run).state_dict().items():
        assert torch.equal(value, load_model(again).state_dict()[key]), key
    train(
        dataset,
        tmp_path / "seed1",
        transform=TIME,
        hyperparameters=TWO_EPOCHS,
        seed=1,
        progress=False,
    )
    assert (tmp_path / "seed1" / "history.json").read_bytes() != (
        trained_run / "history.json"
    ).read_bytes()


def test_test_split_does_not_reach_training(trained_run, tmp_path):
    louder_test = make_dataset(tmp_path / "data", gain={"test": 5.0})
    train(louder_test, tmp_path / "run", transform=TIME, hyperparameters=TWO_EPOCHS, progress=False)
    assert (tmp_path / "run" / "history.json").read_bytes() == (
        trained_run / "history.json"
    ).read_bytes()
    assert (tmp_path / "run" / "normalization.json").read_bytes() == (
        trained_run / "normalization.json"
    ).read_bytes()


def test_training_restores_global_torch_state(dataset, tmp_path):
    torch.manual_seed(123)
    rng_before = torch.random.get_rng_state()
    threads, deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    train(
        dataset,
        tmp_path / "run",
        transform=TIME,
        hyperparameters=Hyperparameters(epochs=1),
        threads=2,
        progress=False,
    )
    assert torch.equal(torch.random.get_rng_state(), rng_before)
    assert torch.get_num_threads() == threads
    assert torch.are_deterministic_algorithms_enabled() == deterministic


def test_existing_run_is_not_overwritten(trained_run, other_dataset, tmp_path):
    before = {p.name: p.read_bytes() for p in trained_run.iterdir() if p.is_file()}
    with pytest.raises(ParameterError, match="holds a cnn run on dataset .*--overwrite"):
        train(
            other_dataset, trained_run, transform=TIME, hyperparameters=TWO_EPOCHS, progress=False
        )
    assert {p.name: p.read_bytes() for p in trained_run.iterdir() if p.is_file()} == before


def test_overwrite_replaces_the_run_and_drops_its_metrics(dataset, other_dataset, tmp_path):
    run = tmp_path / "run"
    train(dataset, run, transform=TIME, hyperparameters=Hyperparameters(epochs=1), progress=False)
    (run / "metrics-test.json").write_text("{}")
    train(
        other_dataset,
        run,
        transform=TIME,
        hyperparameters=Hyperparameters(epochs=1),
        overwrite=True,
        progress=False,
    )
    assert json.loads((run / "run.json").read_text())["dataset_hash"] == dataset_hash(other_dataset)
    assert not (run / "metrics-test.json").exists()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"device": "tpu"}, r"device: must be one of \['cpu', 'cuda'\]"),
        ({"threads": 0}, "threads"),
        ({"seed": -1}, "seed"),
        ({"split_set": "cross_speed"}, "split_set: must be one of"),
    ],
)
def test_bad_settings_are_refused_before_writing(dataset, tmp_path, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        train(
            dataset,
            tmp_path / "run",
            transform=TIME,
            hyperparameters=TWO_EPOCHS,
            progress=False,
            **kwargs,
        )
    assert not (tmp_path / "run" / "run.json").exists()


def test_hyperparameters_are_checked():
    with pytest.raises(
        ParameterError, match=r"select_on: must be one of \['accuracy', 'loss'\], got 'auc'"
    ):
        Hyperparameters(select_on="auc")
    with pytest.raises(ParameterError, match="epochs"):
        Hyperparameters(epochs=0)
    with pytest.raises(ParameterError, match="learning_rate"):
        Hyperparameters(learning_rate=0.0)


@pytest.mark.parametrize("select_on", ["accuracy", "loss"])
def test_early_stopping_keeps_the_best_validation_epoch(dataset, tmp_path, select_on):
    hp = Hyperparameters(epochs=10, patience=2, learning_rate=1e-2, select_on=select_on)
    train(dataset, tmp_path / "run", transform=TIME, hyperparameters=hp, progress=False)
    history = json.loads((tmp_path / "run" / "history.json").read_text())
    assert history["stopped_early"]
    assert len(history["epochs"]) == history["best_epoch"] + hp.patience
    data = open_data(dataset, transform=SpectrogramTransform(), cache_dir=tmp_path / "cache")
    normalization = Normalization.from_dict(
        json.loads((tmp_path / "run" / "normalization.json").read_text())
    )
    _, loss = predict(load_model(tmp_path / "run"), data.torch_dataset("validation", normalization))
    best = history["epochs"][history["best_epoch"] - 1]
    assert loss == pytest.approx(best["validation_loss"], rel=1e-6)
    rule = {
        "accuracy": lambda r: (-r["validation_accuracy"], r["validation_loss"]),
        "loss": lambda r: r["validation_loss"],
    }[select_on]
    assert best == min(history["epochs"], key=rule)
