"""Score several trained runs as one model: the mean of their class probabilities.

CNNs that read a record differently are wrong in different places. On benchmark v1 the
synchronous input on the order axis (the default) reads the most within the training speeds.
The same input on the frequency axis holds where the speed leaves them (``docs/benchmarks.md``,
*What the models misread*). The uniform ensemble (``rule="mean"``) averages the members' softmax
probabilities row by row and predicts the most probable class [1]_ [2]_. Its loss is the
cross-entropy of the averaged probabilities.

``rule="speed_gated"`` averages, for each record, only the members that can read it: a member
whose spectral axis is in orders (``transform.fixed_in_hz`` false) votes on a record only if the
record's mean shaft speed (``mean_speed_hz``) lies within the range of its own train records'.
Off that range the structure's resonances, which the crack's impulse rings and which are
fixed in Hz, sit in order bins the member never saw trained, and on benchmark v1 the order
axis falls to 0.28-0.31 there while its in-domain validation reads 0.8. Members on a Hz axis
vote everywhere. A record that no member may read gets the mean of all. The gate reads
nothing but the record's speed, which every record carries; it abstains out of the training
support, as covariate-shift practice advises [3]_.

References
----------
.. [1] T. G. Dietterich, "Ensemble methods in machine learning", Multiple Classifier Systems,
   LNCS 1857, Springer, 2000, 1-15.
.. [2] B. Lakshminarayanan, A. Pritzel, C. Blundell, "Simple and scalable predictive
   uncertainty estimation using deep ensembles", NeurIPS 30 (2017) 6402-6413.
.. [3] J. Quinonero-Candela, M. Sugiyama, A. Schwaighofer, N. D. Lawrence (eds.), "Dataset
   Shift in Machine Learning", MIT Press, 2009, ch. 1 (covariate shift).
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

__all__ = ["RULES", "evaluate_ensemble", "gated_weights", "mean_probabilities"]

RULES = {
    "mean": "mean class probability",
    "speed_gated": "mean class probability of the members that may read the record: "
    "order-axis members only within their training speeds",
}
"""The combination rules, with the words the release's model description uses."""

_AGREE = ("dataset_hash", "split_set", "class_names")
"""Fields of ``run.json`` on which every member must agree."""


def evaluate_ensemble(
    runs: list[str | os.PathLike],
    data: str | os.PathLike,
    *,
    out: str | os.PathLike,
    split: str = "test",
    rule: str = "mean",
    **scoring,
) -> dict[str, object]:
    """Score the ensemble of ``runs`` by ``rule`` on ``split`` of ``data``; write its metrics.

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
    rule : str
        One of :data:`RULES` (module notes).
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
        If there are fewer than two runs, ``out`` is one of them, ``rule`` is unknown, or the
        members disagree on the dataset, the split set, the classes or the rows. Nothing is
        written then.
    """
    runs = [Path(run) for run in runs]
    out = Path(out)
    if len(runs) < 2:
        raise ParameterError("runs", len(runs), "at least 2 run folders for an ensemble")
    if out.resolve() in {run.resolve() for run in runs}:
        raise ParameterError("out", str(out), "a folder that is not one of the members' runs")
    if rule not in RULES:
        raise ParameterError("rule", rule, f"one of {list(RULES)}")
    members = [score_run(run, data, split=split, **scoring) for run in runs]
    weights = gated_weights(members) if rule == "speed_gated" else None
    probabilities = mean_probabilities(members, [str(run) for run in runs], weights)
    first = members[0]
    predictions = probabilities.argmax(axis=1)
    metrics = compute_metrics(
        first.labels,
        predictions,
        class_names=first.class_names,
        metadata=first.metadata,
        probabilities=probabilities,
        fault_classes=first.fault_classes,
    )
    chosen = probabilities[np.arange(len(first.labels)), first.labels]
    loss = float(-np.mean(np.log(np.maximum(chosen, np.finfo(float).tiny))))
    document = {
        "model": "cnn-ensemble",
        "members": [str(run.resolve()) for run in runs],
        "rule": rule,
        "dataset_hash": first.info["dataset_hash"],
        "split_set": first.info["split_set"],
        "loss": loss,
        **metrics,
    }
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(
        out / "ensemble.json",
        json.dumps(
            {
                "kind": "cnn-ensemble",
                "members": document["members"],
                "rule": rule,
                "rule_words": RULES[rule],
            },
            indent=2,
        )
        + "\n",
    )
    write_metrics(out, split, document)
    return {"split": split, **document, "predictions": predictions, "probabilities": probabilities}


def gated_weights(members: list[ScoredRun]) -> np.ndarray:
    """(members, rows) 1 where a member may read a row under ``rule="speed_gated"`` (module
    notes), else 0; a row that no member may read gets 1 from all."""
    speed = members[0].metadata["mean_speed_hz"].to_numpy(dtype=float)
    weights = np.array(
        [
            np.ones_like(speed)
            if m.fixed_in_hz
            else ((speed >= m.train_speed_hz[0]) & (speed <= m.train_speed_hz[1])).astype(float)
            for m in members
        ]
    )
    weights[:, weights.sum(axis=0) == 0] = 1.0
    return weights


def mean_probabilities(
    members: list[ScoredRun], names: list[str], weights: np.ndarray | None = None
) -> np.ndarray:
    """The row-wise mean of the members' class probabilities, once they are shown to score
    the same rows of the same dataset under the same split set and classes (``names`` label
    the members in the refusal); with ``weights`` (members, rows) the weighted mean."""
    first = members[0]
    for name, member in zip(names[1:], members[1:]):
        for field in _AGREE:
            if member.info[field] != first.info[field]:
                raise ParameterError(
                    f"runs ({field})",
                    f"{name}: {member.info[field]!r}",
                    f"{first.info[field]!r}, as in {names[0]}",
                )
        same_rows = np.array_equal(
            member.metadata["sample_id"].to_numpy(), first.metadata["sample_id"].to_numpy()
        )
        if not same_rows or not np.array_equal(member.labels, first.labels):
            raise ParameterError("runs (rows)", name, f"the rows and labels of {names[0]}")
    stacked = np.array([member.probabilities for member in members])
    if weights is None:
        return stacked.mean(axis=0)
    weights = weights.astype(stacked.dtype)  # the plain mean's arithmetic where all vote
    return (weights[:, :, None] * stacked).sum(axis=0) / weights.sum(axis=0)[:, None]
