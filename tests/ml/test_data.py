"""ml.data: spectrogram shapes, train-only normalisation, the cache, split sets, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from datagen.dataset.reader import open_dataset
from datagen.errors import ParameterError
from ml.data import (
    Normalization,
    SpectrogramTransform,
    open_data,
    split_assignment,
)
from tests.ml.conftest import FS_HZ, N_SAMPLES, SPECIMENS, make_dataset, write_split_set

TRANSFORM = SpectrogramTransform()


def test_spectrogram_shape_follows_window_and_hop(dataset, tmp_path):
    n_fft, hop = TRANSFORM.frame_samples(FS_HZ)
    data = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path)
    expected_frames = 1 + (N_SAMPLES - n_fft) // hop
    for split, n_specimens in (("train", 8), ("validation", 3), ("test", 4)):
        spectrograms = data.log_spectrograms(split)
        assert spectrograms.shape == (4 * n_specimens, n_fft // 2 + 1, expected_frames)
        assert spectrograms.dtype == np.float32
        assert np.isfinite(spectrograms).all()
    torch_set = data.torch_dataset("validation", data.fit_normalization())
    inputs, label = torch_set[0]
    assert inputs.shape == (n_fft // 2 + 1, expected_frames) and label.dtype == torch.int64


def test_transform_reads_the_amplitude_of_a_sine_on_a_bin():
    transform = SpectrogramTransform(window_s=0.064, hop_s=0.032, floor=1e-9)
    t = torch.arange(N_SAMPLES, dtype=torch.float64) / FS_HZ
    n_fft, _ = transform.frame_samples(FS_HZ)
    on_bin = 20 * FS_HZ / n_fft
    spec = transform(3.0 * torch.cos(2 * torch.pi * on_bin * t)[None], FS_HZ)
    assert torch.allclose(spec[0, 20].exp(), torch.tensor(3.0, dtype=torch.float64))
    assert spec[0].exp().max(dim=0).values.max() == pytest.approx(3.0)


def test_transform_refuses_records_too_short_for_the_model(dataset, tmp_path):
    too_long = SpectrogramTransform(window_s=0.4, hop_s=0.2)
    with pytest.raises(ParameterError, match="window_s/hop_s"):
        too_long(torch.zeros(1, N_SAMPLES), FS_HZ)
    with pytest.raises(ParameterError, match=r"8 frames in 0.5 s records \(got 1\)"):
        open_data(dataset, transform=too_long, cache_dir=tmp_path / "cache")
    assert not (tmp_path / "cache").exists()
    with pytest.raises(ParameterError, match="hop_s"):
        SpectrogramTransform(window_s=0.01, hop_s=0.02)


def test_normalization_comes_from_the_train_split_only(tmp_path):
    base = make_dataset(tmp_path / "base")
    louder_test = make_dataset(tmp_path / "test_x3", gain={"test": 3.0, "validation": 2.0})
    louder_train = make_dataset(tmp_path / "train_x3", gain={"train": 3.0})
    fitted = {
        name: open_data(
            root, transform=TRANSFORM, cache_dir=tmp_path / name / "cache"
        ).fit_normalization()
        for name, root in (("base", base), ("test", louder_test), ("train", louder_train))
    }
    np.testing.assert_array_equal(fitted["base"].mean, fitted["test"].mean)
    np.testing.assert_array_equal(fitted["base"].std, fitted["test"].std)
    # a gain of 3 shifts every log-amplitude bin by about log(3)
    assert np.median(fitted["train"].mean - fitted["base"].mean) == pytest.approx(
        np.log(3.0), rel=0.05
    )


def test_normalized_train_split_is_standard_per_bin(dataset, tmp_path):
    data = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path)
    train = data.torch_dataset("train", data.fit_normalization()).inputs.double()
    np.testing.assert_allclose(train.mean(dim=(0, 2)), 0.0, atol=1e-5)
    np.testing.assert_allclose(train.std(dim=(0, 2), correction=0), 1.0, atol=1e-4)


def test_normalization_round_trips_through_json():
    fitted = Normalization.fit(np.random.default_rng(0).normal(size=(5, 7, 9)).astype(np.float32))
    restored = Normalization.from_dict(fitted.to_dict())
    np.testing.assert_array_equal(restored.mean, fitted.mean)
    np.testing.assert_array_equal(restored.std, fitted.std)


def test_cache_is_keyed_by_dataset_hash_and_transform(dataset, other_dataset, tmp_path):
    first = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path)
    second = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path)
    assert not first.cache_hit and second.cache_hit
    np.testing.assert_array_equal(first.values, second.values)
    other_transform = open_data(
        dataset, cache_dir=tmp_path, transform=SpectrogramTransform(window_s=0.016, hop_s=0.008)
    )
    other_data = open_data(other_dataset, transform=TRANSFORM, cache_dir=tmp_path)
    assert not other_transform.cache_hit and not other_data.cache_hit
    assert other_transform.values.shape[1] != first.values.shape[1]
    keys = {
        TRANSFORM.cache_key(first.dataset_hash),
        TRANSFORM.cache_key(other_data.dataset_hash),
        other_transform.transform.cache_key(first.dataset_hash),
    }
    assert {p.name for p in tmp_path.iterdir()} == keys


def test_cache_hit_reads_the_stored_array(dataset, tmp_path):
    open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path)
    (stored,) = tmp_path.glob("*/spectrograms.npy")
    values = np.load(stored)
    values[:] = 7.0
    np.save(stored, values)
    assert (open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path).values == 7.0).all()


def test_spectrograms_do_not_depend_on_sharding(dataset, tmp_path):
    sharded = make_dataset(tmp_path / "sharded", shards_per_split=3)
    one = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path / "one")
    three = open_data(sharded, transform=TRANSFORM, cache_dir=tmp_path / "three")
    assert one.dataset_hash == three.dataset_hash
    for split in ("train", "test"):
        np.testing.assert_array_equal(one.log_spectrograms(split), three.log_spectrograms(split))
        assert one.metadata(split)["sample_id"].equals(three.metadata(split)["sample_id"])


def test_spectrograms_and_noisy_copies_do_not_depend_on_the_worker_count(tmp_path):
    from ml.augment import NoiseAugmentation, noisy_copies

    sharded = make_dataset(tmp_path / "sharded", shards_per_split=3)
    augmentation = NoiseAugmentation(copies=1, snr_db=(0.0, 10.0))
    one = open_data(sharded, transform=TRANSFORM, cache_dir=tmp_path / "one")
    two = open_data(sharded, transform=TRANSFORM, cache_dir=tmp_path / "two", jobs=2)
    assert not two.cache_hit
    np.testing.assert_array_equal(one.values, two.values)
    np.testing.assert_array_equal(
        noisy_copies(one, augmentation, tmp_path / "one")[0],
        noisy_copies(two, augmentation, tmp_path / "two", jobs=2)[0],
    )


def test_split_set_assigns_rows_by_specimen(tmp_path):
    root = make_dataset(tmp_path / "data")
    write_split_set(
        root,
        "swapped",
        {"train": [8, 9, 10, 0, 1, 2, 3], "validation": [4, 5], "test": [11, 12, 13, 14]},
    )
    metadata = open_dataset(root).metadata
    assignment = split_assignment(open_dataset(root), "swapped")
    by_specimen = dict(zip(metadata["specimen_id"], assignment))
    assert by_specimen[8] == "train" and by_specimen[4] == "validation"
    assert by_specimen[6] == "" and by_specimen[7] == ""  # not listed: in no split
    data = open_data(root, transform=TRANSFORM, cache_dir=tmp_path / "cache", split_set="swapped")
    assert set(data.metadata("validation")["specimen_id"]) == {4, 5}
    assert data.splits == ("test", "train", "validation")


def test_split_set_errors_name_the_problem(tmp_path):
    root = make_dataset(tmp_path / "data")
    dataset = open_dataset(root)
    with pytest.raises(ParameterError, match=r"split_set: must be one of \[\]"):
        split_assignment(dataset, "iid")
    write_split_set(root, "iid", {"train": [0], "validation": [1], "test": [2]})
    write_split_set(root, "overlap", {"train": [0, 1], "validation": [1], "test": [2]})
    write_split_set(root, "unknown", {"train": [0], "validation": [1], "test": [999]})
    with pytest.raises(ParameterError, match=r"one of \['iid', 'overlap', 'unknown'\]"):
        split_assignment(dataset, "cross_speed")
    with pytest.raises(ParameterError, match=r"specimens \[1\] in several splits"):
        split_assignment(dataset, "overlap")
    with pytest.raises(ParameterError, match=r"specimens \[999\]"):
        split_assignment(dataset, "unknown")
    with pytest.raises(ParameterError, match="split_set"):
        split_assignment(dataset, "../iid")


def test_unknown_split_and_missing_channel_are_refused(dataset, tmp_path):
    data = open_data(dataset, transform=TRANSFORM, cache_dir=tmp_path / "cache")
    with pytest.raises(
        ParameterError,
        match=r"split: must be one of \['test', 'train', "
        r"'validation'\], got 'val'",
    ):
        data.metadata("val")
    with pytest.raises(
        ParameterError,
        match=r"channel: must be one of \['accel_pinion_y', "
        r"'speed_hz'\], got 'accel_gear_x'",
    ):
        open_data(
            dataset,
            transform=SpectrogramTransform(channel="accel_gear_x"),
            cache_dir=tmp_path / "other",
        )
    assert not (tmp_path / "other").exists()
    with pytest.raises(ParameterError, match="manifest.json"):
        open_data(tmp_path, transform=TRANSFORM, cache_dir=tmp_path / "cache")


def test_every_specimen_of_the_fixture_lies_in_one_split(dataset):
    metadata = open_dataset(dataset).metadata
    assert metadata.groupby("specimen_id")["split"].nunique().max() == 1
    assert metadata["specimen_id"].nunique() == len(SPECIMENS)
