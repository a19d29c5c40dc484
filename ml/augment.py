"""Noise augmentation: noisy copies of every record, transformed and cached like the records.

A model fitted on records from a clean sensor meets a noisier one in the field (benchmark v1's
``cross_snr`` trains at 25-40 dB and tests at 10-20 dB). What the sensor adds is broadband and
independent of the gearbox, so a training record with more noise added is a record the gearbox
could have given (the usual remedy for a noise shift in vibration diagnosis, e.g. Zhang et al.
[1]_, who train a CNN on raw signals with noise added at SNRs down to -4 dB).

Copy ``c`` of the record with sample id ``i`` is the record's vibration channel plus white
Gaussian noise (:func:`datagen.physics.sensor.add_noise`) at an SNR drawn uniformly in dB from
``snr_db``, against the record's own mean power, which holds the sensor noise it already has:
against the clean signal the copy's SNR is at most the drawn one. The draws come from
``PCG64(SeedSequence([seed, i, c]))``, so a copy is the same on every run, split set and
training seed, and the copies of a dataset are computed once per input and cached beside the
records' (:func:`noisy_copies`). The speed channel is left as it is.

References
----------
.. [1] W. Zhang, G. Peng, C. Li, Y. Chen, Z. Zhang, "A new deep learning model for fault
   diagnosis with good anti-noise and domain adaptation ability on raw vibration signals",
   Sensors 17 (2017) 425, doi:10.3390/s17020425.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from datagen.errors import ParameterError, require_int
from datagen.physics.noise import SNR_RANGE_DB
from datagen.physics.sensor import add_noise
from ml.data import Perturbation, SpectrogramSet, write_cache

__all__ = ["NOISE_SEED", "NoiseAugmentation", "noisy_copies"]

NOISE_SEED = 20261225
"""Root of the copies' draws: fixed, so every training seed and split set shares one cache."""


@dataclass(frozen=True, kw_only=True)
class NoiseAugmentation:
    """``copies`` noisy copies of every record at SNRs drawn uniformly from ``snr_db``.

    Parameters
    ----------
    copies : int
        Copies per record (>= 1).
    snr_db : tuple of float
        ``(low, high)`` in dB, ``low <= high``, both in [-20, 120].
    seed : int
        Root of the draws (>= 0).

    Examples
    --------
    >>> NoiseAugmentation(copies=2, snr_db=(5.0, 30.0)).to_dict()
    {'copies': 2, 'snr_db': [5.0, 30.0], 'seed': 20261225}
    >>> NoiseAugmentation(copies=2, snr_db=(30.0, 5.0))
    Traceback (most recent call last):
    ...
    datagen.errors.ParameterError: noise_snr_db: must be [low, high] in dB with -20 <= low <= high <= 120, got [30.0, 5.0]
    """

    copies: int
    snr_db: tuple[float, float]
    seed: int = NOISE_SEED

    def __post_init__(self) -> None:
        require_int("noise_copies", self.copies, 1)
        require_int("seed", self.seed, 0)
        low, high = _snr_pair(self.snr_db)
        object.__setattr__(self, "snr_db", (low, high))

    def perturb(self, channel: str, copy: int) -> Perturbation:
        """The :class:`ml.data.Perturbation` that makes copy ``copy`` of ``channel``."""

        def add(signals: dict[str, np.ndarray], sample_ids: np.ndarray) -> dict[str, np.ndarray]:
            records = signals[channel]
            noisy = np.empty_like(records)
            for row, sample_id in enumerate(sample_ids):
                rng = np.random.Generator(
                    np.random.PCG64(np.random.SeedSequence([self.seed, int(sample_id), copy]))
                )
                snr = float(rng.uniform(*self.snr_db))
                noisy[row] = add_noise(records[row], snr, rng)
            return {**signals, channel: noisy}

        return add

    def to_dict(self) -> dict[str, object]:
        """The fields as a JSON-ready dict."""
        document = asdict(self)
        document["snr_db"] = list(self.snr_db)
        return document


def noisy_copies(
    spectrograms: SpectrogramSet,
    augmentation: NoiseAugmentation,
    cache_dir: str | os.PathLike,
    *,
    jobs: int = 1,
) -> tuple[np.ndarray, ...]:
    """The inputs of every row's noisy copies, one array per copy, in ``sample_id`` order.

    Each copy is computed once, in ``jobs`` worker processes, into ``cache_dir/<key>/``
    (``key`` hashes the dataset, the transform, the augmentation and the copy index) and
    memory-mapped afterwards, as :func:`ml.data.open_data` does for the records themselves.
    """
    transform = spectrograms.transform
    copies = []
    for copy in range(augmentation.copies):
        described = {"augmentation": augmentation.to_dict(), "copy": copy}
        folder = Path(cache_dir) / _copy_key(
            transform.cache_key(spectrograms.dataset_hash), described
        )
        if not (folder / "info.json").is_file():
            write_cache(
                spectrograms.dataset,
                transform,
                folder,
                spectrograms.dataset_hash,
                perturb=augmentation.perturb(transform.channel, copy),
                info=described,
                jobs=jobs,
            )
        copies.append(np.load(folder / "spectrograms.npy", mmap_mode="r"))
    return tuple(copies)


def _copy_key(records_key: str, described: dict[str, object]) -> str:
    text = json.dumps({"records": records_key, **described}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _snr_pair(value: object) -> tuple[float, float]:
    low_limit, high_limit = SNR_RANGE_DB
    allowed = f"[low, high] in dB with {low_limit:g} <= low <= high <= {high_limit:g}"
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError("noise_snr_db", value, allowed) from None
    if not low_limit <= low <= high <= high_limit:
        raise ParameterError("noise_snr_db", [low, high], allowed)
    return low, high
