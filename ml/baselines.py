"""Reference baselines beside the CNN: the majority class and a classic-indicator classifier.

Both fit on the ``train`` split and report on ``validation`` and ``test`` through
:mod:`ml.metrics`, so their metrics files have the CNN's format. The indicator baseline
computes :func:`datagen.analysis.indicators.condition_indicators` of every record after
angular resampling on the exact shaft angle (``2 pi`` times the trapezoidal running integral of
the ``speed_hz`` channel): raw-signal statistics, and the gear indicators of the
time-synchronous average with every mesh harmonic in the order bandwidth taken as meshing (FM0,
FM4, M6A, M8A, NA4, NB4, energy ratio, sideband level factor and energy ratio, per-tooth
residual energy, noise floors from the spread between revolutions), plus the mean speed and its
fluctuation read off the speed channel. A classifier from a small fixed grid of scikit-learn
histogram gradient boosting and random forests (:data:`CANDIDATES`) is fitted on ``train`` and
the one of highest ``validation`` accuracy kept. On a dataset with reference records a third
baseline, ``indicators_ref``, reads each record against its specimen's reference
(:func:`ml.reference.reference_table`), with the same choice of classifier. A baseline run
folder holds::

    RUN/run.json                                  dataset hash, split set, settings, versions
    RUN/majority/metrics-<split>.json, confusion-<split>.png, probabilities-<split>.npy
    RUN/indicators/metrics-<split>.json, confusion-<split>.png, probabilities-<split>.npy
    RUN/indicators_ref/...                        the same, with reference records only
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

import numpy as np
import pandas as pd
import sklearn
from sklearn.ensemble import HistGradientBoostingClassifier, RandomForestClassifier
from tqdm import tqdm

import datagen
from datagen.analysis.envelope import bearing_indicators
from datagen.analysis.indicators import condition_indicators
from datagen.dataset.reader import Dataset, open_dataset
from datagen.errors import ParameterError, require_int
from ml.data import dataset_hash, split_assignment, split_rows
from ml.fault_scores import fault_classes
from ml.metrics import compute_metrics, write_metrics
from ml.records import angle_records, check_channels
from ml.reference import has_references, reference_table
from ml.train import check_run_folder, clear_run_folder, write_json

__all__ = [
    "BASELINES",
    "CANDIDATES",
    "REFERENCE_BASELINE",
    "EVALUATION_SPLITS",
    "indicator_table",
    "run_baselines",
]

BASELINES = ("majority", "indicators")
REFERENCE_BASELINE = "indicators_ref"
"""The baseline that reads a record against its reference (datasets with reference records)."""
EVALUATION_SPLITS = ("validation", "test")
_CLASSIFIERS = {
    "sklearn.ensemble.HistGradientBoostingClassifier": HistGradientBoostingClassifier,
    "sklearn.ensemble.RandomForestClassifier": RandomForestClassifier,
}
CANDIDATES: tuple[tuple[str, dict[str, object]], ...] = (
    *(
        (
            "sklearn.ensemble.HistGradientBoostingClassifier",
            {
                "learning_rate": rate,
                "max_leaf_nodes": leaves,
                "max_iter": 300,
                "l2_regularization": 1.0,
            },
        )
        for rate in (0.05, 0.1)
        for leaves in (15, 31)
    ),
    *(
        (
            "sklearn.ensemble.RandomForestClassifier",
            {"n_estimators": 300, "min_samples_leaf": leaf, "max_features": share, "n_jobs": 1},
        )
        for leaf in (1, 5)
        for share in ("sqrt", 0.5)
    ),
)
"""The indicator classifiers tried, ``(class, parameters)``; the one of best validation accuracy
is kept (the first on a tie, and the first when there is no validation split). Each is seeded
with the run's ``seed`` and uses one core."""


def run_baselines(
    data: str | os.PathLike,
    out: str | os.PathLike,
    *,
    channel: str = "accel_pinion_y",
    split_set: str | None = None,
    seed: int = 0,
    overwrite: bool = False,
    progress: bool = True,
    features: pd.DataFrame | None = None,
    angle_source: str = "speed",
    reference_features: pd.DataFrame | None = None,
    reference: bool = True,
) -> dict[str, dict[str, dict[str, object]]]:
    """Fit the baselines on ``train``; write and return their metrics per split.

    Parameters
    ----------
    data : path-like
        Built dataset folder, with ``channel`` and the ``speed_hz`` channel.
    out : path-like
        Run folder; refused if it already holds a run, unless ``overwrite``.
    channel : str
        Vibration channel the indicators are computed on.
    split_set : str, optional
        A split set in ``data/splits/`` instead of the ``split`` column.
    seed : int
        ``random_state`` of every candidate classifier (>= 0).
    overwrite : bool
        Replace a run already in ``out``.
    progress : bool
        Show a progress bar over records while computing indicators.
    features : DataFrame, optional
        :func:`indicator_table` of this dataset and ``channel``, computed once and reused for
        several split sets or seeds (its rows must be those of the dataset's metadata).
    angle_source : str
        Where the shaft angle comes from: ``"speed"`` (the exact ``speed_hz`` channel) or
        ``"tacho"`` (the pulse train, as a test rig records it).
    reference_features : DataFrame, optional
        :func:`ml.reference.reference_table` of this dataset, computed once and reused (only
        for a dataset with reference records).
    reference : bool
        Fit :data:`REFERENCE_BASELINE` where the dataset has reference records (False: the
        single-record baselines only, as the noise-free ceiling needs).

    Returns
    -------
    dict
        ``{baseline: {split: metrics}}`` for :data:`BASELINES` (and
        :data:`REFERENCE_BASELINE` on a dataset with reference records) and the present
        :data:`EVALUATION_SPLITS`. Each entry also holds ``probabilities``, the class
        probabilities of the split's rows (shape ``(n_rows, n_classes)``, rows in
        :func:`~ml.data.split_rows` order), which the run folder keeps as
        ``probabilities-<split>.npy``; they are not part of the metrics file.
    """
    out, data = Path(out), Path(data)
    require_int("seed", seed, 0)
    check_run_folder(out, overwrite=overwrite)
    if not (data / "manifest.json").is_file():
        raise ParameterError("data", str(data), "a dataset folder holding manifest.json")
    dataset = open_dataset(data)
    check_channels(dataset, channel, angle_source)
    assignment = split_assignment(dataset, split_set)
    train_rows = split_rows(dataset.metadata, assignment, "train")
    splits = [s for s in EVALUATION_SPLITS if s in assignment]
    data_hash = dataset_hash(data)
    if features is None:
        features = indicator_table(
            dataset, channel=channel, progress=progress, angle_source=angle_source
        )
    elif len(features) != len(dataset.metadata):
        raise ParameterError(
            "features", f"{len(features)} rows", f"the {len(dataset.metadata)} rows of {data}"
        )
    labels = dataset.metadata["label"].to_numpy()
    class_names = list(dataset.file_metadata["class_names"])
    classes = fault_classes(dataset.metadata, len(class_names))

    validation_rows = (
        split_rows(dataset.metadata, assignment, "validation")
        if "validation" in assignment
        else None
    )
    classifier, chosen, tried = _select_classifier(
        features.to_numpy(), labels, train_rows, validation_rows, seed=seed
    )
    names, described = BASELINES, {}
    if reference and has_references(dataset.metadata):
        if reference_features is None:
            reference_features = reference_table(
                dataset, features, channel=channel, angle_source=angle_source
            )
        reference_classifier, reference_chosen, reference_tried = _select_classifier(
            reference_features.to_numpy(), labels, train_rows, validation_rows, seed=seed
        )
        names = (*BASELINES, REFERENCE_BASELINE)
        described[REFERENCE_BASELINE] = _description(
            reference_features, reference_chosen, reference_tried
        )
    # the most frequent training class; the lowest label on a tie
    majority = int(np.bincount(labels[train_rows], minlength=len(class_names)).argmax())
    one_hot = np.eye(len(class_names))[majority]
    probability = {
        "majority": lambda rows: np.tile(one_hot, (len(rows), 1)),
        "indicators": lambda rows: _class_probabilities(
            classifier, features.iloc[rows].to_numpy(), len(class_names)
        ),
        REFERENCE_BASELINE: lambda rows: _class_probabilities(
            reference_classifier, reference_features.iloc[rows].to_numpy(), len(class_names)
        ),
    }

    clear_run_folder(out)
    results = {}
    for name in names:
        results[name] = {}
        for split in splits:
            rows = split_rows(dataset.metadata, assignment, split)
            probabilities = probability[name](rows)
            metrics = compute_metrics(
                labels[rows],
                probabilities.argmax(axis=1),
                class_names=class_names,
                metadata=dataset.metadata.iloc[rows],
                probabilities=probabilities,
                fault_classes=classes,
            )
            document = {"model": name, "dataset_hash": data_hash, "split_set": split_set, **metrics}
            write_metrics(out / name, split, document)
            np.save(out / name / f"probabilities-{split}.npy", probabilities)
            results[name][split] = {"split": split, **document, "probabilities": probabilities}
    write_json(
        out / "run.json",
        {
            "kind": "baseline",
            "dataset_hash": data_hash,
            "data": str(data.resolve()),
            "config_hash": dataset.file_metadata.get("config_hash"),
            "split_set": split_set,
            "split_sizes": {
                s: int((assignment == s).sum()) for s in sorted(set(assignment.tolist()) - {""})
            },
            "class_names": class_names,
            "channel": channel,
            "baselines": {
                "majority": {"class": majority},
                "indicators": _description(features, chosen, tried),
                **described,
            },
            "seed": seed,
            "versions": _versions(dataset.file_metadata),
        },
    )
    return results


def _description(features: pd.DataFrame, chosen: tuple, tried: list[dict]) -> dict[str, object]:
    """How an indicator baseline was fitted, for ``run.json``."""
    return {
        "features": list(features.columns),
        "classifier": chosen[0],
        "parameters": chosen[1],
        "selection": "highest validation accuracy",
        "candidates": tried,
    }


def indicator_table(
    dataset: Dataset, *, channel: str, progress: bool = False, angle_source: str = "speed"
) -> pd.DataFrame:
    """Condition indicators and operating condition of every row of ``dataset.metadata``.

    One row per metadata row, same order, one column per feature: the
    :func:`~datagen.analysis.indicators.condition_indicators` of ``channel`` and what a user
    reads off the angle source, ``speed_mean_hz`` and ``speed_fluctuation`` (its standard
    deviation over its mean). No label or crack column enters. The shaft angle and speed of each
    record are :func:`datagen.analysis.tacho_tracking.record_angle` and ``record_speed`` of
    ``angle_source``'s channel: the exact ``speed_hz``, or the ``tacho`` pulses (N per
    revolution from the file metadata); ``mesh_order`` (the pinion tooth count) and ``fs_hz``
    come from the file metadata. A dataset with bearing classes (``bearings`` in its file
    metadata) adds :func:`~datagen.analysis.envelope.bearing_indicators`: envelope levels at
    each bearing's defect orders and the spectral kurtosis.
    """
    fs_hz = float(dataset.file_metadata["fs_hz"])
    mesh_order = int(dataset.file_metadata["mesh_order"])
    bearings = dataset.file_metadata.get("bearings")
    rows = []
    bar = tqdm(total=len(dataset.metadata), desc="indicators", unit="record", disable=not progress)
    for record in angle_records(dataset, channel=channel, angle_source=angle_source):
        x, angle = record.signal, record.angle
        row = condition_indicators(x, fs_hz, angle, mesh_order=mesh_order)
        if bearings:
            row.update(bearing_indicators(x, fs_hz, angle, bearings))
        mean_speed = float(record.speed.mean())
        row.update(
            speed_mean_hz=mean_speed, speed_fluctuation=float(record.speed.std()) / mean_speed
        )
        rows.append(row)
        bar.update()
    bar.close()
    return pd.DataFrame(rows)


def _select_classifier(
    x: np.ndarray,
    labels: np.ndarray,
    train_rows: np.ndarray,
    validation_rows: np.ndarray | None,
    *,
    seed: int,
) -> tuple[object, tuple[str, dict[str, object]], list[dict[str, object]]]:
    """Fit every :data:`CANDIDATES` entry on ``train``; keep the best on ``validation``.

    Returns the fitted classifier, its ``(class, parameters)`` and, per candidate, its class,
    parameters and validation accuracy (``None`` without a validation split, when only the
    first candidate is fitted).
    """
    candidates = (
        CANDIDATES if validation_rows is not None and validation_rows.size else CANDIDATES[:1]
    )
    best, tried = None, []
    for name, parameters in candidates:
        model = _CLASSIFIERS[name](**parameters, random_state=seed)
        model.fit(x[train_rows], labels[train_rows])
        accuracy = (
            None
            if len(candidates) == 1
            else float(np.mean(model.predict(x[validation_rows]) == labels[validation_rows]))
        )
        tried.append(
            {"classifier": name, "parameters": parameters, "validation_accuracy": accuracy}
        )
        if best is None or (accuracy is not None and accuracy > best[0]):
            best = (accuracy, model, (name, parameters))
    return best[1], best[2], tried


def _class_probabilities(model, x: np.ndarray, n_classes: int) -> np.ndarray:
    """``model.predict_proba(x)`` spread onto all ``n_classes`` columns (absent classes 0)."""
    probabilities = np.zeros((len(x), n_classes))
    probabilities[:, model.classes_.astype(int)] = model.predict_proba(x)
    return probabilities


def _versions(file_metadata: dict[str, object]) -> dict[str, object]:
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scikit_learn": sklearn.__version__,
        "gearbox_datagen": datagen.__version__,
        "dataset_generator": file_metadata.get("generator_version"),
    }
