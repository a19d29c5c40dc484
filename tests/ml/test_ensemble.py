"""ml.ensemble: the uniform ensemble of trained runs, and refusals that write nothing."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from datagen.errors import ParameterError
from ml.ensemble import evaluate_ensemble
from ml.evaluate import evaluate, score_run
from ml.train import Hyperparameters, train
from tests.ml.conftest import TIME, TRAIN_EPOCHS


def snapshot(folder):
    return {str(p.relative_to(folder)): p.stat().st_mtime_ns for p in folder.rglob("*")}


@pytest.fixture(scope="module")
def second_run(dataset, tmp_path_factory):
    """Another run on the same dataset, from another seed."""
    out = tmp_path_factory.mktemp("second") / "run"
    train(dataset, out, transform=TIME, hyperparameters=Hyperparameters(epochs=TRAIN_EPOCHS),
          seed=7, progress=False)
    return out


def test_the_ensemble_is_the_mean_of_its_members(trained_run, second_run, dataset, tmp_path):
    members = [shutil.copytree(run, tmp_path / name)
               for run, name in ((trained_run, "a"), (second_run, "b"))]
    alone = [evaluate(run, dataset, split="test") for run in members]
    before = [snapshot(run) for run in members]
    got = evaluate_ensemble(members, dataset, out=tmp_path / "ensemble", split="test")
    mean = 0.5 * (alone[0]["probabilities"] + alone[1]["probabilities"])
    assert not np.allclose(alone[0]["probabilities"], alone[1]["probabilities"])
    np.testing.assert_allclose(got["probabilities"], mean, rtol=1e-12)
    assert (got["predictions"] == mean.argmax(axis=1)).all()
    labels = score_run(members[0], dataset, split="test").labels
    assert got["loss"] == pytest.approx(-np.mean(np.log(mean[np.arange(16), labels])))
    written = json.loads((tmp_path / "ensemble" / "metrics-test.json").read_text())
    got.pop("predictions"), got.pop("probabilities")
    assert written == got
    assert written["model"] == "cnn-ensemble" and written["split"] == "test"
    assert written["members"] == [str(m.resolve()) for m in members]
    assert sum(map(sum, written["confusion_matrix"])) == written["n_samples"] == 16
    assert json.loads((tmp_path / "ensemble" / "ensemble.json").read_text())["members"] == (
        written["members"])
    assert [snapshot(run) for run in members] == before  # members' folders untouched


def test_an_ensemble_of_one_run_twice_scores_as_the_run(trained_run, dataset, tmp_path):
    run = shutil.copytree(trained_run, tmp_path / "run")
    alone = evaluate(run, dataset, split="validation")
    got = evaluate_ensemble([run, run], dataset, out=tmp_path / "twice", split="validation")
    np.testing.assert_allclose(got["probabilities"], alone["probabilities"], rtol=1e-12)
    for key in ("accuracy", "confusion_matrix", "recall_per_class", "healthy_auroc"):
        assert got[key] == alone[key]
    assert got["loss"] == pytest.approx(alone["loss"], rel=1e-5)


def test_refusals_name_the_parameter_and_write_nothing(trained_run, dataset, other_dataset,
                                                        tmp_path):
    run = shutil.copytree(trained_run, tmp_path / "run")
    renamed = shutil.copytree(trained_run, tmp_path / "renamed")
    info = json.loads((renamed / "run.json").read_text())
    info["class_names"] = ["h", "m", "s"]
    (renamed / "run.json").write_text(json.dumps(info))
    before = snapshot(run)
    cases = [([run], "runs: must be at least 2 run folders"),
             ([run, renamed], r"runs \(class_names\): must be \['healthy', 'moderate', 'severe'\]"),
             ([run, run], "out: must be a folder that is not one of the members' runs")]
    for runs, message in cases:
        out = run if "not one of" in message else tmp_path / "ensemble"
        with pytest.raises(ParameterError, match=message):
            evaluate_ensemble(runs, dataset, out=out)
    with pytest.raises(ParameterError, match="the dataset the run was trained on"):
        evaluate_ensemble([run, run], other_dataset, out=tmp_path / "ensemble")
    assert not (tmp_path / "ensemble").exists()
    assert snapshot(run) == before
