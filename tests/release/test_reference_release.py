"""A release with reference records: the reference models on every split set, and the card
saying what the reference buys."""

from __future__ import annotations

import json
import re

import pytest

from datagen.cli import main
from datagen.dataset.scenario import REFERENCE_SPLIT

from .conftest import MINI


@pytest.fixture(scope="module")
def reference_release(tmp_path_factory):
    """benchmark-v1-mini with one reference record per record, one seed, one CNN epoch."""
    folder = tmp_path_factory.mktemp("reference-release")
    text = MINI.read_text(encoding="utf-8")
    config = folder / "mini-references.toml"
    config.write_text(
        re.sub(
            r"(?m)^samples_per_specimen = 3.*$",
            "samples_per_specimen = 3\nreference_records = 3",
            text,
        ),
        encoding="utf-8",
    )
    out = folder / "release"
    argv = ["release", str(config), "--out", str(out), "--version", "1.0.0"]
    assert main([*argv, "--epochs", "1", "--seeds", "41", "--jobs", "2", "--quiet"]) == 0
    return out


def test_every_split_set_scores_both_reference_models_on_the_same_test_rows(reference_release):
    results = json.loads((reference_release / "results.json").read_text(encoding="utf-8"))
    for split_set, models in results["summary"].items():
        assert {"cnn_ref", "indicators_ref", "indicators"} <= set(models), split_set
    runs = {(r["split_set"], r["model"]): r for r in results["runs"]}
    for (split_set, model), run in runs.items():
        if model.endswith("_ref"):
            assert run["n_test"] == runs[(split_set, "indicators")]["n_test"]
    assert results["models"]["cnn_ref"]["reference"] is True
    assert "change_kurtosis" in results["models"]["indicators_ref"]["features"]


def test_no_split_file_lists_a_reference_shard(reference_release):
    for path in (reference_release / "splits").glob("*.json"):
        document = json.loads(path.read_text(encoding="utf-8"))
        listed = json.dumps(document)
        assert f"data/{REFERENCE_SPLIT}-" not in listed, path.name


def test_the_card_says_what_the_reference_buys_on_every_split_set(reference_release):
    card = (reference_release / "README.md").read_text(encoding="utf-8")
    section = card.split("### What the reference records buy", 1)[1].split("\n\n")[2]
    rows = [
        line for line in section.splitlines() if line.startswith("| ") and "split set" not in line
    ]
    results = json.loads((reference_release / "results.json").read_text(encoding="utf-8"))
    assert [row.split(" | ")[0].lstrip("| ") for row in rows] == results["split_sets"]
    assert "CNN against the reference" in section and "noise-free ceiling" in section
    assert "The `reference` split holds 3 reference records of every specimen" in card
