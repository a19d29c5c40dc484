"""ml.evaluate: the metrics file of a trained run, and refusals that write nothing."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from datagen.errors import ParameterError
from ml.evaluate import evaluate

KEYS = {
    "accuracy",
    "balanced_accuracy",
    "macro_f1",
    "confusion_matrix",
    "per_condition",
    "severity_mae",
    "n_samples",
    "class_names",
    "model",
    "split",
    "split_set",
    "dataset_hash",
    "loss",
    "recall_per_class",
    "per_regime",
    "healthy_auroc",
    "severity_spearman",
    "fault_type_accuracy",  # None on a crack dataset (ml.fault_scores)
    "severity_spearman_per_type",
}


@pytest.fixture
def run_copy(trained_run, tmp_path):
    """A private copy of the trained run, free to be written."""
    return shutil.copytree(trained_run, tmp_path / "run")


def snapshot(folder):
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*")}


def test_evaluate_writes_the_metrics_file(run_copy, dataset):
    returned = evaluate(run_copy, dataset, split="test")
    written = json.loads((run_copy / "metrics-test.json").read_text())
    predictions, probabilities = returned.pop("predictions"), returned.pop("probabilities")
    assert written == returned
    assert probabilities.shape == (16, 3) and (predictions == probabilities.argmax(axis=1)).all()
    assert np.allclose(probabilities.sum(axis=1), 1.0)
    assert set(written) == KEYS
    assert written["split"] == "test" and written["model"] == "cnn"
    assert sum(map(sum, written["confusion_matrix"])) == written["n_samples"] == 16
    assert set(written["per_condition"]) == {"fluctuation", "snr_db", "mean_speed_hz"}
    for bins in written["per_condition"].values():
        assert sum(b["n_samples"] for b in bins) == 16
    assert (run_copy / "confusion-test.png").is_file()
    evaluate(run_copy, dataset, split="validation")
    validation = json.loads((run_copy / "metrics-validation.json").read_text())
    history = json.loads((run_copy / "history.json").read_text())
    best = history["epochs"][history["best_epoch"] - 1]
    assert validation["accuracy"] == pytest.approx(best["validation_accuracy"])


def test_evaluating_another_dataset_is_refused(run_copy, other_dataset):
    before = snapshot(run_copy)
    with pytest.raises(ParameterError, match="the dataset the run was trained on"):
        evaluate(run_copy, other_dataset)
    assert snapshot(run_copy) == before


def test_unknown_split_is_refused(run_copy, dataset):
    before = snapshot(run_copy)
    with pytest.raises(
        ParameterError,
        match=r"split: must be one of \['test', 'train', "
        r"'validation'\], got 'holdout'",
    ):
        evaluate(run_copy, dataset, split="holdout")
    assert snapshot(run_copy) == before


def test_a_folder_without_a_run_is_refused(tmp_path, dataset):
    with pytest.raises(ParameterError, match="run: must be a folder holding a complete cnn run"):
        evaluate(tmp_path, dataset)
    assert list(tmp_path.iterdir()) == []
