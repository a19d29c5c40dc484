"""The causal prognostics baseline of a run-to-failure dataset: fit, select, score, draw.

:func:`prognose` is the pure part: from a table of records (one row per record of a life, the
growth columns and feature columns) it fits the :data:`~ml.rul_predictors.PREDICTORS` on the
``train`` lives, chooses their candidates on ``validation`` and scores every predictor on
``validation`` and ``test`` with :func:`ml.rul_metrics.rul_metrics`. :func:`run_prognostics`
reads a built growth dataset, computes its :func:`ml.baselines.indicator_table` (cached in the
output folder) and writes::

    OUT/prognostics.json                metrics per predictor and split, choices, versions
    OUT/predictions-<split>.csv         true and predicted RUL of every record
    OUT/lives/life-<specimen_id>.png    per test life: true RUL, each prediction, alpha bands
    OUT/features-<channel>.parquet      the feature cache (with features-<channel>.json)

The validation metrics of ``health_indicator`` and ``regressor`` are those their candidates were
chosen on, so they flatter them; the test metrics do not.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from datagen.dataset.files import atomic_write_text
from datagen.dataset.reader import open_dataset
from datagen.errors import ParameterError, require_int
from ml.baselines import _versions, indicator_table
from ml.data import dataset_hash
from ml.metrics import pyplot, save_png
from ml.records import check_channels
from ml.rul_metrics import ALPHA, rul_metrics
from ml.rul_predictors import LIFE, PREDICTORS, fit_predictors, life_rows
from ml.train import write_json

__all__ = ["COLUMNS", "SPLITS", "format_prognostics_table", "prognose", "run_prognostics"]

COLUMNS = (LIFE, "split", "cycle", "rul_cycles", "failure_cycle", "life_fraction", "crack_ratio")
"""Columns :func:`prognose` needs besides the features; only ``specimen_id``, ``cycle`` and the
features of a predicted row are read to predict it."""
SPLITS = ("train", "validation", "test")
SCORED = ("validation", "test")


def prognose(table: pd.DataFrame, features: list[str], *, seed: int = 0) -> dict[str, object]:
    """Fit on ``train``, choose on ``validation``, score on ``validation`` and ``test``.

    Parameters
    ----------
    table : DataFrame
        One row per record: :data:`COLUMNS` and ``features``. ``split`` is one of
        :data:`SPLITS` per specimen, each present; ``cycle`` >= 0; ``failure_cycle`` > 0, one
        per specimen; ``rul_cycles`` >= 0.
    features : list of str
        Feature columns, numeric (NaN allowed), none of :data:`COLUMNS`.
    seed : int
        ``random_state`` of every regressor (>= 0).

    Returns
    -------
    dict
        ``metrics`` (predictor -> split -> :func:`~ml.rul_metrics.rul_metrics`), ``fitted``
        (the constants and choices of each predictor), ``n_lives`` and ``n_records`` per split,
        ``predictors``, ``features``, ``seed``, and ``predictions`` (split -> DataFrame of
        ``specimen_id``, ``cycle``, ``rul_cycles``, ``failure_cycle`` and one column per
        predictor, rows by life then cycle), which is not JSON.
    """
    require_int("seed", seed, 0)
    frames = _check_table(table, features)
    predict, fitted = fit_predictors(
        frames["train"], frames["validation"], list(features), seed=seed
    )
    metrics = {name: {} for name in PREDICTORS}
    predictions = {}
    for split in SCORED:
        frame = frames[split]
        frame = frame.iloc[np.concatenate(life_rows(frame))].reset_index(drop=True)
        predicted = predict(frame)
        predictions[split] = frame[[LIFE, "cycle", "rul_cycles", "failure_cycle"]].assign(
            **predicted
        )
        for name in PREDICTORS:
            metrics[name][split] = rul_metrics(
                frame["rul_cycles"],
                predicted[name],
                life=frame[LIFE],
                cycle=frame["cycle"],
                failure_cycle=frame["failure_cycle"],
            )
    return {
        "predictors": list(PREDICTORS),
        "features": list(features),
        "seed": seed,
        "n_lives": {s: int(f[LIFE].nunique()) for s, f in frames.items()},
        "n_records": {s: len(f) for s, f in frames.items()},
        "metrics": metrics,
        "fitted": fitted,
        "predictions": predictions,
    }


def run_prognostics(
    dataset_root: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    channel: str = "accel_pinion_y",
    seed: int = 0,
    progress: bool = False,
    features_dir: str | os.PathLike | None = None,
    angle_source: str = "speed",
) -> dict[str, object]:
    """Run :func:`prognose` on a built growth dataset and write its results to ``out_dir``.

    The features are the :func:`~ml.baselines.indicator_table` of ``channel`` with the shaft
    angle from ``angle_source`` (``"speed"`` or ``"tacho"``), computed once and cached in
    ``features_dir`` (default ``out_dir``) under the dataset's content hash, so runs of several
    seeds can share them; splits are the ``split`` column. Returns the results of
    :func:`prognose` with ``dataset_hash``, ``channel``, ``angle_source`` and ``versions``
    added.
    """
    root, out = Path(dataset_root), Path(out_dir)
    require_int("seed", seed, 0)
    if not (root / "manifest.json").is_file():
        raise ParameterError("dataset_root", str(root), "a dataset folder holding manifest.json")
    dataset = open_dataset(root)
    missing = [c for c in COLUMNS if c not in dataset.metadata.columns]
    if missing:
        raise ParameterError(
            "dataset_root", f"{root} without columns {missing}", "a run-to-failure (growth) dataset"
        )
    check_channels(dataset, channel, angle_source)
    data_hash = dataset_hash(root)
    cache = out if features_dir is None else Path(features_dir)
    features = _cached_features(dataset, cache, channel, data_hash, progress, angle_source)
    table = pd.concat([dataset.metadata[list(COLUMNS)].reset_index(drop=True), features], axis=1)
    results = prognose(table, list(features.columns), seed=seed)
    results.update(
        dataset_hash=data_hash,
        data=str(root.resolve()),
        channel=channel,
        angle_source=angle_source,
        versions=_versions(dataset.file_metadata),
    )
    write_json(
        out / "prognostics.json",
        {"kind": "prognostics", **{k: v for k, v in results.items() if k != "predictions"}},
    )
    for split, frame in results["predictions"].items():
        atomic_write_text(out / f"predictions-{split}.csv", frame.to_csv(index=False))
    test = results["predictions"]["test"]
    for life, frame in test.groupby(LIFE, sort=True):
        save_png(_life_figure(frame, life), out / "lives" / f"life-{life}.png")
    return results


def format_prognostics_table(results: dict[str, object]) -> str:
    """Markdown table of every predictor's metrics per scored split of :func:`prognose`.

    Examples
    --------
    >>> m = {"n_lives": 2, "rmse_cycles": 1.0e5, "rmse_life": 0.25, "phm08_score_mean": 3.0,
    ...      "phm08_score": 60.0, "alpha_lambda_accuracy": 0.5, "alpha_lambda_at_lambda": 1.0,
    ...      "prognostic_horizon": 0.3, "alpha": 0.2, "lambda": 0.5}
    >>> print(format_prognostics_table({"metrics": {"mean_life": {"test": m}}}).splitlines()[2])
    | mean_life | test | 2 | 100000 | 0.250 | 3.00 | 60.0 | 0.500 | 1.000 | 0.300 |
    """
    lines = [
        "| predictor | split | lives | RUL RMSE (cycles) | RMSE / life | PHM08 mean | "
        "PHM08 sum | alpha-lambda acc. | acc. at lambda | horizon |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, splits in results["metrics"].items():
        for split, m in splits.items():
            lines.append(
                f"| {name} | {split} | {m['n_lives']} | {m['rmse_cycles']:.0f} | "
                f"{m['rmse_life']:.3f} | {m['phm08_score_mean']:.2f} | {m['phm08_score']:.1f} | "
                f"{m['alpha_lambda_accuracy']:.3f} | {m['alpha_lambda_at_lambda']:.3f} | "
                f"{m['prognostic_horizon']:.3f} |"
            )
    return "\n".join(lines)


def _check_table(table: pd.DataFrame, features: list[str]) -> dict[str, pd.DataFrame]:
    """The table's rows per split, after checking it against :func:`prognose`'s contract."""
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise ParameterError("table", f"columns missing: {missing}", f"columns {list(COLUMNS)}")
    bad = [
        f
        for f in features
        if f not in table.columns or f in COLUMNS or not pd.api.types.is_numeric_dtype(table[f])
    ]
    if not len(features) or bad:
        raise ParameterError(
            "features",
            bad or list(features),
            f"a non-empty list of numeric table columns other than {list(COLUMNS)}",
        )
    for column, low in (("cycle", 0.0), ("rul_cycles", 0.0)):
        values = table[column].to_numpy(dtype=np.float64)
        if not np.all(np.isfinite(values)) or values.min() < low:
            raise ParameterError(column, float(np.nanmin(values)), f"finite values >= {low}")
    per_life = table.groupby(LIFE).agg(
        splits=("split", "nunique"),
        failures=("failure_cycle", "nunique"),
        failure=("failure_cycle", "min"),
    )
    if (per_life["splits"] > 1).any():
        shared = per_life.index[per_life["splits"] > 1].tolist()
        raise ParameterError(
            "split", f"specimens {shared[:5]} in several splits", "one split per specimen"
        )
    if (per_life["failures"] > 1).any() or not (per_life["failure"] > 0).all():
        raise ParameterError(
            "failure_cycle",
            "several or non-positive values in a life",
            "one value > 0 per specimen",
        )
    frames = {split: table[table["split"] == split].reset_index(drop=True) for split in SPLITS}
    for split, frame in frames.items():
        if frame.empty:
            raise ParameterError(
                "split",
                f"no {split} rows (splits: {sorted(set(table['split']))})",
                f"all of {list(SPLITS)}",
            )
    return frames


def _cached_features(
    dataset, out: Path, channel: str, data_hash: str, progress: bool, angle_source: str
) -> pd.DataFrame:
    """The indicator table from ``out``'s cache when it is of this dataset, else computed."""
    name = channel if angle_source == "speed" else f"{channel}-{angle_source}"
    path, info_path = out / f"features-{name}.parquet", out / f"features-{name}.json"
    info = json.loads(info_path.read_text()) if info_path.is_file() else {}
    if info.get("dataset_hash") == data_hash and path.is_file():
        return pd.read_parquet(path)
    features = indicator_table(
        dataset, channel=channel, progress=progress, angle_source=angle_source
    )
    out.mkdir(parents=True, exist_ok=True)
    features.to_parquet(path, index=False)
    write_json(
        info_path,
        {
            "dataset_hash": data_hash,
            "channel": channel,
            "angle_source": angle_source,
            "n_rows": len(features),
        },
    )
    return features


def _life_figure(frame: pd.DataFrame, life):
    """True RUL with its (1 +- alpha) cone and +- alpha * failure band, and every prediction."""
    plt = pyplot()
    cycle, true = frame["cycle"].to_numpy(), frame["rul_cycles"].to_numpy()
    failure = float(frame["failure_cycle"].iloc[0])
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    ax.fill_between(
        cycle, (1 - ALPHA) * true, (1 + ALPHA) * true, color="0.85", label=f"(1 ± {ALPHA}) true RUL"
    )
    for sign in (-1, 1):
        ax.plot(
            cycle,
            true + sign * ALPHA * failure,
            ":",
            color="0.5",
            label=f"true RUL ± {ALPHA} failure cycle" if sign > 0 else None,
        )
    ax.plot(cycle, true, "k-", lw=2, label="true RUL")
    for name in PREDICTORS:
        ax.plot(cycle, frame[name], ".-", label=name)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("cycle (pinion revolutions)")
    ax.set_ylabel("remaining useful life (cycles)")
    ax.set_title(f"test life {life}: failure at {failure:.3g} cycles")
    ax.legend(fontsize="small")
    return fig
