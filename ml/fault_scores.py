"""Scores of a multi-fault dataset: fault type with severity aside, and severity within a type.

A dataset whose rows carry a ``fault`` column (:mod:`datagen.dataset.fault_rows`) has classes
that are a fault type at a severity: ``spall_small`` and ``spall_large`` are both of type
``spall``, a compound class is of type ``spall+bearing_outer``. A diagnosis user asks three
questions of such a model beside its accuracy, answered here from the classes'
:class:`FaultClasses`:

* *Which fault is it?* :func:`fault_type_accuracy` counts a prediction right when the predicted
  class has the true row's fault type, whatever its severity.
* *Is anything wrong at all?* :func:`faulty_auroc` is the AUROC of faulty against healthy
  rows, scored by the probability of the non-healthy classes.
* *Does the predicted severity follow the fault?* :func:`severity_spearman_per_type` is, for
  each type with two or more classes, Spearman's rank correlation of the true
  ``fault_severity`` with the predicted severity *within that type*: the classes' mean
  ``fault_severity`` weighted by the class probabilities renormalised over the type's classes
  (a model that puts no probability on the type has no severity for that row, which is left
  out).

Both scores are those of :mod:`ml.ordinal` (whose docstring gives their references) on the
fault types' rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ml.ordinal import healthy_auroc, severity_spearman

__all__ = [
    "HEALTHY",
    "FaultClasses",
    "fault_classes",
    "fault_type_accuracy",
    "faulty_auroc",
    "severity_spearman_per_type",
]

HEALTHY = "healthy"
"""The fault type of a class without a fault."""


@dataclass(frozen=True)
class FaultClasses:
    """The fault type and the mean ``fault_severity`` of every class, by class index."""

    types: tuple[str, ...]
    severity: tuple[float, ...]

    def type_of(self, classes: np.ndarray) -> np.ndarray:
        """The fault type of each class index in ``classes``."""
        return np.asarray(self.types, dtype=object)[np.asarray(classes, dtype=int)]


def fault_classes(metadata: pd.DataFrame, n_classes: int) -> FaultClasses | None:
    """The :class:`FaultClasses` of a dataset from the ``label``, ``fault`` and
    ``fault_severity`` columns of all its rows; ``None`` without a ``fault`` column.

    Raises
    ------
    ValueError
        If a class has rows of two fault types or no rows at all.

    Examples
    --------
    >>> rows = pd.DataFrame({"label": [0, 1, 1, 2], "fault": ["healthy", "spall", "spall", "spall"],
    ...                      "fault_severity": [0.0, 0.3, 0.5, 0.8]})
    >>> fault_classes(rows, 3)
    FaultClasses(types=('healthy', 'spall', 'spall'), severity=(0.0, 0.4, 0.8))
    """
    if "fault" not in metadata:
        return None
    types, severity = [], []
    for label in range(n_classes):
        rows = metadata[metadata["label"] == label]
        kinds = sorted(set(rows["fault"].astype(str)))
        if len(kinds) != 1:
            raise ValueError(f"class {label}: rows of fault types {kinds}, expected exactly one")
        types.append(kinds[0])
        severity.append(float(rows["fault_severity"].mean()))
    return FaultClasses(tuple(types), tuple(severity))


def fault_type_accuracy(
    labels: np.ndarray, predictions: np.ndarray, classes: FaultClasses
) -> float:
    """Share of rows whose predicted class has the true class's fault type.

    Examples
    --------
    >>> c = FaultClasses(("healthy", "spall", "spall"), (0.0, 0.4, 0.8))
    >>> fault_type_accuracy(np.array([1, 2, 0]), np.array([2, 2, 1]), c)
    0.6666666666666666
    """
    return float(np.mean(classes.type_of(labels) == classes.type_of(predictions)))


def faulty_auroc(
    labels: np.ndarray,
    predictions: np.ndarray,
    probabilities: np.ndarray | None,
    classes: FaultClasses,
) -> float | None:
    """AUROC of faulty against healthy rows, scored by ``1 - p(healthy classes)`` (without
    probabilities: 1 where a faulty class is predicted); ``None`` unless both are present.

    Examples
    --------
    >>> c = FaultClasses(("healthy", "spall"), (0.0, 0.5))
    >>> faulty_auroc(np.array([0, 1]), np.array([0, 1]), np.array([[0.7, 0.3], [0.4, 0.6]]), c)
    1.0
    """
    healthy = np.asarray(classes.types) == HEALTHY
    truth = (~healthy[np.asarray(labels, dtype=int)]).astype(float)
    if probabilities is None:
        score = (~healthy[np.asarray(predictions, dtype=int)]).astype(float)
    else:
        score = 1.0 - np.asarray(probabilities, dtype=float)[:, healthy].sum(axis=1)
    return healthy_auroc(truth, score)


def severity_spearman_per_type(
    labels: np.ndarray,
    predictions: np.ndarray,
    probabilities: np.ndarray | None,
    fault_severity: np.ndarray,
    classes: FaultClasses,
) -> dict[str, float | None]:
    """``{type: Spearman rho}`` of the true ``fault_severity`` with the predicted severity
    within the type, for every type with two or more classes and rows (see the module
    docstring); ``None`` where undefined.

    Without probabilities the predicted class stands for them (one-hot).

    Examples
    --------
    >>> c = FaultClasses(("healthy", "spall", "spall"), (0.0, 0.4, 0.8))
    >>> p = np.array([[0, 0.9, 0.1], [0, 0.2, 0.8], [0, 0.6, 0.4], [1.0, 0, 0]])
    >>> severity_spearman_per_type(np.array([1, 2, 1, 2]), p.argmax(1), p,
    ...                            np.array([0.3, 0.9, 0.5, 0.7]), c)
    {'spall': 1.0}
    """
    labels, predictions = np.asarray(labels, dtype=int), np.asarray(predictions, dtype=int)
    n = len(classes.types)
    p = np.eye(n)[predictions] if probabilities is None else np.asarray(probabilities, dtype=float)
    true_types = classes.type_of(labels)
    class_types = np.asarray(classes.types, dtype=object)
    severity = np.asarray(classes.severity, dtype=float)
    scores: dict[str, float | None] = {}
    for kind in dict.fromkeys(classes.types):
        members = class_types == kind
        if members.sum() < 2 or kind == HEALTHY:
            continue
        rows = true_types == kind
        weight = p[rows][:, members].sum(axis=1)
        keep = weight > 0.0
        if not rows.any() or keep.sum() < 2:
            scores[kind] = None
            continue
        predicted = (p[rows][:, members] @ severity[members])[keep] / weight[keep]
        scores[kind] = severity_spearman(np.asarray(fault_severity)[rows][keep], predicted)
    return scores
