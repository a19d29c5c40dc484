"""The plan of a build: which specimens go to which split, how many records each has, and the
shard list.

Each class's specimens are shuffled by the class's own generator and dealt to the splits in
proportion to ``splits`` (each split with a positive fraction gets at least one specimen of
every class), so splits are grouped by specimen and stratified by class. With ``[growth]`` the
lives form one group (:attr:`~datagen.dataset.config.Config.specimen_groups`), dealt alike.

A specimen has ``samples_per_specimen`` records; a life has as many as its monitoring schedule
gives (:mod:`datagen.dataset.life`), at most that. Record ``j`` of a specimen has ``sample_id =
specimen_id * samples_per_specimen + j``. A split's records, in ``sample_id`` order, are cut
into shards of ``output.shard_size`` rows (each life's records into shards of their own, so no
shard holds two lives); the shard list is train, then validation, then test. With
``dataset.reference_records``, the reference records of all specimens, in ``sample_id`` order,
follow in shards of the split ``reference``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from datagen.dataset.config import SPLITS, Config, config_hash
from datagen.dataset.scenario import (
    REFERENCE_SPLIT,
    SPLIT_STREAM,
    draw_specimen,
    first_reference_id,
    locate_sample,
    seed_sequence,
    specimen_id,
)
from datagen.dataset.shards import shard_name
from datagen.errors import ParameterError


@dataclass(frozen=True, kw_only=True)
class ShardTask:
    """One planned shard: rows ``start:stop`` of its split's sample sequence."""

    split: str
    index: int
    count: int
    path: str
    start: int
    stop: int

    @property
    def rows(self) -> int:
        """Number of samples in the shard."""
        return self.stop - self.start


@dataclass(frozen=True, kw_only=True, eq=False)
class Plan:
    """Specimens per split and the shard list of a config."""

    config: Config
    config_hash: str
    specimens: dict[str, np.ndarray]
    tasks: tuple[ShardTask, ...]
    records: dict[str, np.ndarray]  # records of each specimen, aligned with ``specimens``

    def sample_ids(self, task: ShardTask) -> np.ndarray:
        """The ``sample_id`` values of ``task``'s rows, increasing."""
        if task.split == REFERENCE_SPLIT:
            first = first_reference_id(self.config)
            return first + np.arange(task.start, task.stop, dtype=np.int64)
        per = self.config.dataset.samples_per_specimen
        ends = np.cumsum(self.records[task.split])
        positions = np.arange(task.start, task.stop)
        owner = np.searchsorted(ends, positions, side="right")
        first = ends[owner] - self.records[task.split][owner]
        return self.specimens[task.split][owner] * per + positions - first

    def records_of(self) -> dict[int, int]:
        """``{specimen_id: record count}`` of every specimen."""
        return {
            int(i): int(n)
            for split in SPLITS
            for i, n in zip(self.specimens[split], self.records[split])
        }

    @property
    def n_samples(self) -> int:
        """Records in all splits (reference records not counted)."""
        return int(sum(n.sum() for n in self.records.values()))

    def split_of_sample(self, sample_id: int) -> str:
        """The split holding record ``sample_id``: its specimen's, or ``reference``."""
        specimen, _, is_reference = locate_sample(self.config, sample_id)
        return REFERENCE_SPLIT if is_reference else self.split_of(specimen)

    def split_of(self, specimen: int) -> str:
        """The split holding specimen id ``specimen``."""
        for split, ids in self.specimens.items():
            if np.any(ids == specimen):
                return split
        raise ParameterError("specimen_id", specimen, f"an id below {self.n_specimens}")

    @property
    def n_specimens(self) -> int:
        """Specimens in all splits."""
        return sum(len(ids) for ids in self.specimens.values())

    def select(self, shards: tuple[int, int] | None) -> tuple[ShardTask, ...]:
        """The tasks ``shards = (A, B)`` of the shard list (all if None)."""
        if shards is None:
            return self.tasks
        start, stop = shards
        if not 0 <= start < stop <= len(self.tasks):
            raise ParameterError(
                "shards", f"{start}:{stop}", f"a range A:B with 0 <= A < B <= {len(self.tasks)}"
            )
        return self.tasks[start:stop]


def split_counts(fractions: dict[str, float], n: int) -> dict[str, int]:
    """Deal ``n`` specimens to splits by ``fractions``: one to each positive split, then greedily.

    Each further specimen goes to the split furthest below its quota ``fraction * n``
    (ties to the earlier split).

    Examples
    --------
    >>> split_counts({"train": 0.6, "validation": 0.2, "test": 0.2}, 3)
    {'train': 1, 'validation': 1, 'test': 1}
    >>> split_counts({"train": 0.6, "validation": 0.2, "test": 0.2}, 10)
    {'train': 6, 'validation': 2, 'test': 2}
    """
    counts = {split: int(fraction > 0) for split, fraction in fractions.items()}
    order = list(fractions)
    for _ in range(n - sum(counts.values())):
        best = max(order, key=lambda s: (fractions[s] * n - counts[s], -order.index(s)))
        counts[best] += 1
    return counts


def make_plan(config: Config) -> Plan:
    """The :class:`Plan` of ``config``."""
    dataset = config.dataset
    counts = split_counts(config.splits.fractions(), dataset.specimens_per_class)
    members: dict[str, list[int]] = {split: [] for split in SPLITS}
    for label in range(config.specimen_groups):
        rng = np.random.default_rng(seed_sequence(config, SPLIT_STREAM, label))
        order = rng.permutation(dataset.specimens_per_class)
        start = 0
        for split in SPLITS:
            chosen = order[start : start + counts[split]]
            members[split] += [specimen_id(config, label=label, index=int(k)) for k in chosen]
            start += counts[split]
    specimens = {split: np.array(sorted(ids), dtype=np.int64) for split, ids in members.items()}
    records = {split: record_counts(config, ids) for split, ids in specimens.items()}
    tasks = []
    size, fmt = config.output.shard_size, config.output.format
    for split in SPLITS:
        bounds = _shard_bounds(records[split], size, per_life=config.growth.enabled)
        count = len(bounds)
        tasks += [
            ShardTask(
                split=split,
                index=i,
                count=count,
                path=shard_name(split, i, count, fmt),
                start=start,
                stop=stop,
            )
            for i, (start, stop) in enumerate(bounds)
        ]
    tasks += _reference_tasks(config, sum(len(ids) for ids in specimens.values()))
    return Plan(
        config=config,
        config_hash=config_hash(config),
        specimens=specimens,
        tasks=tuple(tasks),
        records=records,
    )


def _reference_tasks(config: Config, n_specimens: int) -> list[ShardTask]:
    """The shards of the ``reference`` split: every specimen's reference records, in
    ``sample_id`` (so specimen) order, ``output.shard_size`` rows each."""
    total = n_specimens * config.dataset.reference_records
    bounds = _shard_bounds(np.array([total]), config.output.shard_size, per_life=False)
    return [
        ShardTask(
            split=REFERENCE_SPLIT,
            index=i,
            count=len(bounds),
            path=shard_name(REFERENCE_SPLIT, i, len(bounds), config.output.format),
            start=start,
            stop=stop,
        )
        for i, (start, stop) in enumerate(bounds if total else [])
    ]


def record_counts(config: Config, specimen_ids: np.ndarray) -> np.ndarray:
    """Records of each specimen: ``samples_per_specimen``, or a life's scheduled records."""
    if not config.growth.enabled:
        return np.full(len(specimen_ids), config.dataset.samples_per_specimen, dtype=np.int64)
    return np.array(
        [len(draw_specimen(config, specimen_id=int(i)).life.records) for i in specimen_ids],
        dtype=np.int64,
    )


def _shard_bounds(records: np.ndarray, size: int, *, per_life: bool) -> list[tuple[int, int]]:
    """``(start, stop)`` positions of each shard of a split whose specimens have ``records``.

    Examples
    --------
    >>> _shard_bounds(np.array([3, 3]), 4, per_life=False)
    [(0, 4), (4, 6)]
    >>> _shard_bounds(np.array([3, 5]), 4, per_life=True)
    [(0, 3), (3, 7), (7, 8)]
    """
    total = int(records.sum())
    if not per_life:
        return [(start, min(start + size, total)) for start in range(0, total, size)]
    bounds, start = [], 0
    for n in (int(n) for n in records):
        bounds += [(start + k, start + min(k + size, n)) for k in range(0, n, size)]
        start += n
    return bounds
