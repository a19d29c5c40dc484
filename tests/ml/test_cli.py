"""End to end through ``datagen``: train -> evaluate -> baseline, errors, lazy imports."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

from datagen.cli.app import build_parser, main
from ml.data import SpectrogramTransform
from ml.inputs import DEFAULT_INPUT
from ml.order_input import OrderSpectrogramTransform
from ml.sync_input import SynchronousSpectrogramTransform
from ml.train import Hyperparameters


def test_train_evaluate_baseline_end_to_end(dataset, tmp_path, capsys):
    run, baseline = str(tmp_path / "run"), str(tmp_path / "baseline")
    assert (
        main(
            [
                "train",
                str(dataset),
                "--out",
                run,
                "--epochs",
                "2",
                "--seed",
                "3",
                "--input",
                "time",
                "--select-on",
                "loss",
            ]
        )
        == 0
    )
    assert "best epoch" in capsys.readouterr().out
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert (info["seed"], info["hyperparameters"]["select_on"]) == (3, "loss")
    assert main(["evaluate", run, "--data", str(dataset), "--split", "test"]) == 0
    table = capsys.readouterr().out
    metrics = json.loads((tmp_path / "run" / "metrics-test.json").read_text())
    assert f"accuracy {metrics['accuracy']:.4f}" in table and "confusion matrix" in table
    assert main(["baseline", str(dataset), "--out", baseline]) == 0
    assert "indicators on test" in capsys.readouterr().out
    assert (tmp_path / "baseline" / "indicators" / "metrics-test.json").is_file()


def test_runs_share_a_cache_and_noise_options_reach_the_run(dataset, tmp_path, capsys):
    cache = tmp_path / "cache"
    common = [str(dataset), "--epochs", "1", "--input", "time", "--cache-dir", str(cache)]
    for name, extra in (("a", []), ("b", ["--noise-copies", "1", "--noise-snr-db", "3", "9"])):
        args = ["train", *common, "--out", str(tmp_path / name), "--jobs", "2", *extra]
        assert main(args) == 0
    assert not (tmp_path / "a" / "cache").exists() and not (tmp_path / "b" / "cache").exists()
    # the records' inputs, the default's two copies and run b's one copy
    assert len(list(cache.glob("*/spectrograms.npy"))) == 4
    info = json.loads((tmp_path / "b" / "run.json").read_text())
    assert (info["hyperparameters"]["noise_copies"], info["hyperparameters"]["noise_snr_db"]) == (
        1,
        [3.0, 9.0],
    )
    before = sorted(cache.rglob("*"))
    evaluate = ["evaluate", str(tmp_path / "b"), "--data", str(dataset), "--cache-dir", str(cache)]
    assert main(evaluate) == 0
    assert sorted(cache.rglob("*")) == before


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["evaluate", "{run}", "--data", "{data}", "--split", "val"],
            "split: must be one of ['test', 'train', 'validation'], got 'val'",
        ),
        (["evaluate", "{run}", "--data", "{other}"], "the dataset the run was trained on"),
        (
            ["train", "{data}", "--out", "{new}", "--input", "time", "--channel", "accel_gear_x"],
            "channel: must be one of ['accel_pinion_y', 'speed_hz'], got 'accel_gear_x'",
        ),
        (["train", "{other}", "--out", "{run}"], "pass --overwrite to replace it"),
        (
            ["train", "{data}", "--out", "{new}", "--split-set", "iid"],
            "split_set: must be one of []",
        ),
        (
            ["evaluate", "{run}", "{run}", "--data", "{data}"],
            "--out: must be a folder for the ensemble's metrics when 2 runs are scored",
        ),
        (
            ["evaluate", "{run}", "--data", "{data}", "--out", "{new}"],
            "--out: must be left out when",
        ),
        (
            ["evaluate", "{run}", "--data", "{data}", "--rule", "speed_gated"],
            "--rule: must be left out when one run is scored, got 'speed_gated'",
        ),
    ],
)
def test_bad_input_exits_2_with_a_message(
    args, message, dataset, other_dataset, trained_run, tmp_path, capsys
):
    paths = {"run": trained_run, "data": dataset, "other": other_dataset, "new": tmp_path / "new"}
    before = {p: p.stat().st_mtime_ns for p in trained_run.rglob("*")}
    assert main([a.format(**paths) for a in args]) == 2
    assert message in capsys.readouterr().err
    assert {p: p.stat().st_mtime_ns for p in trained_run.rglob("*")} == before
    assert not (tmp_path / "new" / "run.json").exists()


def test_cli_defaults_match_the_library_defaults():
    parser = build_parser()
    args = parser.parse_args(["train", "DATA", "--out", "RUN"])
    hp, transform, order = Hyperparameters(), SpectrogramTransform(), OrderSpectrogramTransform()
    assert (
        args.epochs,
        args.batch_size,
        args.lr,
        args.patience,
        args.schedule,
        args.select_on,
    ) == (hp.epochs, hp.batch_size, hp.learning_rate, hp.patience, hp.schedule, hp.select_on)
    assert (args.channel, args.window_s, args.hop_s) == (
        transform.channel,
        transform.window_s,
        transform.hop_s,
    )
    assert (args.samples_per_rev, args.window_revs, args.hop_revs, args.input_revs) == (
        order.samples_per_rev,
        order.window_revs,
        order.hop_revs,
        order.input_revs,
    )
    assert args.max_order is None  # each angle input keeps its own band
    # ... which the help states
    assert (order.max_order, SynchronousSpectrogramTransform().max_order) == (200.0, 400.0)
    sync = SynchronousSpectrogramTransform()
    assert (args.frame_revs, args.angle_hop_revs, args.mesh_order, args.parts) == (
        sync.frame_revs,
        sync.hop_revs,
        sync.mesh_order,
        sync.parts,
    )
    assert (args.axis, args.max_frequency_hz, args.frequency_bins) == (
        sync.axis,
        sync.max_frequency_hz,
        sync.frequency_bins,
    )
    assert args.circular_shift is hp.circular_shift
    assert (args.noise_copies, tuple(args.noise_snr_db)) == (hp.noise_copies, hp.noise_snr_db)
    assert args.input == DEFAULT_INPUT
    assert (args.seed, args.device, args.threads, args.split_set) == (0, "cpu", 1, None)


def _choices(parser, command, option):
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return next(a.choices for a in sub.choices[command]._actions if option in a.option_strings)


def test_cli_choices_are_the_library_vocabularies():
    """The ml commands list their choices by hand (reading them would import torch at
    registration); this keeps each list the library's own."""
    from datagen.analysis.tacho_tracking import ANGLE_CHANNELS
    from ml.ensemble import RULES
    from ml.inputs import INPUTS
    from ml.sync_input import AXES, PARTS
    from ml.train import DEVICES, SCHEDULES, SELECTIONS

    parser = build_parser()
    expected = {
        ("train", "--device"): DEVICES,
        ("train", "--schedule"): SCHEDULES,
        ("train", "--select-on"): SELECTIONS,
        ("train", "--input"): INPUTS,
        ("train", "--parts"): PARTS,
        ("train", "--axis"): AXES,
        ("train", "--angle"): ANGLE_CHANNELS,
        ("evaluate", "--rule"): RULES,
        ("evaluate", "--device"): DEVICES,
        ("baseline", "--angle"): ANGLE_CHANNELS,
        ("prognose", "--angle"): ANGLE_CHANNELS,
    }
    for (command, option), vocabulary in expected.items():
        assert sorted(_choices(parser, command, option)) == sorted(vocabulary), (command, option)


def test_registering_the_ml_commands_imports_neither_torch_nor_sklearn():
    code = (
        "import sys; from datagen.cli.app import build_parser; build_parser(); "
        "print(sorted({'torch', 'sklearn'} & set(sys.modules)))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "[]"
