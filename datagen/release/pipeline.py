"""``datagen release``: a versioned benchmark release of a config, with its splits and baselines.

:func:`release` turns a dataset folder into a release in five steps, each one resumable:

1. build (or resume) the data with :func:`datagen.dataset.build.build`;
2. write the split sets of :mod:`datagen.dataset.splits` to ``DIR/splits/<name>.json``;
3. unless ``skip_baselines``, run the CNN, indicator and majority baselines on every split set
   with every seed (:mod:`datagen.release.baselines`), build the noise-free twin and score the
   indicator baseline on it (:mod:`datagen.release.ceiling`), and write ``DIR/results.json``;
   for a run-to-failure config (``[growth]``), run the prognostics baselines instead
   (:mod:`datagen.release.prognostics`);
4. rewrite ``manifest.json`` with the release ``version``, the content hash and, under
   ``files``, the split files, ``results.json`` and ``config.toml`` with their checksums, so
   ``datagen verify`` covers them;
5. write the release card ``README.md`` (:func:`datagen.release.card.write_release_card`, or
   :func:`datagen.release.prognostics_card.write_prognostics_card` for lives), with one
   ``configs:`` entry per split set.

Every split of every split set must be a list of whole shard files (what a ``configs:`` entry
of a card can name), so the config must put one specimen per shard: ``output.shard_size`` a
divisor of ``dataset.samples_per_specimen``. This is checked before anything is built.

A folder is a release when its manifest has a ``version``. Running the release again resumes
the build (kept shards are not simulated again) and rewrites the rest; with
``skip_baselines`` a ``results.json`` and ``baselines/`` left by an earlier run are removed, so
a data-only release never shows stale numbers.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from datagen.dataset.build import BuildReport, build
from datagen.dataset.config import Config, config_hash
from datagen.dataset.files import atomic_write_text
from datagen.dataset.hashing import content_hash
from datagen.dataset.manifest import (
    FILES_KEY,
    MANIFEST_NAME,
    FileEntry,
    read_manifest,
    write_manifest,
)
from datagen.dataset.plan import make_plan
from datagen.dataset.scenario import REFERENCE_SPLIT
from datagen.dataset.splits import (
    SPLIT_DIR,
    SplitSet,
    make_split_sets,
    split_files,
    write_split_sets,
)
from datagen.errors import ParameterError
from datagen.release.baselines import (
    BASELINE_DIR,
    CHANNEL,
    BaselineBudget,
    results_document,
    run_baselines,
)
from datagen.release.card import write_release_card
from datagen.release.ceiling import run_ceiling
from datagen.release.prognostics import prognostics_document, run_release_prognostics
from datagen.release.prognostics_card import write_prognostics_card

RESULTS_NAME = "results.json"
_VERSION = re.compile(r"(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)\.(0|[1-9][0-9]*)")


@dataclass(frozen=True, kw_only=True, eq=False)
class ReleaseReport:
    """Outcome of :func:`release`; times in seconds."""

    root: Path
    version: str
    build: BuildReport
    split_sets: dict[str, SplitSet]
    results: dict | None
    build_s: float
    baselines_s: float
    wall_s: float
    files: list[str] = field(default_factory=list)


def check_version(version: object) -> str:
    """Return ``version`` if it reads ``X.Y.Z`` (non-negative integers, no leading zeros).

    Examples
    --------
    >>> check_version("1.0.0")
    '1.0.0'
    >>> check_version("v1")
    Traceback (most recent call last):
    ...
    datagen.errors.ParameterError: version: must be X.Y.Z with non-negative integers X, Y, Z (no leading zeros), got 'v1'
    """
    if not isinstance(version, str) or not _VERSION.fullmatch(version):
        raise ParameterError(
            "version", version, "X.Y.Z with non-negative integers X, Y, Z (no leading zeros)"
        )
    return version


def check_layout(config: Config) -> None:
    """Refuse a config whose shards could hold records of two specimens.

    Raises
    ------
    ParameterError
        Naming ``output.shard_size``, unless it divides ``dataset.samples_per_specimen``.
    """
    per, size = config.dataset.samples_per_specimen, config.output.shard_size
    if per % size:
        raise ParameterError(
            "output.shard_size",
            size,
            f"a divisor of dataset.samples_per_specimen = {per} (one specimen "
            "per shard, so that every split of every split set is a list of "
            "files)",
        )


def release(
    config: Config,
    *,
    out: str | os.PathLike,
    version: str,
    jobs: int = 1,
    skip_baselines: bool = False,
    budget: BaselineBudget = BaselineBudget(),
    cache_dir: str | os.PathLike | None = None,
    overwrite: bool = False,
    progress: bool = False,
    log=None,
) -> ReleaseReport:
    """Build and release ``config`` in the folder ``out`` as version ``version``.

    Parameters
    ----------
    config : Config
        The release config (e.g. ``configs/benchmark-v1.toml``).
    out : path-like
        Release folder; created if missing, resumed if it holds this config.
    version : str
        Data version ``X.Y.Z``.
    jobs : int
        Worker processes for the build and for the baseline runs.
    skip_baselines : bool
        A data-only release: no ``results.json``.
    budget : BaselineBudget
        Seeds and CNN budget of the baselines.
    cache_dir : path-like, optional
        Spectrogram cache of the CNN runs (default: a temporary folder, removed afterwards).
    overwrite : bool
        Replace a folder that holds another config's data.
    progress : bool
        Progress bar of the build on stderr.
    log : callable, optional
        Called with one line of text per step and per baseline run.
    """
    start = time.perf_counter()
    log = log or (lambda message: None)
    version = check_version(version)
    check_layout(config)
    plan = make_plan(config)
    split_sets = make_split_sets(config, plan.specimens)  # refuses undefined sets before building
    root = Path(out)
    report = build(config, out=root, jobs=jobs, overwrite=overwrite, progress=progress)
    build_s = report.wall_s
    log(
        f"build: {report.samples_built} records simulated, {report.kept} shards kept, "
        f"{build_s:.1f} s"
    )
    digest = config_hash(config)
    write_split_sets(root, split_sets, records=plan.records_of(), config_hash=digest)
    manifest = read_manifest(root)
    per_shard = _shard_specimens(plan)
    files = {name: split_files(split_set, per_shard) for name, split_set in split_sets.items()}
    data_hash = content_hash(root)
    results, baselines_s = None, 0.0
    _remove_results(root)
    if not skip_baselines:
        stage = _prognostics if config.growth.enabled else _baselines
        results = stage(
            root,
            config,
            split_sets,
            budget=budget,
            jobs=jobs,
            cache_dir=cache_dir,
            version=version,
            config_hash=digest,
            content_hash=data_hash,
            build_s=build_s,
            log=log,
        )
        baselines_s = results["timing_s"]["baselines"]
        # the build time is this call's: say how much of the data it simulated
        results["build"] = {"records_simulated": report.samples_built, "shards_kept": report.kept}
        text = json.dumps(results, indent=2, sort_keys=True, allow_nan=False)
        atomic_write_text(root / RESULTS_NAME, text + "\n")
    listed = _write_release_manifest(root, manifest, version=version, content_hash=data_hash)
    card = write_prognostics_card if config.growth.enabled else write_release_card
    card(
        root,
        plan,
        manifest.shards,
        version=version,
        split_sets=split_sets,
        split_files=files,
        content_hash=data_hash,
        results=results,
    )
    return ReleaseReport(
        root=root,
        version=version,
        build=report,
        split_sets=split_sets,
        results=results,
        build_s=build_s,
        baselines_s=baselines_s,
        wall_s=time.perf_counter() - start,
        files=listed,
    )


def _shard_specimens(plan) -> dict[str, set[int]]:
    """``{shard path: specimen ids of its rows}`` of every planned shard but the reference
    records' (they are in no split of a split set)."""
    per = plan.config.dataset.samples_per_specimen
    return {
        task.path: {int(i) // per for i in plan.sample_ids(task)}
        for task in plan.tasks
        if task.split != REFERENCE_SPLIT
    }


def _remove_results(root: Path) -> None:
    """Remove the results and baseline runs of an earlier release of this folder."""
    (root / RESULTS_NAME).unlink(missing_ok=True)
    runs = root / BASELINE_DIR
    if runs.is_dir():
        shutil.rmtree(runs)


def _baselines(
    root: Path,
    config: Config,
    split_sets: dict[str, SplitSet],
    *,
    budget: BaselineBudget,
    jobs: int,
    cache_dir,
    version: str,
    config_hash: str,
    content_hash: str,
    build_s: float,
    log,
) -> dict:
    names = tuple(split_sets)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="datagen-release-cache-") as scratch:
        cache = Path(cache_dir) if cache_dir is not None else Path(scratch)
        runs, models, timing = run_baselines(
            root, names, budget=budget, jobs=jobs, cache_dir=cache, log=log
        )
        twin = Path(scratch) / "noise-free-twin"
        ceiling_runs, ceiling = run_ceiling(
            config,
            split_sets,
            folder=twin,
            budget=budget,
            cache_dir=cache,
            channel=CHANNEL,
            jobs=jobs,
            log=log,
        )
    runs += ceiling_runs
    models["ceiling"] = {
        "pipeline": "the indicators model, fitted, selected and scored on the noise-free twin"
    }
    models["cnn_ceiling"] = {
        "pipeline": "the default CNN without noisy copies, trained, selected and scored on "
        "the noise-free twin"
    }
    timing["ceiling"] = ceiling["build_s"] + ceiling["fit_s"]
    timing["baselines"] = time.perf_counter() - start
    log(f"baselines: {len(runs)} test scores in {timing['baselines']:.1f} s")
    return results_document(
        runs=runs,
        models=models,
        timing={"build": build_s, **timing},
        budget=budget,
        jobs=jobs,
        version=version,
        config_hash=config_hash,
        content_hash=content_hash,
        split_sets=names,
        ceiling=ceiling,
    )


def _prognostics(
    root: Path,
    config: Config,
    split_sets: dict[str, SplitSet],
    *,
    budget: BaselineBudget,
    jobs: int,
    cache_dir,
    version: str,
    config_hash: str,
    content_hash: str,
    build_s: float,
    log,
) -> dict:
    start = time.perf_counter()
    runs, timing = run_release_prognostics(root, seeds=budget.seeds, log=log)
    baselines_s = time.perf_counter() - start
    log(f"prognostics: {len(budget.seeds)} seeds in {baselines_s:.1f} s")
    return prognostics_document(
        runs=runs,
        timing=timing,
        seeds=budget.seeds,
        jobs=jobs,
        version=version,
        config_hash=config_hash,
        content_hash=content_hash,
        build_s=build_s,
        baselines_s=baselines_s,
    )


def _write_release_manifest(root: Path, manifest, *, version: str, content_hash: str) -> list[str]:
    """Rewrite ``manifest.json`` with the release keys; return the paths under ``files``."""
    paths = sorted(p.relative_to(root).as_posix() for p in (root / SPLIT_DIR).glob("*.json"))
    paths += [name for name in (RESULTS_NAME, "config.toml") if (root / name).is_file()]
    entries = [asdict(FileEntry.of(root, path)) for path in sorted(paths)]
    extra = {**manifest.extra, "version": version, "content_hash": content_hash, FILES_KEY: entries}
    write_manifest(root, manifest.shards, extra)
    return [entry["path"] for entry in entries]


def is_release(root: str | os.PathLike) -> bool:
    """True when ``root`` holds a manifest written by :func:`release`."""
    path = Path(root) / MANIFEST_NAME
    return path.is_file() and "version" in read_manifest(root).extra
