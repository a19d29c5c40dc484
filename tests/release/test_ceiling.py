"""The noise-free ceiling: the twin keeps every draw but the noise; the release reports it."""

from __future__ import annotations

import json
import math

from datagen.dataset.config import config_hash
from datagen.dataset.scenario import draw_sample, draw_specimen
from datagen.release.ceiling import CEILING_MODEL, CNN_CEILING_MODEL, noise_free_twin

KEPT = ("profile_kind", "mean_speed_hz", "fluctuation", "load_nm", "sample_id", "seed")


def test_the_twin_draws_every_specimen_and_condition_of_the_release_without_noise(mini):
    twin = noise_free_twin(mini)
    assert twin.noise.enabled is False and config_hash(twin) != config_hash(mini)
    assert twin.dataset.name == mini.dataset.name + "-noise-free"
    per = mini.dataset.specimens_per_class
    for specimen_id in (0, per + 3, 5 * per + 7):
        specimen, twin_specimen = (draw_specimen(c, specimen_id=specimen_id) for c in (mini, twin))
        assert specimen == twin_specimen
        for index in range(mini.dataset.samples_per_specimen):
            sample = draw_sample(mini, specimen, index=index)
            quiet = draw_sample(twin, twin_specimen, index=index)
            assert {k: getattr(quiet, k) for k in KEPT} == {k: getattr(sample, k) for k in KEPT}
            assert quiet.profile == sample.profile
            assert math.isfinite(sample.snr_db) and math.isnan(quiet.snr_db)


def test_a_release_reports_the_indicators_and_the_cnn_on_the_noise_free_twin(released):
    results = json.loads((released / "results.json").read_text())
    ceiling = results["ceiling"]
    assert ceiling["config_hash"] != results["config_hash"]
    assert ceiling["content_hash"] != results["content_hash"]
    indicators = {
        (r["split_set"], r["seed"]): r["n_test"]
        for r in results["runs"]
        if r["model"] == "indicators"
    }
    for model in (CEILING_MODEL, CNN_CEILING_MODEL):
        rows = [r for r in results["runs"] if r["model"] == model]
        assert {r["split_set"] for r in rows} == set(results["split_sets"])
        assert {r["seed"] for r in rows} == set(results["seeds"])
        # the same test specimens, scored without noise
        assert {(r["split_set"], r["seed"]): r["n_test"] for r in rows} == indicators
    cnn_ceiling = [r for r in results["runs"] if r["model"] == CNN_CEILING_MODEL]
    assert all(r["epochs_run"] >= 1 and r["best_epoch"] >= 1 for r in cnn_ceiling)
    card = (released / "README.md").read_text()
    assert "| iid | noise-free ceiling (indicators) |" in card
    assert "| iid | noise-free ceiling (CNN) |" in card
    assert "Test accuracy per operating regime" in card
    # the twin is scratch: nothing of it is left in the release
    assert not any("noise-free" in p.name for p in released.rglob("*"))


def test_the_cnn_ceiling_is_the_default_cnn_without_noisy_copies():
    from datagen.release.baselines import cnn_members
    from datagen.release.ceiling import cnn_ceiling_member
    from ml.train import Hyperparameters

    ((transform, overrides),) = cnn_ceiling_member().values()
    default, own = cnn_members()["cnn"]
    assert transform == default and overrides == {**own, "noise_copies": 0}
    assert Hyperparameters(**overrides).noise_augmentation() is None
    assert Hyperparameters(**own).noise_augmentation() is not None
