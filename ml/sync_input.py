"""Synchronous input: the angle spectrogram of one record's time-synchronous average.

A root crack on a pinion tooth is a short impulse at one angle, once per revolution. Averaged
over all whole revolutions of a record (the time-synchronous average, TSA, Lebold et al. [1]_),
what is not periodic in the shaft revolution falls by ``1 / sqrt(n_revs)``; removing the mesh
harmonics leaves the residual, where a local tooth fault stands out [1]_. A short-time spectrum
along the angle of that one revolution, taken circularly (the TSA is periodic), puts the
impulse in a broadband stripe at the cracked tooth's angle: the spectral axis on one side, angle
within the revolution on the other. Every record gives the same shape, whatever its speed and
length.

The spectral axis is orders (the default), frequency, or both stacked. The vibration a sensor
records is the mesh excitation, fixed in orders, through the structure's transfer path, fixed
in Hz (its resonances ring at the same frequencies whatever the speed [2]_); the crack's
impulse is broadband, so what it shows is mostly the transfer path: the resonances it rings.
On the order axis those move with the speed (a 4 kHz resonance is order 400 at 10 Hz and 133
at 30 Hz), so a model trained at some speeds meets the ringing in unseen bins at others. On
the frequency axis, order bins mapped to Hz with the record's mean shaft speed, they stay in
their bins while the frames stay locked to the angle.

References
----------
.. [1] M. Lebold, K. McClintic, R. Campbell, C. Byington, K. Maynard, "Review of vibration
   analysis methods for gearbox diagnostics and prognostics", Proc. 54th Meeting of the Society
   for Machinery Failure Prevention Technology (MFPT 54), Virginia Beach, 2000, 623-634.
.. [2] R. B. Randall, "Vibration-based Condition Monitoring", Wiley, 2011, sec. 2.2 and ch. 5
   (the response as forcing through the transfer path; separating the two).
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

__all__ = ["AXES", "PARTS", "SynchronousSpectrogramTransform", "mesh_residual"]

PARTS = ("tsa", "residual", "both")
"""Which signals of the revolution are transformed; ``both`` stacks TSA then residual bins."""
AXES = ("order", "frequency", "both")
"""The spectral axis: orders, Hz (order bins mapped with the record's mean shaft speed), or
both stacked (per part its order bins, then its frequency bins)."""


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
    ``k / frame_revs``, as ``log(max(amplitude, floor))`` with each frame scaled by
    ``2 / sum(window)``. With ``axis="order"`` the bins up to ``max_order`` are kept; with
    ``axis="frequency"`` every frame's log amplitudes are interpolated linearly from the
    frequencies ``k f / frame_revs`` (``f`` the record's mean shaft speed, from its angle
    source) onto ``frequency_bins`` points from 0 to ``max_frequency_hz``, and points above
    the grid's Nyquist order read the floor.

    Defaults (chosen on benchmark v1's iid validation): frames of 1/4 revolution (512 points,
    bins of 4 orders; 1/8 and 1/2 revolution read worse), a hop of 1/32 revolution (32 frames,
    0.6 teeth of 19), TSA and residual stacked (either alone reads far worse), the order axis
    to order 400 (101 bins: validation accuracy 0.785 and 0.799 at seeds 41 and 42, against
    0.70 to order 200 and 0.761 to order 700). The spectral axis is the frequency axis (to
    0.4 fs, the acquisition chain's passband, in 101 bins: 80 Hz at 20 kHz): it reads less
    in-domain than the order axis (0.69 against 0.785 at seed 41) but holds where the speed
    leaves the training range, where the order axis does not (``cross_speed`` 0.569 against
    0.309, release 1.3.0 of benchmark v1); the documentation's *Benchmarks* page
    (``docs/benchmarks.md``) gives the measurements.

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
        Highest order kept on the order axis, in [1 / frame_revs, samples_per_rev / 2].
    axis : str
        One of :data:`AXES`.
    max_frequency_hz : float, optional
        Top of the frequency axis, > 0 and at most half the records' sampling rate; default
        0.4 of it, the acquisition chain's passband.
    frequency_bins : int
        Points of the frequency axis (>= 2), ``max_frequency_hz / (frequency_bins - 1)`` apart.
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
    axis: str = "frequency"
    max_frequency_hz: float | None = None
    frequency_bins: int = 101
    noise_floor: bool = False
    floor: float = 1e-6

    def __post_init__(self) -> None:
        require_range("frame_revs", self.frame_revs, 0.0, 1.0, low_open=True)
        require_range("hop_revs", self.hop_revs, 0.0, self.frame_revs, low_open=True)
        self._check_grid("frame_revs", "hop_revs")
        frames = 1.0 / self.hop_revs
        if abs(frames - round(frames)) > 1e-9 or round(frames) < MIN_FRAMES:
            raise ParameterError(
                "hop_revs",
                self.hop_revs,
                f"1/n for a whole n >= {MIN_FRAMES} (frames per revolution)",
            )
        require_range("max_order", self.max_order, 1.0 / self.frame_revs, self.samples_per_rev / 2)
        require_int("mesh_order", self.mesh_order, 1)
        if not isinstance(self.noise_floor, bool):
            raise ParameterError("noise_floor", self.noise_floor, "True or False")
        if self.parts not in PARTS:
            raise ParameterError("parts", self.parts, f"one of {list(PARTS)}")
        if self.axis not in AXES:
            raise ParameterError("axis", self.axis, f"one of {list(AXES)}")
        if self.max_frequency_hz is not None:
            require_range("max_frequency_hz", self.max_frequency_hz, 0.0, low_open=True, unit="Hz")
        require_int("frequency_bins", self.frequency_bins, 2)
        require_range("floor", self.floor, 0.0, low_open=True)

    @property
    def frame_points(self) -> tuple[int, int]:
        """Frame length and hop in angle-grid points."""
        return (
            round(self.frame_revs * self.samples_per_rev),
            round(self.hop_revs * self.samples_per_rev),
        )

    @property
    def circular(self) -> bool:
        """The frames wrap around one revolution, so a circular shift of them is a record too
        (training may shift them, :class:`ml.train.Hyperparameters`)."""
        return True

    @property
    def fixed_in_hz(self) -> bool:
        """The spectral axis is Hz alone (``axis="frequency"``), where the structure's
        resonances keep their bins at every speed; orders move them."""
        return self.axis == "frequency"

    @property
    def bins_per_part(self) -> int:
        """Bins per transformed signal: the :attr:`order_bins`, the ``frequency_bins``, or
        both, by :attr:`axis`."""
        return {
            "order": self.order_bins,
            "frequency": self.frequency_bins,
            "both": self.order_bins + self.frequency_bins,
        }[self.axis]

    @property
    def order_bins(self) -> int:
        """Bins of the order axis: orders ``0, 1 / frame_revs, ... max_order``."""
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
        return self._on_angle_grid(x, self.angle(speed_hz, fs_hz), fs_hz)

    def _on_angle_grid(self, x: np.ndarray, angle: np.ndarray, fs_hz: float) -> np.ndarray:
        return angular_resample(
            np.asarray(x, dtype=np.float64), fs_hz, angle, samples_per_rev=self.samples_per_rev
        )[1]

    def signals(self, x: np.ndarray, speed_hz: np.ndarray, fs_hz: float) -> list[np.ndarray]:
        """The one-revolution signals transformed: TSA and/or residual, per :attr:`parts`."""
        return self._parts(synchronous_average(self.revolutions(x, speed_hz, fs_hz)))

    def _parts(self, tsa: np.ndarray) -> list[np.ndarray]:
        chosen = {"tsa": [tsa], "residual": [mesh_residual(tsa, self.mesh_order)]}
        chosen["both"] = chosen["tsa"] + chosen["residual"]
        return chosen[self.parts]

    def angle_spectrogram(self, revolution: np.ndarray) -> np.ndarray:
        """Log-amplitude circular spectrogram ``(order bins, n_frames)`` of one revolution, on
        the order axis (on the frequency axis every order bin, which :meth:`to_frequency` maps).

        Frame ``j`` covers grid points ``j * hop .. j * hop + length - 1`` modulo the revolution.
        """
        revolution = np.asarray(revolution, dtype=np.float64)
        if revolution.shape != (self.samples_per_rev,):
            raise ParameterError(
                "revolution",
                f"shape {revolution.shape}",
                f"({self.samples_per_rev},), one revolution",
            )
        return np.log(np.maximum(self._amplitude(revolution), self.floor))

    def _amplitude(self, revolutions: np.ndarray) -> np.ndarray:
        """Circular-frame amplitudes ``(..., order bins, n_frames)`` of ``(..., spr)``: the
        bins to ``max_order`` on the order axis, all of them on the frequency axis."""
        length, hop = self.frame_points
        wrapped = np.concatenate([revolutions, revolutions[..., :length]], axis=-1)
        frames = np.lib.stride_tricks.sliding_window_view(wrapped, length, axis=-1)[..., ::hop, :][
            ..., : self.n_frames, :
        ]
        window = np.hanning(length + 1)[:-1]  # periodic Hann
        bins = self.order_bins if self.axis == "order" else length // 2 + 1
        amplitude = np.abs(np.fft.rfft(frames * window, axis=-1)[..., :bins])
        return np.swapaxes(amplitude * (2.0 / window.sum()), -1, -2)

    def frequency_grid(self, fs_hz: float) -> np.ndarray:
        """The frequency axis in Hz for records sampled at ``fs_hz``."""
        top = 0.4 * fs_hz if self.max_frequency_hz is None else self.max_frequency_hz
        if top > fs_hz / 2:
            raise ParameterError(
                "max_frequency_hz", top, f"at most half the sampling rate, {fs_hz / 2:g} Hz"
            )
        return np.linspace(0.0, top, self.frequency_bins)

    def to_frequency(self, log_amplitude: np.ndarray, shaft_hz: float, fs_hz: float) -> np.ndarray:
        """Order-bin rows ``(order bins, n_frames)`` of a record turning at ``shaft_hz`` on
        the frequency axis ``(frequency_bins, n_frames)`` of :meth:`frequency_grid`, linear in
        the log amplitude; points above the last order bin's frequency read ``log(floor)``."""
        require_range("shaft_hz", shaft_hz, 0.0, low_open=True, unit="Hz")
        source_hz = shaft_hz * np.arange(log_amplitude.shape[0]) / self.frame_revs
        grid = self.frequency_grid(fs_hz)
        position = np.interp(grid, source_hz, np.arange(len(source_hz)), right=np.nan)
        inside = ~np.isnan(position)
        low = np.minimum(np.floor(position[inside]).astype(int), len(source_hz) - 2)
        weight = (position[inside] - low)[:, None]
        out = np.full((self.frequency_bins, log_amplitude.shape[1]), math.log(self.floor))
        out[inside] = (1.0 - weight) * log_amplitude[low] + weight * log_amplitude[low + 1]
        return out

    def record(self, x: np.ndarray, speed_hz: np.ndarray, fs_hz: float) -> np.ndarray:
        """Spectrogram ``(n_bins, n_frames)`` of one record, float32."""
        if self.axis != "order":
            self.frequency_grid(fs_hz)  # refuse a bad axis before the work
        angle = self.angle(speed_hz, fs_hz)
        revolutions = self._on_angle_grid(x, angle, fs_hz)
        tsa = synchronous_average(revolutions)
        parts = [np.log(np.maximum(self._amplitude(s), self.floor)) for s in self._parts(tsa)]
        if self.noise_floor:
            noise = self._amplitude(revolutions - tsa).mean(axis=(0, 2))
            noise = np.log(np.maximum(noise / math.sqrt(len(revolutions)), self.floor))
            parts = [part - noise[:, None] for part in parts]
        if self.axis != "order":
            shaft_hz = (angle[-1] - angle[0]) / (2 * math.pi) * fs_hz / (len(angle) - 1)
            on_hz = [self.to_frequency(part, shaft_hz, fs_hz) for part in parts]
            parts = (
                on_hz
                if self.axis == "frequency"
                else [
                    np.concatenate([part[: self.order_bins], hz]) for part, hz in zip(parts, on_hz)
                ]
            )
        return np.concatenate(parts, axis=0).astype(np.float32)

    def compute(self, signals: dict[str, np.ndarray], fs_hz: float) -> np.ndarray:
        """Spectrograms ``(rows, n_bins, n_frames)`` of a batch of records."""
        return np.stack(
            [
                self.record(x, speed, fs_hz)
                for x, speed in zip(signals[self.channel], signals[self.channels[1]])
            ]
        )
