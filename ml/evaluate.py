"""Evaluate a trained run on one split of its dataset: metrics file, confusion matrix, table."""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch

from ml.data import Normalization, open_data
from ml.metrics import compute_metrics, write_metrics
from ml.model import SeverityCNN
from ml.inputs import transform_from_run
from ml.train import check_device, predict_proba, read_run, torch_settings

__all__ = ["evaluate"]


def evaluate(
    run: str | os.PathLike,
    data: str | os.PathLike,
    *,
    split: str = "test",
    device: str = "cpu",
    threads: int = 1,
    cache_dir: str | os.PathLike | None = None,
) -> dict[str, object]:
    """Score the model of ``run`` on ``split`` of ``data``; write and return the metrics.

    The dataset must be the one the run was trained on (same dataset hash), and the split
    comes from the run's split set. Writes ``run/metrics-<split>.json`` (the keys of
    :func:`ml.metrics.compute_metrics`, plus ``model``, ``split``, ``split_set``,
    ``dataset_hash`` and the mean cross-entropy ``loss``) and ``run/confusion-<split>.png``.
    The spectrograms come from ``cache_dir`` (default ``run/cache``), with the transform
    ``run.json`` records (its ``input``, time or order, and fields).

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
    info = read_run(run, kind="cnn")
    check_device(device)
    with torch_settings(threads):
        spectrograms = open_data(data, transform=transform_from_run(info),
                                 cache_dir=run / "cache" if cache_dir is None else cache_dir,
                                 split_set=info["split_set"],
                                 expected_hash=info["dataset_hash"])
        normalization = Normalization.from_dict(
            json.loads((run / "normalization.json").read_text(encoding="utf-8")))
        dataset = spectrograms.torch_dataset(split, normalization)
        model = SeverityCNN(n_freq_bins=dataset.inputs.shape[1],
                            n_classes=len(info["class_names"]), width=info["model"]["width"],
                            dropout=info["model"]["dropout"], seed=0)
        model.load_state_dict(torch.load(run / "model.pt", map_location="cpu", weights_only=True))
        probabilities, loss = predict_proba(model.to(device), dataset, device=device)
    predictions = probabilities.argmax(axis=1)
    metrics = compute_metrics(dataset.labels.numpy(), predictions,
                              class_names=info["class_names"], metadata=dataset.metadata,
                              probabilities=probabilities)
    document = {"model": "cnn", "dataset_hash": info["dataset_hash"],
                "split_set": info["split_set"], "loss": loss, **metrics}
    write_metrics(run, split, document)
    return {"split": split, **document, "predictions": predictions,
            "probabilities": probabilities}
