"""``datagen verify --regenerate``: simulate stored samples again and compare them with the
stored rows, as identical, within a stated tolerance, or differing."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from datagen.dataset.build import SampleRenderer, load_plan
from datagen.dataset.guarantee import SCALAR_RTOL, SIMULATED_COLUMNS, SIMULATED_RTOL, TOLERANCE_ULPS
from datagen.dataset.reader import SHARD_COLUMN, open_dataset
from datagen.dataset.shards import Shard, read_shard
from datagen.errors import ParameterError

__all__ = ["RegenerateReport", "regenerate"]


@dataclass(frozen=True, kw_only=True)
class RegenerateReport:
    """Outcome of :func:`regenerate`: the sample ids simulated again, those identical to the
    stored row, those within :data:`TOLERANCE_ULPS`, and those that differ beyond it."""

    checked: tuple[int, ...]
    mismatched: tuple[int, ...]
    within_tolerance: tuple[int, ...] = ()
    largest_ulps: float = 0.0  # largest signal difference, in float32 ULPs of the record's peak
    stored_version: str | None = None  # generator version the dataset was written by

    @property
    def identical(self) -> tuple[int, ...]:
        """Samples whose row and signals are bit for bit the stored ones."""
        other = set(self.mismatched) | set(self.within_tolerance)
        return tuple(s for s in self.checked if s not in other)

    @property
    def passed(self) -> bool:
        return not self.mismatched


def regenerate(root: str | os.PathLike, *, count: int, seed: int = 0) -> RegenerateReport:
    """Simulate ``count`` stored samples again and compare them with the stored rows.

    The samples are ``numpy.random.default_rng(seed).choice`` of the rows (without
    replacement). Each is identical (scalars equal, NaN matching NaN, signals bit for bit),
    within tolerance (:data:`TOLERANCE_ULPS`) or differs. The report carries the version that
    wrote the dataset so that a caller can say so when it differs from the running one.
    """
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ParameterError("count", count, "a positive integer")
    root = Path(root)
    plan = load_plan(root)
    dataset = open_dataset(root)
    rows = len(dataset.metadata)
    picks = np.sort(np.random.default_rng(seed).choice(rows, size=min(count, rows), replace=False))
    chosen = dataset.metadata.iloc[picks]
    renderer = SampleRenderer(plan.config)
    checked, mismatched, close, largest = [], [], [], 0.0
    for path, group in chosen.groupby(SHARD_COLUMN, sort=True):
        shard = read_shard(root / path)
        position = {int(sid): i for i, sid in enumerate(shard.columns["sample_id"])}
        for sample_id in (int(s) for s in group["sample_id"]):
            row, signals = renderer.render(sample_id, plan.split_of_sample(sample_id))
            checked.append(sample_id)
            verdict, ulps = _compare_row(shard, position[sample_id], row, signals)
            largest = max(largest, ulps) if verdict != "differ" else largest
            if verdict == "differ":
                mismatched.append(sample_id)
            elif verdict == "close":
                close.append(sample_id)
    stored = dataset.manifest.extra.get("generator_version")
    return RegenerateReport(
        checked=tuple(sorted(checked)),
        mismatched=tuple(sorted(mismatched)),
        within_tolerance=tuple(sorted(close)),
        largest_ulps=largest,
        stored_version=None if stored is None else str(stored),
    )


def _compare_row(
    shard: Shard, i: int, row: dict, signals: dict[str, np.ndarray]
) -> tuple[str, float]:
    """("same" | "close" | "differ", largest signal difference in float32 ULPs of the peak)."""
    if list(shard.columns) != list(row) or list(shard.signals) != list(signals):
        return "differ", math.inf
    verdict = "same"
    for name, value in row.items():
        stored = shard.columns[name].iloc[i]
        same_nan = isinstance(value, float) and math.isnan(value) and math.isnan(stored)
        if same_nan or stored == value:
            continue
        if isinstance(value, float) and math.isclose(
            float(stored),
            float(value),
            rel_tol=(SIMULATED_RTOL if name in SIMULATED_COLUMNS else SCALAR_RTOL),
        ):
            verdict = "close"
            continue
        return "differ", math.inf
    largest = 0.0
    for name, values in signals.items():
        stored = shard.signals[name][i]
        if np.array_equal(stored, values):
            continue
        if stored.shape != values.shape:
            return "differ", math.inf
        peak = np.spacing(np.float32(np.max(np.abs(stored.astype(float)))))
        ulps = float(np.max(np.abs(stored.astype(float) - values.astype(float))) / float(peak))
        largest = max(largest, ulps)
        if not ulps <= TOLERANCE_ULPS:
            return "differ", ulps
        verdict = "close"
    return verdict, largest
