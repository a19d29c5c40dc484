"""ml.sync_input: an impulse at a known angle, the mesh residual, shapes, runs, refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from datagen.errors import ParameterError
from ml.evaluate import evaluate
from ml.inputs import transform_from_run
from datagen.analysis.order_tracking import shaft_angle
from ml.sync_input import SynchronousSpectrogramTransform, mesh_residual
from ml.train import Hyperparameters, train

FS = 20_000.0
SMALL = SynchronousSpectrogramTransform(samples_per_rev=128, frame_revs=0.25, hop_revs=0.0625,
                                        max_order=40.0, mesh_order=5)


def run_up(seconds: float = 2.0):
    """Speed 8 -> 24 Hz and its shaft angle."""
    speed = np.linspace(8.0, 24.0, round(FS * seconds))
    return speed, shaft_angle(speed, FS)


def impulse_train(angle: np.ndarray, at_rev: float, width_rev: float = 0.004) -> np.ndarray:
    """A narrow Gaussian pulse once per revolution, centred at fraction ``at_rev`` of it."""
    phase = (angle / (2 * np.pi) - at_rev + 0.5) % 1.0 - 0.5
    return np.exp(-0.5 * (phase / width_rev) ** 2)


@pytest.mark.parametrize("at_rev", [0.2, 0.55, 0.9])
def test_an_impulse_gives_the_largest_broadband_frame_at_its_angle(at_rev):
    speed, angle = run_up()
    x = np.cos(19 * angle) + 3.0 * impulse_train(angle, at_rev)
    t = SynchronousSpectrogramTransform(parts="residual")
    spec = np.exp(t.record(x, speed, FS))
    assert spec.shape == (t.n_bins, t.n_frames)
    broadband = spec[round(40 * t.frame_revs):].sum(axis=0)  # orders 40 and above
    frame = int(broadband.argmax())
    # frame j's centre is at (j * hop + frame / 2) of a revolution
    centre = (frame * t.hop_revs + t.frame_revs / 2) % 1.0
    assert abs((centre - at_rev + 0.5) % 1.0 - 0.5) <= t.hop_revs / 2 + 1e-9
    # far from the impulse only the 1/19 ghost at every tooth that removing the mesh orders
    # (the pulse's own orders 19 k) leaves
    far = (frame + t.n_frames // 2) % t.n_frames
    assert broadband[far] < 0.1 * broadband[frame]


def test_mesh_harmonics_leave_no_residual_energy():
    speed, angle = run_up()
    x = 1.0 + np.cos(19 * angle) + 0.5 * np.sin(38 * angle + 0.3) + 0.2 * np.cos(95 * angle)
    t = SynchronousSpectrogramTransform()
    tsa, residual = t.signals(x, speed, FS)
    assert np.std(tsa) > 0.5
    assert np.max(np.abs(residual)) < 1e-3
    # the residual's spectrogram rows lie at the floor, the TSA's do not
    spec = t.record(x, speed, FS)
    assert spec[:t.bins_per_part].max() > np.log(0.1)
    assert spec[t.bins_per_part:].max() < np.log(1e-3)


def test_noise_not_locked_to_the_shaft_averages_out():
    speed, angle = run_up()
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, 1.0, angle.size)
    (tsa,) = SynchronousSpectrogramTransform(parts="tsa").signals(noise, speed, FS)
    n_revs = int(angle[-1] // (2 * np.pi))
    assert np.std(tsa) < 2.0 / np.sqrt(n_revs)


def test_mesh_residual_keeps_other_orders():
    grid = 2 * np.pi * np.arange(128) / 128
    x = 2.0 + np.cos(5 * grid) + 0.3 * np.cos(7 * grid) + 0.1 * np.sin(10 * grid)
    np.testing.assert_allclose(mesh_residual(x, 5), 0.3 * np.cos(7 * grid), atol=1e-12)


def test_every_record_gives_one_shape_and_the_transform_round_trips(dataset, tmp_path):
    from ml.data import open_data

    s = open_data(dataset, transform=SMALL, cache_dir=tmp_path)
    assert s.values.shape[1:] == (SMALL.n_bins, SMALL.n_frames)
    assert np.isfinite(np.asarray(s.values)).all()
    info = {"input": "synchronous", "transform": SMALL.to_dict()}
    assert transform_from_run(json.loads(json.dumps(info))) == SMALL
    assert SMALL.cache_key("a") != SynchronousSpectrogramTransform(
        **{**SMALL.to_dict(), "parts": "tsa"}).cache_key("a")


def test_synchronous_run_trains_evaluates_and_gives_probabilities(dataset, tmp_path):
    hp = Hyperparameters(epochs=2, batch_size=8)
    run = train(dataset, tmp_path / "run", transform=SMALL, hyperparameters=hp, seed=3,
                progress=False)
    assert run["input"] == "synchronous" and run["transform"] == SMALL.to_dict()
    assert run["input_shape"] == [SMALL.n_bins, SMALL.n_frames]
    metrics = evaluate(tmp_path / "run", dataset, split="test")
    probabilities = metrics["probabilities"]
    np.testing.assert_allclose(probabilities.sum(axis=1), 1.0, rtol=1e-6)
    assert (metrics["predictions"] == probabilities.argmax(axis=1)).all()
    train(dataset, tmp_path / "again", transform=SMALL, hyperparameters=hp, seed=3,
          progress=False)
    assert ((tmp_path / "run" / "history.json").read_bytes()
            == (tmp_path / "again" / "history.json").read_bytes())


@pytest.mark.parametrize("kwargs, match", [
    ({"samples_per_rev": 4}, "samples_per_rev"),
    ({"frame_revs": 1.5}, "frame_revs"),
    ({"hop_revs": 0.2}, "hop_revs"),  # 1 / 0.2 = 5 frames, under MIN_FRAMES
    ({"hop_revs": 0.3, "frame_revs": 0.5}, "hop_revs"),
    ({"frame_revs": 0.1}, "frame_revs"),  # 204.8 points
    ({"max_order": 2000.0}, "max_order"),
    ({"mesh_order": 0}, "mesh_order"),
    ({"parts": "phase"}, "parts"),
    ({"floor": 0.0}, "floor"),
    ({"channel": ""}, "channel"),
])
def test_bad_settings_are_refused(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        SynchronousSpectrogramTransform(**kwargs)


def test_a_revolution_of_the_wrong_length_is_refused():
    with pytest.raises(ParameterError, match="revolution"):
        SMALL.angle_spectrogram(np.zeros(100))


def test_noise_floor_gives_a_signal_to_noise_ratio():
    speed, angle = run_up()
    rng = np.random.default_rng(1)
    tone = np.cos(19 * angle)
    t = SynchronousSpectrogramTransform(noise_floor=True)
    quiet = t.record(tone + 0.1 * rng.normal(size=angle.size), speed, FS)
    # the same record ten times louder reads the same ratios
    np.testing.assert_allclose(t.record(10.0 * (tone + 0.1 * rng.normal(size=angle.size)),
                                        speed, FS)[:t.bins_per_part].mean(),
                               quiet[:t.bins_per_part].mean(), atol=0.1)
    # more noise, lower ratio at the mesh order
    mesh_bin = round(19 * t.frame_revs)
    noisy = t.record(tone + 1.0 * rng.normal(size=angle.size), speed, FS)
    assert noisy[mesh_bin].mean() < quiet[mesh_bin].mean() - 1.5
