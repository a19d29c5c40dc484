"""Build a dataset folder: plan the shards, run them in parallel, resume, write manifest and card.

Plan: :mod:`datagen.dataset.plan` deals specimens to splits and cuts the shard list.

Run. One task builds one shard: it simulates the shard's samples, writes the shard itself
(:func:`datagen.dataset.shards.write_shard`: temp file, fsync, rename) and returns a small
:class:`ShardRecord`; nothing else crosses process boundaries. Tasks run through joblib, on
loky processes (BLAS, OpenMP and numba pinned to one thread each) or on a dask cluster.

Resume. A shard already on disk is kept when it was written with the same config hash and
generator version, holds exactly its planned ``sample_id`` values and (if a manifest exists)
matches the manifest's checksum; every other planned shard is (re)built. A folder holding a
different config is refused unless ``overwrite``. Once every shard exists, ``manifest.json``
and the ``README.md`` dataset card are written from the shard records.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import time
import zipfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed, parallel_config
from threadpoolctl import threadpool_limits

import datagen
from datagen.dataset.bearing_info import bearing_metadata
from datagen.dataset.card import write_dataset_card
from datagen.dataset.config import (
    SPLITS,
    Config,
    ConfigError,
    differing_keys,
    load_config,
    to_toml,
)
from datagen.dataset.fault_rows import fault_columns, fault_row
from datagen.dataset.files import atomic_write_text
from datagen.dataset.life import GROWTH_COLUMNS
from datagen.dataset.manifest import MANIFEST_NAME, ManifestEntry, read_manifest, write_manifest
from datagen.dataset.plan import Plan, ShardTask, make_plan
from datagen.dataset.scenario import (
    CHANNEL_UNITS,
    REFERENCE_LABEL,
    REFERENCE_SPLIT,
    acquisition_chain,
    draw_reference,
    draw_sample,
    draw_specimen,
    fault_free,
    locate_sample,
    physics_scenario,
    record,
    sample_grid,
    sample_label,
    simulated_channels,
)
from datagen.dataset.shards import ShardInfo, read_shard, write_shard
from datagen.errors import ParameterError
from datagen.physics.simulation import simulate

CONFIG_NAME = "config.toml"
BACKENDS = ("loky", "dask")
COLUMNS = {
    "sample_id": np.int64,
    "specimen_id": np.int64,
    "split": str,
    "label": np.int64,
    "label_name": str,
    "crack_depth_m": np.float64,
    "crack_ratio": np.float64,
    "crack_angle_rad": np.float64,
    "accuracy_grade": np.int64,
    "profile": str,
    "mean_speed_hz": np.float64,
    "fluctuation": np.float64,
    "load_nm": np.float64,
    "snr_db": np.float64,
    "noise_color_alpha": np.float64,
    "min_mesh_force_n": np.float64,
    "contact_loss": np.int64,
    "seed": np.int64,
}
"""Scalar columns of every row and their dtypes, in file order."""
REGIME_COLUMN = "regime"
"""Column of the regime name, after ``snr_db``; only in datasets whose config has regimes."""
GROWTH_DTYPES = {
    "cycle": np.float64,
    "life_fraction": np.float64,
    "rul_cycles": np.float64,
    "failure_cycle": np.float64,
    "failure_mode": str,
    "hours": np.float64,
}
"""Columns of the life (:data:`datagen.dataset.life.GROWTH_COLUMNS`), after ``crack_angle_rad``;
only in datasets whose config has ``[growth]``."""


def columns_of(config: Config) -> dict[str, type]:
    """The scalar columns of ``config``'s rows: :data:`COLUMNS`, with ``regime`` if it has any,
    the life columns with ``[growth]`` and the fault columns with fault classes."""
    items = list(COLUMNS.items())
    faults = list(fault_columns(config).items())
    if faults:
        at = list(COLUMNS).index("label_name") + 1
        items = items[:at] + faults + items[at:]
    if config.regimes:
        at = list(COLUMNS).index("snr_db") + 1
        items = items[:at] + [(REGIME_COLUMN, str)] + items[at:]
    if config.growth.enabled:
        at = [name for name, _ in items].index("crack_angle_rad") + 1
        items = items[:at] + [(name, GROWTH_DTYPES[name]) for name in GROWTH_COLUMNS] + items[at:]
    return dict(items)


_THREAD_ENV = {
    name: "1"
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
}


# --- one shard -----------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class ShardRecord:
    """What a task sends back: the written shard and where its time went (seconds)."""

    path: str
    split: str
    rows: int
    bytes: int
    sha256: str
    simulate_s: float
    noise_s: float
    write_s: float
    task_s: float
    peak_rss_mb: float

    def entry(self) -> ManifestEntry:
        """The manifest entry of the written shard."""
        return ManifestEntry(
            path=self.path, split=self.split, rows=self.rows, bytes=self.bytes, sha256=self.sha256
        )


@dataclass(frozen=True, kw_only=True, eq=False)
class ShardJob:
    """Everything a worker needs to build one shard."""

    config: Config
    config_hash: str
    task: ShardTask
    sample_ids: np.ndarray
    root: str


class SampleRenderer:
    """Turns sample ids into rows and signals, reusing each specimen's mesh table.

    Samples of one specimen should come together: only the last specimen's table is kept (a
    record of a life, with its own depth, builds its own).
    ``simulate_s`` and ``noise_s`` accumulate the time spent in the physics (tables included)
    and in the sensor.
    """

    def __init__(self, config: Config) -> None:
        self.config = config
        self.grid = sample_grid(config)
        self._end_s = float(self.grid.times()[-1])  # a bearing defect's pulses run to here
        self._columns = list(columns_of(config))
        self._fault_sizes = list(fault_columns(config))[2:]
        self.simulate_s = 0.0
        self.noise_s = 0.0
        self._specimen = None
        self._key = None
        self._table = None

    def render(self, sample_id: int, split: str) -> tuple[dict, dict[str, np.ndarray]]:
        """The scalar row (a dict of :func:`columns_of`) and the float32 channels of one sample."""
        specimen_id_, index, is_reference = locate_sample(self.config, int(sample_id))
        start = time.perf_counter()
        key = (specimen_id_, is_reference)
        if self._specimen is None or self._key != key:
            drawn = draw_specimen(self.config, specimen_id=specimen_id_)
            self._specimen = fault_free(drawn) if is_reference else drawn
            self._key = key
            self._table = None if self._specimen.life else self._specimen.mesh_table()
        specimen = self._specimen
        draw = draw_reference if is_reference else draw_sample
        sample = draw(self.config, specimen, index=index)
        table = self._table or specimen.mesh_table(sample.crack)
        response = simulate(
            physics_scenario(specimen, sample, table, self._end_s),
            self.grid,
            outputs=simulated_channels(self.config),
            acquisition=acquisition_chain(self.config),
            max_step_s=self.config.signal.max_step_s,
            min_steps_per_sample=self.config.signal.min_steps_per_sample,
        )
        middle = time.perf_counter()
        signals = record(self.config, specimen, sample, response)
        self.simulate_s += middle - start
        self.noise_s += time.perf_counter() - middle
        label = REFERENCE_LABEL if is_reference else sample_label(self.config, specimen, sample)
        crack = sample.crack or specimen.crack
        forces = [response.min_mesh_force_n, response.min_pair_force_n]
        row = {
            "sample_id": sample.sample_id,
            "specimen_id": specimen.specimen_id,
            "split": split,
            "label": label,
            "label_name": REFERENCE_SPLIT if is_reference else self.config.classes[label].name,
            "crack_depth_m": 0.0 if crack is None else crack.depth_m,
            "crack_ratio": 0.0 if crack is None else crack.ratio(specimen.pair.pinion),
            "crack_angle_rad": specimen.crack_angle_rad,
            "accuracy_grade": specimen.accuracy_grade,
            "profile": sample.profile_kind,
            "mean_speed_hz": sample.mean_speed_hz,
            "fluctuation": sample.fluctuation,
            "load_nm": sample.load_nm,
            "snr_db": sample.snr_db,
            "noise_color_alpha": sample.color_alpha,
            "min_mesh_force_n": float(np.nanmin(forces)),
            "contact_loss": response.separations,
            "seed": sample.seed,
        }
        if specimen.regime is not None:
            row[REGIME_COLUMN] = self.config.regimes[specimen.regime].name
        row.update(fault_row(specimen, crack))
        if sample.point is not None:
            row.update(sample.point.columns(specimen.life.life))
        for name in self._fault_sizes:  # sizes of the other kinds
            row.setdefault(name, math.nan)
        return {name: row[name] for name in self._columns}, signals


def file_metadata(config: Config, digest: str) -> dict[str, object]:
    """Metadata shared by every shard of a dataset (``write_shard`` prefixes ``datagen.``);
    ``tacho_pulses_per_rev`` only where a ``tacho`` channel is stored."""
    pair = config.gears
    channels = config.signal.channels
    tacho = {"tacho_pulses_per_rev": config.tacho.pulses_per_rev} if "tacho" in channels else {}
    return {
        "config_hash": digest,
        "generator_version": datagen.__version__,
        "fs_hz": config.signal.fs_hz,
        "duration_s": config.signal.duration_s,
        "channels": list(config.signal.channels),
        "units": {name: CHANNEL_UNITS[name] for name in config.signal.channels},
        "class_names": list(config.class_names),
        "mesh_order": pair.teeth_pinion,
        "teeth_gear": pair.teeth_gear,
        **tacho,
        **bearing_metadata(config),
    }


def build_shard(job: ShardJob) -> ShardRecord:
    """Simulate and write one shard (runs in a worker); return its :class:`ShardRecord`."""
    start = time.perf_counter()
    with _single_threaded():
        renderer = SampleRenderer(job.config)
        n = len(job.sample_ids)
        signals = {
            name: np.empty((n, renderer.grid.samples), dtype=np.float32)
            for name in job.config.signal.channels
        }
        rows = []
        for i, sample_id in enumerate(job.sample_ids):
            row, channels = renderer.render(sample_id, job.task.split)
            rows.append(row)
            for name, values in channels.items():
                signals[name][i] = values
        columns = {
            name: np.array([row[name] for row in rows], dtype=dtype)
            for name, dtype in columns_of(job.config).items()
        }
        metadata = {
            **file_metadata(job.config, job.config_hash),
            "split": job.task.split,
            "shard_index": job.task.index,
            "shard_count": job.task.count,
        }
        written = time.perf_counter()
        info = write_shard(
            Path(job.root) / job.task.path, columns, signals, metadata, fmt=job.config.output.format
        )
    end = time.perf_counter()
    return ShardRecord(
        path=job.task.path,
        split=job.task.split,
        rows=info.rows,
        bytes=info.bytes,
        sha256=info.sha256,
        simulate_s=renderer.simulate_s,
        noise_s=renderer.noise_s,
        write_s=end - written,
        task_s=end - start,
        peak_rss_mb=_peak_rss_mb(),
    )


@contextlib.contextmanager
def _single_threaded() -> Iterator[None]:
    """Pin BLAS/OpenMP (threadpoolctl) and numba to one thread; restore them afterwards."""
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        numba.set_num_threads(previous)


def _peak_rss_mb() -> float:
    """Peak resident set size of this process in MiB (NaN where ``resource`` is missing)."""
    try:
        import resource
    except ImportError:
        return math.nan
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# --- running -------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class BuildReport:
    """Outcome of :func:`build`."""

    root: Path
    built: tuple[ShardRecord, ...]
    kept: int
    missing: tuple[str, ...]
    wall_s: float

    @property
    def complete(self) -> bool:
        """True when every shard exists and the manifest and card were written."""
        return not self.missing

    @property
    def samples_built(self) -> int:
        """Samples simulated by this run."""
        return sum(r.rows for r in self.built)


def build(
    config: Config,
    *,
    out: str | os.PathLike,
    jobs: int = 1,
    backend: str = "loky",
    scheduler: str | None = None,
    shards: tuple[int, int] | None = None,
    overwrite: bool = False,
    progress: bool = False,
) -> BuildReport:
    """Build (or resume) the dataset of ``config`` in the folder ``out``.

    Parameters
    ----------
    config : Config
        The resolved config.
    out : path-like
        Dataset folder; created if missing.
    jobs : int
        Worker processes (loky), or workers of the local dask cluster.
    backend : {"loky", "dask"}
        joblib backend. ``"dask"`` needs ``pip install .[distributed]``.
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://HOST:PORT``); without one a local cluster
        of ``jobs`` worker processes is started. Only with ``backend="dask"``.
    shards : (int, int), optional
        Build only shards ``A:B`` of the shard list, so several machines can share ``out``.
    overwrite : bool
        Replace a folder that holds another config's data (or other files).
    progress : bool
        Show a tqdm progress bar on stderr.

    Returns
    -------
    BuildReport
        Shards built and kept; ``missing`` lists shards that do not exist yet (only possible
        with ``shards``), in which case no manifest is written.
    """
    start = time.perf_counter()
    jobs = _checked_jobs(jobs)
    if backend not in BACKENDS:
        raise ParameterError("backend", backend, f"one of {list(BACKENDS)}")
    if scheduler is not None and backend != "dask":
        raise ParameterError("scheduler", scheduler, "given only with backend 'dask'")
    root = Path(out)
    plan = make_plan(config)
    selected = plan.select(shards)
    _prepare_folder(root, config, overwrite=overwrite)
    _remove_temp_files(root, [task.path for task in selected])
    listed = _manifest_checksums(root)
    kept = {task.path: _complete_shard(root, plan, task, listed) for task in selected}
    kept = {path: entry for path, entry in kept.items() if entry is not None}
    todo = [task for task in selected if task.path not in kept]
    built = tuple(
        _run(plan, todo, root, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress)
    )
    missing = finish(root, plan, known={**kept, **{r.path: r.entry() for r in built}})
    return BuildReport(
        root=root,
        built=built,
        kept=len(kept),
        missing=tuple(missing),
        wall_s=time.perf_counter() - start,
    )


def _checked_jobs(jobs: int) -> int:
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("jobs", jobs, "a positive integer")
    return jobs


def _run(
    plan: Plan,
    tasks: list[ShardTask],
    root: Path,
    *,
    jobs: int,
    backend: str,
    scheduler: str | None,
    progress: bool,
) -> Iterator[ShardRecord]:
    """Run ``tasks`` and yield their records as they finish, advancing the progress bar."""
    from tqdm import tqdm

    calls = (
        delayed(build_shard)(
            ShardJob(
                config=plan.config,
                config_hash=plan.config_hash,
                task=task,
                sample_ids=plan.sample_ids(task),
                root=str(root),
            )
        )
        for task in tasks
    )
    total = sum(task.rows for task in tasks)
    with (
        tqdm(
            total=total,
            unit="sample",
            desc="build",
            disable=not progress or not tasks,
            dynamic_ncols=True,
            smoothing=0.1,
        ) as bar,
        _backend(backend, jobs, scheduler),
    ):
        for result in Parallel(return_as="generator_unordered")(calls):
            bar.update(result.rows)
            yield result


@contextlib.contextmanager
def _backend(backend: str, jobs: int, scheduler: str | None) -> Iterator[None]:
    """joblib's loky backend with single-threaded workers, or its dask backend on a client."""
    if backend == "loky":
        with parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1):
            yield
        return
    try:
        import distributed
    except ImportError:
        raise ParameterError(
            "backend", backend, "installed first: pip install '.[distributed]'"
        ) from None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            import logging

            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=jobs,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                    env=_THREAD_ENV,
                )
            )
            scheduler = cluster.scheduler_address
        stack.enter_context(distributed.Client(scheduler))
        with parallel_config(backend="dask", n_jobs=-1):
            yield


# --- the folder ----------------------------------------------------------------------------


def _prepare_folder(root: Path, config: Config, *, overwrite: bool) -> None:
    """Refuse or clear a folder holding something else; then write ``config.toml``."""
    stored = root / CONFIG_NAME
    text = to_toml(config)
    if stored.is_file():
        try:
            other = load_config(stored)
        except ConfigError as error:
            conflict = f"its {CONFIG_NAME} does not load ({error})"
        else:
            conflict = (
                None
                if other == config
                else (
                    "it holds another config's data (keys differ: "
                    f"{', '.join(differing_keys(other, config))})"
                )
            )
    elif root.is_dir() and any(root.iterdir()):
        conflict = f"it is not empty and has no {CONFIG_NAME}"
    else:
        conflict = None
    if conflict is not None:
        if not overwrite:
            raise ParameterError(
                "out",
                str(root),
                f"a new folder or one holding this config's "
                f"dataset, but {conflict}; pass --overwrite to replace it",
            )
        _clear(root)
    if not stored.is_file() or stored.read_text(encoding="utf-8") != text:
        atomic_write_text(stored, text)


def _clear(root: Path) -> None:
    """Remove what a build writes (shards, temp files, manifest, card, config); nothing else."""
    data = root / "data"
    if data.is_dir():
        for path in data.iterdir():
            if path.is_file() and (_is_temp(path) or _is_shard_file(path)):
                path.unlink()
    for name in (MANIFEST_NAME, "README.md", CONFIG_NAME):
        (root / name).unlink(missing_ok=True)
    _remove_temp_files(root, [MANIFEST_NAME, "README.md", CONFIG_NAME])


def _is_temp(path: Path) -> bool:
    return path.name.startswith(".") and path.name.endswith(".tmp")


def _is_shard_file(path: Path) -> bool:
    stem, _, suffix = path.name.rpartition(".")
    parts = stem.rsplit("-", 3)
    return (
        suffix in ("parquet", "npz")
        and len(parts) == 4
        and parts[2] == "of"
        and parts[1].isdigit()
        and parts[3].isdigit()
    )


def _remove_temp_files(root: Path, paths: Iterable[str]) -> None:
    """Remove temp files a killed writer left beside each of ``paths`` (relative to ``root``)."""
    for relative in paths:
        target = root / relative
        if target.parent.is_dir():
            for temp in target.parent.glob(f".{target.name}.*.tmp"):
                temp.unlink(missing_ok=True)


def _manifest_checksums(root: Path) -> dict[str, str]:
    """``{path: sha256}`` of an existing manifest (empty if there is none)."""
    if not (root / MANIFEST_NAME).is_file():
        return {}
    try:
        return {entry.path: entry.sha256 for entry in read_manifest(root).shards}
    except (ValueError, TypeError, KeyError):
        return {}


def _complete_shard(
    root: Path, plan: Plan, task: ShardTask, listed: dict[str, str]
) -> ManifestEntry | None:
    """The manifest entry of ``task``'s shard if it is on disk, complete and current."""
    path = root / task.path
    if not path.is_file():
        return None
    try:
        shard = read_shard(path, channels=())
    except (OSError, ValueError, KeyError, zipfile.BadZipFile):
        return None
    metadata = shard.metadata
    if (
        metadata.get("config_hash") != plan.config_hash
        or metadata.get("generator_version") != datagen.__version__
        or "sample_id" not in shard.columns
        or not np.array_equal(shard.columns["sample_id"].to_numpy(), plan.sample_ids(task))
    ):
        return None
    with open(path, "rb") as file:
        digest = hashlib.file_digest(file, "sha256").hexdigest()
    if task.path in listed and listed[task.path] != digest:
        return None
    info = ShardInfo(path=path, rows=shard.rows, bytes=path.stat().st_size, sha256=digest)
    return ManifestEntry.from_info(info, root=root, split=task.split)


def finish(
    root: str | os.PathLike, plan: Plan, *, known: dict[str, ManifestEntry] | None = None
) -> list[str]:
    """Write ``manifest.json`` and the card once every planned shard is complete.

    ``known`` holds entries of shards just written (not re-checked). Returns the paths of the
    shards that are missing or stale; when there are any, nothing is written.
    """
    root = Path(root)
    known = dict(known or {})
    listed = _manifest_checksums(root)
    entries, missing = [], []
    for task in plan.tasks:
        entry = known.get(task.path) or _complete_shard(root, plan, task, listed)
        if entry is None:
            missing.append(task.path)
        else:
            entries.append(entry)
    if missing:
        return missing
    config = plan.config
    extra = {
        "config_hash": plan.config_hash,
        "generator_version": datagen.__version__,
        "format": config.output.format,
        "rows": sum(e.rows for e in entries),
        "splits": {
            split: sum(e.rows for e in entries if e.split == split)
            for split in (*SPLITS, REFERENCE_SPLIT)
            if any(e.split == split for e in entries)
        },
    }
    write_manifest(root, entries, extra)
    write_dataset_card(root, plan, entries)
    _remove_temp_files(root, [task.path for task in plan.tasks])
    _remove_temp_files(root, [MANIFEST_NAME, "README.md", CONFIG_NAME])
    return []


def load_plan(root: str | os.PathLike) -> Plan:
    """The plan of the dataset folder ``root``, from its ``config.toml``."""
    return make_plan(load_config(Path(root) / CONFIG_NAME))


_MOVED = {
    "regenerate": "datagen.dataset.regenerate",
    "RegenerateReport": "datagen.dataset.regenerate",
}
"""Names that generator 0.5.0 moved out of this module: still importable from here, with a
warning, for one version."""


def __getattr__(name: str):
    if name in _MOVED:
        import importlib
        import warnings

        warnings.warn(
            f"datagen.dataset.build.{name} moved to {_MOVED[name]}.{name} in generator 0.5.0; "
            "the old name goes in 0.6.0",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
