"""What a dataset folder holds, example signals per class, and the crack histories of some
lives of a run-to-failure dataset (``datagen inspect``).

Reads the folder through :func:`datagen.dataset.reader.open_dataset` (scalar columns only);
the plot reads one row per class from its shard. (Named ``inspection``, not ``inspect``: a
module ``inspect.py`` in this folder would shadow the standard library's whenever the folder is
on ``sys.path``, as when a script in it is run directly.)
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from datagen.analysis.spectra import spectrogram
from datagen.dataset.config import load_config
from datagen.dataset.reader import SHARD_COLUMN, Dataset, open_dataset
from datagen.dataset.scenario import REFERENCE_SPLIT, draw_specimen
from datagen.dataset.shards import read_shard
from datagen.errors import ParameterError


def summary(root: str | os.PathLike) -> str:
    """Counts per split and class, specimens, duration, size on disk and config hash."""
    dataset = open_dataset(root)
    meta, info = dataset.metadata, dataset.file_metadata
    manifest = dataset.manifest
    classes = list(info["class_names"])
    seconds = len(meta) * info["duration_s"]
    units = info["units"]
    formats = "/".join(sorted({Path(entry.path).suffix[1:] for entry in manifest.shards}))
    size = sum(entry.bytes for entry in manifest.shards)
    lines = [
        f"dataset      {Path(root)}",
        f"config hash  {info['config_hash']}",
        f"generator    datagen {info['generator_version']}",
        f"samples      {len(meta)} from {meta['specimen_id'].nunique()} specimens; "
        f"{info['duration_s']:g} s at {info['fs_hz']:g} Hz each, {_duration(seconds)} in all",
        "channels     " + ", ".join(f"{name} ({units[name]})" for name in dataset.channels),
        f"on disk      {len(manifest.shards)} {formats} shards, {_size(size)}",
        *_lives_line(meta),
        *_reference_line(meta),
        "",
        _table(meta, classes),
    ]
    return "\n".join(lines) + "\n"


def _lives_line(meta: pd.DataFrame) -> list[str]:
    if "failure_cycle" not in meta:
        return []
    lives = meta.groupby("specimen_id").first()
    modes = ", ".join(f"{n} by {mode}" for mode, n in lives["failure_mode"].value_counts().items())
    return [
        f"lives        {len(lives)} run to failure ({modes}); failure at "
        f"{lives['failure_cycle'].min():.3g}-{lives['failure_cycle'].max():.3g} cycles"
    ]


def _reference_line(meta: pd.DataFrame) -> list[str]:
    references = meta[meta["split"] == REFERENCE_SPLIT]
    if references.empty:
        return []
    return [
        f"references   {len(references)} of {references['specimen_id'].nunique()} specimens "
        "(split reference, label -1: each specimen's gear pair before the fault)"
    ]


def _table(meta: pd.DataFrame, classes: list[str]) -> str:
    """Samples per split and class, with totals and specimen counts (the reference records,
    which have no class, are :func:`_reference_line`'s)."""
    meta = meta[meta["split"] != REFERENCE_SPLIT]
    counts = pd.crosstab(
        meta["split"], pd.Categorical(meta["label_name"], categories=classes), dropna=False
    )
    order = [s for s in ("train", "validation", "test") if s in counts.index]
    counts = counts.reindex(order)
    counts["samples"] = counts.sum(axis=1)
    counts["specimens"] = meta.groupby("split")["specimen_id"].nunique().reindex(order)
    counts.loc["all"] = [
        *counts[classes].sum(),
        counts["samples"].sum(),
        meta["specimen_id"].nunique(),
    ]
    counts.columns.name = None
    return counts.rename_axis("split").reset_index().to_string(index=False)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:g} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.2f} h"


def _size(n_bytes: int) -> str:
    units = ("B", "KiB", "MiB", "GiB", "TiB")
    value, power = float(n_bytes), 0
    while value >= 1024 and power < len(units) - 1:
        value, power = value / 1024, power + 1
    return f"{n_bytes} B" if power == 0 else f"{value:.1f} {units[power]}"


def plot(root: str | os.PathLike, out: str | os.PathLike) -> Path:
    """Draw, per class, the signal and spectrogram of its lowest ``sample_id`` into ``out``.

    The channel is the first acceleration channel (the first channel if there is none).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dataset = open_dataset(root)
    classes = list(dataset.file_metadata["class_names"])
    channel = next((c for c in dataset.channels if c.startswith("accel_")), dataset.channels[0])
    fs = float(dataset.file_metadata["fs_hz"])
    unit = dataset.file_metadata["units"][channel]
    fig, axes = plt.subplots(
        len(classes), 2, figsize=(11, 2.4 * len(classes)), squeeze=False, constrained_layout=True
    )
    for label, name in enumerate(classes):
        row = _first_row(dataset, label)
        left, right = axes[label]
        if row is None:
            left.set_title(f"{name}: no samples")
            continue
        x = _signal(dataset, row, channel)
        t = np.arange(x.size) / fs
        left.plot(t, x, lw=0.5)
        left.set_title(
            f"{name} (sample {row['sample_id']}, q/q_max {row['crack_ratio']:.2f}, "
            f"{row['profile']} {row['mean_speed_hz']:.1f} Hz, SNR "
            f"{row['snr_db']:.0f} dB)",
            fontsize=8,
        )
        left.set_ylabel(f"{channel} ({unit})", fontsize=8)
        window = min(0.05, x.size / fs / 4)
        times, freqs, magnitude = spectrogram(x, fs, window_s=window, hop_s=window / 4)
        right.pcolormesh(
            times, freqs, 20 * np.log10(magnitude + 1e-12 * magnitude.max()), shading="auto"
        )
        right.set_ylabel("frequency (Hz)", fontsize=8)
    axes[-1][0].set_xlabel("time (s)")
    axes[-1][1].set_xlabel("time (s)")
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def plot_lives(root: str | os.PathLike, out: str | os.PathLike, *, count: int = 6) -> Path:
    """Draw crack depth against cycles for the first ``count`` lives of a ``[growth]`` dataset.

    The curve is the life as the config grows it again; the dots are the stored records'
    ``crack_ratio`` at their ``cycle``, so a wrong record shows off the curve.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dataset = open_dataset(root)
    config = load_config(Path(root) / "config.toml")
    if not config.growth.enabled:
        raise ParameterError(
            "--lives", str(root), "a run-to-failure dataset (its config.toml enables [growth])"
        )
    meta = dataset.metadata
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    for specimen_id in sorted(meta["specimen_id"].unique())[:count]:
        specimen = draw_specimen(config, specimen_id=int(specimen_id))
        life = specimen.life.life
        cycles = np.linspace(0.0, life.failure_cycle, 400)
        q_max = specimen.crack.depth_m / specimen.crack_ratio
        (line,) = ax.plot(
            cycles,
            life.depth_m(cycles) / q_max,
            lw=1,
            label=f"specimen {specimen_id} ({life.failure_mode})",
        )
        rows = meta[meta["specimen_id"] == specimen_id]
        ax.plot(rows["cycle"], rows["crack_ratio"], "o", ms=3, color=line.get_color())
    ax.set_xlabel("pinion revolutions (load cycles of the cracked tooth)")
    ax.set_ylabel("crack depth q / q_max")
    ax.set_title(
        "crack growth along the first lives (lines: the life; dots: the records)", fontsize=9
    )
    ax.legend(fontsize=7)
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def _first_row(dataset: Dataset, label: int) -> pd.Series | None:
    rows = dataset.metadata[dataset.metadata["label"] == label]
    return None if rows.empty else rows.sort_values("sample_id").iloc[0]


def _signal(dataset: Dataset, row: pd.Series, channel: str) -> np.ndarray:
    shard = read_shard(dataset.root / row[SHARD_COLUMN], channels=(channel,))
    position = int(np.flatnonzero(shard.columns["sample_id"].to_numpy() == row["sample_id"])[0])
    return np.asarray(shard.signals[channel][position], dtype=float)
