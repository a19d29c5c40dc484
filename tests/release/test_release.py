"""``datagen release`` end to end on the mini config: files, card, results, verify."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from datagen.cli import main
from datagen.dataset.card import parse_front_matter
from datagen.dataset.config import SPLITS
from datagen.dataset.manifest import read_manifest
from datagen.dataset.reader import open_dataset
from datagen.dataset.shards import read_shard
from datagen.dataset.splits import SPLIT_SETS, read_split_set, specimen_list_sha256
from datagen.release.baselines import (
    METRICS,
    MODELS,
    REFERENCE_MODELS,
    RESULTS_SCHEMA,
    SEEDS,
    SELECTION_WORDS,
)
from datagen.release.pipeline import check_layout, is_release

from .conftest import MINI, V1, V2


def _front(root):
    return parse_front_matter((root / "README.md").read_text(encoding="utf-8"))


def test_a_release_holds_card_manifest_config_splits_and_results(released):
    for name in ("README.md", "manifest.json", "config.toml", "results.json"):
        assert (released / name).is_file(), name
    assert sorted(p.stem for p in (released / "splits").glob("*.json")) == sorted(SPLIT_SETS)
    manifest = read_manifest(released)
    assert manifest.extra["version"] == "1.0.0" and is_release(released)
    listed = [entry["path"] for entry in manifest.extra["files"]]
    assert listed == sorted(
        ["config.toml", "results.json", *(f"splits/{n}.json" for n in SPLIT_SETS)]
    )


def test_split_files_match_their_sha256_and_the_rows(released):
    meta = open_dataset(released).metadata
    for name in SPLIT_SETS:
        document = json.loads((released / "splits" / f"{name}.json").read_text())
        assert document["sha256"] == specimen_list_sha256(document)
        split_set = read_split_set(released, name)
        for split in SPLITS:
            rows = meta[meta["specimen_id"].isin(split_set.specimens[split])]
            assert len(rows) == document["sizes"][split]["samples"] > 0


def test_the_card_has_a_configs_entry_per_split_set_listing_existing_files(released):
    front = _front(released)
    configs = {c["config_name"]: c["data_files"] for c in front["configs"]}
    assert list(configs) == ["default", *SPLIT_SETS]
    assert front["version"] == "1.0.0" and front["license"] == "cc-by-4.0"
    for name in SPLIT_SETS:
        split_set = read_split_set(released, name)
        files = {item["split"]: item["path"] for item in configs[name]}
        assert list(files) == list(SPLITS)
        for split, paths in files.items():
            specimens = set()
            for path in paths:
                assert (released / path).is_file(), path
                shard = read_shard(released / path, channels=())
                specimens |= set(shard.columns["specimen_id"].tolist())
            assert specimens == set(split_set.specimens[split]), (name, split)


def test_the_card_says_how_the_data_is_made_and_how_to_check_it(released):
    body = (released / "README.md").read_text(encoding="utf-8").split("\n---\n", 1)[1]
    for needle in (
        "## How the data is made",
        "Hashim, Mishra & Shakya",
        "## Labels",
        "## Operating regimes",
        "## Columns",
        "| `crack_depth_m` | float64 | m |",
        "| `accel_pinion_y` | m/s^2 |",
        "## Split sets",
        "## Baseline results",
        "## Intended uses",
        "## Known limits",
        "## Licence and versions",
        "datagen release config.toml",
        "datagen verify DIR --regenerate 20",
        "| iid | CNN |",
        "| iid | CNN, order axis |",
        "| iid | CNN ensemble (orders + frequency) |",
        "| iid | indicators |",
        "| iid | noise-free ceiling (CNN) |",
        "spectral axis in Hz (order bins mapped with the record's mean shaft speed); each "
        "training input turned by a random whole number of frames; each drawn from the record "
        "or one of its 2 noisy copies (white noise at an SNR of 0-25 dB",
        "the indicator model and the CNN (without noisy copies) are fitted and scored on the "
        "noise-free twin",
        "| severity_extrap | majority class |",
        "records (0.0 %) separate",
        "* One fault type (a straight root crack",
    ):
        assert needle in body, needle


def test_results_json_has_every_run_and_a_summary_over_the_seeds(released):
    results = json.loads((released / "results.json").read_text())
    assert results["schema"] == RESULTS_SCHEMA and results["version"] == "1.0.0"
    assert results["seeds"] == list(SEEDS) and results["metrics"] == list(METRICS)
    assert results["split_sets"] == list(SPLIT_SETS)
    runs = results["runs"]
    models = [m for m in MODELS if m not in REFERENCE_MODELS]  # the mini has no references
    assert len(runs) == len(SPLIT_SETS) * len(models) * len(SEEDS)
    assert {(r["split_set"], r["model"], r["seed"]) for r in runs} == {
        (s, m, seed) for s in SPLIT_SETS for m in models for seed in SEEDS
    }
    for run in runs:
        low = {"severity_spearman": -1.0}
        assert all(run[m] is None or low.get(m, 0.0) <= run[m] <= 1.0 for m in METRICS)
        assert run["accuracy"] is not None and run["n_test"] > 0
        assert sum(run["per_regime"].values()) > 0 or run["accuracy"] == 0.0
    for split_set, models in results["summary"].items():
        for model, scores in models.items():
            for metric in METRICS:
                values = [
                    r[metric]
                    for r in runs
                    if r["split_set"] == split_set and r["model"] == model and r[metric] is not None
                ]
                if not values:
                    assert scores[metric]["mean"] is None
                    continue
                assert scores[metric]["mean"] == pytest.approx(np.mean(values), abs=1e-6)
                std = np.std(values, ddof=1) if len(values) > 1 else 0.0
                assert scores[metric]["std"] == pytest.approx(std, abs=1e-6)
    assert results["summary"]["iid"]["majority"]["accuracy"]["std"] == 0.0
    # the majority class predicts one class: it cannot rank healthy against cracked
    assert results["summary"]["iid"]["majority"]["healthy_auroc"]["mean"] == 0.5
    assert set(results["timing_s"]) == {
        "build",
        "indicators",
        "cnn",
        "forest",
        "ceiling",
        "baselines",
    }
    assert results["models"]["cnn"]["hyperparameters"]["epochs"] == 1
    for model in ("cnn", "cnn_order"):  # each run keeps its best validation accuracy
        assert results["models"][model]["hyperparameters"]["select_on"] == "accuracy"
        assert results["models"][model]["selection"] == SELECTION_WORDS["accuracy"]
    assert (released / "baselines" / "cross_snr" / "cnn-seed42" / "model.pt").is_file()
    default, order = results["models"]["cnn"], results["models"]["cnn_order"]
    assert (default["transform"]["axis"], order["transform"]["axis"]) == ("frequency", "order")
    assert default["hyperparameters"]["circular_shift"] is True
    assert default["hyperparameters"]["noise_copies"] == 2
    assert order["hyperparameters"]["circular_shift"] is False
    assert results["models"]["cnn_ensemble"]["members"] == ["cnn", "cnn_order"]
    assert results["ceiling"]["models"]["cnn_ceiling"] == "cnn, without noisy copies"
    ensemble = json.loads(
        (
            released / "baselines" / "cross_snr" / "cnn_ensemble-seed42" / "metrics-test.json"
        ).read_text()
    )
    assert [Path(m).name for m in ensemble["members"]] == ["cnn-seed42", "cnn_order-seed42"]
    entry = next(
        r
        for r in runs
        if (r["split_set"], r["model"], r["seed"]) == ("cross_snr", "cnn_ensemble", 42)
    )
    assert entry["accuracy"] == pytest.approx(ensemble["accuracy"])


def test_verify_with_regenerate_passes_on_a_release(released, capsys):
    assert main(["verify", str(released), "--regenerate", "20"]) == 0
    out = capsys.readouterr().out
    assert "0 missing, 0 corrupt" in out and "7 other files ok" in out
    assert "20 samples simulated again: 20 identical, 0 within tolerance" in out
    assert ", 0 differ" in out


@pytest.mark.parametrize("target", ["shard", "split file"])
def test_one_flipped_byte_fails_verify_naming_the_file(released, tmp_path, capsys, target):
    copy = tmp_path / "copy"
    shutil.copytree(released, copy)
    if target == "shard":
        relative = read_manifest(copy).shards[5].path
    else:
        relative = "splits/cross_speed.json"
    data = bytearray((copy / relative).read_bytes())
    data[len(data) // 2] ^= 0x01
    (copy / relative).write_bytes(bytes(data))
    assert main(["verify", str(copy)]) == 1
    assert f"corrupt  {relative}" in capsys.readouterr().out


def test_a_data_only_release_resumes_and_drops_stale_results(released, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(released, copy)
    assert (
        main(
            [
                "release",
                str(MINI),
                "--out",
                str(copy),
                "--version",
                "1.0.1",
                "--skip-baselines",
                "--quiet",
            ]
        )
        == 0
    )
    assert not (copy / "results.json").exists() and not (copy / "baselines").exists()
    assert "data-only release" in (copy / "README.md").read_text()
    assert read_manifest(copy).extra["version"] == "1.0.1"
    assert main(["verify", str(copy)]) == 0
    assert {e.sha256 for e in read_manifest(copy).shards} == {
        e.sha256 for e in read_manifest(released).shards
    }


def test_bad_version_and_layout_fail_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["release", str(MINI), "--out", str(out), "--version", "1.0"]) == 2
    assert "version: must be X.Y.Z" in capsys.readouterr().err
    assert main(["release", "configs/quick.toml", "--out", str(out), "--version", "1.0.0"]) == 2
    assert "output.shard_size: must be a divisor of dataset.samples_per_specimen = 4" in (
        capsys.readouterr().err
    )
    assert not out.exists()


def test_v2_is_v1_plus_the_realistic_chain_the_load_that_keeps_contact_and_references():
    from datagen.dataset.config import differing_keys, load_config

    v1, v2 = load_config(V1), load_config(V2)
    check_layout(v2)
    assert differing_keys(v1, v2) == [
        "dataset.name",
        "dataset.reference_records",
        "noise.color_alpha",
        "noise.tones",
        "operating.load_nm",
        "specimen.accuracy_grade",
    ]
    assert v2.signal.acquisition == "anti_aliased"
    assert sorted(v2.specimen.accuracy_grade.support) == [3, 4, 5]
    assert v2.noise.color_alpha.support[0] > 0.0 and v2.noise.tones
    # ten times v1's load: below it the ISO-graded pairs lose contact (see the config)
    assert min(v2.operating.load_nm.support) >= 10 * min(v1.operating.load_nm.support)
    # one reference per record: every record has one at its own set point (release 2.3.0)
    assert v2.dataset.reference_records == v2.dataset.samples_per_specimen


def test_release_configs_pin_the_step_that_meets_the_line_bar():
    from datagen.dataset.config import load_config
    from datagen.physics.step_plan import DEFAULT_STEP_S

    root = Path(V1).parent
    for name in (
        "benchmark-v1",
        "benchmark-v1-mini",
        "benchmark-v2",
        "benchmark-small",
        "prognostics-v1",
        "prognostics-mini",
        "benchmark-faults-v1",
        "benchmark-faults-mini",
    ):
        text = (root / f"{name}.toml").read_text()
        assert "max_step_s = 2.5e-5" in text, name  # pinned, not left to the default
        assert load_config(root / f"{name}.toml").signal.max_step_s == DEFAULT_STEP_S, name


def test_the_v1_config_is_the_benchmark_the_issue_asks_for():
    from datagen.dataset.config import load_config
    from datagen.dataset.splits import available_split_sets

    v1, mini = load_config(V1), load_config(MINI)
    check_layout(v1)
    assert v1.classes == mini.classes and len(v1.classes) >= 6
    assert v1.classes[0].depth == (0.0, 0.0)
    assert all(low < high for low, high in (c.depth for c in v1.classes[1:]))
    assert v1.dataset.specimens_per_class >= 50
    assert v1.regimes == mini.regimes and v1.operating == mini.operating
    assert v1.noise == mini.noise and v1.specimen == mini.specimen
    assert available_split_sets(v1) == available_split_sets(mini) == SPLIT_SETS
    kinds = set()
    for index in range(len(v1.regimes)):
        op, _ = v1.conditions(index)
        kinds |= set(op.profile.support)
        assert max(op.sinusoidal.fluctuation.support) <= 0.05
    assert kinds == {"constant", "sinusoidal", "ramp", "random"}


def test_datagen_build_and_release_registration_do_not_import_torch(tmp_path):
    code = (
        "import sys; from datagen.cli import main; "
        f"main(['build', '{MINI}', '--out', '{tmp_path / 'b'}', '--quiet', '--jobs', '1']); "
        "sys.exit(int('torch' in sys.modules))"
    )
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
