"""Score several trained runs as one model: the mean of their class probabilities.

CNNs that read a record differently are wrong in different places. On benchmark v1 the
synchronous input on the order axis (the default) reads the most within the training speeds.
The same input on the frequency axis holds where the speed leaves them (README, *Benchmark
releases*). The uniform ensemble averages the members' softmax probabilities row by row and
predicts the most probable class [1]_ [2]_. Its loss is the cross-entropy of the averaged
probabilities.

References
----------
.. [1] T. G. Dietterich, "Ensemble methods in machine learning", Multiple Classifier Systems,
   LNCS 1857, Springer, 2000, 1-15.
.. [2] B. Lakshminarayanan, A. Pritzel, C. Blundell, "Simple and scalable predictive
   uncertainty estimation using deep ensembles", NeurIPS 30 (2017) 6402-6413.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from datagen.dataset.files import atomic_write_text
from datagen.errors import ParameterError
from ml.evaluate import ScoredRun, score_run
from ml.metrics import compute_metrics, write_metrics

__all__ = ["evaluate_ensemble", "mean_probabilities"]

_AGREE = ("dataset_hash", "split_set", "class_names")
"""Fields of ``run.json`` on which every member must agree."""


def evaluate_ensemble(
    runs: list[str | os.PathLike],
    data: str | os.PathLike,
    *,
    out: str | os.PathLike,
    split: str = "test",
    **scoring,
) -> dict[str, object]:
    """Score the uniform ensemble of ``runs`` on ``split`` of ``data`` and write its metrics.

    Every member is scored as :func:`ml.evaluate.evaluate` scores it, but nothing is written
    into the members' folders. Writes ``out/metrics-<split>.json``, ``out/confusion-<split>.png``
    and ``out/ensemble.json``, which lists the members. The metrics document has the keys of
    :func:`ml.evaluate.evaluate`, with ``model`` ``"cnn-ensemble"`` and ``members``.

    Parameters
    ----------
    runs : list of path-like
        At least two CNN run folders trained on ``data`` with the same split set and classes.
    data : path-like
        The dataset the runs were trained on.
    out : path-like
        Folder for the ensemble's files (created). It must not be one of the runs.
    split : str
        The split to score.
    **scoring
        ``device``, ``threads`` and ``cache_dir``, as :func:`ml.evaluate.score_run`;
        ``cache_dir`` defaults to each run's own cache.

    Returns
    -------
    dict
        ``split`` and the document written, plus ``predictions`` and ``probabilities``, as
        :func:`ml.evaluate.evaluate` returns them.

    Raises
    ------
    ParameterError
        If there are fewer than two runs, ``out`` is one of them, or the members disagree on
        the dataset, the split set, the classes or the rows. Nothing is written then.
    """
    runs = [Path(run) for run in runs]
    out = Path(out)
    if len(runs) < 2:
        raise ParameterError("runs", len(runs), "at least 2 run folders for an ensemble")
    if out.resolve() in {run.resolve() for run in runs}:
        raise ParameterError("out", str(out), "a folder that is not one of the members' runs")
    members = [score_run(run, data, split=split, **scoring) for run in runs]
    probabilities = mean_probabilities(members, [str(run) for run in runs])
    first = members[0]
    predictions = probabilities.argmax(axis=1)
    metrics = compute_metrics(first.labels, predictions, class_names=first.class_names,
                              metadata=first.metadata, probabilities=probabilities)
    chosen = probabilities[np.arange(len(first.labels)), first.labels]
    loss = float(-np.mean(np.log(np.maximum(chosen, np.finfo(float).tiny))))
    document = {"model": "cnn-ensemble", "members": [str(run.resolve()) for run in runs],
                "dataset_hash": first.info["dataset_hash"],
                "split_set": first.info["split_set"], "loss": loss, **metrics}
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "ensemble.json", json.dumps(
        {"kind": "cnn-ensemble", "members": document["members"], "rule": "mean probability"},
        indent=2) + "\n")
    write_metrics(out, split, document)
    return {"split": split, **document, "predictions": predictions,
            "probabilities": probabilities}


def mean_probabilities(members: list[ScoredRun], names: list[str]) -> np.ndarray:
    """The row-wise mean of the members' class probabilities, once they are shown to score
    the same rows of the same dataset under the same split set and classes (``names`` label
    the members in the refusal)."""
    first = members[0]
    for name, member in zip(names[1:], members[1:]):
        for field in _AGREE:
            if member.info[field] != first.info[field]:
                raise ParameterError(f"runs ({field})", f"{name}: {member.info[field]!r}",
                                     f"{first.info[field]!r}, as in {names[0]}")
        same_rows = np.array_equal(member.metadata["sample_id"].to_numpy(),
                                   first.metadata["sample_id"].to_numpy())
        if not same_rows or not np.array_equal(member.labels, first.labels):
            raise ParameterError("runs (rows)", name, f"the rows and labels of {names[0]}")
    return np.mean([member.probabilities for member in members], axis=0)
