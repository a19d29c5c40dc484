"""Reading a record against its specimen's reference records (ml.reference and its users)."""

import json

import numpy as np
import pandas as pd
import pytest

from datagen.dataset.build import build
from datagen.dataset.config import parse_config
from datagen.errors import ParameterError
from ml.baselines import REFERENCE_BASELINE, run_baselines
from ml.data import open_data
from ml.evaluate import score_run
from ml.inputs import default_transform
from ml.reference import change_features, matched_references, relative_features
from ml.sync_input import SynchronousSpectrogramTransform
from ml.train import Hyperparameters, train

CONFIG = {
    "dataset": {
        "specimens_per_class": 3,
        "samples_per_specimen": 3,
        "reference_records": 3,
        "seed": 5,
    },
    "signal": {"duration_s": 0.25},
    "classes": [
        {"name": "healthy", "depth": [0.0, 0.0]},
        {"name": "cracked", "depth": [0.5, 0.7]},
    ],
    "output": {"shard_size": 3},
}


def _metadata(rows):
    return pd.DataFrame(rows, columns=["sample_id", "specimen_id", "split"])


def test_each_record_is_paired_with_the_reference_of_its_specimen_nearest_in_speed():
    metadata = _metadata(
        [
            (0, 0, "train"),
            (1, 0, "train"),
            (2, 1, "test"),
            (10, 0, "reference"),
            (11, 0, "reference"),
            (12, 1, "reference"),
        ]
    )
    speeds = np.array([20.0, 12.0, 20.0, 11.0, 19.0, 30.0])
    assert matched_references(metadata, speeds).tolist() == [4, 3, 5, -1, -1, -1]


def test_a_specimen_without_references_is_a_named_error():
    metadata = _metadata([(0, 0, "train"), (1, 1, "train"), (10, 0, "reference")])
    with pytest.raises(ParameterError, match="specimen 1 without reference records"):
        matched_references(metadata, np.zeros(3))


def test_relative_features_are_the_change_against_the_matched_reference():
    metadata = _metadata([(0, 0, "train"), (10, 0, "reference"), (11, 0, "reference")])
    features = pd.DataFrame({"rms": [5.0, 2.0, 3.0], "speed_mean_hz": [15.0, 10.0, 14.0]})
    table = relative_features(metadata, features)
    assert table["rms_vs_reference"].tolist()[0] == 2.0
    assert table["speed_mean_hz_vs_reference"].tolist()[0] == 1.0
    assert table["rms_vs_reference"].iloc[1:].isna().all()


def test_the_change_of_the_average_sees_a_local_event_and_nothing_without_one():
    angle = np.linspace(0.0, 2 * np.pi, 512, endpoint=False)
    healthy = np.cos(19 * angle) + 0.1 * np.cos(angle)
    cracked = healthy.copy()
    cracked[100:104] += 1.0  # one tooth's impact
    table = change_features(
        np.array([healthy, cracked, healthy]), np.array([2, 2, -1]), mesh_order=19
    )
    assert table["change_rms_ratio"].iloc[0] == 0.0
    assert table["change_kurtosis"].iloc[1] > 50.0
    assert table["change_tooth_energy_peak"].iloc[1] > 10.0
    assert table.iloc[2].isna().all()


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("references")
    build(parse_config(CONFIG), out=root, jobs=2)
    return root


def test_the_reference_baseline_runs_beside_the_others_and_never_on_references(dataset, tmp_path):
    results = run_baselines(dataset, tmp_path / "run", progress=False)
    assert set(results) == {"majority", "indicators", REFERENCE_BASELINE}
    for split, metrics in results[REFERENCE_BASELINE].items():
        assert metrics["n_samples"] == results["indicators"][split]["n_samples"] == 6
    described = json.loads((tmp_path / "run" / "run.json").read_text())["baselines"]
    features = described[REFERENCE_BASELINE]["features"]
    assert "rms_vs_reference" in features and "change_kurtosis" in features
    single = run_baselines(dataset, tmp_path / "single", progress=False, reference=False)
    assert set(single) == {"majority", "indicators"}  # what the noise-free ceiling fits


def test_a_cnn_reads_the_record_stacked_on_its_change_and_scores_it_the_same_way(dataset, tmp_path):
    transform = default_transform()
    cache = tmp_path / "cache"
    plain = open_data(dataset, transform=transform, cache_dir=cache)
    paired = open_data(dataset, transform=transform, cache_dir=cache, reference=True)
    own, stacked = plain.log_spectrograms("train"), paired.log_spectrograms("train")
    bins = own.shape[1]
    assert stacked.shape[1] == 2 * bins
    assert np.array_equal(stacked[:, :bins], own)
    # each train row's change is its spectrogram minus its matched reference's
    metadata = paired.dataset.metadata
    ids = metadata["sample_id"].to_numpy()
    rows = np.flatnonzero(metadata["split"].to_numpy() == "train")
    rows = rows[np.argsort(ids[rows])]
    value = {int(i): v for i, v in zip(np.sort(ids), paired.values)}
    for k, row in enumerate(rows):
        expected = value[int(ids[row])] - value[int(ids[paired.references[row]])]
        assert np.array_equal(stacked[k, bins:], expected, equal_nan=True)

    run = train(
        dataset,
        tmp_path / "run",
        transform=transform,
        hyperparameters=Hyperparameters(epochs=2, noise_copies=0),
        seed=1,
        progress=False,
        cache_dir=cache,
        reference=True,
    )
    assert run["reference"] is True and run["input_shape"][0] == 2 * bins
    assert set(run["split_sizes"]) == {"train", "validation", "test"}
    scored = score_run(tmp_path / "run", dataset, split="validation", cache_dir=cache)
    history = json.loads((tmp_path / "run" / "history.json").read_text())
    best = history["epochs"][history["best_epoch"] - 1]
    accuracy = np.mean(scored.probabilities.argmax(axis=1) == scored.labels)
    assert accuracy == pytest.approx(best["validation_accuracy"])


def test_the_reference_split_is_no_split_to_score(dataset, tmp_path):
    spectrograms = open_data(dataset, transform=default_transform(), cache_dir=tmp_path)
    with pytest.raises(
        ParameterError, match=r"split: must be one of \['test', 'train', 'validation'\]"
    ):
        spectrograms.metadata("reference")


def test_a_tacho_only_dataset_pairs_its_records_by_the_speed_its_pulses_give(tmp_path):
    config = {**CONFIG, "signal": {**CONFIG["signal"], "channels": ["accel_pinion_y", "tacho"]}}
    config["tacho"] = {"pulses_per_rev": 60}
    build(parse_config(config), out=tmp_path / "data", jobs=2)
    transform = SynchronousSpectrogramTransform(angle_source="tacho", pulses_per_rev=60)
    paired = open_data(
        tmp_path / "data", transform=transform, cache_dir=tmp_path / "cache", reference=True
    )
    metadata = paired.dataset.metadata
    records = np.flatnonzero(metadata["split"].to_numpy() != "reference")
    matched = metadata.iloc[paired.references[records]]
    assert set(matched["split"]) == {"reference"}
    assert np.array_equal(
        matched["specimen_id"].to_numpy(), metadata["specimen_id"].to_numpy()[records]
    )
    # reference r is recorded at record r's condition, so it is the one found
    assert np.array_equal(
        matched["mean_speed_hz"].to_numpy(), metadata["mean_speed_hz"].to_numpy()[records]
    )
