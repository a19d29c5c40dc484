"""Synchronous input: the angle spectrogram of one record's time-synchronous average.

A root crack on a pinion tooth is a short impulse at one angle, once per revolution. Averaged
over all whole revolutions of a record (the time-synchronous average, TSA, Lebold et al. [1]_),
what is not periodic in the shaft revolution falls by ``1 / sqrt(n_revs)``; removing the mesh
harmonics leaves the residual, where a local tooth fault stands out [1]_. A short-time spectrum
along the angle of that one revolution, taken circularly (the TSA is periodic), puts the
impulse in a broadband stripe at the cracked tooth's angle: orders on one axis, angle within
the revolution on the other. Every record gives the same shape, whatever its speed and length.

References
----------
.. [1] M. Lebold, K. McClintic, R. Campbell, C. Byington, K. Maynard, "Review of vibration
   analysis methods for gearbox diagnostics and prognostics", Proc. 54th Meeting of the Society
   for Machinery Failure Prevention Technology (MFPT 54), Virginia Beach, 2000, 623-634.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from datagen.analysis.order_tracking import angular_resample, synchronous_average
from datagen.errors import ParameterError, require_int, require_range
from ml.model import MIN_FRAMES
from ml.order_input import AngleGridInput

__all__ = ["PARTS", "SynchronousSpectrogramTransform", "mesh_residual"]

PARTS = ("tsa", "residual", "both")
"""Which signals of the revolution are transformed; ``both`` stacks TSA then residual bins."""


def mesh_residual(tsa: np.ndarray, mesh_order: int) -> np.ndarray:
    """The TSA without its mean and mesh harmonics: orders ``0, m, 2m, ...`` zeroed in its FFT.

    Examples
    --------
    >>> angle = 2 * np.pi * np.arange(64) / 64
    >>> x = np.cos(4 * angle) + 0.5 * np.cos(3 * angle)
    >>> np.allclose(mesh_residual(x, 4), 0.5 * np.cos(3 * angle))
    True
    """
    spectrum = np.fft.rfft(np.asarray(tsa, dtype=np.float64))
    spectrum[::mesh_order] = 0.0
    return np.fft.irfft(spectrum, n=len(tsa))


@dataclass(frozen=True, kw_only=True)
class SynchronousSpectrogramTransform(AngleGridInput):
    """A vibration channel and its speed channel to the angle spectrogram of its TSA.

    The record is resampled to ``samples_per_rev`` points per pinion revolution (as
    :class:`ml.order_input.OrderSpectrogramTransform` does), averaged over all its whole
    revolutions (:func:`datagen.analysis.order_tracking.synchronous_average`) and, for the
    residual, stripped of the mesh harmonics (:func:`mesh_residual`). Frames of ``frame_revs``
    of a revolution with a periodic Hann window start every ``hop_revs``, wrapping around the
    end of the revolution, so there are ``1 / hop_revs`` frames; bin ``k`` is order
    ``k / frame_revs``, kept up to ``max_order`` as ``log(max(amplitude, floor))`` with each
    frame scaled by ``2 / sum(window)``.

    Defaults (chosen on benchmark v1 validation, iid split set): frames of 1/4 revolution (512
    points, bins of 4 orders; 1/8 and 1/2 revolution read worse), orders to 400 (101 bins:
    validation accuracy 0.785 and 0.799 at seeds 41 and 42 against 0.696 and 0.694 to order
    200, and 0.761 to order 700, seed 41). Order 400 is 4-8 kHz at the 10-18 Hz shafts of v1's
    slow regimes, so it holds the transfer path's 3-5 kHz resonance that the crack's impulse
    rings; order 200 held it only at the fast shafts. At the fastest shafts (about 33 Hz)
    orders above 0.4 fs / 33 Hz = 242 lie in the anti-aliasing filter's stopband or above the
    record's Nyquist, and read the floor. A hop of 1/32 revolution (32 frames, 0.6 teeth of 19),
    TSA and residual stacked (202 bins; either alone reads far worse).

    Parameters
    ----------
    channel : str
        Vibration column; the speed comes from ``speed_hz``.
    samples_per_rev : int
        Points per revolution of the angle grid (>= 8).
    frame_revs, hop_revs : float
        Frame length and advance as fractions of a revolution, ``0 < hop_revs <= frame_revs <=
        1``; both times ``samples_per_rev`` whole numbers, ``1 / hop_revs`` a whole number of at
        least :data:`ml.model.MIN_FRAMES`.
    max_order : float
        Highest order kept, in [1 / frame_revs, samples_per_rev / 2].
    mesh_order : int
        Teeth of the pinion: the residual drops orders ``0, mesh_order, 2 mesh_order, ...``.
    parts : str
        One of :data:`PARTS`.
    noise_floor : bool
        Divide every amplitude by the record's own noise left in the TSA, per order bin: the
        mean angle-spectrum amplitude of the revolutions minus their average, over
        ``sqrt(n_revs)`` (so the output is the log of a signal-to-noise ratio, whatever the
        record's noise level and length).
    floor : float
        Smallest amplitude before the logarithm (> 0).

    Examples
    --------
    >>> t = SynchronousSpectrogramTransform()
    >>> t.n_bins, t.n_frames
    (202, 32)
    """

    input: ClassVar[str] = "synchronous"
    channel: str = "accel_pinion_y"
    samples_per_rev: int = 2048
    angle_source: str = "speed"
    pulses_per_rev: int = 1
    frame_revs: float = 0.25
    hop_revs: float = 0.03125
    max_order: float = 400.0
    mesh_order: int = 19
    parts: str = "both"
    noise_floor: bool = False
    floor: float = 1e-6

    def __post_init__(self) -> None:
        require_range("frame_revs", self.frame_revs, 0.0, 1.0, low_open=True)
        require_range("hop_revs", self.hop_revs, 0.0, self.frame_revs, low_open=True)
        self._check_grid("frame_revs", "hop_revs")
        frames = 1.0 / self.hop_revs
        if abs(frames - round(frames)) > 1e-9 or round(frames) < MIN_FRAMES:
            raise ParameterError("hop_revs", self.hop_revs,
                                 f"1/n for a whole n >= {MIN_FRAMES} (frames per revolution)")
        require_range("max_order", self.max_order, 1.0 / self.frame_revs,
                      self.samples_per_rev / 2)
        require_int("mesh_order", self.mesh_order, 1)
        if not isinstance(self.noise_floor, bool):
            raise ParameterError("noise_floor", self.noise_floor, "True or False")
        if self.parts not in PARTS:
            raise ParameterError("parts", self.parts, f"one of {list(PARTS)}")
        require_range("floor", self.floor, 0.0, low_open=True)

    @property
    def frame_points(self) -> tuple[int, int]:
        """Frame length and hop in angle-grid points."""
        return (round(self.frame_revs * self.samples_per_rev),
                round(self.hop_revs * self.samples_per_rev))

    @property
    def bins_per_part(self) -> int:
        """Order bins per transformed signal: orders ``0, 1 / frame_revs, ... max_order``."""
        return math.floor(self.max_order * self.frame_revs + 1e-9) + 1

    @property
    def n_bins(self) -> int:
        """Rows of the output: :attr:`bins_per_part` per part (two for ``both``)."""
        return self.bins_per_part * (2 if self.parts == "both" else 1)

    @property
    def n_frames(self) -> int:
        """Frames along the revolution, ``1 / hop_revs``."""
        return round(1.0 / self.hop_revs)

    @property
    def input_frames(self) -> None:
        """Frames per model input: None, the whole (fixed-size) spectrogram."""
        return None

    def revolutions(self, x: np.ndarray, speed_hz: np.ndarray, fs_hz: float) -> np.ndarray:
        """The record on the angle grid, ``(n_revs, samples_per_rev)``, whole revolutions."""
        return angular_resample(np.asarray(x, dtype=np.float64), fs_hz,
                                self.angle(speed_hz, fs_hz),
                                samples_per_rev=self.samples_per_rev)[1]

    def signals(self, x: np.ndarray, speed_hz: np.ndarray, fs_hz: float) -> list[np.ndarray]:
        """The one-revolution signals transformed: TSA and/or residual, per :attr:`parts`."""
        return self._parts(synchronous_average(self.revolutions(x, speed_hz, fs_hz)))

    def _parts(self, tsa: np.ndarray) -> list[np.ndarray]:
        chosen = {"tsa": [tsa], "residual": [mesh_residual(tsa, self.mesh_order)]}
        chosen["both"] = chosen["tsa"] + chosen["residual"]
        return chosen[self.parts]

    def angle_spectrogram(self, revolution: np.ndarray) -> np.ndarray:
        """Log-amplitude circular spectrogram ``(bins_per_part, n_frames)`` of one revolution.

        Frame ``j`` covers grid points ``j * hop .. j * hop + length - 1`` modulo the revolution.
        """
        revolution = np.asarray(revolution, dtype=np.float64)
        if revolution.shape != (self.samples_per_rev,):
            raise ParameterError("revolution", f"shape {revolution.shape}",
                                 f"({self.samples_per_rev},), one revolution")
        return np.log(np.maximum(self._amplitude(revolution), self.floor))

    def _amplitude(self, revolutions: np.ndarray) -> np.ndarray:
        """Circular-frame amplitudes ``(..., bins_per_part, n_frames)`` of ``(..., spr)``."""
        length, hop = self.frame_points
        wrapped = np.concatenate([revolutions, revolutions[..., :length]], axis=-1)
        frames = np.lib.stride_tricks.sliding_window_view(wrapped, length, axis=-1)[
            ..., ::hop, :][..., :self.n_frames, :]
        window = np.hanning(length + 1)[:-1]  # periodic Hann
        amplitude = np.abs(np.fft.rfft(frames * window, axis=-1)[..., :self.bins_per_part])
        return np.swapaxes(amplitude * (2.0 / window.sum()), -1, -2)

    def record(self, x: np.ndarray, speed_hz: np.ndarray, fs_hz: float) -> np.ndarray:
        """Spectrogram ``(n_bins, n_frames)`` of one record, float32."""
        revolutions = self.revolutions(x, speed_hz, fs_hz)
        tsa = synchronous_average(revolutions)
        parts = [np.log(np.maximum(self._amplitude(s), self.floor)) for s in self._parts(tsa)]
        spec = np.concatenate(parts, axis=0)
        if self.noise_floor:
            noise = self._amplitude(revolutions - tsa).mean(axis=(0, 2))
            noise /= math.sqrt(len(revolutions))
            spec -= np.tile(np.log(np.maximum(noise, self.floor)), len(parts))[:, None]
        return spec.astype(np.float32)

    def compute(self, signals: dict[str, np.ndarray], fs_hz: float) -> np.ndarray:
        """Spectrograms ``(rows, n_bins, n_frames)`` of a batch of records."""
        return np.stack([self.record(x, speed, fs_hz)
                         for x, speed in zip(signals[self.channel], signals[self.channels[1]])])
