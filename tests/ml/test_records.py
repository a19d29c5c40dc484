"""ml.records: every record once, in metadata order, with the angle source it was asked for."""

import numpy as np
import pytest

from datagen.dataset.reader import open_dataset
from datagen.errors import ParameterError
from ml.records import angle_records
from tests.ml.conftest import make_dataset


def test_records_come_in_metadata_order_with_their_own_speed_over_several_shards(tmp_path):
    dataset = open_dataset(make_dataset(tmp_path, shards_per_split=2))
    records = list(angle_records(dataset, channel="accel_pinion_y"))
    assert len(records) == len(dataset.metadata)
    speeds = np.array([record.speed.mean() for record in records])
    assert np.allclose(speeds, dataset.metadata["mean_speed_hz"], rtol=0.02)
    first = records[0]
    assert np.array_equal(first.signal, dataset.signals("accel_pinion_y")[0])
    assert first.angle[0] == 0.0 and np.all(np.diff(first.angle) > 0)


def test_no_channel_reads_only_the_angle_source(dataset):
    records = list(angle_records(open_dataset(dataset), channel=None))
    assert {record.signal is None for record in records} == {True}
    assert all(len(record.speed) == len(record.trace) for record in records)


@pytest.mark.parametrize(
    ("channel", "angle_source", "named"),
    [
        ("accel_gear_x", "speed", "channel"),
        ("accel_pinion_y", "tacho", "channel"),
        ("accel_pinion_y", "encoder", "angle_source"),
    ],
)
def test_a_channel_or_angle_source_not_stored_is_refused_before_any_record(
    dataset, channel, angle_source, named
):
    with pytest.raises(ParameterError, match=named):
        angle_records(open_dataset(dataset), channel=channel, angle_source=angle_source)
