"""The baselines of a release: CNN, indicator forest and majority class on every split set.

For every split set and every seed (41, 42 and 43 by default) the release trains the CNN on
the default input of :func:`ml.train.train` (:func:`ml.inputs.default_transform`; a fixed epoch
budget, the epoch of lowest validation loss kept) and scores it once on ``test`` (:func:`ml.evaluate.evaluate`), and fits the random
forest on condition indicators and the majority class (:func:`ml.baselines.run_baselines`).
The seed drives the CNN's weights, data order and dropout and the forest's ``random_state``;
the majority class has no randomness, so its spread is 0. The spectrograms are computed once
into a shared cache and the indicators once per release, not once per run.

Runs are independent and each is deterministic with one torch thread, so they go to ``jobs``
worker processes (joblib loky) without changing a number. Every run writes its folder under
``DIR/baselines/<split set>/`` (``cnn-seed41/``: weights, history, metrics; ``forest-seed41/``:
both baselines' metrics). :func:`results_document` collects the test scores into the
``results.json`` document (:data:`RESULTS_SCHEMA`):

``runs``
    one entry per split set, model and seed: ``accuracy``, ``balanced_accuracy``,
    ``macro_f1``, ``severity_mae``, ``n_test`` and ``fit_s`` (seconds in that run);
``summary``
    ``{split set: {model: {metric: {"mean", "std", "values"}}}}``, std with ddof 1;
``timing_s``
    ``build`` (this call's build), ``indicators``, ``cnn`` and ``forest`` (summed over runs),
    ``baselines`` (wall time of the whole baseline stage).
"""

from __future__ import annotations

import json
import os
import platform
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import datagen
from datagen.errors import ParameterError, require_int
from datagen.dataset.reader import open_dataset

SEEDS = (41, 42, 43)
"""Seeds of every model on every split set."""
MODELS = ("cnn", "indicators", "majority")
METRICS = ("accuracy", "balanced_accuracy", "macro_f1")
"""Test metrics in the results table."""
BASELINE_DIR = "baselines"
CHANNEL = "accel_pinion_y"
RESULTS_SCHEMA = "gearbox-datagen/release-results/1"


@dataclass(frozen=True, kw_only=True)
class BaselineBudget:
    """What the release's baselines may spend.

    Parameters
    ----------
    seeds : tuple of int
        Seeds of every model on every split set (>= 0, distinct, at least one).
    epochs : int
        Most CNN epochs; the weights of the epoch with the lowest validation loss are kept.
    patience : int
        Stop a CNN run after this many epochs without a lower validation loss.
    batch_size : int
        CNN batch size.
    threads : int
        Torch threads per CNN run (results depend on it; 1 is the reference).
    """

    seeds: tuple[int, ...] = SEEDS
    epochs: int = 40
    patience: int = 10
    batch_size: int = 32
    threads: int = 1

    def __post_init__(self) -> None:
        if (not isinstance(self.seeds, tuple) or not self.seeds
                or len(set(self.seeds)) != len(self.seeds)):
            raise ParameterError("seeds", self.seeds, "a non-empty tuple of distinct integers")
        for seed in self.seeds:
            require_int("seeds[]", seed, 0)
        for name in ("epochs", "patience", "batch_size", "threads"):
            require_int(name, getattr(self, name), 1)


def run_baselines(
    root: str | os.PathLike,
    split_sets: tuple[str, ...],
    *,
    budget: BaselineBudget = BaselineBudget(),
    jobs: int = 1,
    cache_dir: str | os.PathLike,
    log=None,
) -> tuple[list[dict], dict[str, object], dict[str, float]]:
    """Run every model with every seed on every split set of the release in ``root``.

    Returns the run entries (sorted by split set, model, seed), the model descriptions and the
    times (``indicators``, ``cnn``, ``forest``, ``baselines``), in seconds.
    """
    from joblib import Parallel, delayed, parallel_config

    from ml.baselines import indicator_table
    from ml.data import open_data
    from ml.inputs import default_transform

    root = Path(root)
    log = log or (lambda message: None)
    start = time.perf_counter()
    features = indicator_table(open_dataset(root), channel=CHANNEL)
    indicators_s = time.perf_counter() - start
    log(f"indicators of {len(features)} records in {indicators_s:.1f} s")
    open_data(root, transform=default_transform(CHANNEL), cache_dir=cache_dir)
    tasks = [(name, kind, seed) for name in split_sets for kind in ("cnn", "forest")
             for seed in budget.seeds]
    calls = (delayed(_run_one)(str(root), name, kind, seed, budget, str(cache_dir),
                               features if kind == "forest" else None)
             for name, kind, seed in tasks)
    runs, models, cnn_s, forest_s = [], {}, 0.0, 0.0
    with parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1), \
            warnings.catch_warnings():
        # loky replaces a worker whose memory grew (a torch run) between tasks, and says so
        warnings.filterwarnings("ignore", message="A worker stopped while some jobs",
                                category=UserWarning)
        for outcome in Parallel(return_as="generator_unordered")(calls):
            entries, described, seconds = outcome
            runs += entries
            models.update(described)
            if entries[0]["model"] == "cnn":
                cnn_s += seconds
            else:
                forest_s += seconds
            for entry in entries:
                log(f"{entry['split_set']} {entry['model']} seed {entry['seed']}: test accuracy "
                    f"{entry['accuracy']:.3f}, macro-F1 {entry['macro_f1']:.3f} "
                    f"({entry['fit_s']:.1f} s)")
    runs.sort(key=lambda r: (split_sets.index(r["split_set"]), MODELS.index(r["model"]),
                             r["seed"]))
    models["indicators"]["features"] = list(features.columns)
    timing = {"indicators": indicators_s, "cnn": cnn_s, "forest": forest_s,
              "baselines": time.perf_counter() - start}
    return runs, {name: models[name] for name in MODELS}, timing


def _run_one(root: str, split_set: str, kind: str, seed: int, budget: BaselineBudget,
             cache_dir: str, features) -> tuple[list[dict], dict, float]:
    """One CNN run, or one forest-and-majority run, in a worker; its test scores."""
    start = time.perf_counter()
    folder = Path(root) / BASELINE_DIR / split_set / f"{kind}-seed{seed}"
    if kind == "cnn":
        from ml.evaluate import evaluate
        from ml.inputs import default_transform
        from ml.train import Hyperparameters, train

        hyperparameters = Hyperparameters(epochs=budget.epochs, patience=budget.patience,
                                          batch_size=budget.batch_size)
        run = train(root, folder, transform=default_transform(CHANNEL),
                    hyperparameters=hyperparameters, seed=seed,
                    split_set=split_set, threads=budget.threads, overwrite=True,
                    progress=False, cache_dir=cache_dir)
        metrics = evaluate(folder, root, split="test", threads=budget.threads,
                           cache_dir=cache_dir)
        seconds = time.perf_counter() - start
        entry = _entry(split_set, "cnn", seed, metrics, seconds)
        entry.update(best_epoch=run["best_epoch"], epochs_run=run["epochs_run"])
        described = {"cnn": {"class": run["model"]["class"],
                             "n_parameters": run["model"]["n_parameters"],
                             "hyperparameters": run["hyperparameters"],
                             "transform": run["transform"], "threads": budget.threads,
                             "selection": "lowest validation loss"}}
        return [entry], described, seconds
    from ml.baselines import run_baselines as fit_baselines

    results = fit_baselines(root, folder, channel=CHANNEL, split_set=split_set, seed=seed,
                            overwrite=True, progress=False, features=features)
    seconds = time.perf_counter() - start
    info = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    described = {"indicators": {"classifier": info["baselines"]["indicators"]["classifier"],
                                "parameters": info["baselines"]["indicators"]["parameters"]},
                 "majority": {"rule": "the most frequent train class (lowest label on a tie)"}}
    entries = [_entry(split_set, name, seed, results[name]["test"], seconds)
               for name in ("indicators", "majority")]
    return entries, described, seconds


def _entry(split_set: str, model: str, seed: int, metrics: dict, seconds: float) -> dict:
    return {"split_set": split_set, "model": model, "seed": seed,
            **{m: float(metrics[m]) for m in (*METRICS, "severity_mae")},
            "n_test": int(metrics["n_samples"]), "fit_s": round(seconds, 3)}


def summarise(runs: list[dict]) -> dict[str, dict[str, dict[str, dict]]]:
    """``{split set: {model: {metric: {"mean", "std", "values"}}}}`` over the seeds.

    ``std`` is the sample standard deviation (ddof 1), 0 for a single seed.

    Examples
    --------
    >>> runs = [{"split_set": "iid", "model": "cnn", "seed": s, "accuracy": a,
    ...          "balanced_accuracy": a, "macro_f1": a} for s, a in ((41, 0.8), (42, 0.9))]
    >>> summarise(runs)["iid"]["cnn"]["accuracy"]["mean"]
    0.85
    """
    summary: dict = {}
    for run in runs:
        models = summary.setdefault(run["split_set"], {})
        models.setdefault(run["model"], []).append(run)
    for split_set, models in summary.items():
        for model, group in models.items():
            models[model] = {}
            for metric in METRICS:
                values = [g[metric] for g in sorted(group, key=lambda g: g["seed"])]
                std = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
                models[model][metric] = {"mean": round(float(np.mean(values)), 6),
                                         "std": round(std, 6), "values": values}
    return summary


def results_document(*, runs: list[dict], models: dict, timing: dict[str, float],
                     budget: BaselineBudget, jobs: int, version: str, config_hash: str,
                     content_hash: str, split_sets: tuple[str, ...]) -> dict:
    """The ``results.json`` document (see the module docstring)."""
    import sklearn
    import torch

    return {
        "schema": RESULTS_SCHEMA,
        "version": version,
        "generator_version": datagen.__version__,
        "config_hash": config_hash,
        "content_hash": content_hash,
        "split_sets": list(split_sets),
        "seeds": list(budget.seeds),
        "metrics": list(METRICS),
        "budget": asdict(budget) | {"seeds": list(budget.seeds)},
        "models": models,
        "runs": runs,
        "summary": summarise(runs),
        "timing_s": {key: round(value, 3) for key, value in timing.items()},
        "environment": {"cpus": _cpus(), "jobs": jobs, "python": platform.python_version(),
                        "numpy": np.__version__, "torch": torch.__version__,
                        "scikit_learn": sklearn.__version__},
    }


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
