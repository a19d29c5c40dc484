"""Evaluate a trained run on one split of its dataset: metrics file, confusion matrix, table."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from ml.data import Normalization, open_data
from ml.fault_scores import FaultClasses, fault_classes
from ml.inputs import transform_from_run
from ml.metrics import compute_metrics, write_metrics
from ml.model import SeverityCNN
from ml.train import check_device, predict_proba, read_run, torch_settings

__all__ = ["ScoredRun", "evaluate", "score_run"]


@dataclass(frozen=True)
class ScoredRun:
    """The class probabilities of one run on one split, with what scoring them needs."""

    info: dict  # the run's run.json
    labels: np.ndarray  # (n,) true class of every row, in sample_id order
    probabilities: np.ndarray  # (n, n_classes) softmax probabilities of the same rows
    loss: float  # mean cross-entropy
    metadata: pd.DataFrame  # the rows' metadata, same order
    train_speed_hz: tuple[float, float]  # least and greatest mean_speed_hz of the run's train rows
    fault_classes: FaultClasses | None = (
        None  # fault type and severity per class (multi-fault data)
    )

    @property
    def class_names(self) -> list[str]:
        return list(self.info["class_names"])

    @property
    def fixed_in_hz(self) -> bool:
        """The run's input keeps the structure's resonances in their bins at every speed."""
        return transform_from_run(self.info).fixed_in_hz


def evaluate(
    run: str | os.PathLike, data: str | os.PathLike, *, split: str = "test", **scoring
) -> dict[str, object]:
    """Score the model of ``run`` on ``split`` of ``data``; write and return the metrics.

    The dataset must be the one the run was trained on (same dataset hash), and the split
    comes from the run's split set. Writes ``run/metrics-<split>.json`` (the keys of
    :func:`ml.metrics.compute_metrics`, plus ``model``, ``split``, ``split_set``,
    ``dataset_hash`` and the mean cross-entropy ``loss``) and ``run/confusion-<split>.png``.
    ``scoring`` takes ``device``, ``threads`` and ``cache_dir``, as :func:`score_run`.

    Returns
    -------
    dict
        ``split`` and the document written, plus (not written) ``predictions``, the predicted
        class of every row of the split in ``sample_id`` order, and ``probabilities``, their
        softmax class probabilities ``(n, n_classes)``, for
        :func:`ml.metrics.compute_metrics`.

    Raises
    ------
    ParameterError
        If ``run`` holds no complete CNN run, ``data`` is another dataset, or ``split`` is not
        one of its splits; nothing is written then.
    """
    run = Path(run)
    scored = score_run(run, data, split=split, **scoring)
    predictions = scored.probabilities.argmax(axis=1)
    metrics = compute_metrics(
        scored.labels,
        predictions,
        class_names=scored.class_names,
        metadata=scored.metadata,
        probabilities=scored.probabilities,
        fault_classes=scored.fault_classes,
    )
    document = {
        "model": "cnn",
        "dataset_hash": scored.info["dataset_hash"],
        "split_set": scored.info["split_set"],
        "loss": scored.loss,
        **metrics,
    }
    write_metrics(run, split, document)
    return {
        "split": split,
        **document,
        "predictions": predictions,
        "probabilities": scored.probabilities,
    }


def score_run(
    run: str | os.PathLike,
    data: str | os.PathLike,
    *,
    split: str = "test",
    device: str = "cpu",
    threads: int = 1,
    cache_dir: str | os.PathLike | None = None,
) -> ScoredRun:
    """The class probabilities of the model of ``run`` on ``split`` of ``data``; writes nothing
    but the spectrogram cache.

    The spectrograms come from ``cache_dir`` (default ``run/cache``), with the transform
    ``run.json`` records (its ``input`` and fields); the model runs on ``device`` with
    ``threads`` torch CPU threads. Refusals as :func:`evaluate`.
    """
    run = Path(run)
    info = read_run(run, kind="cnn")
    check_device(device)
    with torch_settings(threads):
        spectrograms = open_data(
            data,
            transform=transform_from_run(info),
            cache_dir=run / "cache" if cache_dir is None else cache_dir,
            split_set=info["split_set"],
            expected_hash=info["dataset_hash"],
            reference=info.get("reference", False),
        )
        normalization = Normalization.from_dict(
            json.loads((run / "normalization.json").read_text(encoding="utf-8"))
        )
        dataset = spectrograms.torch_dataset(split, normalization)
        model = SeverityCNN(
            n_freq_bins=dataset.inputs.shape[1],
            n_classes=len(info["class_names"]),
            width=info["model"]["width"],
            dropout=info["model"]["dropout"],
            seed=0,
        )
        model.load_state_dict(torch.load(run / "model.pt", map_location="cpu", weights_only=True))
        probabilities, loss = predict_proba(model.to(device), dataset, device=device)
        speeds = spectrograms.metadata("train")["mean_speed_hz"]
    return ScoredRun(
        info=info,
        labels=dataset.labels.numpy(),
        probabilities=probabilities,
        loss=loss,
        metadata=dataset.metadata,
        train_speed_hz=(float(speeds.min()), float(speeds.max())),
        fault_classes=fault_classes(spectrograms.dataset.metadata, len(info["class_names"])),
    )
