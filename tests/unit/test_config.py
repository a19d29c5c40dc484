"""Build config: distributions, defaults, round trips, errors naming key/value/range, reference."""

import pickle
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from datagen.cli import main
from datagen.dataset import config as cfg
from datagen.dataset.config import (
    ConfigError,
    config_data,
    config_hash,
    load_config,
    parse_config,
    to_toml,
)
from datagen.dataset.config_reference import reference_markdown, reference_rows
from datagen.dataset.config_tables import FAULT_SIZE_KEYS, SignalConfig
from datagen.dataset.distributions import KINDS, Choice, Fixed, LogUniform, Uniform

ROOT = Path(__file__).resolve().parents[2]
HEALTHY = {"name": "healthy", "depth": [0, 0]}


def _dist(value):
    return parse_config({"noise": {"snr_db": value}}).noise.snr_db


# --- distributions -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, expected",
    [
        (20, Fixed(value=20.0)),
        ({"fixed": 25.5}, Fixed(value=25.5)),
        ({"choice": [10, 20]}, Choice(values=(10.0, 20.0))),
        ({"choice": [10, 20], "weights": [3, 1]}, Choice(values=(10.0, 20.0), weights=(3.0, 1.0))),
        ({"uniform": [10, 30]}, Uniform(low=10.0, high=30.0)),
        ({"log_uniform": [1, 100]}, LogUniform(low=1.0, high=100.0)),
    ],
)
def test_every_distribution_parses(value, expected):
    assert _dist(value) == expected


def test_fixed_draws_nothing_from_the_generator():
    rng = np.random.default_rng(1)
    assert Fixed(value=3.0).sample(rng) == 3.0
    assert rng.random() == np.random.default_rng(1).random()


def test_choice_follows_its_weights_and_never_draws_a_zero_weight():
    rng = np.random.default_rng(2)
    dist = Choice(values=(1.0, 2.0, 3.0), weights=(3.0, 1.0, 0.0))
    draws = np.array([dist.sample(rng) for _ in range(4000)])
    assert set(draws) == {1.0, 2.0}
    assert np.mean(draws == 1.0) == pytest.approx(0.75, abs=0.03)  # 4.4 sigma at n = 4000
    assert dist.support == (1.0, 2.0)


def test_uniform_and_log_uniform_stay_inside_and_centre_where_they_should():
    rng = np.random.default_rng(3)
    uniform = np.array([Uniform(low=10.0, high=30.0).sample(rng) for _ in range(4000)])
    log_uniform = np.array([LogUniform(low=1.0, high=100.0).sample(rng) for _ in range(4000)])
    assert uniform.min() >= 10.0 and uniform.max() <= 30.0
    assert uniform.mean() == pytest.approx(20.0, abs=0.5)  # sd of the mean 0.09
    assert log_uniform.min() >= 1.0 and log_uniform.max() <= 100.0
    assert np.log10(log_uniform).mean() == pytest.approx(1.0, abs=0.03)  # sd 0.009


def test_categorical_keys_take_a_name_or_a_choice_of_names():
    assert parse_config({"operating": {"profile": "ramp"}}).operating.profile == Fixed(value="ramp")
    both = parse_config({"operating": {"profile": {"choice": ["ramp", "random"]}}})
    assert both.operating.profile.support == ("ramp", "random")


# --- defaults, files, round trips ----------------------------------------------------------


def test_shipped_default_is_the_repository_quick_config():
    shipped = ROOT / "datagen" / "configs" / "quick.toml"
    assert shipped.read_bytes() == (ROOT / "configs" / "quick.toml").read_bytes()
    assert load_config() == load_config(ROOT / "configs" / "quick.toml")


def test_every_repository_config_loads():
    for path in sorted((ROOT / "configs").glob("*.toml")):
        assert load_config(path).n_samples > 0, path


def test_empty_config_is_the_schema_defaults():
    assert parse_config({}) == cfg.Config()
    assert [c.name for c in parse_config({}).classes] == ["healthy", "small", "medium", "large"]


def test_resolved_toml_reads_back_equal():
    config = parse_config(
        {
            "crack": {"angle_deg": {"choice": [30, 45], "weights": [1, 2]}},
            "specimen": {"bearing_stiffness_n_per_m": {"log_uniform": [5e8, 8e8]}},
            "operating": {"profile": "sinusoidal"},
            "noise": {"enabled": False},
        }
    )
    assert parse_config(tomllib.loads(to_toml(config))) == config


def test_resolved_toml_keeps_every_float_bit_for_bit():
    awkward = [0.1 + 0.2, 1e-7 / 3, 2.068e11 + 0.5, 1 / 3]
    config = parse_config(
        {
            "signal": {"settle_s": awkward[0] / 3},
            "specimen": {
                "youngs_modulus_pa": {"choice": awkward[2:3]},
                "mesh_damping_ratio": {"uniform": [awkward[1], 1 / 3]},
            },
        }
    )
    again = parse_config(tomllib.loads(to_toml(config)))
    assert again == config and config_hash(again) == config_hash(config)


def test_an_empty_override_table_in_a_regime_changes_nothing():
    bare = parse_config({"regimes": [{"name": "a"}]})
    empty = parse_config({"regimes": [{"name": "a", "operating": {"sinusoidal": {}}}]})
    assert empty == bare and config_hash(empty) == config_hash(bare)


def test_config_hash_covers_content_but_not_storage():
    base = load_config()
    data = config_data(base)
    data["output"] = {"format": "npz", "shard_size": 3}
    assert config_hash(parse_config(data)) == config_hash(base)
    data["dataset"]["seed"] += 1
    assert config_hash(parse_config(data)) != config_hash(base)


def test_int_given_for_a_float_key_is_a_float():
    assert parse_config({"signal": {"fs_hz": 40000}}).signal.fs_hz == 40000.0


# --- errors ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "data, message",
    [
        (
            {"operating": {"sinusoidal": {"fluctuation": 0.7}}},
            "operating.sinusoidal.fluctuation: must be a distribution with support in [0, 0.5], got 0.7",
        ),
        (
            {"signal": {"fs_hz": "fast"}},
            "signal.fs_hz: must be a number in [1000, 1e+06] Hz, got 'fast'",
        ),
        (
            {"dataset": {"seed": -1}},
            "dataset.seed: must be an integer in [0, 9223372036854775807], got -1",
        ),
        ({"dataset": {"seed": True}}, "dataset.seed: must be an integer in"),
        (
            {"output": {"format": "csv"}},
            "output.format: must be one of ['parquet', 'npz'], got 'csv'",
        ),
        (
            {"noise": {"snr_db": {"uniform": [30, 10]}}},
            "noise.snr_db.uniform: must be [low, high] with low <= high, got [30, 10]",
        ),
        ({"noise": {"snr_db": {"normal": [1, 2]}}}, "noise.snr_db: must be a distribution"),
        (
            {"specimen": {"youngs_modulus_pa": {"log_uniform": [0, 1e11]}}},
            "specimen.youngs_modulus_pa.log_uniform: must be [low, high] with 0 < low <= high",
        ),
        (
            {"operating": {"load_nm": {"choice": [1, -2]}}},
            "operating.load_nm: must be a distribution with support in [0, 10000] N m, got "
            "{'choice': [1, -2]}",
        ),
        (
            {"operating": {"profile": {"choice": ["ramp", "spiral"]}}},
            "operating.profile.choice: must be distinct names from ['constant', 'sinusoidal', 'ramp', "
            "'random'], got ['ramp', 'spiral']",
        ),
        (
            {"operating": {"profile": {"choice": ["ramp", "random"], "weights": [1]}}},
            "operating.profile.weights: must be 2 numbers >= 0, one per choice, with a positive sum",
        ),
        (
            {"signal": {"channels": ["accel_pinion_y", "encoder"]}},
            "signal.channels: must be a non-empty list of distinct names from ['accel_pinion_x'",
        ),
        ({"signal": 3}, "signal: must be a table ([signal]), got 3"),
        ({"classes": []}, "classes: must be a non-empty array of tables ([[classes]]), got []"),
        (
            {"classes": [HEALTHY, {"depth": [0.1, 0.2]}]},
            "classes[1].name: must be set: class name (label_name), got nothing",
        ),
        (
            {"classes": [HEALTHY, {"name": "x", "depth": [0.5, 1.2]}]},
            "classes[1].depth: must be inside [0, 1] (q / q_max), got [0.5, 1.2]",
        ),
        (
            {
                "classes": [
                    HEALTHY,
                    {"name": "a", "depth": [0.2, 0.5]},
                    {"name": "b", "depth": [0.4, 0.6]},
                ]
            },
            "classes[2].depth: must be a band above classes[1].depth = [0.2, 0.5]",
        ),
        (
            {"classes": [HEALTHY, {"name": "healthy", "depth": [0.1, 0.2]}]},
            "classes[1].name: must be a name no earlier class has, got 'healthy'",
        ),
        (
            {"classes": [{"name": "a", "depth": [0.1, 0.2]}]},
            "classes[0].depth: must be [0, 0]: class 0 is the healthy class, got [0.1, 0.2]",
        ),
        (
            {"classes": [HEALTHY, {"name": "a", "depth": [0, 0.2]}]},
            "classes[1].depth: must be a band with low > 0 (only class 0 is healthy), got [0.0, 0.2]",
        ),
        (
            {"crack": {"depth_unit": "mm"}, "classes": [HEALTHY, {"name": "x", "depth": [1, 5]}]},
            "classes[1].depth: must be inside [0, 3.93583] mm (q_max = h_b / sin(nu) at the largest "
            "crack.angle_deg, 45 deg), got [1.0, 5.0]",
        ),
        (
            {"splits": {"train": 0.5}},
            "splits: must be fractions summing to 1, got {'train': 0.5, "
            "'validation': 0.2, 'test': 0.2}",
        ),
        (
            {"dataset": {"specimens_per_class": 2}},
            "dataset.specimens_per_class: must be an integer >= 3 (one specimen per class in each split",
        ),
        (
            {"signal": {"fs_hz": 1000}},
            "signal.fs_hz: must be > 1218.7 Hz, twice the highest mesh "
            "frequency (19 teeth x 32.0711 Hz), got 1000.0",
        ),
        (
            {"operating": {"ramp": {"rate_hz_per_s": 100}}},
            "operating.ramp.rate_hz_per_s: must be within +-27.27 Hz/s",
        ),
        (
            {"specimen": {"transfer_path_resonance_hz": 9500}},
            "specimen.transfer_path_resonance_hz: must be below 9000 Hz (0.45 x signal.fs_hz), "
            "got 9500.0",
        ),
        ({"signal": {"duration_s": 1e-5}}, "signal.duration_s: must be >= 0.0001 s"),
    ],
)
def test_bad_value_names_key_value_and_range(data, message):
    with pytest.raises(ConfigError) as error:
        parse_config(data)
    assert str(error.value).startswith(message)


@pytest.mark.parametrize(
    "data, message",
    [
        ({"seed": 3}, "seed: must be a known key of the config (one of ['classes', 'crack', "),
        (
            {"operating": {"sinusoidal": {"fluctuaton": 0.1}}},
            "operating.sinusoidal.fluctuaton: must be a known key of [operating.sinusoidal] (did you "
            "mean fluctuation?), got 0.1",
        ),
        (
            {"classes": [HEALTHY, {"name": "a", "depth": [0.1, 0.2], "unit": "mm"}]},
            "classes[1].unit: must be a known key of [classes[1]]",
        ),
    ],
)
def test_unknown_key_is_an_error_naming_its_path(data, message):
    with pytest.raises(ConfigError) as error:
        parse_config(data)
    assert str(error.value).startswith(message)


def test_invalid_toml_and_missing_files_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[signal\nfs_hz = 1\n")
    with pytest.raises(ConfigError, match=re.escape(f"{bad}: must be a valid TOML file")):
        load_config(bad)
    with pytest.raises(ConfigError, match="must be a readable TOML file"):
        load_config(tmp_path / "absent.toml")


def test_direct_construction_is_checked_too():
    with pytest.raises(ConfigError, match=re.escape("signal.fs_hz: must be a number in [1000")):
        SignalConfig(fs_hz=-1.0)


def test_config_error_survives_pickling_to_and_from_workers():
    error = ConfigError("noise.snr_db", 200, "in [-20, 120] dB")
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) and again.name == "noise.snr_db"


def test_cli_prints_config_errors_and_exits_2(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text("[noise]\nsnr_db = 500\n")
    assert main(["build", str(path), "--out", str(tmp_path / "ds"), "--quiet"]) == 2
    assert "datagen: error: noise.snr_db: must be a distribution" in capsys.readouterr().err
    assert not (tmp_path / "ds").exists()


# --- reference ------------------------------------------------------------------------------


def _leaf_keys(data, prefix=""):
    """Key paths of the config data, walked independently of reference_rows."""
    for name, value in data.items():
        key = f"{prefix}{name}"
        if key == "specimen.gears":  # one row: a table of [gears] keys as distributions
            yield key
        elif name in ("classes", "regimes", "tones"):
            yield key
            yield from (f"{prefix}{name}[].{k}" for k in value[0])
        elif isinstance(value, dict) and not set(value) <= {*KINDS, "weights"}:
            yield from _leaf_keys(value, key + ".")
        else:
            yield key


def test_datagen_config_lists_every_key_with_type_default_and_range(capsys):
    assert main(["config"]) == 0
    text = capsys.readouterr().out
    keys = list(
        _leaf_keys(
            config_data(
                parse_config(
                    {
                        "regimes": [{"name": "a"}],
                        "noise": {"tones": [{"frequency_hz": 50, "level_db": -20}]},
                        "growth": {"enabled": True},
                        "gears": {"preset": "chen-shao-2011"},
                        "specimen": {
                            "gears": {"face_width_m": {"uniform": [0.0199, 0.0201]}},
                            "backlash_m": 1e-4,  # unset by default: not in the data
                        },
                        "signal": {"channels": ["accel_pinion_y", "tacho"]},
                    }
                )
            )
        )
    )
    # a class sets either a crack band, one fault kind's keys or a compound class's parts: the
    # others are not in its data
    parts = ("faults", "faults[].fault", "faults[].severity", "faults[].bearing")
    keys += [f"classes[].{k}" for k in ("fault", "bearing", "severity", *parts, *FAULT_SIZE_KEYS)]
    keys.append("dataset.reference_records")  # 0 by default, and never with [growth]
    assert len(keys) == len(reference_rows()) > 30
    for row in reference_rows():
        assert row.key in keys
        assert f"{row.key} ({row.type}) = {row.default}\n    allowed: {row.allowed}\n" in text
    rows = {row.key: row for row in reference_rows()}
    assert rows["operating.sinusoidal.fluctuation"].default == "{uniform = [0.01, 0.1]}"
    assert rows["operating.sinusoidal.fluctuation"].allowed == "support in [0, 0.5]"
    assert rows["classes[].depth"].default == "not set"
    assert rows["classes[].name"].default == "required"


def test_documented_configuration_reference_is_the_generated_one(capsys):
    """Regenerate with: .venv/bin/datagen docs (it writes docs/reference/configuration.md)."""
    page = (ROOT / "docs" / "reference" / "configuration.md").read_text(encoding="utf-8")
    assert main(["config", "--markdown"]) == 0
    generated = capsys.readouterr().out
    assert generated == reference_markdown()
    assert generated.strip() in page


def test_reference_defaults_are_toml_the_parser_accepts():
    """Each default, as the reference prints it, parses back inside its allowed range."""
    for row in reference_rows():
        if row.default != "required" and not row.key.startswith(("classes", "regimes")):
            section, _, name = row.key.rpartition(".")
            data = {}
            node = data
            for part in section.split("."):
                node = node.setdefault(part, {})
            if row.default == "not set":  # no value to parse back: absent from the data
                default = config_data(cfg.Config())
                for part in section.split("."):
                    default = default[part]
                assert name not in default, row.key
                continue
            node[name] = tomllib.loads(f"v = {row.default}")["v"]
            assert config_data(parse_config(data)) == config_data(cfg.Config()), row.key


def test_formats_are_the_ones_the_shard_writer_knows():
    from datagen.dataset import shards

    assert cfg.FORMATS == shards.FORMATS
