"""Reading a record against its specimen's reference records.

A dataset built with ``dataset.reference_records`` holds, for every specimen, records of its
own gear pair before the fault (split ``reference``; :func:`datagen.dataset.scenario.draw_reference`):
the same errors, bearings and transfer path, at the speed and load of its ordinary records.
Condition monitoring reads a record as a *change* against such a baseline. Here a record's
reference is the reference record of its specimen whose measured mean speed (``speed_mean_hz``,
read off the speed channel like every other feature) is nearest to its own; a reference
recorded at the record's set point has the same speed trace, so it is found exactly.

:func:`reference_table` gives what the reference-reading indicator baseline reads: the
single-record indicators, their changes against the reference, and the indicators of the
change of the time-synchronous average (TSA) itself [2]_, the record's TSA minus its
reference's on the same angle grid. Gear errors, bearings and transfer path are the same in
both, so what is left is the fault and the noise.

References
----------
.. [1] P. D. Samuel, D. J. Pines, "A review of vibration-based techniques for helicopter
   transmission diagnostics", J. Sound Vib. 282 (2005) 475-508 (diagnosis against a healthy
   baseline of the same transmission).
.. [2] P. D. McFadden, "Detecting fatigue cracks in gears by amplitude and phase demodulation
   of the meshing vibration", J. Vib. Acoust. Stress Reliab. Des. 108 (1986) 165-170 (the
   synchronous average and the residual of the regular meshing pattern).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from datagen.analysis.gear_statistics import kurtosis, rms, tooth_energy_peak
from datagen.analysis.order_tracking import angular_resample, synchronous_average
from datagen.dataset.reader import Dataset
from datagen.dataset.scenario import REFERENCE_SPLIT
from datagen.errors import ParameterError
from ml.records import angle_records

SPEED_FEATURE = "speed_mean_hz"
"""The feature that pairs a record with its reference: the mean of the measured speed."""
SUFFIX = "_vs_reference"
"""Suffix of the difference columns of :func:`relative_features`."""
SAMPLES_PER_REV = 512
"""Angle-grid points per revolution of the TSAs compared (orders up to 255)."""


def has_references(metadata: pd.DataFrame) -> bool:
    """Whether ``metadata`` holds reference records."""
    return bool((metadata["split"] == REFERENCE_SPLIT).any())


def matched_references(metadata: pd.DataFrame, speed_hz: np.ndarray) -> np.ndarray:
    """Position (in ``metadata``) of each row's reference: the reference record of the same
    specimen whose ``speed_hz`` is nearest (the lowest ``sample_id`` on a tie); -1 for the
    reference rows themselves.

    Raises
    ------
    ParameterError
        If a specimen with ordinary rows has no reference record.
    """
    speed_hz = np.asarray(speed_hz, dtype=float)
    is_reference = (metadata["split"] == REFERENCE_SPLIT).to_numpy()
    specimens = metadata["specimen_id"].to_numpy()
    order = np.argsort(metadata["sample_id"].to_numpy(), kind="stable")
    references: dict[int, np.ndarray] = {}
    for position in order[is_reference[order]]:
        references.setdefault(int(specimens[position]), []).append(position)
    matched = np.full(len(metadata), -1, dtype=np.int64)
    for row in np.flatnonzero(~is_reference):
        candidates = np.asarray(references.get(int(specimens[row]), []), dtype=np.int64)
        if candidates.size == 0:
            raise ParameterError(
                "data",
                f"specimen {specimens[row]} without reference records",
                "a dataset built with dataset.reference_records >= 1",
            )
        matched[row] = candidates[np.argmin(np.abs(speed_hz[candidates] - speed_hz[row]))]
    return matched


def relative_features(metadata: pd.DataFrame, features: pd.DataFrame) -> pd.DataFrame:
    """``features`` beside their change against each row's reference.

    One row per metadata row: every feature ``f`` and ``f`` minus the same feature of the
    row's :func:`matched_references` record (column ``f`` + :data:`SUFFIX`); NaN for the
    reference rows.
    """
    if len(features) != len(metadata):
        raise ParameterError(
            "features", f"{len(features)} rows", f"the {len(metadata)} rows of the metadata"
        )
    matched = matched_references(metadata, features[SPEED_FEATURE].to_numpy())
    values = features.to_numpy(dtype=float)
    change = np.full_like(values, np.nan)
    rows = matched >= 0
    change[rows] = values[rows] - values[matched[rows]]
    changes = pd.DataFrame(change, columns=[f"{name}{SUFFIX}" for name in features.columns])
    return pd.concat([features.reset_index(drop=True), changes], axis=1)


def measured_speeds(dataset: Dataset, *, angle_source: str = "speed") -> np.ndarray:
    """Mean shaft speed in Hz of every metadata row, read off its ``angle_source`` channel
    (as :func:`ml.baselines.indicator_table`'s ``speed_mean_hz``)."""
    records = angle_records(dataset, channel=None, angle_source=angle_source)
    return np.array([float(record.speed.mean()) for record in records])


def reference_table(
    dataset: Dataset, features: pd.DataFrame, *, channel: str, angle_source: str = "speed"
) -> pd.DataFrame:
    """What the reference-reading indicator baseline reads, one row per metadata row:
    :func:`relative_features` of ``features`` (:func:`ml.baselines.indicator_table`) and
    :func:`change_features` of the rows' synchronous averages (NaN for reference rows)."""
    metadata = dataset.metadata.reset_index(drop=True)
    matched = matched_references(metadata, features[SPEED_FEATURE].to_numpy())
    tsas = synchronous_averages(dataset, channel=channel, angle_source=angle_source)
    mesh_order = int(dataset.file_metadata["mesh_order"])
    changes = change_features(tsas, matched, mesh_order=mesh_order)
    return pd.concat([relative_features(metadata, features), changes], axis=1)


def synchronous_averages(
    dataset: Dataset,
    *,
    channel: str,
    angle_source: str = "speed",
    samples_per_rev: int = SAMPLES_PER_REV,
) -> np.ndarray:
    """The TSA of ``channel`` of every metadata row, shape ``(rows, samples_per_rev)``, its
    mean removed, on the shaft angle of ``angle_source`` (as :func:`ml.baselines.indicator_table`)."""
    fs_hz = float(dataset.file_metadata["fs_hz"])
    averages = []
    for record in angle_records(dataset, channel=channel, angle_source=angle_source):
        _, revolutions = angular_resample(
            record.signal.astype(float), fs_hz, record.angle, samples_per_rev=samples_per_rev
        )
        average = synchronous_average(revolutions)
        averages.append(average - average.mean())
    return np.array(averages)


def change_features(tsas: np.ndarray, matched: np.ndarray, *, mesh_order: int) -> pd.DataFrame:
    """Indicators of the change ``d`` of each row's TSA ``a`` against its reference's ``r``
    (rows ``matched``; -1 gives NaN).

    ``change_rms_ratio`` rms(d) / rms(r); ``change_kurtosis`` the kurtosis of d (a local
    change, a cracked tooth, is impulsive); ``change_tooth_energy_peak`` the peak over mean of
    d's energy in one tooth's window; ``change_peak_ratio`` max |d| / rms(r);
    ``tsa_rms_log_ratio`` ln(rms(a) / rms(r)); ``tsa_correlation`` the correlation of a and r.
    """
    names = (
        "change_rms_ratio",
        "change_kurtosis",
        "change_tooth_energy_peak",
        "change_peak_ratio",
        "tsa_rms_log_ratio",
        "tsa_correlation",
    )
    values = np.full((len(tsas), len(names)), np.nan)
    for row in np.flatnonzero(matched >= 0):
        record, reference = tsas[row], tsas[matched[row]]
        change, scale = record - reference, rms(reference)
        values[row] = (
            rms(change) / scale,
            kurtosis(change),
            tooth_energy_peak(change, mesh_order=mesh_order),
            float(np.max(np.abs(change))) / scale,
            float(np.log(rms(record) / scale)),
            float(np.corrcoef(record, reference)[0, 1]),
        )
    return pd.DataFrame(values, columns=list(names))
