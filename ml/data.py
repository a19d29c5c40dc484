"""Spectrogram inputs for the severity classifier: splits, STFT transform, cache, normalisation.

A built dataset is read through :func:`datagen.dataset.reader.open_dataset`. One channel of every row
is turned into a log-amplitude short-time spectrum with :func:`torch.stft` (periodic Hann
window), or with :class:`ml.order_input.OrderSpectrogramTransform` into an order spectrogram
(rows of fewer revolutions padded with NaN frames), once, and cached under ``<cache_dir>/<key>/`` where ``key`` hashes the dataset's
content hash and the transform; later runs memory-map the cache. Rows are assigned to splits
by the ``split`` column or by a named split set, ``DATA/splits/<name>.json``, that lists
specimen ids per split. Each frequency bin is standardised with a mean and standard deviation
fitted on the training split only (:meth:`SpectrogramSet.fit_normalization`).

Within a split, rows are ordered by ``sample_id``, so nothing downstream depends on how the
dataset was sharded.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import ClassVar, Protocol

import numpy as np
import pandas as pd
import torch

from datagen.dataset.files import atomic_write_text
from datagen.dataset.hashing import content_hash
from datagen.dataset.reader import Dataset, open_dataset
from datagen.dataset.scenario import REFERENCE_SPLIT
from datagen.dataset.shards import read_shard
from datagen.dataset.splits import specimen_list_sha256
from datagen.errors import ParameterError, require_int, require_range
from ml.model import MIN_FRAMES
from ml.reference import matched_references, measured_speeds

__all__ = [
    "SPEED_CHANNEL",
    "SPLITS",
    "Normalization",
    "SpectrogramDataset",
    "SpectrogramSet",
    "SpectrogramTransform",
    "dataset_hash",
    "load_split_set",
    "open_data",
    "split_assignment",
    "split_rows",
    "write_cache",
]

SPLITS = ("train", "validation", "test")
"""The splits a split set defines; ``train`` fits, ``validation`` selects, ``test`` reports."""
SPEED_CHANNEL = "speed_hz"
"""Channel holding the exact pinion-shaft speed in Hz, sampled with the vibration."""
_NAME = re.compile(r"[A-Za-z0-9_]+")
_STD_FLOOR = 1e-6  # a bin that is constant over the training split is centred, not blown up
_BATCH_ROWS = 256


class Perturbation(Protocol):
    """Changes a batch of records (channel name to ``(rows, n)`` array) of the given sample ids."""

    def __call__(
        self, signals: dict[str, np.ndarray], sample_ids: np.ndarray
    ) -> dict[str, np.ndarray]: ...


@dataclass(frozen=True, kw_only=True)
class SpectrogramTransform:
    """One channel to a log-amplitude spectrogram of shape ``(n_freq_bins, n_frames)``.

    Frames of ``round(window_s * fs)`` samples, a periodic Hann window, a hop of
    ``round(hop_s * fs)`` samples and full frames only (``center=False``). Each frame is scaled
    by ``2 / sum(window)`` so that a sine of amplitude A on a bin (other than DC and Nyquist)
    reads A, as in :func:`datagen.analysis.spectra.spectrogram`; then ``log(max(amplitude, floor))``.

    The defaults suit the gearbox records (fs 20 kHz, 1 s, pinion 10-50 Hz, 19 teeth): a
    25.6 ms frame (512 samples at 20 kHz, 257 bins) has 39 Hz bins, so the mesh fundamental
    (190-950 Hz) lies at bin 5 or above, well clear of DC, and the 10 kHz range holds ten or
    more mesh harmonics. The 12.8 ms hop (half a frame) gives 77 frames per 1 s record, and
    one input is the whole record: 10-50 pinion revolutions, so every crack impact in it.

    Parameters
    ----------
    channel : str
        Signal column to transform.
    window_s : float
        Frame length in seconds (> 0).
    hop_s : float
        Frame advance in seconds, in (0, window_s].
    floor : float
        Smallest amplitude, in channel units, before the logarithm (> 0).

    Examples
    --------
    >>> transform = SpectrogramTransform()
    >>> transform.frame_samples(20_000.0)
    (512, 256)
    >>> x = torch.sin(2 * torch.pi * 1250.0 * torch.arange(20_000) / 20_000.0)[None]
    >>> spec = transform(x, 20_000.0)
    >>> tuple(spec.shape), round(float(spec[0, 32].exp().mean()), 4)
    ((1, 257, 77), 1.0)
    """

    input: ClassVar[str] = "time"
    channel: str = "accel_pinion_y"
    window_s: float = 0.0256
    hop_s: float = 0.0128
    floor: float = 1e-6

    def __post_init__(self) -> None:
        if not isinstance(self.channel, str) or not self.channel:
            raise ParameterError("channel", self.channel, "a channel name")
        require_range("window_s", self.window_s, 0.0, low_open=True, unit="s")
        require_range("hop_s", self.hop_s, 0.0, self.window_s, low_open=True, unit="s")
        require_range("floor", self.floor, 0.0, low_open=True)

    def frame_samples(self, fs_hz: float) -> tuple[int, int]:
        """Frame length and hop in samples at sampling rate ``fs_hz``."""
        n_fft = round(self.window_s * fs_hz)
        if n_fft < 2:
            raise ParameterError("window_s", self.window_s, f"at least 2 samples at {fs_hz:g} Hz")
        return n_fft, max(1, round(self.hop_s * fs_hz))

    def n_frames(self, n_samples: int, fs_hz: float) -> int:
        """Number of frames of a record of ``n_samples``; at least the model's minimum."""
        n_fft, hop = self.frame_samples(fs_hz)
        frames = 1 + (n_samples - n_fft) // hop if n_samples >= n_fft else 0
        if frames < MIN_FRAMES:
            raise ParameterError(
                "window_s/hop_s",
                f"{self.window_s:g} s/{self.hop_s:g} s",
                f"short enough for {MIN_FRAMES} frames in {n_samples / fs_hz:g} s records "
                f"(got {frames})",
            )
        return frames

    def __call__(self, signals: torch.Tensor, fs_hz: float) -> torch.Tensor:
        """Log-amplitude spectrograms ``(batch, n_fft // 2 + 1, n_frames)`` of ``(batch, n)``."""
        n_fft, hop = self.frame_samples(fs_hz)
        self.n_frames(signals.shape[-1], fs_hz)  # raises for records too short for the model
        window = torch.hann_window(n_fft, periodic=True, dtype=signals.dtype)
        frames = torch.stft(
            signals, n_fft, hop_length=hop, window=window, center=False, return_complex=True
        )
        amplitude = frames.abs() * (2.0 / window.sum())
        return amplitude.clamp_min(self.floor).log()

    @property
    def channels(self) -> tuple[str]:
        """Columns read per record."""
        return (self.channel,)

    @property
    def input_frames(self) -> None:
        """Frames per model input: None, the whole record."""
        return None

    @property
    def circular(self) -> bool:
        """The frames do not wrap around a revolution: they run along the record's time."""
        return False

    @property
    def fixed_in_hz(self) -> bool:
        """The spectral axis is in Hz, where the structure's resonances keep their bins at
        every speed (:mod:`ml.ensemble`)."""
        return True

    def compute(self, signals: dict[str, np.ndarray], fs_hz: float) -> np.ndarray:
        """Spectrograms ``(rows, n_freq_bins, n_frames)`` of a batch of records, as float32."""
        return self(_readonly_tensor(signals[self.channel]), fs_hz).numpy()

    def to_dict(self) -> dict[str, object]:
        """The fields as a JSON-ready dict (``SpectrogramTransform(**d)`` rebuilds it)."""
        return asdict(self)

    def cache_key(self, data_hash: str) -> str:
        """Cache folder name: 24 hex digits of SHA-256 over the dataset hash and the fields."""
        text = json.dumps({"dataset_hash": data_hash, "transform": self.to_dict()}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:24]


@dataclass(frozen=True, kw_only=True, eq=False)
class Normalization:
    """Per-frequency-bin standardisation ``(x - mean) / std`` of log spectrograms."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, log_spectrograms: np.ndarray) -> Normalization:
        """Fit on ``(n, n_freq_bins, n_frames)`` arrays: statistics over samples and frames."""
        values = np.asarray(log_spectrograms)
        if values.ndim != 3 or len(values) == 0:
            raise ParameterError(
                "log_spectrograms",
                f"shape {values.shape}",
                "a non-empty (n, n_freq_bins, n_frames) array",
            )
        # order spectrograms pad a row with NaN after its last frame
        mean_of, std_of = (np.nanmean, np.nanstd) if np.isnan(values).any() else (np.mean, np.std)
        mean = mean_of(values, axis=(0, 2), dtype=np.float64)
        std = np.maximum(std_of(values, axis=(0, 2), dtype=np.float64), _STD_FLOOR)
        return cls(mean=mean.astype(np.float32), std=std.astype(np.float32))

    def __call__(self, log_spectrograms: np.ndarray) -> np.ndarray:
        """Standardised float32 copy of ``(n, n_freq_bins, n_frames)`` log spectrograms."""
        return ((log_spectrograms - self.mean[:, None]) / self.std[:, None]).astype(np.float32)

    def to_dict(self) -> dict[str, list[float]]:
        """``mean`` and ``std`` as lists (float32 values survive a JSON round trip exactly)."""
        return {"mean": self.mean.tolist(), "std": self.std.tolist()}

    @classmethod
    def from_dict(cls, document: dict[str, list[float]]) -> Normalization:
        """Inverse of :meth:`to_dict`."""
        return cls(
            mean=np.asarray(document["mean"], dtype=np.float32),
            std=np.asarray(document["std"], dtype=np.float32),
        )


class SpectrogramDataset(torch.utils.data.Dataset):
    """Normalised spectrograms of one split as a torch ``Dataset`` of ``(input, label)`` pairs.

    Rows may end in NaN frames (order spectrograms of records with fewer revolutions);
    ``n_frames`` holds each row's number of valid frames and ``input_frames`` the frames of one
    model input (None: the whole record).

    Parameters
    ----------
    inputs : ndarray, shape (n, n_freq_bins, n_frames), float32
        Normalised spectrograms, shared (not copied) by the tensors.
    labels : ndarray, shape (n,)
        Class indices.
    metadata : DataFrame
        The scalar columns of the ``n`` rows, in the same order.
    input_frames : int, optional
        Frames per model input; None for the whole record.
    circular : bool
        The frames wrap around one revolution (a circular shift of a row is a row too).
    variants : sequence of ndarray, optional
        Other versions of the same rows, each shaped as ``inputs`` (noisy copies,
        :mod:`ml.augment`); ``versions`` then stacks ``inputs`` and them, ``(1 + len(variants),
        n, n_freq_bins, n_frames)``, and training draws one version per row and step.
    """

    def __init__(
        self,
        inputs: np.ndarray,
        labels: np.ndarray,
        metadata: pd.DataFrame,
        input_frames: int | None = None,
        circular: bool = False,
        variants: tuple[np.ndarray, ...] = (),
    ) -> None:
        self.inputs = torch.from_numpy(np.ascontiguousarray(inputs, dtype=np.float32))
        self.versions = (
            torch.from_numpy(np.stack([inputs, *variants]).astype(np.float32)) if variants else None
        )
        self.labels = torch.from_numpy(np.array(labels, dtype=np.int64))
        self.metadata = metadata.reset_index(drop=True)
        self.n_frames = torch.from_numpy((~np.isnan(inputs[:, 0, :])).sum(axis=1).astype(np.int64))
        self.input_frames = input_frames
        self.circular = circular

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor]:
        return self.inputs[index], self.labels[index]


@dataclass(frozen=True, kw_only=True, eq=False)
class SpectrogramSet:
    """The cached log spectrograms of a dataset's rows, with their split assignment.

    Build with :func:`open_data`. ``values`` holds one spectrogram per row in ``sample_id``
    order (a read-only memory map of the cache); ``cache_hit`` tells whether it was read from
    the cache rather than computed. With ``references`` (the metadata position of each row's
    reference record, :func:`ml.reference.matched_references`) every row reads as its
    spectrogram stacked on its change against its reference's, ``2 n_freq_bins`` bins.
    """

    dataset: Dataset
    dataset_hash: str
    transform: SpectrogramTransform  # or ml.order_input.OrderSpectrogramTransform
    assignment: np.ndarray
    values: np.ndarray
    cache_hit: bool
    references: np.ndarray | None = None

    @property
    def splits(self) -> tuple[str, ...]:
        """Names of the non-empty splits, sorted."""
        return tuple(sorted(set(self.assignment.tolist()) - {""}))

    @property
    def class_names(self) -> list[str]:
        """Class names by label, from the file metadata."""
        return list(self.dataset.file_metadata["class_names"])

    def metadata(self, split: str) -> pd.DataFrame:
        """Scalar columns of the rows of ``split``, ordered by ``sample_id``."""
        return self.dataset.metadata.iloc[self._rows(split)].reset_index(drop=True)

    def log_spectrograms(self, split: str, values: np.ndarray | None = None) -> np.ndarray:
        """Un-normalised log spectrograms ``(n, n_freq_bins, n_frames)`` of ``split`` (a copy);
        from ``values`` (one per row in ``sample_id`` order, as ``self.values``) when given.
        With ``references``, each stacked on its change against its reference's (from the
        same ``values``)."""
        ids = self.dataset.metadata["sample_id"].to_numpy()
        sorted_ids = np.sort(ids)
        source = self.values if values is None else values
        rows = self._rows(split)
        own = source[np.searchsorted(sorted_ids, ids[rows])]
        if self.references is None:
            return own
        reference = source[np.searchsorted(sorted_ids, ids[self.references[rows]])]
        return np.concatenate([own, own - reference], axis=1)

    def fit_normalization(self) -> Normalization:
        """Per-bin statistics of the ``train`` split, and of no other."""
        return Normalization.fit(self.log_spectrograms("train"))

    def torch_dataset(
        self,
        split: str,
        normalization: Normalization,
        variants: tuple[np.ndarray, ...] = (),
    ) -> SpectrogramDataset:
        """The rows of ``split`` normalised with ``normalization``, as a torch ``Dataset``;
        ``variants`` (arrays shaped as ``values``, such as :func:`ml.augment.noisy_copies`)
        become its other versions of each row."""
        metadata = self.metadata(split)
        return SpectrogramDataset(
            normalization(self.log_spectrograms(split)),
            metadata["label"].to_numpy(),
            metadata,
            input_frames=self.transform.input_frames,
            circular=self.transform.circular,
            variants=tuple(normalization(self.log_spectrograms(split, v)) for v in variants),
        )

    def _rows(self, split: str) -> np.ndarray:
        return split_rows(self.dataset.metadata, self.assignment, split)


def dataset_hash(root: str | os.PathLike) -> str:
    """The dataset's identity: :func:`datagen.dataset.hashing.content_hash` of its decoded content.

    Independent of the file format, the sharding and the library versions that wrote it; it
    costs one pass over the signals.
    """
    return content_hash(root)


def load_split_set(root: str | os.PathLike, name: str) -> dict[str, list[int]]:
    """Read ``root/splits/<name>.json``: specimen ids per split, for the splits in :data:`SPLITS`.

    The file is a JSON object with the keys ``train``, ``validation`` and ``test``, each a list
    of specimen ids; other keys are ignored, except ``sha256``, which when present must be
    :func:`datagen.dataset.splits.specimen_list_sha256` of the lists (release split files carry it).

    Raises
    ------
    ParameterError
        If there is no such split set (the message lists those there are), a split is
        missing or shares a specimen with another, or the lists do not match the ``sha256``.
    """
    folder = Path(root) / "splits"
    path = folder / f"{name}.json"
    if not isinstance(name, str) or not _NAME.fullmatch(name) or not path.is_file():
        available = sorted(p.stem for p in folder.glob("*.json"))
        raise ParameterError("split_set", name, f"one of {available} (files in {folder})")
    document = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(document, dict) or set(SPLITS) - set(document):
        raise ParameterError(f"split set {path}", sorted(document), f"keys {list(SPLITS)}")
    specimens = {split: [int(i) for i in document[split]] for split in SPLITS}
    if "sha256" in document and document["sha256"] != specimen_list_sha256(specimens):
        raise ParameterError(
            f"split set {path}",
            f"sha256 {document['sha256']}",
            f"the SHA-256 of its specimen lists, "
            f"{specimen_list_sha256(specimens)} (was the file edited?)",
        )
    listed = [i for ids in specimens.values() for i in ids]
    if len(set(listed)) != len(listed):
        shared = sorted({i for i in listed if listed.count(i) > 1})
        raise ParameterError(
            f"split set {path}", f"specimens {shared} in several splits", "disjoint splits"
        )
    return specimens


def split_assignment(dataset: Dataset, split_set: str | None = None) -> np.ndarray:
    """Split name of every row of ``dataset.metadata`` (``""`` where a split set omits it).

    Without ``split_set`` the ``split`` column decides; with one, the row's ``specimen_id``
    and the lists of :func:`load_split_set`. Reference records (``split`` ``reference``) are in
    no split (``""``) either way: they are read beside their specimen's records, never as rows.
    """
    is_reference = dataset.metadata["split"].to_numpy() == REFERENCE_SPLIT
    if split_set is None:
        return np.where(is_reference, "", dataset.metadata["split"].to_numpy(dtype=str))
    return np.where(is_reference, "", _split_set_assignment(dataset, split_set))


def _split_set_assignment(dataset: Dataset, split_set: str) -> np.ndarray:
    """Split name of every row by its ``specimen_id`` in split set ``split_set``."""
    specimens = load_split_set(dataset.root, split_set)
    present = set(dataset.metadata["specimen_id"].tolist())
    unknown = sorted({i for ids in specimens.values() for i in ids} - present)
    if unknown:
        raise ParameterError(
            f"split set {split_set!r}", f"specimens {unknown[:10]}", "specimen ids of this dataset"
        )
    split_of = {i: split for split, ids in specimens.items() for i in ids}
    return np.array([split_of.get(i, "") for i in dataset.metadata["specimen_id"]], dtype=str)


def split_rows(metadata: pd.DataFrame, assignment: np.ndarray, split: str) -> np.ndarray:
    """Positions in ``metadata`` of the rows assigned to ``split``, ordered by ``sample_id``.

    Raises
    ------
    ParameterError
        If no row is assigned to ``split`` (the reference records are in none); the message
        lists the splits there are.
    """
    rows = np.flatnonzero(assignment == split)
    if len(rows) == 0:
        raise ParameterError("split", split, f"one of {sorted(set(assignment.tolist()) - {''})}")
    return rows[np.argsort(metadata["sample_id"].to_numpy()[rows], kind="stable")]


def open_data(
    root: str | os.PathLike,
    *,
    transform: SpectrogramTransform,
    cache_dir: str | os.PathLike,
    split_set: str | None = None,
    expected_hash: str | None = None,
    jobs: int = 1,
    reference: bool = False,
) -> SpectrogramSet:
    """Open a built dataset as spectrograms, computing them once into ``cache_dir``.

    Parameters
    ----------
    root : path-like
        Dataset folder (with ``manifest.json``).
    transform : SpectrogramTransform or ml.order_input.OrderSpectrogramTransform
        The transform; its channels must be the dataset's.
    cache_dir : path-like
        Folder of cache entries, one ``<key>/`` per dataset hash and transform.
    split_set : str, optional
        Name of a split set in ``root/splits/``; the ``split`` column when None.
    expected_hash : str, optional
        The dataset hash a run was trained on; another dataset is refused before anything is
        written.
    jobs : int
        Worker processes that compute a missing cache entry (:func:`write_cache`).
    reference : bool
        Read every row against its specimen's reference record (a dataset built with
        ``dataset.reference_records``; :attr:`SpectrogramSet.references`), the one nearest in
        mean speed read off the transform's angle source (``speed`` for a time input).
    """
    root = Path(root)
    if not (root / "manifest.json").is_file():
        raise ParameterError("data", str(root), "a dataset folder holding manifest.json")
    dataset = open_dataset(root)
    for channel in transform.channels:
        if channel not in dataset.channels:
            raise ParameterError("channel", channel, f"one of {list(dataset.channels)}")
    assignment = split_assignment(dataset, split_set)
    data_hash = dataset_hash(root)
    if expected_hash is not None and data_hash != expected_hash:
        raise ParameterError(
            "data",
            f"{root} (dataset hash {data_hash[:16]}...)",
            f"the dataset the run was trained on (dataset hash {expected_hash[:16]}...)",
        )
    # paired by the speed read off the input's own angle source: a tacho-only dataset has no
    # speed channel
    angle_source = getattr(transform, "angle_source", "speed")
    references = (
        matched_references(dataset.metadata, measured_speeds(dataset, angle_source=angle_source))
        if reference
        else None
    )
    folder = Path(cache_dir) / transform.cache_key(data_hash)
    cache_hit = (folder / "info.json").is_file()
    if not cache_hit:
        write_cache(dataset, transform, folder, data_hash, jobs=jobs)
    return SpectrogramSet(
        dataset=dataset,
        dataset_hash=data_hash,
        transform=transform,
        assignment=assignment,
        cache_hit=cache_hit,
        values=np.load(folder / "spectrograms.npy", mmap_mode="r"),
        references=references,
    )


def write_cache(
    dataset: Dataset,
    transform,
    folder: Path,
    data_hash: str,
    *,
    perturb: Perturbation | None = None,
    info: dict[str, object] | None = None,
    jobs: int = 1,
) -> None:
    """Compute every row's spectrogram into ``folder/spectrograms.npy`` in ``sample_id`` order.

    ``perturb``, when given, changes each batch of records before the transform (it receives
    the batch's signals and ``sample_id`` values; :mod:`ml.augment` adds noise there), and
    ``info`` is added to the entry's ``info.json``. With ``jobs`` > 1 the shards are
    transformed in that many worker processes (joblib loky); every record's input is its own,
    so the array is the same for any ``jobs``. Rows with fewer frames than the longest are
    padded with NaN. The array goes to a temp file that is renamed into place; ``info.json``,
    written last, marks the entry complete.
    """
    require_int("jobs", jobs, 1)
    fs_hz = float(dataset.file_metadata["fs_hz"])
    ids = dataset.metadata["sample_id"].to_numpy()
    position = np.searchsorted(np.sort(ids), ids)
    tmp = folder / f".spectrograms.npy.{secrets.token_hex(4)}.tmp"
    paths = [dataset.root / entry.path for entry in dataset.manifest.shards]
    if jobs > 1:
        from joblib import Parallel, delayed, parallel_config

        with parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1):
            shards = Parallel()(delayed(_shard_inputs)(p, transform, fs_hz, perturb) for p in paths)
    else:
        shards = [_shard_inputs(path, transform, fs_hz, perturb) for path in paths]
    for path, (length, _) in zip(paths, shards):
        if length != shards[0][0]:
            raise ValueError(
                f"{path.relative_to(dataset.root)}: {transform.channels[0]} has {length} "
                f"samples per row, the first shard {shards[0][0]}"
            )
    parts = [part for _, shard_parts in shards for part in shard_parts]
    shape = (len(ids), parts[0].shape[1], max(part.shape[2] for part in parts))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        values = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32, shape=shape)
        start = 0
        for part in parts:
            rows = position[start : start + len(part)]
            values[rows] = np.nan
            values[rows, :, : part.shape[2]] = part
            start += len(part)
        values.flush()
        del values
        os.replace(tmp, folder / "spectrograms.npy")
    finally:
        tmp.unlink(missing_ok=True)
    info = {
        "dataset_hash": data_hash,
        "input": transform.input,
        "transform": transform.to_dict(),
        "fs_hz": fs_hz,
        **(info or {}),
    }
    atomic_write_text(folder / "info.json", json.dumps(info, indent=2, sort_keys=True) + "\n")


def _shard_inputs(
    path: Path, transform, fs_hz: float, perturb: Perturbation | None
) -> tuple[int, list[np.ndarray]]:
    """One shard's record length and the inputs of its rows, in batches of ``_BATCH_ROWS``."""
    shard = read_shard(path, channels=transform.channels)
    signals, sample_ids = shard.signals, shard.columns["sample_id"].to_numpy()
    parts = []
    for first in range(0, len(sample_ids), _BATCH_ROWS):
        batch = {name: values[first : first + _BATCH_ROWS] for name, values in signals.items()}
        if perturb is not None:
            batch = perturb(batch, sample_ids[first : first + _BATCH_ROWS])
        parts.append(transform.compute(batch, fs_hz))
    return signals[transform.channels[0]].shape[1], parts


def _readonly_tensor(array: np.ndarray) -> torch.Tensor:
    """A tensor sharing the memory of a read-only array (zero-copy Arrow views); never written."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The given NumPy array is not writable")
        return torch.from_numpy(array)
