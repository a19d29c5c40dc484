"""``datagen release`` of a multi-fault config: fault-type scores, their tables, and the
release config's classes (configs/benchmark-faults-v1.toml and its mini)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from datagen.cli import main
from datagen.dataset.config import class_fault_kinds, differing_keys, load_config
from datagen.dataset.reader import open_dataset
from datagen.dataset.splits import read_split_set
from datagen.physics.bearing_defects import KINDS as BEARING_KINDS
from datagen.physics.tooth_faults import FAULT_KINDS
from datagen.release.baselines import FAULT_METRICS, MODELS, REFERENCE_MODELS

from .conftest import FAULTS, FAULTS_MINI, V1, V2


def _results(root):
    return json.loads((root / "results.json").read_text())


def test_every_run_scores_fault_types_and_severity_within_each_type(fault_released):
    results = _results(fault_released)
    assert results["metrics"] == list(FAULT_METRICS)
    runs = results["runs"]
    assert {r["model"] for r in runs} == set(MODELS) - set(REFERENCE_MODELS)
    for run in runs:
        # a right class is a right type, so the type is right at least as often
        assert run["accuracy"] <= run["fault_type_accuracy"] <= 1.0
        assert set(run["severity_spearman_per_type"]) == {
            "spall",
            "bearing_inner",
            "spall+bearing_outer",
        }
        assert all(
            rho is None or -1.0 <= rho <= 1.0 for rho in run["severity_spearman_per_type"].values()
        )
    summary = results["summary"]["iid"]["indicators"]
    assert set(summary["recall_per_class"]) == set(
        open_dataset(fault_released).file_metadata["class_names"]
    )


def test_results_say_how_much_of_the_data_the_release_simulated(fault_released):
    from datagen.release.fault_card import kept_shards_words

    results = _results(fault_released)
    assert results["build"] == {"records_simulated": 56, "shards_kept": 0}
    assert kept_shards_words(results) == ""
    resumed = {**results, "build": {"records_simulated": 0, "shards_kept": 28}}
    assert kept_shards_words(resumed) == (
        " (0 records simulated; 28 shards kept from an earlier build of this config, whose "
        "time is not counted)"
    )


def test_the_majority_class_scores_the_share_of_its_fault_type(fault_released):
    meta = open_dataset(fault_released).metadata
    test = meta[meta["specimen_id"].isin(read_split_set(fault_released, "iid").specimens["test"])]
    train = meta[meta["specimen_id"].isin(read_split_set(fault_released, "iid").specimens["train"])]
    majority = int(np.bincount(train["label"]).argmax())
    kind = meta.loc[meta["label"] == majority, "fault"].iloc[0]
    run = next(
        r
        for r in _results(fault_released)["runs"]
        if (r["split_set"], r["model"]) == ("iid", "majority")
    )
    assert run["fault_type_accuracy"] == pytest.approx(float((test["fault"] == kind).mean()))
    assert run["healthy_auroc"] == 0.5  # one class for every row ranks nothing


def test_the_card_gives_fault_scores_per_class_recall_and_the_fault_columns(fault_released):
    body = (fault_released / "README.md").read_text(encoding="utf-8").split("\n---\n", 1)[1]
    names = open_dataset(fault_released).file_metadata["class_names"]
    for needle in (
        "| fault-type accuracy | AUROC healthy/faulty | Spearman severity within type (mean) |",
        "| iid | indicators |",
        "Test recall per class",
        "| class | iid | cross_speed | cross_snr | severity_interp | severity_extrap |",
        "| fault type | iid |",
        "| spall+bearing_outer |",
        "| `fault` | string |",
        "| `spall_length_mm` | float64 | mm |",
        "| `bearing_inner_width_mm` | float64 | mm |",
        "* **Faults**: tooth faults (spall)",
        "* Bearing defects (bearing_inner, bearing_outer) act along the line of action only",
        "level at BPFO, BPFI and 2 BSF",
    ):
        assert needle in body, needle
    for name in names:
        assert f"| {name} | " in body, name
    assert "no bearing fault" not in body


def test_verify_regenerates_records_of_every_fault_kind(fault_released, capsys):
    assert main(["verify", str(fault_released), "--regenerate", "6"]) == 0
    assert "6 identical" in capsys.readouterr().out


def test_the_release_config_holds_every_fault_at_two_severities_on_v1_regimes_and_v2_chain():
    faults, v1, v2 = load_config(FAULTS), load_config(V1), load_config(V2)
    kinds = [
        tuple(class_fault_kinds(c)) or (("crack",) if c.depth[1] > 0 else ())
        for c in faults.classes
    ]
    assert kinds[0] == () and faults.class_names[0] == "healthy"
    single = [k[0] for k in kinds if len(k) == 1]
    for kind in (*FAULT_KINDS, *BEARING_KINDS):
        assert single.count(kind) >= 2, kind  # two severities, as two classes
    compound = [k for k in kinds if len(k) == 2]
    assert len(set(compound)) >= 2 and all(compound.count(k) >= 2 for k in compound)
    assert faults.regimes == v1.regimes
    assert differing_keys(v2, faults) == [
        "classes",
        "dataset.name",
        "dataset.reference_records",  # v2 2.3.0 added them; the faults release has none
        "dataset.samples_per_specimen",
        "dataset.seed",
        "dataset.specimens_per_class",
        "output.shard_size",
    ]


def test_the_mini_is_the_release_config_at_test_size_with_a_subset_of_its_classes():
    faults, mini = load_config(FAULTS), load_config(FAULTS_MINI)
    assert differing_keys(faults, mini) == [
        "classes",
        "dataset.name",
        "dataset.samples_per_specimen",
        "dataset.specimens_per_class",
        "output.shard_size",
    ]
    assert all(c in faults.classes for c in mini.classes)
