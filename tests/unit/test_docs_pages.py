"""The generated documentation pages are the ones committed, and the configuration reference
lists every key of the config's JSON Schema.

Regenerate with ``.venv/bin/datagen docs`` (``datagen docs --check`` names the stale pages).
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from datagen.cli import docs_pages
from datagen.cli.app import build_parser, main
from datagen.dataset.config_reference import json_schema

ROOT = Path(__file__).resolve().parents[2]


def test_committed_pages_are_the_generated_ones():
    stale = docs_pages.stale_pages(ROOT, build_parser())
    assert not stale, f"stale generated pages {stale}: run `.venv/bin/datagen docs`"


@pytest.fixture()
def checkout(tmp_path: Path) -> Path:
    """The files `datagen docs` reads and writes, copied out of the repository."""
    for name in (
        docs_pages.README,
        docs_pages.CONFIG_PAGE,
        docs_pages.COMMANDS_PAGE,
        docs_pages.RESULTS_PAGE,
    ):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    shutil.copytree(ROOT / docs_pages.RELEASES_FOLDER, tmp_path / docs_pages.RELEASES_FOLDER)
    return tmp_path


def test_check_names_each_stale_page_and_docs_rewrites_it(checkout, capsys):
    assert main(["docs", "--check", "--root", str(checkout)]) == 0
    page = checkout / docs_pages.CONFIG_PAGE
    page.write_text(page.read_text().replace("| `noise.snr_db` |", "| `noise.snr` |"))
    release = checkout / docs_pages.RELEASES_FOLDER / "benchmark-v1-1.4.0.json"
    document = json.loads(release.read_text())
    document["metrics"]["rows"][2]["values"][0] = [0.5, 0.1]  # iid, the ensemble's accuracy
    release.write_text(json.dumps(document))
    capsys.readouterr()
    assert main(["docs", "--check", "--root", str(checkout)]) == 1
    out = capsys.readouterr().out
    for name in (docs_pages.CONFIG_PAGE, docs_pages.RESULTS_PAGE, docs_pages.README):
        assert f"stale    {name}" in out
    assert docs_pages.COMMANDS_PAGE not in out
    assert main(["docs", "--root", str(checkout)]) == 0
    assert docs_pages.stale_pages(checkout, build_parser()) == []
    # the multi-fault release's two columns come first (releases by name), then v1's
    assert (
        "| `iid` | 0.220 ± 0.014 | 0.280 ± 0.006 | 0.500 ± 0.100 |"
        in (checkout / docs_pages.README).read_text()
    )


def schema_keys(schema: dict) -> list[str]:
    """Every key path of the config's JSON Schema, as the reference writes them: tables
    joined by dots, arrays of tables as ``name[]``. The override tables (``[specimen.gears]``,
    ``regimes[].operating``, ...) are keys of their own, not walked into."""
    defs = schema["$defs"]
    found = []

    def walk(node: dict, prefix: str) -> None:
        for name, entry in node.get("properties", {}).items():
            path = prefix + name
            found.append(path)
            ref = entry.get("$ref") or entry.get("items", {}).get("$ref")
            if ref:
                target = ref.rsplit("/", 1)[1]
                if target.endswith("Overrides") or target == "SpecimenGearsConfig":
                    continue
                walk(defs[target], path + ("[]." if "items" in entry else "."))

    walk(schema, "")
    return found


def missing_keys(page: str, keys: list[str]) -> list[str]:
    """The keys that have no row of their own in the reference table of ``page``."""
    rows = set(re.findall(r"^\| `([^`]+)` \|", page, flags=re.MULTILINE))
    return [
        key
        for key in keys
        if key not in rows
        and key
        not in {
            # tables whose keys are rows of their own; the table itself has no row
            "dataset",
            "signal",
            "tacho",
            "crack",
            "gears",
            "specimen",
            "operating",
            "operating.sinusoidal",
            "operating.ramp",
            "operating.random",
            "noise",
            "growth",
            "splits",
            "output",
        }
    ]


def test_configuration_page_has_a_row_for_every_schema_key(capsys):
    assert main(["config", "--json-schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json_schema()
    keys = schema_keys(printed)
    assert len(keys) > 80
    assert {
        "noise.tones[].level_db",
        "regimes[].operating",
        "specimen.gears",
        "classes[].depth",
        "operating.sinusoidal.fluctuation",
    } <= set(keys)
    page = (ROOT / docs_pages.CONFIG_PAGE).read_text(encoding="utf-8")
    assert missing_keys(page, keys) == []


def test_the_key_check_sees_a_missing_row():
    page = (ROOT / docs_pages.CONFIG_PAGE).read_text(encoding="utf-8")
    cut = "\n".join(
        line for line in page.splitlines() if not line.startswith("| `growth.paris_m` |")
    )
    assert missing_keys(cut, schema_keys(json_schema())) == ["growth.paris_m"]


def test_release_files_hold_whole_tables():
    documents = docs_pages.releases(ROOT)
    assert {(d["release"], d["version"]) for d in documents} == {
        ("benchmark-faults-v1", "1.0.0"),
        ("benchmark-v1", "1.3.0"),
        ("benchmark-v1", "1.4.0"),
        ("benchmark-v2", "2.2.0"),
        ("benchmark-v2", "2.3.0"),
        ("prognostics-v1", "1.1.0"),
    }
    for document in documents:
        width = len(document["metrics"]["columns"])
        assert all(len(row["values"]) == width for row in document["metrics"]["rows"])
        if document["kind"] == "classification":
            regimes = len(document["accuracy_per_regime"]["regimes"])
            assert all(
                len(row["values"]) == regimes for row in document["accuracy_per_regime"]["rows"]
            )
    results = (ROOT / docs_pages.RESULTS_PAGE).read_text(encoding="utf-8")
    assert (
        "| iid | CNN ensemble (orders + frequency) | 0.796 ± 0.010 | 0.796 ± 0.010 | "
        "0.794 ± 0.011 | 0.956 ± 0.003 | 0.969 ± 0.002 |"
    ) in results
    assert "| health_indicator | 60,017 | 0.206 | 3,333 | 0.204 | 0.399 |" in results
    # a multi-fault release adds its per-class recall and within-type severity tables
    assert "| healthy | 0.01 / 0.01 / 0.02 |" in results
    assert "| missing_tooth | 0.95 / 0.88 / 0.95 |" in results


def test_api_reference_covers_every_public_module():
    listed = {m for package in docs_pages.API_PACKAGES for m in docs_pages.package_modules(package)}
    files = set()
    for package in ("datagen", "ml"):
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            if not any(part.startswith("_") for part in parts):
                files.add(".".join(parts))
    assert files - {"datagen"} <= listed, sorted(files - {"datagen"} - listed)
    page = docs_pages.api_page("datagen.bench")
    assert "::: datagen.bench.solver\n" in page and "::: datagen.bench\n" in page


def _classification_results() -> dict:
    from datagen.release.baselines import METRICS, summarise

    runs = []
    for split_set, regimes in (("iid", ("fast", "slow")), ("cross_speed", ("fast",))):
        for model, level in (
            ("indicators", 0.6),
            ("cnn", 0.7),
            ("cnn_ensemble", 0.75),
            ("majority", 0.2),
        ):
            for seed in (41, 42, 43):
                score = level + 0.01 * (seed - 42) + (0.05 if split_set == "iid" else 0.0)
                runs.append(
                    {
                        "split_set": split_set,
                        "model": model,
                        "seed": seed,
                        **{m: score for m in METRICS},
                        "severity_spearman": None if model == "majority" else score,
                        "per_regime": {r: score - 0.1 * i for i, r in enumerate(regimes)},
                    }
                )
    return {
        "version": "9.0.0",
        "generator_version": "0.4.0",
        "split_sets": ["iid", "cross_speed"],
        "seeds": [41, 42, 43],
        "metrics": list(METRICS),
        "summary": summarise(runs),
        "models": {},
        "timing_s": {"build": 12.3, "baselines": 456.7},
        "environment": {"cpus": 2},
    }


def _release_folder(path: Path, results: dict) -> Path:
    path.mkdir()
    (path / "results.json").write_text(json.dumps(results))
    (path / "config.toml").write_text("[signal]\nmax_step_s = 2.5e-05\n")
    return path


def test_release_file_renders_the_release_cards_tables(tmp_path):
    from datagen.release.card import regime_table, results_table

    results = _classification_results()
    document = docs_pages.release_file(
        _release_folder(tmp_path / "r", results),
        release="benchmark-v1",
        config="configs/benchmark-v1.toml",
    )
    assert docs_pages.metrics_table(document) == results_table(results)
    assert docs_pages.regime_table(document) == regime_table(results)
    assert "| cross_speed | majority class | 0.200 ± 0.010 |" in results_table(results)
    assert document["wall_s"] == {"build": 12, "baselines": 457}
    text = docs_pages.dump_release_file(document)
    assert json.loads(text) == json.loads(json.dumps(document))


def test_prognostics_release_file_keeps_the_readme_columns(tmp_path):
    def stats(rmse, life):
        return {
            "rmse_cycles": {"mean": rmse, "std": 0.0},
            "rmse_life": {"mean": life, "std": 0.0},
            "phm08_score": {"mean": 79544.4, "std": 0.0},
            "alpha_lambda_accuracy": {"mean": 0.125, "std": 0.0},
            "prognostic_horizon": {"mean": 0.0, "std": 0.0},
        }

    results = {
        "kind": "prognostics",
        "version": "9.0.0",
        "generator_version": "0.4.0",
        "seeds": [41],
        "summary": {"constant_mean": stats(89431.2, 0.37)},
        "ceiling": {"summary": {"regressor": stats(36812.0, 0.125)}},
        "timing_s": {"build": 28.0},
    }
    document = docs_pages.release_file(
        _release_folder(tmp_path / "p", results), release="prognostics-v1", config="c.toml"
    )
    table = docs_pages.metrics_table(document)
    assert "| constant_mean (the reference) | 89,431 | 0.370 | 79,544 | 0.125 | 0.000 |" in table
    assert "| ceiling: regressor on the true depth | 36,812 | 0.125 |" in table


def test_add_release_writes_its_file_and_the_readme_shows_the_newest(checkout, tmp_path):
    folder = _release_folder(tmp_path / "release", _classification_results())
    assert (
        main(
            [
                "docs",
                "--root",
                str(checkout),
                "--add-release",
                str(folder),
                "--name",
                "benchmark-v1",
                "--config",
                "configs/benchmark-v1.toml",
            ]
        )
        == 0
    )
    assert (checkout / docs_pages.RELEASES_FOLDER / "benchmark-v1-9.0.0.json").is_file()
    readme = (checkout / docs_pages.README).read_text()
    assert "1.0.0 indicators | v1 9.0.0 CNN ensemble | v1 9.0.0 indicators | v2 2.3.0" in readme
    assert "| 0.280 ± 0.006 | 0.800 ± 0.010 | 0.650 ± 0.010 | 0.438 ± 0.003 |" in readme
    assert "| 0.253 ± 0.000 | n/a | n/a | 0.402 ± 0.010 |" in readme  # a split set 9.0.0 lacks
    assert "v2 2.3.0 indicators vs reference |" in readme  # only a release that scores it
    assert "v1 1.3.0" not in readme
    assert "## benchmark-v1 9.0.0" in (checkout / docs_pages.RESULTS_PAGE).read_text()
    assert docs_pages.stale_pages(checkout, build_parser()) == []
