"""A release of ``configs/benchmark-v1-mini.toml`` with every baseline, built once per session.

The CNN gets one epoch per run (the mini is for the release path, not for its numbers); all
five split sets, three models and seeds 41, 42 and 43 run, in two worker processes.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MINI = ROOT / "configs" / "benchmark-v1-mini.toml"
V1 = ROOT / "configs" / "benchmark-v1.toml"
V2 = ROOT / "configs" / "benchmark-v2.toml"
FAULTS = ROOT / "configs" / "benchmark-faults-v1.toml"
FAULTS_MINI = ROOT / "configs" / "benchmark-faults-mini.toml"


@pytest.fixture(scope="session")
def mini():
    from datagen.dataset.config import load_config

    return load_config(MINI)


@pytest.fixture(scope="session")
def released(tmp_path_factory) -> Path:
    """``datagen release configs/benchmark-v1-mini.toml --out DIR --version 1.0.0``; read-only."""
    from datagen.cli import main

    out = tmp_path_factory.mktemp("release") / "v1-mini"
    assert (
        main(
            [
                "release",
                str(MINI),
                "--out",
                str(out),
                "--version",
                "1.0.0",
                "--epochs",
                "1",
                "--jobs",
                "2",
                "--quiet",
            ]
        )
        == 0
    )
    return out


@pytest.fixture(scope="session")
def fault_released(tmp_path_factory) -> Path:
    """``datagen release configs/benchmark-faults-mini.toml`` with one seed and one CNN epoch;
    read-only."""
    from datagen.cli import main

    out = tmp_path_factory.mktemp("release") / "faults-mini"
    argv = ["release", str(FAULTS_MINI), "--out", str(out), "--version", "1.0.0"]
    argv += ["--epochs", "1", "--seeds", "41", "--jobs", "2", "--quiet"]
    assert main(argv) == 0
    return out
