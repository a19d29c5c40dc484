"""ML subcommands of ``datagen`` (train, evaluate, baseline, prognose). Imports torch lazily.

Nothing here imports torch or scikit-learn at module level: ``datagen build`` loads this
module to register the subcommands and must stay free of them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from datagen.cli.options import default_jobs, positive_int


def _train(args: argparse.Namespace) -> int:
    from ml.data import SpectrogramTransform
    from ml.order_input import OrderSpectrogramTransform
    from ml.sync_input import SynchronousSpectrogramTransform
    from ml.train import Hyperparameters, train

    # --max-order is shared; without it each angle input keeps its own default
    band = {} if args.max_order is None else {"max_order": args.max_order}
    band.update(_angle_source(args))
    if args.input == "time":
        band = {}  # the time input reads no angle
        transform = SpectrogramTransform(
            channel=args.channel, window_s=args.window_s, hop_s=args.hop_s
        )
    elif args.input == "synchronous":
        transform = SynchronousSpectrogramTransform(
            channel=args.channel,
            samples_per_rev=args.samples_per_rev,
            frame_revs=args.frame_revs,
            hop_revs=args.angle_hop_revs,
            mesh_order=args.mesh_order,
            parts=args.parts,
            axis=args.axis,
            max_frequency_hz=args.max_frequency_hz,
            frequency_bins=args.frequency_bins,
            **band,
        )
    else:
        transform = OrderSpectrogramTransform(
            channel=args.channel,
            samples_per_rev=args.samples_per_rev,
            window_revs=args.window_revs,
            hop_revs=args.hop_revs,
            input_revs=args.input_revs,
            **band,
        )
    hyperparameters = Hyperparameters(
        epochs=args.epochs,
        batch_size=args.batch_size,
        learning_rate=args.lr,
        patience=args.patience,
        schedule=args.schedule,
        circular_shift=args.circular_shift,
        select_on=args.select_on,
        noise_copies=args.noise_copies,
        noise_snr_db=tuple(args.noise_snr_db),
    )
    run = train(
        args.data,
        args.out,
        transform=transform,
        hyperparameters=hyperparameters,
        seed=args.seed,
        split_set=args.split_set,
        device=args.device,
        threads=args.threads,
        overwrite=args.overwrite,
        jobs=args.jobs,
        cache_dir=args.cache_dir,
        reference=args.reference,
    )
    print(
        f"wrote {args.out}: best epoch {run['best_epoch']} of {run['epochs_run']}, "
        f"{run['model']['n_parameters']} parameters, splits {run['split_sizes']}"
    )
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from datagen.errors import ParameterError
    from ml.ensemble import evaluate_ensemble
    from ml.evaluate import evaluate
    from ml.metrics import format_table

    options = {
        "split": args.split,
        "device": args.device,
        "threads": args.threads,
        "cache_dir": args.cache_dir,
    }
    if len(args.run) == 1:
        if args.out is not None:
            raise ParameterError(
                "--out",
                str(args.out),
                "left out when one run is scored (its metrics go into the run folder)",
            )
        if args.rule is not None:
            raise ParameterError("--rule", args.rule, "left out when one run is scored")
        metrics = evaluate(args.run[0], args.data, **options)
        folder = args.run[0]
    else:
        if args.out is None:
            raise ParameterError(
                "--out",
                None,
                f"a folder for the ensemble's metrics when {len(args.run)} runs are scored",
            )
        metrics = evaluate_ensemble(
            args.run, args.data, out=args.out, rule=args.rule or "mean", **options
        )
        folder = args.out
    print(format_table(metrics))
    print(f"wrote {Path(folder) / f'metrics-{args.split}.json'}")
    return 0


def _baseline(args: argparse.Namespace) -> int:
    from ml.baselines import run_baselines
    from ml.metrics import format_table

    results = run_baselines(
        args.data,
        args.out,
        channel=args.channel,
        split_set=args.split_set,
        seed=args.seed,
        overwrite=args.overwrite,
        angle_source=args.angle,
    )
    for splits in results.values():
        for metrics in splits.values():
            print(format_table(metrics))
    print(f"wrote {args.out}")
    return 0


def _prognose(args: argparse.Namespace) -> int:
    from ml.prognostics import format_prognostics_table, run_prognostics

    results = run_prognostics(
        args.data,
        args.out,
        channel=args.channel,
        seed=args.seed,
        progress=True,
        angle_source=args.angle,
    )
    print(format_prognostics_table(results))
    print(f"wrote {args.out}")
    return 0


def _angle_source(args: argparse.Namespace) -> dict[str, object]:
    """The angle-source fields of an angle input: ``--angle``, and with ``tacho`` the pulses
    per revolution that the dataset's file metadata records."""
    if args.angle == "speed":
        return {}
    from datagen.dataset.reader import open_dataset

    pulses = open_dataset(args.data).file_metadata.get("tacho_pulses_per_rev", 1)
    return {"angle_source": "tacho", "pulses_per_rev": int(pulses)}


def _add_device(p) -> None:
    """--device and --threads, shared by train and evaluate."""
    p.add_argument("--device", choices=["cpu", "cuda"], default="cpu")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")


def _add_cache_dir(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--cache-dir",
        type=Path,
        default=None,
        help="input cache, which runs on one dataset may share (default: RUN/cache)",
    )


def add_ml_commands(sub) -> None:
    """Register the ML subcommands on the ``datagen`` subparsers object ``sub``."""
    p = sub.add_parser(
        "train", help="train the severity CNN on a dataset's order (or time-frequency) spectrograms"
    )
    p.add_argument("data", type=Path, help="built dataset folder")
    p.add_argument("--out", type=Path, required=True, help="run folder to write")
    p.add_argument(
        "--epochs", type=int, default=40, help="most epochs (early stopping on validation)"
    )
    p.add_argument("--seed", type=int, default=0, help="root seed of weights, data order, dropout")
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--lr", type=float, default=3e-3, help="Adam (peak) learning rate")
    p.add_argument(
        "--patience",
        type=int,
        default=8,
        help="epochs without a better validation figure (--select-on)",
    )
    p.add_argument(
        "--select-on",
        choices=["accuracy", "loss"],
        default="accuracy",
        help="keep the epoch of highest validation accuracy (ties to the lower "
        "loss) or of lowest validation loss",
    )
    p.add_argument(
        "--schedule",
        choices=["constant", "onecycle"],
        default="onecycle",
        help="learning-rate schedule (one cycle peaks at --lr)",
    )
    p.add_argument(
        "--input",
        choices=["time", "order", "synchronous"],
        default="synchronous",
        help="angle spectrogram of the time-synchronous average on the speed_hz "
        "channel (default), order spectrogram, or time-frequency STFT",
    )
    g = p.add_argument_group("--input time")
    g.add_argument("--window-s", type=float, default=0.0256, help="STFT frame length in seconds")
    g.add_argument("--hop-s", type=float, default=0.0128, help="STFT hop in seconds")
    g = p.add_argument_group("--input order")
    g.add_argument(
        "--samples-per-rev", type=int, default=2048, help="angle-grid points per pinion revolution"
    )
    g.add_argument("--window-revs", type=float, default=2.0, help="frame length in revolutions")
    g.add_argument("--hop-revs", type=float, default=0.5, help="frame advance in revolutions")
    g.add_argument(
        "--max-order",
        type=float,
        default=None,
        help="highest order kept (default: 200 for --input order, 400 for synchronous)",
    )
    g.add_argument(
        "--input-revs",
        type=float,
        default=8.0,
        help="revolutions per input (a random crop in training, the whole record at evaluation)",
    )
    g = p.add_argument_group("--input synchronous (also --samples-per-rev, --max-order)")
    g.add_argument(
        "--frame-revs",
        type=float,
        default=0.25,
        help="frame length along the averaged revolution, in revolutions",
    )
    g.add_argument(
        "--angle-hop-revs",
        type=float,
        default=0.03125,
        help="frame advance along the averaged revolution, in revolutions",
    )
    g.add_argument(
        "--mesh-order", type=int, default=19, help="pinion teeth: orders removed from the residual"
    )
    g.add_argument(
        "--parts",
        choices=["tsa", "residual", "both"],
        default="both",
        help="transform the average, its mesh residual, or both stacked",
    )
    g.add_argument(
        "--axis",
        choices=["order", "frequency", "both"],
        default="frequency",
        help="spectral axis: Hz (order bins mapped with the record's mean shaft "
        "speed, so the structure's resonances keep their bins at every speed) "
        "or orders (to --max-order)",
    )
    g.add_argument(
        "--max-frequency-hz",
        type=float,
        default=None,
        help="top of the frequency axis (at most fs / 2; default 0.4 fs, the "
        "acquisition chain's passband)",
    )
    g.add_argument("--frequency-bins", type=int, default=101, help="points of the frequency axis")
    g.add_argument(
        "--circular-shift",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="turn each training input by a random number of frames around the "
        "revolution (the cracked tooth may sit at any angle)",
    )
    g.add_argument(
        "--reference",
        action="store_true",
        help="read each record against its specimen's reference record (a dataset with "
        "dataset.reference_records): its input stacked on the change against the reference's",
    )
    p.add_argument(
        "--jobs",
        type=positive_int,
        default=default_jobs(),
        help="worker processes that compute the inputs' cache (default: the available cores; "
        "the run does not depend on it)",
    )
    _add_cache_dir(p)
    g = p.add_argument_group("noise augmentation")
    g.add_argument(
        "--noise-copies",
        type=int,
        default=2,
        help="noisy copies of every training record, white noise at a drawn SNR "
        "(default %(default)s; 0: none)",
    )
    g.add_argument(
        "--noise-snr-db",
        type=float,
        nargs=2,
        metavar=("LOW", "HIGH"),
        default=(0.0, 25.0),
        help="range of the copies' SNR against the record, dB (default 0 25)",
    )
    _add_common(p)
    _add_device(p)
    p.set_defaults(func=_train)

    p = sub.add_parser(
        "evaluate", help="score a trained run (or the mean of several) on one split of its dataset"
    )
    p.add_argument(
        "run",
        type=Path,
        nargs="+",
        help="run folder written by 'datagen train'; several: their ensemble (--rule)",
    )
    p.add_argument("--data", type=Path, required=True, help="the dataset the run was trained on")
    p.add_argument("--split", default="test", help="split to score (default: test)")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for the ensemble's metrics (with several runs)",
    )
    p.add_argument(
        "--rule",
        choices=["mean", "speed_gated"],
        default=None,
        help="with several runs: the mean class probability (default), or that of "
        "the members that may read each record (order-axis runs only within "
        "their training speeds)",
    )
    _add_cache_dir(p)
    _add_device(p)
    p.set_defaults(func=_evaluate)

    p = sub.add_parser("baseline", help="majority-class and condition-indicator baselines")
    p.add_argument("data", type=Path, help="built dataset folder")
    p.add_argument("--out", type=Path, required=True, help="run folder to write")
    p.add_argument("--seed", type=int, default=0, help="random-forest seed")
    _add_common(p)
    p.set_defaults(func=_baseline)

    p = sub.add_parser(
        "prognose",
        help="causal remaining-useful-life baselines of a run-to-failure (growth) dataset",
    )
    p.add_argument("data", type=Path, help="built growth dataset folder")
    p.add_argument(
        "--out", type=Path, required=True, help="folder to write (its feature cache is reused)"
    )
    p.add_argument("--seed", type=int, default=0, help="regressor seed")
    p.add_argument("--channel", default="accel_pinion_y", help="vibration channel to use")
    p.add_argument(
        "--angle",
        choices=["speed", "tacho"],
        default="speed",
        help="shaft angle from the exact speed_hz channel or from the tacho pulses",
    )
    p.set_defaults(func=_prognose)


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--channel", default="accel_pinion_y", help="vibration channel to use")
    p.add_argument(
        "--angle",
        choices=["speed", "tacho"],
        default="speed",
        help="shaft angle from the exact speed_hz channel or from the tacho pulses",
    )
    p.add_argument(
        "--split-set",
        metavar="NAME",
        help="assign splits by the specimen lists of DATA/splits/NAME.json",
    )
    p.add_argument("--overwrite", action="store_true", help="replace a run already in --out")
