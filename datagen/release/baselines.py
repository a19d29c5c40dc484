"""The baselines of a release: CNN, indicators and majority class on every split set.

For every split set and every seed (41, 42 and 43 by default) the release trains two CNNs
(:func:`cnn_members`: the default input of :func:`ml.train.train`, on orders, and the same
input on the frequency axis; a fixed epoch budget, the epoch of highest validation accuracy
kept),
scores each once on ``test`` (:func:`ml.evaluate.evaluate`) and their uniform ensemble
(:func:`ml.ensemble.evaluate_ensemble`), and fits the classifier of the gear indicators (gradient
boosting or a forest, chosen on validation) and the majority class
(:func:`ml.baselines.run_baselines`). The seed drives the CNN's weights, data order, crops and
dropout and the indicator classifiers' ``random_state``;
the majority class has no randomness, so its spread is 0. The spectrograms are computed once
into a shared cache and the indicators once per release, not once per run.

Runs are independent and each is deterministic with one torch thread, so they go to ``jobs``
worker processes (joblib loky) without changing a number. Every run writes its folder under
``DIR/baselines/<split set>/`` (``cnn-seed41/`` and ``cnn_frequency-seed41/``: weights, history,
metrics; ``cnn_ensemble-seed41/``: its metrics and members; ``forest-seed41/``: both baselines'
metrics). :func:`results_document` collects the test scores into the
``results.json`` document (:data:`RESULTS_SCHEMA`):

``runs``
    one entry per split set, model and seed: ``accuracy``, ``balanced_accuracy``,
    ``macro_f1``, ``healthy_auroc``, ``severity_spearman`` (:mod:`ml.ordinal`),
    ``severity_mae``, ``recall_per_class``, ``per_regime`` (regime -> accuracy), ``n_test``
    and ``fit_s`` (seconds in that run), and on a multi-fault dataset ``fault_type_accuracy``
    and ``severity_spearman_per_type`` (:mod:`ml.fault_scores`); model ``ceiling`` is the
    indicator baseline on the noise-free twin (:mod:`datagen.release.ceiling`);
``summary``
    ``{split set: {model: {metric: {"mean", "std", "values"}, "per_regime": {...},
    "recall_per_class": {...}}}}``, std with ddof 1 (and ``severity_spearman_per_type`` on a
    multi-fault dataset);
``ceiling``
    the noise-free twin's config and content hashes and times (``None`` without it);
``timing_s``
    ``build`` (this call's build), ``indicators``, ``cnn`` and ``forest`` (summed over runs),
    ``ceiling`` (twin build and fits), ``baselines`` (wall time of the whole baseline stage).
``build``
    ``records_simulated`` and ``shards_kept`` by this call's build (added by
    :func:`datagen.release.pipeline.release`: a resumed build's time leaves out the kept shards).
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import time
import warnings
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import datagen
from datagen.dataset.reader import open_dataset
from datagen.errors import ParameterError, require_int

SEEDS = (41, 42, 43)
"""Seeds of every model on every split set."""
MODELS = (
    "cnn",
    "cnn_order",
    "cnn_ensemble",
    "cnn_ref",
    "indicators",
    "indicators_ref",
    "majority",
    "ceiling",
    "cnn_ceiling",
)
"""Models of the results, in table order; ``cnn_ref`` and ``indicators_ref`` (the default CNN
and the indicators reading each record against its reference, :mod:`ml.reference`) only on a
dataset with reference records;
``ceiling`` and ``cnn_ceiling`` are :mod:`datagen.release.ceiling`."""
REFERENCE_MODELS = ("indicators_ref", "cnn_ref")
"""The models of :data:`MODELS` that only a dataset with reference records has (card order)."""
METRICS = ("accuracy", "balanced_accuracy", "macro_f1", "healthy_auroc", "severity_spearman")
"""Test metrics in the results table (the last two ``None`` where undefined)."""
FAULT_METRICS = (
    "accuracy",
    "balanced_accuracy",
    "macro_f1",
    "fault_type_accuracy",
    "healthy_auroc",
    "severity_spearman",
)
"""Test metrics of a multi-fault release (:mod:`ml.fault_scores`): ``healthy_auroc`` ranks
faulty against healthy records and ``severity_spearman`` is the mean within-type correlation."""
BASELINE_DIR = "baselines"
CHANNEL = "accel_pinion_y"
RESULTS_SCHEMA = "gearbox-datagen/release-results/2"
SELECTION_WORDS = {
    "accuracy": "highest validation accuracy (ties to the lower loss)",
    "loss": "lowest validation loss",
}
"""How a run's ``select_on`` reads in the model descriptions."""
ENSEMBLE_RULE = "speed_gated"
"""How the release combines its two CNNs (:data:`ml.ensemble.RULES`; releases before 1.3.0
and 2.2.0 took the plain mean): outside the speeds it was trained on, the order-axis member
abstains."""


@dataclass(frozen=True, kw_only=True)
class BaselineBudget:
    """What the release's baselines may spend.

    Parameters
    ----------
    seeds : tuple of int
        Seeds of every model on every split set (>= 0, distinct, at least one).
    epochs : int
        Most CNN epochs; the weights of the epoch with the highest validation accuracy are kept
        (ties to the lower loss; :class:`ml.train.Hyperparameters`).
    patience : int
        Stop a CNN run after this many epochs without a higher validation accuracy.
    batch_size : int
        CNN batch size.
    threads : int
        Torch threads per CNN run (results depend on it; 1 is the reference).
    """

    seeds: tuple[int, ...] = SEEDS
    epochs: int = 40
    patience: int = 40
    batch_size: int = 32
    threads: int = 1

    def __post_init__(self) -> None:
        if (
            not isinstance(self.seeds, tuple)
            or not self.seeds
            or len(set(self.seeds)) != len(self.seeds)
        ):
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
    from joblib import Parallel, delayed

    from ml.baselines import indicator_table
    from ml.reference import has_references, reference_table

    root = Path(root)
    log = log or (lambda message: None)
    start = time.perf_counter()
    dataset = open_dataset(root)
    features = indicator_table(dataset, channel=CHANNEL)
    references = (
        reference_table(dataset, features, channel=CHANNEL)
        if has_references(dataset.metadata)
        else None
    )
    indicators_s = time.perf_counter() - start
    log(f"indicators of {len(features)} records in {indicators_s:.1f} s")
    fill_cache(root, cache_dir, jobs=jobs)
    tasks = [
        (name, kind, seed)
        for name in split_sets
        for kind in ("cnn", "forest")
        for seed in budget.seeds
    ]
    calls = (
        delayed(_run_one)(
            str(root),
            name,
            kind,
            seed,
            budget,
            str(cache_dir),
            (features, references) if kind == "forest" else None,
            reference=references is not None,
        )
        for name, kind, seed in tasks
    )
    runs, models, cnn_s, forest_s = [], {}, 0.0, 0.0
    with quiet_workers(jobs):
        for outcome in Parallel(return_as="generator_unordered")(calls):
            entries, described, seconds = outcome
            runs += entries
            models.update(described)
            if entries[0]["model"].startswith("cnn"):
                cnn_s += seconds
            else:
                forest_s += seconds
            for entry in entries:
                log(
                    f"{entry['split_set']} {entry['model']} seed {entry['seed']}: test accuracy "
                    f"{entry['accuracy']:.3f}, macro-F1 {entry['macro_f1']:.3f} "
                    f"({entry['fit_s']:.1f} s)"
                )
    runs.sort(key=lambda r: (split_sets.index(r["split_set"]), MODELS.index(r["model"]), r["seed"]))
    models["indicators"]["features"] = list(features.columns)
    if references is not None:
        models["indicators_ref"]["features"] = list(references.columns)
    timing = {
        "indicators": indicators_s,
        "cnn": cnn_s,
        "forest": forest_s,
        "baselines": time.perf_counter() - start,
    }
    return runs, {name: models[name] for name in MODELS if name in models}, timing


@contextlib.contextmanager
def quiet_workers(jobs: int) -> Iterator[None]:
    """joblib's loky backend with ``jobs`` single-threaded workers, without the warning it gives
    when it replaces a worker whose memory grew (a torch run) between tasks."""
    from joblib import parallel_config

    with (
        parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1),
        warnings.catch_warnings(),
    ):
        warnings.filterwarnings(
            "ignore", message="A worker stopped while some jobs", category=UserWarning
        )
        yield


def _run_one(
    root: str,
    split_set: str,
    kind: str,
    seed: int,
    budget: BaselineBudget,
    cache_dir: str,
    tables: tuple | None,
    *,
    reference: bool,
) -> tuple[list[dict], dict, float]:
    """The CNN runs (both members and their ensemble, and ``cnn_ref`` with ``reference``), or
    one forest-and-majority run on ``tables`` (the indicator table and the reference table or
    None), in a worker; their test scores."""
    if kind == "cnn":
        return _cnn_runs(Path(root), split_set, seed, budget, cache_dir, reference=reference)
    start = time.perf_counter()
    folder = Path(root) / BASELINE_DIR / split_set / f"{kind}-seed{seed}"
    from ml.baselines import run_baselines as fit_baselines

    results = fit_baselines(
        root,
        folder,
        channel=CHANNEL,
        split_set=split_set,
        seed=seed,
        overwrite=True,
        progress=False,
        features=tables[0],
        reference_features=tables[1],
    )
    seconds = time.perf_counter() - start
    names = [name for name in ("indicators", "indicators_ref", "majority") if name in results]
    entries = [entry_of(split_set, name, seed, results[name]["test"], seconds) for name in names]
    for entry in entries:
        if entry["model"] != "majority":
            entry.update(chosen_classifier(folder, entry["model"]))
    described = describe_indicators()
    if "indicators_ref" in results:
        described["indicators_ref"] = dict(described["indicators"])
    return entries, described, seconds


def cnn_members(channel: str = CHANNEL) -> dict[str, tuple[object, dict[str, object]]]:
    """The release's two CNNs by model name: (input transform, hyperparameter overrides).

    ``cnn`` is the default of :func:`ml.train.train` (:func:`ml.inputs.default_transform` on
    the frequency axis, turned by a random whole number of frames and trained on noisy copies
    of its records, :class:`ml.train.Hyperparameters`); ``cnn_order`` the same input on the
    order axis, unturned. ``cnn_ensemble`` combines their class probabilities by
    :data:`ENSEMBLE_RULE` (:mod:`ml.ensemble`).
    """
    from dataclasses import replace

    from ml.inputs import default_transform

    default = default_transform(channel)
    return {
        "cnn": (default, {}),
        "cnn_order": (replace(default, axis="order"), {"circular_shift": False}),
    }


def fill_cache(root: Path, cache_dir, members: dict | None = None, *, jobs: int = 1) -> None:
    """Compute the inputs of every CNN of ``members`` (default :func:`cnn_members`), and their
    noisy copies, into the shared cache in ``jobs`` processes before the runs start."""
    from ml.augment import noisy_copies
    from ml.data import open_data
    from ml.train import Hyperparameters

    for transform, overrides in (cnn_members() if members is None else members).values():
        spectrograms = open_data(root, transform=transform, cache_dir=cache_dir, jobs=jobs)
        augmentation = Hyperparameters(**overrides).noise_augmentation()
        if augmentation is not None:
            noisy_copies(spectrograms, augmentation, cache_dir, jobs=jobs)


def train_and_score(
    root: Path,
    split_set: str,
    seed: int,
    budget: BaselineBudget,
    cache_dir: str,
    model: str,
    member: tuple[object, dict[str, object]],
    folder: Path,
    reference: bool = False,
) -> tuple[dict, dict]:
    """Train CNN ``member`` (input transform, hyperparameter overrides) into ``folder`` within
    ``budget`` and score it once on ``test``; with ``reference``, reading each record against
    its reference (:func:`ml.train.train`).

    Returns its run entry (model name ``model``, with ``best_epoch`` and ``epochs_run``) and
    its ``models`` description.
    """
    transform, overrides = member
    from ml.evaluate import evaluate
    from ml.train import Hyperparameters, train

    began = time.perf_counter()
    hyperparameters = Hyperparameters(
        epochs=budget.epochs, patience=budget.patience, batch_size=budget.batch_size, **overrides
    )
    run = train(
        root,
        folder,
        transform=transform,
        hyperparameters=hyperparameters,
        seed=seed,
        split_set=split_set,
        threads=budget.threads,
        overwrite=True,
        progress=False,
        cache_dir=cache_dir,
        reference=reference,
    )
    metrics = evaluate(folder, root, split="test", threads=budget.threads, cache_dir=cache_dir)
    entry = entry_of(split_set, model, seed, metrics, time.perf_counter() - began)
    entry.update(best_epoch=run["best_epoch"], epochs_run=run["epochs_run"])
    described = {
        "class": run["model"]["class"],
        "n_parameters": run["model"]["n_parameters"],
        "hyperparameters": run["hyperparameters"],
        "input": run.get("input", "time"),
        "transform": run["transform"],
        "threads": budget.threads,
        "selection": SELECTION_WORDS[hyperparameters.select_on],
        **({"reference": True} if reference else {}),
    }
    return entry, described


def _cnn_runs(
    root: Path,
    split_set: str,
    seed: int,
    budget: BaselineBudget,
    cache_dir: str,
    *,
    reference: bool = False,
) -> tuple[list[dict], dict, float]:
    """Both CNNs of :func:`cnn_members` and their ensemble on one split set and seed (the
    ensemble's ``fit_s`` is the time of all three); with ``reference``, also ``cnn_ref``: the
    default CNN reading each record against its reference."""
    start = time.perf_counter()
    from ml.ensemble import RULES, evaluate_ensemble

    entries, described, folders = [], {}, []
    members = cnn_members()
    for model, member in members.items():
        folder = root / BASELINE_DIR / split_set / f"{model}-seed{seed}"
        where = (root, split_set, seed, budget, cache_dir)
        entry, described[model] = train_and_score(*where, model, member, folder)
        entries.append(entry)
        folders.append(folder)
    metrics = evaluate_ensemble(
        folders,
        root,
        out=root / BASELINE_DIR / split_set / f"cnn_ensemble-seed{seed}",
        split="test",
        rule=ENSEMBLE_RULE,
        threads=budget.threads,
        cache_dir=cache_dir,
    )
    seconds = time.perf_counter() - start
    entries.append(entry_of(split_set, "cnn_ensemble", seed, metrics, seconds))
    described["cnn_ensemble"] = {
        "members": list(members),
        "rule": RULES[ENSEMBLE_RULE],
        "rule_key": ENSEMBLE_RULE,
    }
    if reference:
        folder = root / BASELINE_DIR / split_set / f"cnn_ref-seed{seed}"
        where = (root, split_set, seed, budget, cache_dir)
        entry, described["cnn_ref"] = train_and_score(
            *where, "cnn_ref", members["cnn"], folder, reference=True
        )
        entries.append(entry)
    return entries, described, seconds


def describe_indicators() -> dict[str, dict]:
    """The ``models`` entries of the indicator and majority baselines."""
    from ml.baselines import CANDIDATES

    return {
        "indicators": {
            "selection": "per run, the candidate of highest validation accuracy "
            "(the chosen one is in each run's entry)",
            "candidates": [{"classifier": c, "parameters": p} for c, p in CANDIDATES],
        },
        "majority": {"rule": "the most frequent train class (lowest label on a tie)"},
    }


def chosen_classifier(folder: Path, model: str = "indicators") -> dict[str, object]:
    """``classifier`` and ``parameters`` that the indicator baseline ``model`` of the run in
    ``folder`` chose on validation."""
    info = json.loads((folder / "run.json").read_text(encoding="utf-8"))["baselines"]
    return {"classifier": info[model]["classifier"], "parameters": info[model]["parameters"]}


def entry_of(split_set: str, model: str, seed: int, metrics: dict, seconds: float) -> dict:
    """One ``runs`` entry of ``results.json``: the test metrics of one model, seed, split set."""
    entry = {
        "split_set": split_set,
        "model": model,
        "seed": seed,
        **{m: _number(metrics[m]) for m in (*METRICS, "severity_mae")},
        "recall_per_class": metrics["recall_per_class"],
        "per_regime": {name: group["accuracy"] for name, group in metrics["per_regime"].items()},
        "n_test": int(metrics["n_samples"]),
        "fit_s": round(seconds, 3),
    }
    if metrics.get("fault_type_accuracy") is not None:
        entry["fault_type_accuracy"] = float(metrics["fault_type_accuracy"])
        entry["severity_spearman_per_type"] = dict(metrics["severity_spearman_per_type"])
    return entry


def metrics_of(runs: list[dict]) -> tuple[str, ...]:
    """The table metrics of ``runs``: :data:`FAULT_METRICS` if they score fault types, else
    :data:`METRICS`."""
    return FAULT_METRICS if any("fault_type_accuracy" in r for r in runs) else METRICS


def _number(value: float | None) -> float | None:
    return None if value is None else float(value)


def summarise(runs: list[dict]) -> dict[str, dict[str, dict[str, dict]]]:
    """``{split set: {model: {metric: {"mean", "std", "values"}}}}`` over the seeds.

    ``std`` is the sample standard deviation (ddof 1), 0 for a single seed; both are over the
    defined values (a metric ``None`` in every run has mean and std ``None``). Besides the
    metrics of :func:`metrics_of`, ``per_regime`` gives ``{regime: mean test accuracy}``,
    ``recall_per_class`` ``{class: mean test recall}`` and, on a multi-fault dataset,
    ``severity_spearman_per_type`` ``{type: mean rho}`` (``None`` where no seed defines it).

    Examples
    --------
    >>> runs = [{"split_set": "iid", "model": "cnn", "seed": s, "accuracy": a,
    ...          "balanced_accuracy": a, "macro_f1": a} for s, a in ((41, 0.8), (42, 0.9))]
    >>> summarise(runs)["iid"]["cnn"]["accuracy"]["mean"]
    0.85
    """
    summary: dict = {}
    metrics = metrics_of(runs)
    for run in runs:
        models = summary.setdefault(run["split_set"], {})
        models.setdefault(run["model"], []).append(run)
    for split_set, models in summary.items():
        for model, group in models.items():
            models[model] = {}
            group = sorted(group, key=lambda g: g["seed"])
            for metric in metrics:
                values = [g.get(metric) for g in group]
                models[model][metric] = _spread(values)
            regimes = sorted({r for g in group for r in g.get("per_regime", {})})
            models[model]["per_regime"] = {
                r: round(float(np.mean([g["per_regime"][r] for g in group])), 6) for r in regimes
            }
            for key in ("recall_per_class", "severity_spearman_per_type"):
                if any(key in g for g in group):
                    models[model][key] = _mean_per_key([g.get(key, {}) for g in group])
    return summary


def _mean_per_key(dicts: list[dict]) -> dict[str, float | None]:
    """``{key: mean of its defined values}`` over ``dicts``, in first-seen key order."""
    keys = dict.fromkeys(k for d in dicts for k in d)
    means = {}
    for key in keys:
        values = [d[key] for d in dicts if d.get(key) is not None]
        means[key] = round(float(np.mean(values)), 6) if values else None
    return means


def _spread(values: list[float | None]) -> dict[str, object]:
    defined = [v for v in values if v is not None]
    if not defined:
        return {"mean": None, "std": None, "values": values}
    std = float(np.std(defined, ddof=1)) if len(defined) > 1 else 0.0
    return {"mean": round(float(np.mean(defined)), 6), "std": round(std, 6), "values": values}


def results_document(
    *,
    runs: list[dict],
    models: dict,
    timing: dict[str, float],
    budget: BaselineBudget,
    jobs: int,
    version: str,
    config_hash: str,
    content_hash: str,
    split_sets: tuple[str, ...],
    ceiling: dict | None = None,
) -> dict:
    """The ``results.json`` document (see the module docstring)."""
    ordered = sorted(
        runs, key=lambda r: (split_sets.index(r["split_set"]), MODELS.index(r["model"]), r["seed"])
    )
    return {
        "schema": RESULTS_SCHEMA,
        "version": version,
        "generator_version": datagen.__version__,
        "config_hash": config_hash,
        "content_hash": content_hash,
        "split_sets": list(split_sets),
        "seeds": list(budget.seeds),
        "metrics": list(metrics_of(ordered)),
        "budget": asdict(budget) | {"seeds": list(budget.seeds)},
        "models": models,
        "runs": ordered,
        "summary": summarise(ordered),
        "ceiling": ceiling,
        "timing_s": {key: round(value, 3) for key, value in timing.items()},
        "environment": environment(jobs),
    }


def environment(jobs: int) -> dict:
    """CPUs, worker count and library versions of a release's baseline runs."""
    import sklearn
    import torch

    return {
        "cpus": _cpus(),
        "jobs": jobs,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "torch": torch.__version__,
        "scikit_learn": sklearn.__version__,
    }


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
