"""Train :class:`ml.model.SeverityCNN` on a built dataset's spectrograms, reproducibly.

:func:`train` fits on the ``train`` split, selects the epoch and stops early on the
``validation`` split alone, and never reads the ``test`` labels; :mod:`ml.evaluate` does, once.
A run folder holds::

    RUN/run.json             dataset hash, split set and sizes, transform, hyper-parameters,
                             seeds, versions (written last: its presence marks a complete run)
    RUN/model.pt             state dict of the selected epoch (torch.load(weights_only=True))
    RUN/normalization.json   per-bin mean and std fitted on the train split
    RUN/history.json         per-epoch losses and accuracies, the selected epoch
    RUN/curves.png           loss and accuracy curves
    RUN/cache/<key>/         spectrograms of every row, keyed by dataset hash and transform
    RUN/metrics-<split>.json, RUN/confusion-<split>.png   written by ml.evaluate

Training is deterministic: torch runs with ``use_deterministic_algorithms(True)`` and an
explicit thread count, weights, data order and dropout draw from seeds derived from one
``seed`` by :class:`numpy.random.SeedSequence`, and the global torch generator is restored
afterwards. The same run twice gives the same ``history.json`` and ``model.pt``.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import os
import platform
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

import datagen
from datagen.dataset.files import atomic_write_bytes, atomic_write_text
from datagen.errors import ParameterError, require_int, require_range
from ml.augment import NoiseAugmentation, noisy_copies
from ml.data import SpectrogramDataset, open_data
from ml.inputs import INPUTS, Transform, default_transform
from ml.metrics import pyplot, save_png
from ml.model import SeverityCNN, count_parameters

__all__ = [
    "SCHEDULES",
    "Hyperparameters",
    "check_device",
    "check_run_folder",
    "clear_run_folder",
    "predict",
    "predict_proba",
    "random_crops",
    "read_run",
    "torch_settings",
    "train",
    "write_json",
]

DEVICES = ("cpu", "cuda")
SCHEDULES = ("constant", "onecycle")
"""Learning-rate schedules: a constant ``learning_rate``, or one cycle peaking at it."""
SELECTIONS = ("accuracy", "loss")
"""What picks the kept epoch: the highest validation accuracy, or the lowest validation loss."""
_STALE = ("run.json", "metrics-*.json", "confusion-*.png", "*/metrics-*.json", "*/confusion-*.png")


@dataclass(frozen=True, kw_only=True)
class Hyperparameters:
    """Optimisation and model settings (Adam; defaults after Zhao et al. 2020, see BENCHMARK).

    ``schedule="onecycle"`` runs the one-cycle policy of Smith & Topin [1]_ over ``epochs``
    (:class:`torch.optim.lr_scheduler.OneCycleLR`: a cosine warm-up over the first
    ``warmup`` fraction of the steps from ``learning_rate / 25`` to ``learning_rate``, then a
    cosine decay to ``learning_rate / 1e4``); early stopping may end it before the last step.

    Parameters
    ----------
    epochs : int
        Most epochs to train (>= 1).
    batch_size : int
        Training batch size (>= 1).
    learning_rate, weight_decay : float
        Adam step size (> 0; the peak of the one-cycle schedule, chosen on the validation split
        of benchmark v1 over 1e-3) and L2 weight decay (>= 0).
    patience : int
        Stop after this many epochs without a better validation figure (``select_on``; >= 1).
    width, dropout : int, float
        Passed to :class:`ml.model.SeverityCNN`.
    schedule : {"constant", "onecycle"}
        Learning-rate schedule, see above.
    warmup : float
        Fraction of the one-cycle steps spent warming up, in (0, 1).
    select_on : {"accuracy", "loss"}
        Which validation figure picks the weights kept and drives early stopping: the highest
        validation accuracy (ties to the lower loss), the figure the benchmark reports and the
        rule the indicator baseline selects by; or the lowest validation loss. The loss can be
        lowest at a barely trained epoch while the accuracy still rises: on benchmark v2 the
        frequency-axis CNN's loss is lowest at epoch 1, near ln 6 (uniform outputs), and
        grows as the model grows confident, so the loss rule kept near-chance weights
        (release 2.1.0).
    circular_shift : bool
        Turn each training input of an input whose frames wrap around the revolution
        (``transform.circular``, the synchronous input) by a random whole number of frames:
        the cracked tooth may sit at any angle of the shaft. Other inputs take a random crop
        instead, and evaluation reads every input unshifted.
    noise_copies : int
        Noisy copies of every training record (>= 0; :mod:`ml.augment`): each step reads a
        row as the record or one of its copies, drawn uniformly. Validation and evaluation
        read the records alone. The default, 2 copies at 0-25 dB, was chosen on benchmark v1's
        validation splits (seed 42) over 5-30 dB and over 4 copies; trained on v1's clean
        regimes, the CNN reads its noisy ones at 0.66 (``cross_snr`` test, seed 42) against
        0.47 without copies. The *Benchmarks* page of the documentation gives the measurements.
    noise_snr_db : tuple of float
        ``(low, high)``: the SNR of each copy's added white noise against the record, drawn
        uniformly in dB.

    References
    ----------
    .. [1] L. N. Smith, N. Topin, "Super-convergence: very fast training of neural networks
       using large learning rates", Proc. SPIE 11006 (2019) 1100612, arXiv:1708.07120.
    """

    epochs: int = 40
    batch_size: int = 32
    learning_rate: float = 3e-3
    weight_decay: float = 1e-5
    patience: int = 8
    width: int = 64
    dropout: float = 0.2
    schedule: str = "onecycle"
    warmup: float = 0.3
    circular_shift: bool = True
    select_on: str = "accuracy"
    noise_copies: int = 2
    noise_snr_db: tuple[float, float] = (0.0, 25.0)

    def __post_init__(self) -> None:
        require_int("noise_copies", self.noise_copies, 0)
        object.__setattr__(self, "noise_snr_db", self.noise_augmentation(copies=1).snr_db)
        if self.select_on not in SELECTIONS:
            raise ParameterError("select_on", self.select_on, f"one of {list(SELECTIONS)}")
        if self.schedule not in SCHEDULES:
            raise ParameterError("schedule", self.schedule, f"one of {list(SCHEDULES)}")
        require_range("warmup", self.warmup, 0.0, 1.0, low_open=True, high_open=True)
        if not isinstance(self.circular_shift, bool):
            raise ParameterError("circular_shift", self.circular_shift, "True or False")
        for name in ("epochs", "batch_size", "patience", "width"):
            require_int(name, getattr(self, name), 1)
        require_range("learning_rate", self.learning_rate, 0.0, low_open=True)
        require_range("weight_decay", self.weight_decay, 0.0)
        require_range("dropout", self.dropout, 0.0, 1.0, high_open=True)

    def noise_augmentation(self, copies: int | None = None) -> NoiseAugmentation | None:
        """The :class:`ml.augment.NoiseAugmentation` of ``noise_copies`` (or ``copies``);
        None for none."""
        copies = self.noise_copies if copies is None else copies
        return NoiseAugmentation(copies=copies, snr_db=self.noise_snr_db) if copies else None


def train(
    data: str | os.PathLike,
    out: str | os.PathLike,
    *,
    transform: Transform | None = None,
    hyperparameters: Hyperparameters = Hyperparameters(),
    seed: int = 0,
    split_set: str | None = None,
    device: str = "cpu",
    threads: int = 1,
    overwrite: bool = False,
    progress: bool = True,
    cache_dir: str | os.PathLike | None = None,
    jobs: int = 1,
    reference: bool = False,
) -> dict[str, object]:
    """Train a run into folder ``out`` and return its ``run.json`` document.

    Parameters
    ----------
    data : path-like
        Built dataset folder.
    out : path-like
        Run folder; refused if it already holds a run, unless ``overwrite``.
    transform : one of :data:`ml.inputs.INPUTS`, optional
        The input: a time-frequency STFT of the record; an order spectrogram
        (:mod:`ml.order_input`), trained on random crops of ``input_revs`` revolutions and
        evaluated on the whole record; or the angle spectrogram of the record's synchronous
        average (:mod:`ml.sync_input`), one fixed-size input per record. Default
        :func:`ml.inputs.default_transform`.
    hyperparameters : Hyperparameters
        Optimisation and model settings.
    seed : int
        Root seed of weights, data order, dropout and crop starts (>= 0).
    split_set : str, optional
        A split set in ``data/splits/`` instead of the ``split`` column.
    device : {"cpu", "cuda"}
        Where to train.
    threads : int
        Torch CPU threads during the run (>= 1); results depend on it.
    overwrite : bool
        Replace a run already in ``out``.
    progress : bool
        Show a progress bar over epochs (loss and validation accuracy) on stderr.
    cache_dir : path-like, optional
        Spectrogram cache folder (default ``out/cache``); runs on one dataset may share one.
    jobs : int
        Worker processes that compute missing cache entries (the inputs and their noisy
        copies); the run does not depend on it.
    reference : bool
        Read every record against its specimen's reference record: the input is its
        spectrogram stacked on its change against the reference's (a dataset built with
        ``dataset.reference_records``; :mod:`ml.reference`).
    """
    out = Path(out)
    transform = default_transform() if transform is None else transform
    require_int("seed", seed, 0)
    check_device(device)
    if not isinstance(transform, tuple(INPUTS.values())):
        raise ParameterError(
            "transform", type(transform).__name__, f"one of {[c.__name__ for c in INPUTS.values()]}"
        )
    check_run_folder(out, overwrite=overwrite)
    init_seed, order_seed, dropout_seed, crop_seed = (
        int(s) for s in np.random.SeedSequence(seed).generate_state(4)
    )
    cache = out / "cache" if cache_dir is None else cache_dir
    with torch_settings(threads), torch.random.fork_rng(devices=_rng_devices(device)):
        torch.manual_seed(dropout_seed)
        spectrograms = open_data(
            data,
            transform=transform,
            cache_dir=cache,
            split_set=split_set,
            jobs=jobs,
            reference=reference,
        )
        normalization = spectrograms.fit_normalization()
        augmentation = hyperparameters.noise_augmentation()
        copies = (
            ()
            if augmentation is None
            else noisy_copies(spectrograms, augmentation, cache, jobs=jobs)
        )
        train_set = spectrograms.torch_dataset("train", normalization, variants=copies)
        validation_set = spectrograms.torch_dataset("validation", normalization)
        class_names = spectrograms.class_names
        model = SeverityCNN(
            n_freq_bins=train_set.inputs.shape[1],
            n_classes=len(class_names),
            width=hyperparameters.width,
            dropout=hyperparameters.dropout,
            seed=init_seed,
        ).to(device)
        history = _fit(
            model,
            train_set,
            validation_set,
            hyperparameters,
            device=device,
            order_seed=order_seed,
            crop_seed=crop_seed,
            progress=progress,
        )
    run = {
        "kind": "cnn",
        "dataset_hash": spectrograms.dataset_hash,
        "data": str(Path(data).resolve()),
        "config_hash": spectrograms.dataset.file_metadata.get("config_hash"),
        "split_set": split_set,
        "split_sizes": {s: len(spectrograms.metadata(s)) for s in spectrograms.splits},
        "class_names": class_names,
        "input": transform.input,
        "transform": transform.to_dict(),
        "reference": reference,
        "input_shape": [
            train_set.inputs.shape[1],
            transform.input_frames or train_set.inputs.shape[2],
        ],
        "model": {
            "class": "SeverityCNN",
            "width": hyperparameters.width,
            "dropout": hyperparameters.dropout,
            "n_parameters": count_parameters(model),
        },
        "hyperparameters": asdict(hyperparameters),
        "seed": seed,
        "derived_seeds": {
            "init": init_seed,
            "data_order": order_seed,
            "dropout": dropout_seed,
            "crop": crop_seed,
        },
        "device": device,
        "threads": threads,
        "best_epoch": history["best_epoch"],
        "epochs_run": len(history["epochs"]),
        "versions": _versions(spectrograms.dataset.file_metadata),
    }
    clear_run_folder(out)
    buffer = io.BytesIO()
    torch.save({k: v.cpu() for k, v in model.state_dict().items()}, buffer)
    atomic_write_bytes(out / "model.pt", buffer.getvalue())
    write_json(out / "normalization.json", normalization.to_dict())
    write_json(out / "history.json", history)
    save_png(_curves_figure(history), out / "curves.png")
    write_json(out / "run.json", run)
    return run


def predict(
    model: nn.Module, dataset: SpectrogramDataset, *, device: str = "cpu", batch_size: int = 256
) -> tuple[np.ndarray, float]:
    """Predicted classes of every row of ``dataset`` (model in eval mode) and the mean loss."""
    probabilities, loss = predict_proba(model, dataset, device=device, batch_size=batch_size)
    return probabilities.argmax(axis=1), loss


def predict_proba(
    model: nn.Module, dataset: SpectrogramDataset, *, device: str = "cpu", batch_size: int = 256
) -> tuple[np.ndarray, float]:
    """Class probabilities (softmax, ``(n, n_classes)``) of every row and the mean loss.

    Each row is read whole, its valid frames only: rows of equal length go through the model
    together. After global average pooling the head is linear, so on an order spectrogram this
    is the mean of the logits of every crop of the record, up to the edges of the convolutions:
    a deterministic rule that uses every revolution, not only the first ``input_revs``.
    """
    model.eval()
    logits = torch.empty(len(dataset), model.n_classes)
    with torch.no_grad():
        for length in torch.unique(dataset.n_frames).tolist():
            rows = torch.nonzero(dataset.n_frames == length).flatten()
            for start in range(0, len(rows), batch_size):
                chosen = rows[start : start + batch_size]
                inputs = dataset.inputs[chosen, :, :length].to(device)
                logits[chosen] = model(inputs).cpu()
    loss = nn.functional.cross_entropy(logits, dataset.labels, reduction="mean").item()
    return torch.softmax(logits, dim=1).numpy(), loss


def random_crops(
    dataset: SpectrogramDataset,
    rows: torch.Tensor,
    generator: torch.Generator,
    *,
    shift: bool = False,
) -> torch.Tensor:
    """Inputs of ``rows``: each a crop of ``input_frames`` from a random start frame.

    With ``input_frames`` None the whole rows, and with ``shift`` on a dataset whose frames
    wrap (``dataset.circular``) each turned by a uniform random whole number of frames. The
    start is uniform over the frames where a whole crop fits in the row's valid frames (a
    random start revolution, in steps of the hop). A dataset with ``versions`` (noisy copies)
    first gives each row a uniformly drawn version of itself.
    """
    if dataset.versions is None:
        inputs = dataset.inputs[rows]
    else:
        drawn = (torch.rand(len(rows), generator=generator) * len(dataset.versions)).long()
        inputs = dataset.versions[drawn, rows]
    batch = torch.arange(len(rows))[:, None]
    if dataset.input_frames is None:
        if not (shift and dataset.circular):
            return inputs
        n_frames = dataset.inputs.shape[2]
        turns = (torch.rand(len(rows), generator=generator) * n_frames).long()
        frames = (turns[:, None] + torch.arange(n_frames)) % n_frames
        return inputs[batch, :, frames].transpose(1, 2)
    span = dataset.n_frames[rows] - dataset.input_frames + 1
    starts = (torch.rand(len(rows), generator=generator) * span).long()
    frames = starts[:, None] + torch.arange(dataset.input_frames)
    return inputs[batch, :, frames].transpose(1, 2)


@contextlib.contextmanager
def torch_settings(threads: int) -> Iterator[None]:
    """Run with ``threads`` torch threads and deterministic algorithms; restore both after."""
    require_int("threads", threads, 1)
    previous = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    try:
        yield
    finally:
        torch.set_num_threads(previous[0])
        torch.use_deterministic_algorithms(previous[1])


def check_run_folder(out: Path, *, overwrite: bool) -> None:
    """Refuse a folder that holds a run (a ``run.json``) unless ``overwrite``."""
    path = out / "run.json"
    if path.is_file() and not overwrite:
        previous = json.loads(path.read_text(encoding="utf-8"))
        raise ParameterError(
            "out",
            str(out),
            f"a folder holding no run yet (it holds a {previous.get('kind')} run on dataset "
            f"{str(previous.get('dataset_hash'))[:16]}...; pass --overwrite to replace it)",
        )


def clear_run_folder(out: Path) -> None:
    """Remove a previous run's ``run.json`` and metrics files before a new run is written."""
    for pattern in _STALE:
        for path in out.glob(pattern):
            path.unlink()


def read_run(run: str | os.PathLike, *, kind: str) -> dict[str, object]:
    """The ``run.json`` of a complete run of ``kind`` ("cnn" or "baseline") in folder ``run``."""
    path = Path(run) / "run.json"
    document = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    if document.get("kind") != kind:
        raise ParameterError(
            "run", str(run), f"a folder holding a complete {kind} run (run.json of kind {kind!r})"
        )
    return document


def write_json(path: Path, document: object) -> Path:
    """Write ``document`` as indented, key-sorted JSON atomically."""
    text = json.dumps(document, indent=2, sort_keys=True, allow_nan=False)
    return atomic_write_text(path, text + "\n")


def check_device(device: str) -> None:
    """Refuse a device other than "cpu" or an available "cuda"; set up deterministic cuBLAS."""
    if device not in DEVICES:
        raise ParameterError("device", device, f"one of {list(DEVICES)}")
    if device == "cuda":
        if not torch.cuda.is_available():
            raise ParameterError("device", device, "'cpu' (this torch build sees no CUDA GPU)")
        # deterministic cuBLAS needs a fixed workspace, set before its first use
        os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")


def _fit(
    model: SeverityCNN,
    train_set: SpectrogramDataset,
    validation_set: SpectrogramDataset,
    hp: Hyperparameters,
    *,
    device: str,
    order_seed: int,
    crop_seed: int,
    progress: bool,
) -> dict[str, object]:
    """Adam on the train set; keep the weights of the best epoch on validation (``hp.select_on``)."""
    optimizer = torch.optim.Adam(
        model.parameters(), lr=hp.learning_rate, weight_decay=hp.weight_decay
    )
    order = torch.Generator().manual_seed(order_seed)
    crops = torch.Generator().manual_seed(crop_seed)
    n_batches = -(-len(train_set) // hp.batch_size)
    scheduler = (
        torch.optim.lr_scheduler.OneCycleLR(
            optimizer,
            max_lr=hp.learning_rate,
            epochs=hp.epochs,
            steps_per_epoch=n_batches,
            pct_start=hp.warmup,
        )
        if hp.schedule == "onecycle"
        else None
    )
    epochs, best_key, best_state, best_epoch = [], (float("inf"), float("inf")), None, 0
    bar = tqdm(range(1, hp.epochs + 1), desc="train", unit="epoch", disable=not progress)
    for epoch in bar:
        model.train()
        total, correct = 0.0, 0
        permutation = torch.randperm(len(train_set), generator=order)
        for first in range(0, len(train_set), hp.batch_size):
            rows = permutation[first : first + hp.batch_size]
            inputs = random_crops(train_set, rows, crops, shift=hp.circular_shift).to(device)
            labels = train_set.labels[rows].to(device)
            logits = model(inputs)
            loss = nn.functional.cross_entropy(logits, labels)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            if scheduler is not None:
                scheduler.step()
            total += loss.item() * len(labels)
            correct += int((logits.argmax(dim=1) == labels).sum())
        predictions, validation_loss = predict(model, validation_set, device=device)
        record = {
            "epoch": epoch,
            "train_loss": total / len(train_set),
            "train_accuracy": correct / len(train_set),
            "learning_rate": optimizer.param_groups[0]["lr"],
            "validation_loss": validation_loss,
            "validation_accuracy": float(np.mean(predictions == validation_set.labels.numpy())),
        }
        epochs.append(record)
        bar.set_postfix(
            loss=f"{record['train_loss']:.4f}", val_acc=f"{record['validation_accuracy']:.3f}"
        )
        key = (
            (validation_loss, 0.0)
            if hp.select_on == "loss"
            else (-record["validation_accuracy"], validation_loss)
        )
        if key < best_key:
            best_key, best_epoch = key, epoch
            best_state = copy.deepcopy(model.state_dict())
        elif epoch - best_epoch >= hp.patience:
            break
    bar.close()
    model.load_state_dict(best_state)
    return {
        "epochs": epochs,
        "best_epoch": best_epoch,
        "selected_on": f"validation_{hp.select_on}",
        "stopped_early": len(epochs) < hp.epochs,
    }


def _curves_figure(history: dict[str, object]):
    plt = pyplot()
    epochs = [r["epoch"] for r in history["epochs"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for ax, metric in zip(axes, ("loss", "accuracy")):
        for split in ("train", "validation"):
            ax.plot(
                epochs,
                [r[f"{split}_{metric}"] for r in history["epochs"]],
                marker="o",
                ms=3,
                label=split,
            )
        ax.axvline(history["best_epoch"], color="grey", ls="--", lw=1, label="selected epoch")
        ax.set_xlabel("epoch")
        ax.set_ylabel(metric)
        ax.grid(alpha=0.3)
        ax.legend()
    return fig


def _rng_devices(device: str) -> list[int]:
    return [torch.cuda.current_device()] if device == "cuda" else []


def _versions(file_metadata: dict[str, object]) -> dict[str, object]:
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "torch": torch.__version__,
        "gearbox_datagen": datagen.__version__,
        "dataset_generator": file_metadata.get("generator_version"),
    }
