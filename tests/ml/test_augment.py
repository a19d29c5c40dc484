"""ml.augment: noisy copies at the drawn SNR, the same on every shard layout, train-only, cached."""

from __future__ import annotations

import json

import numpy as np
import pytest

from datagen.dataset.reader import open_dataset
from datagen.dataset.shards import read_shard
from datagen.errors import ParameterError
from ml.augment import NoiseAugmentation, noisy_copies
from ml.data import open_data
from ml.train import Hyperparameters, train
from tests.ml.conftest import TIME, TRAIN_EPOCHS, make_dataset

AUGMENTATION = NoiseAugmentation(copies=2, snr_db=(5.0, 15.0))


def records_of(root) -> dict[str, dict[int, np.ndarray]]:
    """Every channel of every row of a dataset, by sample id."""
    dataset = open_dataset(root)
    out: dict[str, dict[int, np.ndarray]] = {"accel_pinion_y": {}, "speed_hz": {}}
    for entry in dataset.manifest.shards:
        shard = read_shard(dataset.root / entry.path)
        for row, sample_id in enumerate(shard.columns["sample_id"]):
            for name in out:
                out[name][int(sample_id)] = np.array(shard.signals[name][row])
    return out


def noisy_records(root, augmentation: NoiseAugmentation, copy: int) -> dict[int, np.ndarray]:
    records = records_of(root)
    ids = np.array(sorted(records["accel_pinion_y"]))
    batch = {name: np.stack([records[name][i] for i in ids]) for name in records}
    noisy = augmentation.perturb("accel_pinion_y", copy)(batch, ids)
    np.testing.assert_array_equal(noisy["speed_hz"], batch["speed_hz"])
    return {int(i): x for i, x in zip(ids, noisy["accel_pinion_y"])}


def test_each_copy_carries_noise_at_an_snr_drawn_from_the_range(dataset):
    clean = records_of(dataset)["accel_pinion_y"]
    noisy = noisy_records(dataset, AUGMENTATION, copy=0)
    snr = np.array(
        [
            10
            * np.log10(
                np.mean(clean[i].astype(np.float64) ** 2) / np.mean((noisy[i] - clean[i]) ** 2)
            )
            for i in clean
        ]
    )
    # 2,000 samples: the noise power is estimated within about 3 % (0.14 dB)
    assert snr.min() > 5.0 - 0.5 and snr.max() < 15.0 + 0.5
    assert np.ptp(snr) > 7.0, "drawn over the whole range, not one level"
    assert abs(np.mean(snr) - 10.0) < 1.0


def test_copies_depend_on_the_sample_id_and_copy_not_on_the_sharding(dataset, tmp_path):
    resharded = make_dataset(tmp_path / "resharded", shards_per_split=3)
    first, again = (
        noisy_records(dataset, AUGMENTATION, 0),
        noisy_records(resharded, AUGMENTATION, 0),
    )
    for i in first:
        np.testing.assert_array_equal(first[i], again[i])
    second = noisy_records(dataset, AUGMENTATION, 1)
    assert all(not np.array_equal(first[i], second[i]) for i in first)


def test_noisy_copies_are_cached_per_augmentation(dataset, tmp_path):
    spectrograms = open_data(dataset, transform=TIME, cache_dir=tmp_path)
    copies = noisy_copies(spectrograms, AUGMENTATION, tmp_path)
    assert len(copies) == 2 and copies[0].shape == spectrograms.values.shape
    assert not np.array_equal(copies[0], copies[1])
    assert not np.array_equal(copies[0], spectrograms.values)
    entries = sorted(p.parent for p in tmp_path.glob("*/info.json"))
    assert len(entries) == 3
    again = noisy_copies(spectrograms, AUGMENTATION, tmp_path)
    assert sorted(p.parent for p in tmp_path.glob("*/info.json")) == entries
    np.testing.assert_array_equal(again[1], copies[1])
    noisier = NoiseAugmentation(copies=1, snr_db=(0.0, 5.0))
    noisy_copies(spectrograms, noisier, tmp_path)
    assert len(list(tmp_path.glob("*/info.json"))) == 4
    described = [json.loads((p / "info.json").read_text()) for p in entries]
    assert sorted(d.get("copy", -1) for d in described) == [-1, 0, 1]


def test_augmented_training_is_reproducible_and_never_reads_test_records(dataset, tmp_path):
    hp = Hyperparameters(epochs=TRAIN_EPOCHS, noise_copies=2, noise_snr_db=(5.0, 15.0))
    run = train(dataset, tmp_path / "run", transform=TIME, hyperparameters=hp, progress=False)
    assert run["hyperparameters"]["noise_copies"] == 2
    assert Hyperparameters(**json.loads(json.dumps(run["hyperparameters"]))) == hp
    history = (tmp_path / "run" / "history.json").read_bytes()
    train(dataset, tmp_path / "again", transform=TIME, hyperparameters=hp, progress=False)
    assert (tmp_path / "again" / "history.json").read_bytes() == history
    louder_test = make_dataset(tmp_path / "louder", gain={"test": 5.0})
    train(louder_test, tmp_path / "louder-run", transform=TIME, hyperparameters=hp, progress=False)
    assert (tmp_path / "louder-run" / "history.json").read_bytes() == history
    plain = Hyperparameters(epochs=TRAIN_EPOCHS, noise_copies=0)
    train(dataset, tmp_path / "plain", transform=TIME, hyperparameters=plain, progress=False)
    assert (tmp_path / "plain" / "history.json").read_bytes() != history
    # the normalisation is the records', fitted on the train split alone
    assert (tmp_path / "plain" / "normalization.json").read_bytes() == (
        tmp_path / "run" / "normalization.json"
    ).read_bytes()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"noise_copies": -1}, "noise_copies: must be an integer in [0, inf], got -1"),
        (
            {"noise_snr_db": (30.0, 5.0)},
            "noise_snr_db: must be [low, high] in dB with -20 <= low <= high <= 120, got [30.0, 5.0]",
        ),
        ({"noise_snr_db": (0.0, 200.0)}, "got [0.0, 200.0]"),
        ({"noise_snr_db": 10.0}, "noise_snr_db: must be [low, high] in dB"),
    ],
)
def test_bad_augmentation_is_refused_with_its_range(kwargs, message):
    with pytest.raises(ParameterError) as error:
        Hyperparameters(**kwargs)
    assert message in str(error.value)
