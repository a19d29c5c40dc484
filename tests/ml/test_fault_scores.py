"""Scores of a multi-fault dataset: fault type, faulty against healthy, severity within a type."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ml.fault_scores import (
    FaultClasses,
    fault_classes,
    fault_type_accuracy,
    faulty_auroc,
    severity_spearman_per_type,
)
from ml.metrics import compute_metrics

CLASSES = FaultClasses(
    types=("healthy", "spall", "spall", "bearing_outer", "bearing_outer"),
    severity=(0.0, 0.4, 0.8, 0.4, 0.8),
)
NAMES = ["healthy", "spall_small", "spall_large", "outer_small", "outer_large"]


def _rows(labels, severity):
    return pd.DataFrame(
        {
            "label": labels,
            "fault": [CLASSES.types[k] for k in labels],
            "fault_severity": severity,
        }
    )


def test_fault_classes_read_type_and_mean_severity_of_every_class():
    rows = _rows([0, 1, 1, 2, 3, 4], [0.0, 0.3, 0.5, 0.8, 0.4, 0.8])
    assert fault_classes(rows, 5) == CLASSES
    assert fault_classes(rows.drop(columns="fault"), 5) is None


def test_a_class_with_two_fault_types_is_refused_by_label():
    rows = _rows([0, 1, 1], [0.0, 0.3, 0.5])
    rows.loc[2, "fault"] = "pitting"
    with pytest.raises(ValueError, match=r"class 1: rows of fault types \['pitting', 'spall'\]"):
        fault_classes(rows, 2)
    with pytest.raises(ValueError, match=r"class 2: rows of fault types \[\]"):
        fault_classes(rows.iloc[:2], 3)


def test_fault_type_accuracy_forgives_the_severity_but_not_the_type():
    labels = np.array([1, 2, 3, 4, 0])
    assert fault_type_accuracy(labels, np.array([2, 1, 4, 3, 0]), CLASSES) == 1.0
    assert fault_type_accuracy(labels, np.array([3, 4, 1, 2, 1]), CLASSES) == 0.0
    assert fault_type_accuracy(labels, np.array([1, 1, 1, 1, 1]), CLASSES) == pytest.approx(0.4)


def test_faulty_auroc_ranks_by_the_probability_of_every_non_healthy_class():
    labels = np.array([0, 0, 1, 3])
    p = np.array(
        [
            [0.6, 0.1, 0.1, 0.1, 0.1],
            [0.5, 0.2, 0.0, 0.3, 0.0],
            [0.1, 0.1, 0.1, 0.6, 0.1],  # right type aside, surely faulty
            [0.4, 0.0, 0.0, 0.0, 0.6],
        ]
    )
    assert faulty_auroc(labels, p.argmax(1), p, CLASSES) == 1.0
    inverted = p.copy()
    inverted[:, 0] = 1.0 - p[:, 0]
    assert faulty_auroc(labels, inverted.argmax(1), inverted, CLASSES) == 0.0
    assert faulty_auroc(np.array([1, 2]), np.array([1, 2]), None, CLASSES) is None


def test_severity_spearman_within_a_type_follows_the_ranking_inside_it_only():
    labels = np.array([1, 1, 2, 2, 3, 3, 4, 4])
    true = np.array([0.3, 0.5, 0.7, 0.9, 0.3, 0.5, 0.7, 0.9])
    # spall: severities predicted in order; bearing_outer: in reverse
    p = np.zeros((8, 5))
    for row, (k, w) in enumerate([(1, 0.9), (1, 0.7), (2, 0.7), (2, 0.9)]):
        p[row, k], p[row, 3 - k] = w, 1.0 - w
    for row, (k, w) in enumerate([(4, 0.9), (4, 0.7), (3, 0.7), (3, 0.9)], start=4):
        p[row, k], p[row, 7 - k] = w, 1.0 - w
    scores = severity_spearman_per_type(labels, p.argmax(1), p, true, CLASSES)
    assert scores == {"spall": pytest.approx(1.0), "bearing_outer": pytest.approx(-1.0)}
    # probability on another type does not move the within-type severity
    q = p.copy()
    q[:4, 3] += 5.0
    q /= q.sum(axis=1, keepdims=True)
    assert severity_spearman_per_type(labels, q.argmax(1), q, true, CLASSES) == scores


def test_a_model_without_probability_on_the_type_has_no_severity_there():
    labels = np.array([1, 2, 3, 4])
    one_hot = np.eye(5)[[0, 0, 0, 0]]
    scores = severity_spearman_per_type(labels, one_hot.argmax(1), one_hot, np.ones(4), CLASSES)
    assert scores == {"spall": None, "bearing_outer": None}


def test_compute_metrics_scores_fault_types_only_with_fault_classes():
    labels = np.array([0, 1, 2, 3, 4])
    predictions = np.array([0, 2, 1, 3, 3])
    rows = _rows(labels.tolist(), [0.0, 0.4, 0.8, 0.4, 0.8]).assign(crack_ratio=0.0)
    faults = compute_metrics(
        labels, predictions, class_names=NAMES, metadata=rows, fault_classes=CLASSES
    )
    assert faults["accuracy"] == pytest.approx(0.4)
    assert faults["fault_type_accuracy"] == 1.0
    assert faults["healthy_auroc"] == 1.0
    assert set(faults["severity_spearman_per_type"]) == {"spall", "bearing_outer"}
    cracks = compute_metrics(labels, predictions, class_names=NAMES, metadata=rows)
    assert cracks["fault_type_accuracy"] is None and cracks["severity_spearman_per_type"] == {}
    assert cracks["healthy_auroc"] is None  # crack_ratio 0 everywhere: no cracked row
