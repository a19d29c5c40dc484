"""A dataset's records one by one, with the shaft angle and speed a user reads off them.

Every record-by-record reader of the ML side (:func:`ml.baselines.indicator_table`,
:func:`ml.reference.synchronous_averages`, :func:`ml.reference.measured_speeds`) walks the
shards in manifest order, which is the order of ``dataset.metadata``, and takes the shaft angle
and speed from the ``angle_source`` channel: the exact ``speed_hz`` or the ``tacho`` pulses
(:func:`datagen.analysis.tacho_tracking.record_angle` and ``record_speed``).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from datagen.analysis.tacho_tracking import ANGLE_CHANNELS, record_angle, record_speed
from datagen.dataset.reader import Dataset
from datagen.dataset.shards import read_shard
from datagen.errors import ParameterError


@dataclass(frozen=True)
class AngleRecord:
    """One record: its ``signal`` (None when no channel was asked) and its angle source's
    ``trace``; :attr:`angle` and :attr:`speed` are computed on first use."""

    signal: np.ndarray | None
    trace: np.ndarray
    fs_hz: float
    angle_source: str
    pulses_per_rev: int

    @cached_property
    def angle(self) -> np.ndarray:
        """Shaft angle in rad (:func:`~datagen.analysis.tacho_tracking.record_angle`)."""
        return record_angle(
            self.trace, self.fs_hz, source=self.angle_source, pulses_per_rev=self.pulses_per_rev
        )

    @cached_property
    def speed(self) -> np.ndarray:
        """Shaft speed in Hz (:func:`~datagen.analysis.tacho_tracking.record_speed`)."""
        return record_speed(
            self.trace, self.fs_hz, source=self.angle_source, pulses_per_rev=self.pulses_per_rev
        )


def check_channels(dataset: Dataset, channel: str | None, angle_source: str) -> str:
    """The channel of ``angle_source``, after checking that it and ``channel`` are stored."""
    if angle_source not in ANGLE_CHANNELS:
        raise ParameterError("angle_source", angle_source, f"one of {sorted(ANGLE_CHANNELS)}")
    source = ANGLE_CHANNELS[angle_source]
    for name in (channel, source):
        if name is not None and name not in dataset.channels:
            raise ParameterError("channel", name, f"one of {list(dataset.channels)}")
    return source


def angle_records(
    dataset: Dataset, *, channel: str | None, angle_source: str = "speed"
) -> Iterator[AngleRecord]:
    """Every record of ``dataset`` in metadata order, ``channel`` (None: none) with its angle
    source. The channels are checked before the first record is read."""
    source = check_channels(dataset, channel, angle_source)
    fs_hz = float(dataset.file_metadata["fs_hz"])
    pulses = int(dataset.file_metadata.get("tacho_pulses_per_rev", 1))
    channels = (source,) if channel is None else (channel, source)
    return _records(dataset, channel, source, channels, fs_hz, angle_source, pulses)


def _records(
    dataset: Dataset,
    channel: str | None,
    source: str,
    channels: tuple[str, ...],
    fs_hz: float,
    angle_source: str,
    pulses: int,
) -> Iterator[AngleRecord]:
    """The generator behind :func:`angle_records`, which checks the channels first."""
    for entry in dataset.manifest.shards:
        signals = read_shard(dataset.root / entry.path, channels=channels).signals
        signal_rows = signals[channel] if channel is not None else [None] * len(signals[source])
        for x, trace in zip(signal_rows, signals[source]):
            yield AngleRecord(x, trace, fs_hz, angle_source, pulses)
