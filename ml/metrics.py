"""Classification metrics and the metrics file shared by the CNN and the baselines.

:func:`compute_metrics` turns labels and predictions into accuracy, balanced accuracy,
macro-F1, recall per class, the confusion matrix, the mean absolute error in severity classes,
accuracy per operating-condition bin and per regime, and the detection and ordinal scores of
:mod:`ml.ordinal` (AUROC of healthy against cracked, Spearman correlation of the predicted
severity with ``crack_ratio``); :func:`write_metrics` writes them to ``<folder>/metrics-<split>.json``
with the confusion matrix drawn to ``<folder>/confusion-<split>.png``; :func:`format_table`
renders them for the terminal. Every model reports through these three functions, so every
metrics file has the same keys.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from datagen.dataset.files import atomic_write_bytes, atomic_write_text
from ml.fault_scores import (
    FaultClasses,
    fault_type_accuracy,
    faulty_auroc,
    severity_spearman_per_type,
)
from ml.ordinal import (
    accuracy_per_group,
    crack_score,
    healthy_auroc,
    predicted_severity,
    severity_spearman,
)

__all__ = [
    "CONDITIONS",
    "N_CONDITION_BINS",
    "compute_metrics",
    "condition_bins",
    "format_table",
    "pyplot",
    "save_png",
    "write_metrics",
]

CONDITIONS = ("fluctuation", "snr_db", "mean_speed_hz")
"""Metadata columns that the accuracy is broken down by."""
N_CONDITION_BINS = 4
"""Equal-count bins per condition; a condition with this many distinct values or fewer gets
one bin per value."""


def compute_metrics(
    labels: np.ndarray,
    predictions: np.ndarray,
    *,
    class_names: list[str],
    metadata: pd.DataFrame,
    probabilities: np.ndarray | None = None,
    fault_classes: FaultClasses | None = None,
) -> dict[str, object]:
    """Metrics of predicted against true class indices.

    Parameters
    ----------
    labels, predictions : array_like of int, shape (n,)
        True and predicted classes, in ``[0, len(class_names))``.
    class_names : list of str
        Name of each class, by index.
    metadata : DataFrame
        The ``n`` rows' scalar columns; those of :data:`CONDITIONS` present are binned,
        ``regime`` groups and ``crack_ratio`` feeds the detection and ordinal scores.
    probabilities : array_like, shape (n, len(class_names)), optional
        Predicted class probabilities; the scores of :mod:`ml.ordinal` use them when given
        (class 0 is the healthy class), else the predicted class.
    fault_classes : FaultClasses, optional
        The fault type and severity of every class of a multi-fault dataset
        (:func:`ml.fault_scores.fault_classes`); the scores then follow :mod:`ml.fault_scores`.

    Returns
    -------
    dict
        ``n_samples``; ``accuracy``; ``balanced_accuracy`` (mean recall over the classes
        present in ``labels``); ``macro_f1`` (mean F1 over the classes present in ``labels``
        or ``predictions``, an F1 with no true positive being 0); ``severity_mae`` (mean
        ``|prediction - label|`` in classes); ``class_names``; ``confusion_matrix`` (rows
        true, columns predicted); ``recall_per_class`` (class name -> recall, ``None`` for a
        class absent from ``labels``); ``per_condition`` (condition -> list of bins, each with
        ``bin``, ``low``, ``high``, ``n_samples`` and ``accuracy``); ``per_regime`` (regime ->
        ``n_samples``, ``accuracy``; empty without a ``regime`` column); ``healthy_auroc`` and
        ``severity_spearman`` (``None`` where undefined or without ``crack_ratio``). With
        ``fault_classes``: ``fault_type_accuracy``, ``healthy_auroc`` of faulty against
        healthy rows, ``severity_spearman_per_type`` and ``severity_spearman`` their mean over
        the defined types; else ``fault_type_accuracy`` is ``None`` and
        ``severity_spearman_per_type`` empty.

    Examples
    --------
    >>> m = compute_metrics([0, 0, 1, 2], [0, 1, 1, 1], class_names=["a", "b", "c"],
    ...                     metadata=pd.DataFrame(index=range(4)))
    >>> m["accuracy"], m["balanced_accuracy"], m["severity_mae"], m["confusion_matrix"]
    (0.5, 0.5, 0.5, [[1, 1, 0], [0, 1, 0], [0, 1, 0]])
    """
    labels, predictions = np.asarray(labels, dtype=int), np.asarray(predictions, dtype=int)
    n_classes = len(class_names)
    if labels.shape != predictions.shape or labels.ndim != 1 or len(labels) != len(metadata):
        raise ValueError(
            f"labels {labels.shape}, predictions {predictions.shape} and metadata "
            f"({len(metadata)} rows) must have one entry per sample"
        )
    for name, values in (("labels", labels), ("predictions", predictions)):
        if values.size and (values.min() < 0 or values.max() >= n_classes):
            raise ValueError(f"{name}: must be class indices in [0, {n_classes - 1}]")
    confusion = np.zeros((n_classes, n_classes), dtype=np.int64)
    np.add.at(confusion, (labels, predictions), 1)
    hits = np.diag(confusion).astype(float)
    support, predicted = confusion.sum(axis=1), confusion.sum(axis=0)
    recall = np.divide(hits, support, out=np.zeros(n_classes), where=support > 0)
    precision = np.divide(hits, predicted, out=np.zeros(n_classes), where=predicted > 0)
    f1 = np.divide(
        2 * precision * recall,
        precision + recall,
        out=np.zeros(n_classes),
        where=precision + recall > 0,
    )
    correct = labels == predictions
    if probabilities is not None:
        probabilities = np.asarray(probabilities, dtype=float)
        if probabilities.shape != (len(labels), n_classes):
            raise ValueError(
                f"probabilities {probabilities.shape} must have shape ({len(labels)}, {n_classes})"
            )
    scores = (
        _crack_scores(predictions, probabilities, metadata)
        if fault_classes is None
        else _fault_scores(labels, predictions, probabilities, metadata, fault_classes)
    )
    return {
        "n_samples": int(len(labels)),
        "accuracy": float(correct.mean()),
        "balanced_accuracy": float(recall[support > 0].mean()),
        "macro_f1": float(f1[(support > 0) | (predicted > 0)].mean()),
        "severity_mae": float(np.abs(predictions - labels).mean()),
        "class_names": list(class_names),
        "confusion_matrix": confusion.tolist(),
        "recall_per_class": {
            name: (float(r) if n else None) for name, r, n in zip(class_names, recall, support)
        },
        "per_condition": {
            column: _accuracy_by_bin(metadata[column].to_numpy(float), correct)
            for column in CONDITIONS
            if column in metadata
        },
        "per_regime": (
            accuracy_per_group(metadata["regime"].to_numpy(), correct)
            if "regime" in metadata
            else {}
        ),
        **scores,
    }


def _crack_scores(predictions, probabilities, metadata) -> dict[str, object]:
    """Detection and ordinal scores of a crack dataset (:mod:`ml.ordinal`)."""
    if "crack_ratio" not in metadata:
        return {
            "healthy_auroc": None,
            "severity_spearman": None,
            "fault_type_accuracy": None,
            "severity_spearman_per_type": {},
        }
    ratio = metadata["crack_ratio"].to_numpy(float)
    return {
        "healthy_auroc": healthy_auroc(ratio, crack_score(predictions, probabilities)),
        "severity_spearman": severity_spearman(
            ratio, predicted_severity(predictions, probabilities)
        ),
        "fault_type_accuracy": None,
        "severity_spearman_per_type": {},
    }


def _fault_scores(labels, predictions, probabilities, metadata, classes) -> dict[str, object]:
    """Fault-type, detection and within-type severity scores (:mod:`ml.fault_scores`)."""
    per_type = severity_spearman_per_type(
        labels, predictions, probabilities, metadata["fault_severity"].to_numpy(float), classes
    )
    defined = [rho for rho in per_type.values() if rho is not None]
    return {
        "healthy_auroc": faulty_auroc(labels, predictions, probabilities, classes),
        "severity_spearman": float(np.mean(defined)) if defined else None,
        "fault_type_accuracy": fault_type_accuracy(labels, predictions, classes),
        "severity_spearman_per_type": per_type,
    }


def condition_bins(values: np.ndarray, *, n_bins: int = N_CONDITION_BINS) -> list[dict]:
    """Bins of a condition column: one per value if few, else equal-count (quantile) bins.

    Each bin is ``{"bin": label, "low": low, "high": high, "mask": bool array}``; bins are
    ``[low, high)`` but the last includes ``high``. NaN values (for ``snr_db``: noise-free)
    form a bin of their own, ``"none"`` with no limits.

    Examples
    --------
    >>> [b["bin"] for b in condition_bins(np.array([10.0, 20.0, np.nan, 10.0]))]
    ['10', '20', 'none']
    >>> [b["bin"] for b in condition_bins(np.arange(8.0), n_bins=2)]
    ['[0, 3.5)', '[3.5, 7]']
    """
    values = np.asarray(values, dtype=float)
    finite = np.isfinite(values)
    distinct = np.unique(values[finite])
    bins = []
    if len(distinct) <= n_bins:
        bins = [
            {"bin": f"{v:g}", "low": float(v), "high": float(v), "mask": values == v}
            for v in distinct
        ]
    else:
        edges = np.unique(np.quantile(values[finite], np.linspace(0.0, 1.0, n_bins + 1)))
        for i, (low, high) in enumerate(zip(edges[:-1], edges[1:])):
            last = i == len(edges) - 2
            mask = finite & (values >= low) & ((values <= high) if last else (values < high))
            bins.append(
                {
                    "bin": f"[{low:.3g}, {high:.3g}{']' if last else ')'}",
                    "low": float(low),
                    "high": float(high),
                    "mask": mask,
                }
            )
    if not finite.all():
        bins.append({"bin": "none", "low": None, "high": None, "mask": ~finite})
    return bins


def write_metrics(folder: str | os.PathLike, split: str, metrics: dict[str, object]) -> Path:
    """Write ``metrics-<split>.json`` and ``confusion-<split>.png`` into ``folder``, atomically.

    ``metrics`` is the dict of :func:`compute_metrics` plus identifying keys (``model``,
    ``dataset_hash``, ...); ``split`` is added. Returns the JSON path.
    """
    folder = Path(folder)
    document = {"split": split, **metrics}
    path = atomic_write_text(
        folder / f"metrics-{split}.json",
        json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n",
    )
    save_png(_confusion_figure(document), folder / f"confusion-{split}.png")
    return path


def format_table(metrics: dict[str, object]) -> str:
    """The metrics of :func:`write_metrics` as a plain-text table."""
    names = metrics["class_names"]
    width = max(8, *(len(n) for n in names))
    lines = [
        f"{metrics.get('model', 'model')} on {metrics.get('split', '?')} "
        f"({metrics['n_samples']} samples)",
        f"  accuracy {metrics['accuracy']:.4f}   balanced accuracy "
        f"{metrics['balanced_accuracy']:.4f}   macro-F1 {metrics['macro_f1']:.4f}   "
        f"severity MAE {metrics['severity_mae']:.4f} classes",
        _ordinal_line(metrics),
        "  recall per class: "
        + ", ".join(
            f"{name} {_score(r)}" for name, r in metrics.get("recall_per_class", {}).items()
        ),
        "  confusion matrix (rows true, columns predicted):",
        "  " + " " * width + "".join(f" {n:>{width}}" for n in names),
    ]
    lines += [
        "  " + f"{name:<{width}}" + "".join(f" {c:>{width}d}" for c in row)
        for name, row in zip(names, metrics["confusion_matrix"])
    ]
    lines.append("  accuracy by condition:")
    for column, bins in metrics["per_condition"].items():
        lines += [
            f"    {column:<14} {b['bin']:<18} n={b['n_samples']:<6d} {b['accuracy']:.4f}"
            for b in bins
        ]
    lines += [
        f"    regime {name:<18} n={g['n_samples']:<6d} {g['accuracy']:.4f}"
        for name, g in metrics.get("per_regime", {}).items()
    ]
    return "\n".join(lines)


def _ordinal_line(metrics: dict[str, object]) -> str:
    """The detection and severity scores of :func:`format_table`, worded for the dataset."""
    if metrics.get("fault_type_accuracy") is None:
        return (
            f"  AUROC healthy vs cracked {_score(metrics.get('healthy_auroc'))}   Spearman "
            f"severity vs crack ratio {_score(metrics.get('severity_spearman'))}"
        )
    per_type = metrics.get("severity_spearman_per_type", {})
    return (
        f"  fault-type accuracy {_score(metrics['fault_type_accuracy'])}   AUROC healthy vs "
        f"faulty {_score(metrics.get('healthy_auroc'))}\n  Spearman severity within type: "
        + ", ".join(f"{kind} {_score(rho)}" for kind, rho in per_type.items())
    )


def _score(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.4f}"


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: str | os.PathLike) -> Path:
    """Save a matplotlib figure to ``path`` as PNG atomically and close it."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    pyplot().close(fig)
    return atomic_write_bytes(path, buffer.getvalue())


def _accuracy_by_bin(values: np.ndarray, correct: np.ndarray) -> list[dict[str, object]]:
    return [
        {
            "bin": b["bin"],
            "low": b["low"],
            "high": b["high"],
            "n_samples": int(b["mask"].sum()),
            "accuracy": float(correct[b["mask"]].mean()),
        }
        for b in condition_bins(values)
        if b["mask"].any()
    ]


def _confusion_figure(metrics: dict[str, object]):
    plt = pyplot()
    matrix = np.asarray(metrics["confusion_matrix"])
    names = metrics["class_names"]
    size = 2.0 + 0.7 * len(names)
    fig, ax = plt.subplots(figsize=(size + 1.0, size), constrained_layout=True)
    image = ax.imshow(matrix, cmap="Blues", vmin=0)
    fig.colorbar(image, ax=ax, label="samples")
    for (i, j), count in np.ndenumerate(matrix):
        dark = count > 0.5 * max(1, matrix.max())
        ax.text(j, i, str(count), ha="center", va="center", color="white" if dark else "black")
    ticks = range(len(names))
    ax.set_xticks(ticks, names, rotation=45, ha="right")
    ax.set_yticks(ticks, names)
    ax.set_xlabel("predicted class")
    ax.set_ylabel("true class")
    ax.set_title(
        f"{metrics.get('model', 'model')} on {metrics['split']}: accuracy {metrics['accuracy']:.3f}"
    )
    return fig
