"""The noise-free ceilings of a release: its data without background noise, and the models on it.

A low test score can mean a weak method or data that hold little about the crack. The ceiling
tells them apart: :func:`noise_free_twin` is the release config with ``[noise] enabled =
false`` (in every regime too), so the same specimens, conditions and seeds are simulated and
recorded through the same chain, and only the background noise and tones are missing (the
sample draws do not depend on the noise switch, see :mod:`datagen.dataset.scenario`). The
release builds the whole twin (a superset of every split set's test side, at the cost of one
more build), writes the release's split sets into it, and runs on every split set and seed,
exactly as on the release (fitted on the twin's ``train``, selected on its ``validation``,
scored on its ``test``), two models: the indicator baseline of :mod:`ml.baselines` (model
``ceiling``) and the default CNN (model ``cnn_ceiling``; without noisy copies, as there is no
sensor noise to meet). They are the "noise-free ceiling" rows of the results table: what each
method reads when the sensor is perfect, so what the noise costs it and what the physics
itself hides, and the headroom each has.

The twin is scratch data: it is built under the release's cache folder and removed with it; its
config and content hashes go into ``results.json`` (``ceiling``), so anyone can rebuild it.
"""

from __future__ import annotations

import time
from pathlib import Path

from datagen.dataset.build import build
from datagen.dataset.config import Config, config_data, config_hash, parse_config
from datagen.dataset.hashing import content_hash
from datagen.dataset.plan import make_plan
from datagen.dataset.reader import open_dataset
from datagen.dataset.splits import SplitSet, write_split_sets

__all__ = [
    "CEILING_MODEL",
    "CNN_CEILING_MODEL",
    "cnn_ceiling_member",
    "noise_free_twin",
    "run_ceiling",
]

CEILING_MODEL = "ceiling"
"""Model name of the indicators' ceiling rows in ``results.json``."""
CNN_CEILING_MODEL = "cnn_ceiling"
"""Model name of the CNN's ceiling rows in ``results.json``."""
TWIN_SUFFIX = "-noise-free"


def noise_free_twin(config: Config) -> Config:
    """``config`` with the background noise switched off everywhere, renamed ``<name>-noise-free``.

    Examples
    --------
    >>> from datagen.dataset.config import load_config
    >>> twin = noise_free_twin(load_config())
    >>> twin.noise.enabled, twin.dataset.name.endswith("-noise-free")
    (False, True)
    """
    data = config_data(config)
    data["dataset"]["name"] = data["dataset"]["name"] + TWIN_SUFFIX
    data.setdefault("noise", {})["enabled"] = False
    for regime in data.get("regimes", []):
        if "enabled" in regime.get("noise", {}):
            regime["noise"]["enabled"] = False
    return parse_config(data)


def cnn_ceiling_member() -> dict[str, tuple[object, dict[str, object]]]:
    """The CNN of the ceiling: the release's default CNN without noisy copies."""
    from datagen.release.baselines import cnn_members

    transform, overrides = cnn_members()["cnn"]
    return {CNN_CEILING_MODEL: (transform, {**overrides, "noise_copies": 0})}


def run_ceiling(
    config: Config,
    split_sets: dict[str, SplitSet],
    *,
    folder: Path,
    budget,
    cache_dir: Path,
    channel: str,
    jobs: int,
    log,
) -> tuple[list[dict], dict]:
    """Build the noise-free twin into ``folder`` and score both ceiling models on it.

    ``budget`` is the release's :class:`datagen.release.baselines.BaselineBudget` (seeds and
    CNN budget). Returns the run entries (models :data:`CEILING_MODEL` and
    :data:`CNN_CEILING_MODEL`, one per split set and seed, with their metrics on the twin's
    ``test``) and the ``ceiling`` block of ``results.json`` (twin config hash, content hash,
    build and fit seconds).
    """
    from joblib import Parallel, delayed

    from datagen.release.baselines import fill_cache, quiet_workers
    from ml.baselines import indicator_table

    twin = noise_free_twin(config)
    report = build(twin, out=folder, jobs=jobs, overwrite=True)
    log(f"ceiling: noise-free twin built, {report.samples_built} records, {report.wall_s:.1f} s")
    write_split_sets(
        folder, split_sets, records=make_plan(twin).records_of(), config_hash=config_hash(twin)
    )
    start = time.perf_counter()
    features = indicator_table(open_dataset(folder), channel=channel)
    fill_cache(folder, cache_dir, cnn_ceiling_member(), jobs=jobs)
    tasks = [
        (kind, name, seed)
        for kind in ("cnn", "indicators")
        for name in split_sets
        for seed in budget.seeds
    ]
    with quiet_workers(jobs):
        runs = Parallel()(
            delayed(_cnn_one)(folder, name, seed, budget, str(cache_dir))
            if kind == "cnn"
            else delayed(_fit_one)(folder, name, seed, channel, features)
            for kind, name, seed in tasks
        )
    for run in runs:
        log(
            f"{run['split_set']} {run['model']} seed {run['seed']}: test accuracy "
            f"{run['accuracy']:.3f} ({run['fit_s']:.1f} s)"
        )
    block = {
        "config_hash": config_hash(twin),
        "content_hash": content_hash(folder),
        "build_s": round(report.wall_s, 3),
        "fit_s": round(time.perf_counter() - start, 3),
        "model": "indicators",
        "models": {CEILING_MODEL: "indicators", CNN_CEILING_MODEL: "cnn, without noisy copies"},
        "noise": "off (noise.enabled = false in every regime); everything else as released",
    }
    return runs, block


def _cnn_one(folder: Path, split_set: str, seed: int, budget, cache_dir: str) -> dict:
    """The ceiling CNN on one split set of the twin with one seed: its run entry."""
    from datagen.release.baselines import train_and_score

    ((model, member),) = cnn_ceiling_member().items()
    out = folder / "runs" / split_set / f"cnn-seed{seed}"
    return train_and_score(folder, split_set, seed, budget, cache_dir, model, member, out)[0]


def _fit_one(folder: Path, split_set: str, seed: int, channel: str, features) -> dict:
    """The indicator baseline on one split set of the twin with one seed: its run entry."""
    from datagen.release.baselines import chosen_classifier, entry_of
    from ml.baselines import run_baselines as fit_baselines

    start = time.perf_counter()
    out = folder / "runs" / split_set / f"seed{seed}"
    results = fit_baselines(
        folder,
        out,
        channel=channel,
        split_set=split_set,
        seed=seed,
        overwrite=True,
        progress=False,
        features=features,
        reference=False,  # the ceiling reads one record: its rows are the single-record models'
    )
    return entry_of(
        split_set, CEILING_MODEL, seed, results["indicators"]["test"], time.perf_counter() - start
    ) | chosen_classifier(out)
