"""The release card: the ``README.md`` of a benchmark release.

Beside the build card's front matter (:mod:`datagen.dataset.card`) it has one ``configs:``
entry per split set, and says how the data is made (the physics and its references), what every
column means with its unit, the label semantics, the operating regimes, the split sets and
their checksums, the baseline results, intended uses, known limits, licence, versions, and the
commands that regenerate and verify it.
"""

from __future__ import annotations

import os
from pathlib import Path

import datagen
from datagen.dataset.card import (
    TAGS,
    class_table,
    data_files,
    files_by_split,
    reference_text,
    size_category,
    write_card,
)
from datagen.dataset.config import SPLITS, Config
from datagen.dataset.guarantee import GUARANTEE
from datagen.dataset.manifest import ManifestEntry
from datagen.dataset.plan import Plan
from datagen.dataset.scenario import CHANNEL_UNITS
from datagen.dataset.splits import SplitSet
from datagen.release.baselines import MODELS
from datagen.release.card_limits import contact_losses, span, uses_and_limits
from datagen.release.card_models import (
    ceiling_words,
    cnn_training_words,
    ensemble_rule,
    second_member,
    second_member_words,
    selection_words,
)
from datagen.release.card_reference import reference_section
from datagen.release.fault_card import (
    FAULT_METRIC_NAMES,
    fault_column_docs,
    fault_labels,
    fault_making,
    fault_tables,
    is_fault_config,
    is_fault_results,
    kept_shards_words,
    scores_text,
)

METRIC_NAMES = {
    "accuracy": "accuracy",
    "balanced_accuracy": "balanced accuracy",
    "macro_f1": "macro-F1",
    "healthy_auroc": "AUROC healthy/cracked",
    "severity_spearman": "Spearman severity",
    "fault_type_accuracy": "fault-type accuracy",
}

INPUT_WORDS = {
    "time": "time-frequency spectrograms of the record",
    "order": "order-domain spectrograms (the record resampled on the shaft angle; orders by "
    "revolutions)",
    "synchronous": "the angle spectrogram of the record's synchronous average and its mesh "
    "residual (orders by angle within the revolution)",
}
"""The CNN's input, in words, by ``--input`` kind."""

MODEL_NAMES = {
    "cnn": "CNN",
    "cnn_order": "CNN, order axis",
    "cnn_frequency": "CNN, frequency axis",  # the second member before v1 1.4.0 and v2 2.3.0
    "cnn_ensemble": "CNN ensemble (orders + frequency)",
    "indicators": "indicators",
    "cnn_ref": "CNN against the reference",
    "indicators_ref": "indicators against the reference",
    "majority": "majority class",
    "ceiling": "noise-free ceiling (indicators)",
    "cnn_ceiling": "noise-free ceiling (CNN)",
}

COLUMN_DOCS = (
    (
        "sample_id",
        "int64",
        "",
        "unique record id: specimen_id x samples_per_specimen + j (reference records after all)",
    ),
    (
        "specimen_id",
        "int64",
        "",
        "gear pair id: label x specimens_per_class + k; every split set is grouped by it",
    ),
    (
        "split",
        "string",
        "",
        "the iid split (train, validation, test; reference for reference records); other split "
        "sets are in splits/<name>.json",
    ),
    ("label", "int64", "", "severity class index, 0 = healthy (the table above); -1: reference"),
    ("label_name", "string", "", "class name"),
    ("crack_depth_m", "float64", "m", "root-crack depth q on pinion tooth 0 (0 when healthy)"),
    (
        "crack_ratio",
        "float64",
        "1",
        "q / q_max, with q_max = h_b / sin(nu) the deepest crack the model allows (0 when healthy)",
    ),
    (
        "crack_angle_rad",
        "float64",
        "rad",
        "crack angle nu to the tooth centreline (NaN when healthy)",
    ),
    (
        "accuracy_grade",
        "int64",
        "",
        "ISO 1328-1 accuracy grade within which the specimen's "
        "pitch, profile and run-out errors were drawn (0: ideal "
        "gears)",
    ),
    ("profile", "string", "", "speed-profile kind: constant, sinusoidal, ramp, random"),
    ("mean_speed_hz", "float64", "Hz", "mean pinion-shaft speed f0 over the record"),
    (
        "fluctuation",
        "float64",
        "1",
        "sinusoidal: amplitude F of f0 (1 + F sin(2 pi fm t + phi)); "
        "random: standard deviation over the mean; ramp: abs(end - "
        "start) / f0 over the record; constant: 0",
    ),
    ("load_nm", "float64", "N m", "load torque on the gear (output) shaft at f0"),
    (
        "snr_db",
        "float64",
        "dB",
        "signal-to-noise ratio of the accelerometer channels against "
        "the filtered clean signal (NaN without noise)",
    ),
    ("regime", "string", "", "operating regime of the specimen (the table above)"),
    (
        "noise_color_alpha",
        "float64",
        "1",
        "exponent alpha of the background noise's spectral "
        "density 1/f^alpha: 0 white, 1 pink, 2 brown (NaN "
        "without noise)",
    ),
    (
        "min_mesh_force_n",
        "float64",
        "N",
        "smallest mesh force over the record, of any tooth "
        "pair in contact where the gears have errors",
    ),
    (
        "contact_loss",
        "int64",
        "",
        "how many times a tooth pair separated before its contact ended, "
        "after settling (the contact model simulates it); 0: teeth in contact",
    ),
    ("seed", "int64", "", "the record's SeedSequence state folded to 63 bits"),
)

GROWTH_COLUMN_DOCS = (
    (
        "cycle",
        "float64",
        "cycles",
        "pinion revolutions from the start of the life to the record "
        "(load cycles of the cracked tooth)",
    ),
    ("life_fraction", "float64", "1", "cycle / failure_cycle"),
    ("rul_cycles", "float64", "cycles", "remaining useful life: failure_cycle - cycle"),
    ("failure_cycle", "float64", "cycles", "the life's failure cycle (one per specimen)"),
    (
        "failure_mode",
        "string",
        "",
        "fracture (K_max reached K_IC) or depth_limit (the crack "
        "reached q_max, where the stiffness model ends)",
    ),
    ("hours", "float64", "h", "operating time to the record at the duty speeds"),
)
"""Columns of a run-to-failure release, after ``crack_angle_rad``."""

CHANNEL_DOCS = {
    "accel_pinion_x": "pinion bearing acceleration normal to the line of action, after the "
    "transfer path, with noise",
    "accel_pinion_y": "pinion bearing acceleration along the line of action, after the transfer "
    "path, with noise",
    "accel_gear_x": "gear bearing acceleration normal to the line of action, after the transfer "
    "path, with noise",
    "accel_gear_y": "gear bearing acceleration along the line of action, after the transfer "
    "path, with noise",
    "dte": "dynamic transmission error, exact",
    "speed_hz": "pinion-shaft speed, exact (an ideal tachometer)",
    "angle_rad": "pinion-shaft angle, exact",
    "mesh_stiffness": "mesh stiffness at the pinion angle, exact",
}

REFERENCES = (
    'Hashim, Mishra & Shakya, "A mathematical model based digital twin for gearboxes operating '
    'at variable speeds" (IIT Madras): the seed paper; its Figures 3-10 are redrawn by '
    "`datagen figures`.",
    "D. C. H. Yang, J. Y. Lin, J. Mech. Trans. Autom. Des. 109 (1987) 189-196: potential-energy "
    "tooth stiffness.",
    "X. Tian, MSc thesis, University of Alberta, 2004; S. Wu, M. J. Zuo, A. Parey, J. Sound Vib. "
    "317 (2008) 608-624: the cracked-tooth stiffness and the 19/48 gear set.",
    "P. Sainsot, P. Velex, O. Duverger, J. Mech. Des. 126 (2004) 748-752: fillet-foundation "
    "compliance.",
    "Z. Chen, Y. Shao, Eng. Fail. Anal. 18 (2011) 2149-2164: root circle below the base circle.",
    "I. Howard, S. Jia, J. Wang, Mech. Syst. Signal Process. 15 (2001) 831-853; S. He, R. Gunda, "
    "R. Singh, J. Sound Vib. 301 (2007) 927-949: the 6-DOF model with sliding friction.",
    "S. M. Cox, P. C. Matthews, J. Comput. Phys. 176 (2002) 430-455; A.-K. Kassam, L. N. "
    "Trefethen, SIAM J. Sci. Comput. 26 (2005) 1214-1233: the ETDRK4 integrator.",
    "Z. Zhao et al., ISA Transactions 107 (2020) 224-255: the deep-learning diagnosis benchmark "
    "whose protocol flaws (recording leakage, test-set model selection) these splits avoid.",
)


def write_release_card(
    root: str | os.PathLike,
    plan: Plan,
    entries: list[ManifestEntry],
    *,
    version: str,
    split_sets: dict[str, SplitSet],
    split_files: dict[str, dict[str, list[str]]],
    content_hash: str,
    results: dict | None,
) -> Path:
    """Write the ``README.md`` of a release.

    Parameters
    ----------
    root : path-like
        The release folder.
    plan : Plan
        The dataset's plan.
    entries : list of ManifestEntry
        Its shards.
    version : str
        Data version ``X.Y.Z``.
    split_sets : dict of str to SplitSet
        The split sets, by name.
    split_files : dict of str to dict of str to list of str
        For each split set, the shard paths of each split (:func:`datagen.dataset.splits.split_files`);
        each becomes a ``configs:`` entry of that name.
    content_hash : str
        :func:`datagen.dataset.hashing.content_hash` of the data.
    results : dict, optional
        The ``results.json`` document of the baselines (None: a data-only release).
    """
    config = plan.config
    rows = sum(e.rows for e in entries)
    configs = [{"config_name": "default", "data_files": data_files(files_by_split(entries))}]
    configs += [
        {"config_name": name, "data_files": data_files(split_files[name])} for name in split_sets
    ]
    front_matter = {
        "license": config.dataset.license,
        "pretty_name": config.dataset.name,
        "version": version,
        "task_categories": ["other"],
        "tags": TAGS,
        "size_categories": [size_category(rows)],
        "configs": configs,
    }
    sections = [
        _intro(plan, rows, version, content_hash),
        _loading(split_sets),
        _making(config),
        _labels(config),
        _regimes(config),
        _columns(config),
        _split_section(config, split_sets),
        _results_section(results, list(config.class_names)),
        uses_and_limits(config, contact_losses(root), rows),
        _versions(config, plan.config_hash, version, content_hash),
        _regenerate(),
    ]
    return write_sections(root, front_matter, sections)


def write_sections(root: str | os.PathLike, front_matter: dict, sections: list[str]) -> Path:
    """Write a release card: ``front_matter``, then the Markdown ``sections`` a blank line apart."""
    body = "\n\n".join(section.rstrip("\n") for section in sections) + "\n"
    return write_card(root, front_matter=front_matter, body=body)


def _intro(plan: Plan, rows: int, version: str, content_hash: str) -> str:
    config = plan.config
    sig = config.signal
    return (
        f"# {config.dataset.name} {version}\n\n"
        "A benchmark of synthetic vibration records of a single-stage spur gearbox "
        f"({config.gears.teeth_pinion}/{config.gears.teeth_gear} teeth) "
        "with a root crack on one pinion tooth, for machine-learning fault diagnosis. "
        f"{rows} records of {sig.duration_s:g} s at {sig.fs_hz:g} Hz from {plan.n_specimens} "
        f"specimens (independent gear pairs, {config.dataset.specimens_per_class} per class, "
        f"{config.dataset.samples_per_specimen} records each"
        + (
            f" and {config.dataset.reference_records} reference records"
            if config.dataset.reference_records
            else ""
        )
        + f") in {len(config.classes)} "
        "severity classes, with a continuous ground-truth crack depth on every record, the "
        "exact shaft speed sampled with the vibration, and official split sets grouped by "
        "specimen. Made by the gearbox digital twin `datagen` "
        f"{datagen.__version__}; content hash `{content_hash}`."
        + (
            "\n\n" + reference_text(config) + " They are the `reference` split of the "
            "`default` config of this card."
            if config.dataset.reference_records
            else ""
        )
    )


def _loading(split_sets: dict[str, SplitSet]) -> str:
    names = ", ".join(f"`{n}`" for n in split_sets)
    return (
        "## Loading\n\n"
        f"Every split set ({names}) is a `configs:` entry of this card, so\n\n"
        "```python\n"
        "import datasets\n"
        'ds = datasets.load_dataset("DIR", "cross_speed")   # train / validation / test\n'
        "```\n\n"
        "reads its splits as Parquet (signals as fixed-length float32 arrays); `default` is the "
        "iid split of the `split` column. With this project's tools: "
        "`datagen.dataset.reader.open_dataset(DIR)` (metadata as a DataFrame, signals as zero-copy "
        "numpy arrays), `ml.data.load_split_set(DIR, NAME)`, and `datagen train DIR --out RUN "
        "--split-set NAME` / `datagen baseline DIR --out RUN --split-set NAME`."
    )


def _making(config: Config) -> str:
    refs = "\n".join(f"{i}. {ref}" for i, ref in enumerate(REFERENCES, start=1))
    return (
        "## How the data is made\n\n"
        "* **Mesh stiffness**: potential energy of each tooth (bending, shear, axial) with a "
        "fillet foundation and Hertz contact, tabulated over the pinion angle; the root crack "
        "is a straight line from the root of pinion tooth 0 at angle nu with depth q, valid up "
        "to q_max = h_b / sin(nu) [2-5].\n"
        "* **Dynamics**: a six-degree-of-freedom lumped model (each gear translates along and "
        "normal to the line of action and rotates) with mesh damping and sliding friction whose "
        "sign switches at the pitch point [6]. The speed profile prescribes the rigid-body "
        "rotation; stiffness and friction are indexed by the pinion angle, never by time "
        "modulo a mesh period, so variable speed changes only angle(t), as in the seed paper "
        "[1]. Integrated by fourth-order exponential time differencing between the contact "
        "breakpoints [7]; " + _acquisition(config) + "\n"
        "* **Sensor**: a second-order transfer-path resonance per specimen, then Gaussian "
        f"background noise at the record's SNR ({_background(config)}), stored as float32.\n"
        "* **Randomness**: every draw comes from `numpy.random.SeedSequence(dataset.seed, "
        "spawn_key=ids)`: a specimen's crack, material, bearings, damping and transfer path from "
        "its own key, a record's operating condition and noise from another. The bytes of a "
        "record depend on the config and its ids only, not on workers, shard sizes or order.\n"
        "* **Scatter between specimens**: Young's modulus, bearing stiffness and damping, mesh "
        "damping, friction and the transfer path are drawn per specimen (ranges in "
        "`config.toml`, `[specimen]`).\n"
        f"* **Manufacturing errors**: {_grades(config)}\n"
        + (f"{fault_making(config)}\n" if is_fault_config(config) else "")
        + f"\nReferences\n\n{refs}"
    )


def _labels(config: Config) -> str:
    if is_fault_config(config):
        return "## Labels\n\n" + "\n".join(class_table(config)) + "\n\n" + fault_labels(config)
    return (
        "## Labels\n\n" + "\n".join(class_table(config)) + "\n\n"
        "The label is the severity class of the specimen's crack: its depth band, in increasing "
        "order, with class 0 healthy. Every record of a specimen has the specimen's label and "
        "crack; depths are drawn uniformly inside the band, once per specimen, and stored "
        "continuously (`crack_ratio`, `crack_depth_m`), so the data also serve severity "
        "regression. A label says nothing about the operating condition."
    )


def _regimes(config: Config) -> str:
    if not config.regimes:
        return (
            "## Operating conditions\n\nEvery record draws its speed profile, mean speed, "
            "load and SNR from `[operating]` and `[noise]` of `config.toml`."
        )
    lines = [
        "## Operating regimes",
        "",
        "The operating condition is a property of the specimen: each class's specimens are dealt "
        "in equal shares to the regimes below, and every record of a specimen draws its speed "
        "profile, mean speed, fluctuation, load and SNR inside its regime. This is what makes "
        "`cross_speed` and `cross_snr` both grouped by specimen and free of discarded rows.",
        "",
        "| regime | share | profiles | mean speed (Hz) | sinusoidal F | ramp (Hz/s) | random "
        "std | load (N m) | SNR (dB) | cross_speed | cross_snr |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    total = sum(r.weight for r in config.regimes)
    for index, regime in enumerate(config.regimes):
        op, noise = config.conditions(index)
        snr = span(noise.snr_db) if noise.enabled else "no noise"
        lines.append(
            f"| {regime.name} | {regime.weight / total:.0%} | {', '.join(op.profile.support)} | "
            f"{span(op.mean_speed_hz)} | {span(op.sinusoidal.fluctuation)} | "
            f"{span(op.ramp.rate_hz_per_s)} | {span(op.random.std_fraction)} | "
            f"{span(op.load_nm)} | {snr} | {regime.cross_speed} | {regime.cross_snr} |"
        )
    return "\n".join(lines)


def _columns(config: Config) -> str:
    lines = [
        "## Columns",
        "",
        "One row per record. Scalars:",
        "",
        "| column | type | unit | meaning |",
        "|---|---|---|---|",
    ]
    docs = list(COLUMN_DOCS)
    if config.growth.enabled:
        at = [d[0] for d in docs].index("crack_angle_rad") + 1
        docs[at:at] = GROWTH_COLUMN_DOCS
    if is_fault_config(config):
        at = [d[0] for d in docs].index("label_name") + 1
        docs[at:at] = fault_column_docs(config)
    for name, dtype, unit, doc in docs:
        if name == "regime" and not config.regimes:
            continue
        lines.append(f"| `{name}` | {dtype} | {unit} | {doc} |")
    sig = config.signal
    lines += [
        "",
        f"Signals, each `fixed_size_list<float32>[{round(sig.duration_s * sig.fs_hz)}]` "
        f"sampled at {sig.fs_hz:g} Hz after {sig.settle_s:g} s of simulated start-up:",
        "",
        "| signal | unit | meaning |",
        "|---|---|---|",
    ]
    for name in sig.channels:
        lines.append(f"| `{name}` | {CHANNEL_UNITS[name]} | {CHANNEL_DOCS[name]} |")
    lines += [
        "",
        "File metadata (Parquet key-value, prefix `datagen.`): `fs_hz`, `duration_s`, "
        "`channels`, `units`, `class_names`, `mesh_order` (pinion teeth), "
        "`teeth_gear`, `config_hash`, `generator_version`, `split`, `shard_index`, "
        "`shard_count`.",
    ]
    return "\n".join(lines)


def _split_section(config: Config, split_sets: dict[str, SplitSet]) -> str:
    per = config.dataset.samples_per_specimen
    lines = [
        "## Split sets",
        "",
        "Every split set assigns whole specimens, so no gear pair has records on two sides; "
        "`validation` is always drawn from the train side's distribution (model selection never "
        "sees the shifted domain) and `test` is read once. `splits/<name>.json` lists the "
        'specimen ids of each split with `sha256` = SHA-256 of `json.dumps({"test": [...], '
        '"train": [...], "validation": [...]}, sort_keys=True, separators=(",", ":"))`, '
        "ids sorted.",
        "",
        "| split set | train | validation | test | sha256 (first 16 hex digits) | definition |",
        "|---|---|---|---|---|---|",
    ]
    for name, split_set in split_sets.items():
        counts = [
            f"{len(split_set.specimens[s])} ({len(split_set.specimens[s]) * per})" for s in SPLITS
        ]
        lines.append(
            f"| `{name}` | {' | '.join(counts)} | `{split_set.sha256[:16]}` | "
            f"{split_set.description} |"
        )
    lines += [
        "",
        "Counts are specimens (records). The severity sets hold out depths *inside* "
        "each class band, so every test label was seen in training and accuracy "
        "still measures what it says; their depth ranges per side are in the split "
        "files (`details.depth_ranges`).",
    ]
    return "\n".join(lines)


def _results_section(results: dict | None, class_names: list[str]) -> str:
    if results is None:
        return (
            "## Baseline results\n\nThis is a data-only release (`--skip-baselines`); "
            "`datagen release CONFIG --out DIR --version X.Y.Z` runs them."
        )
    cnn = results["models"]["cnn"]
    timing = results["timing_s"]
    seeds = ", ".join(str(s) for s in results["seeds"])
    return (
        "## Baseline results\n\n"
        f"Test-split scores, mean ± standard deviation (ddof 1) over seeds {seeds}; "
        "`results.json` holds every run. Models: the 1D-CNN "
        f"(`ml.model.SeverityCNN`, {cnn['n_parameters']} parameters) on "
        f"{INPUT_WORDS.get(cnn.get('input', 'time'), cnn.get('input'))}; Adam with a "
        f"one-cycle learning rate, at most {cnn['hyperparameters']['epochs']} epochs, the "
        f"weights of the epoch with the {selection_words(cnn)}; {cnn_training_words(cnn)}. "
        f"{second_member_words(results)}, and the ensemble of the two: the "
        f"{ensemble_rule(results)} (`ml.ensemble`). The indicators: computed order "
        "tracking on `speed_hz`, the synchronous average, its residual and difference signals "
        "over every mesh harmonic in the order band, FM0, FM4, M6A, M8A, NA4, NB4, energy "
        "ratio, sideband level factor, sideband energy ratio, per-tooth residual energy peak "
        "and noise floors from the spread between revolutions, plus the mean speed and its "
        "fluctuation from `speed_hz`; gradient boosting or a random forest, chosen on "
        "validation per run from a fixed grid (`models.indicators.candidates`). The majority "
        "class of train. Each fits on `train`, selects on `validation` only, "
        f"and is scored once on `test`. {ceiling_words(results)} "
        + scores_text(results)
        + "\n\n"
        + results_table(results)
        + "\n\n"
        + fault_tables(results, class_names)
        + reference_section(results, MODEL_NAMES)
        + "Test accuracy per operating regime (mean over the seeds):\n\n"
        + regime_table(results)
        + "\n\n"
        f"Wall time on {results['environment']['cpus']} CPU cores: build "
        f"{timing['build']:.0f} s{kept_shards_words(results)}, baselines {timing['baselines']:.0f} s in "
        f"{results['environment']['jobs']} worker processes (indicators "
        f"{timing['indicators']:.0f} s; summed over the runs, CNN {timing['cnn']:.0f} s and "
        f"indicators with majority {timing['forest']:.0f} s; noise-free twin and ceiling "
        f"{timing.get('ceiling', 0.0):.0f} s). Every run's folder is under "
        f"`baselines/<split set>/` (`cnn-seed41/` and `{second_member(results)}-seed41/`: weights, "
        "normalisation, history, metrics; `cnn_ensemble-seed41/`: its metrics and members; "
        "`forest-seed41/`: the indicator model's and the majority class's metrics)."
    )


def metric_label(metric: str, results: dict) -> str:
    """The column label of ``metric`` in the results table of ``results``."""
    if is_fault_results(results) and metric in FAULT_METRIC_NAMES:
        return FAULT_METRIC_NAMES[metric]
    return METRIC_NAMES[metric]


def results_table(results: dict) -> str:
    """The Markdown table of a ``results.json`` document: split set x model, mean ± std."""
    metrics = results["metrics"]
    lines = [
        "| split set | model | " + " | ".join(metric_label(m, results) for m in metrics) + " |",
        "|---|---|" + "---|" * len(metrics),
    ]
    for split_set, model, scores in _summary_rows(results):
        cells = [_mean_std(scores[m]) for m in metrics]
        name = MODEL_NAMES.get(model, model)
        lines.append(f"| {split_set} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def regime_table(results: dict) -> str:
    """Markdown table of the mean test accuracy per operating regime: split set x model.

    A cell is empty where the split set's test side holds no record of that regime.
    """
    regimes = sorted(
        {
            r
            for models in results["summary"].values()
            for scores in models.values()
            for r in scores.get("per_regime", {})
        }
    )
    if not regimes:
        return ""
    lines = [
        "| split set | model | " + " | ".join(regimes) + " |",
        "|---|---|" + "---|" * len(regimes),
    ]
    for split_set, model, scores in _summary_rows(results):
        per = scores.get("per_regime", {})
        cells = [f"{per[r]:.3f}" if r in per else "" for r in regimes]
        name = MODEL_NAMES.get(model, model)
        lines.append(f"| {split_set} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _summary_rows(results: dict):
    """``(split set, model, scores)`` in release order (JSON files hold them sorted by name)."""
    summary = results["summary"]
    for split_set in results.get("split_sets", list(summary)):
        models = summary.get(split_set, {})
        for model in sorted(models, key=lambda m: MODELS.index(m) if m in MODELS else len(MODELS)):
            yield split_set, model, models[model]


def _mean_std(score: dict) -> str:
    return "n/a" if score["mean"] is None else f"{score['mean']:.3f} ± {score['std']:.3f}"


def _acquisition(config: Config) -> str:
    """How the accelerations are sampled, in words."""
    if config.signal.acquisition == "box_average":
        return (
            "accelerations are interval averages (a box filter, which folds mesh harmonics "
            "above the Nyquist frequency into the record)."
        )
    return (
        "accelerations pass an anti-aliasing chain: an 8th-order elliptic low-pass of the "
        "bearing velocities integrated exactly with the modal state, differenced and "
        "equalised, flat within 0.1 dB to 0.4 fs, aliases at least 100 dB down from 0.6 fs; "
        "0.4-0.5 fs is its transition band."
    )


def _grades(config: Config) -> str:
    """The gears' accuracy in words."""
    grades = sorted(int(g) for g in config.specimen.accuracy_grade.support)
    if grades == [0]:
        return "none: every gear is geometrically ideal."
    return (
        "single pitch deviations of every tooth, a profile deviation (slope and form) of "
        "every tooth, and the run-out of each gear, drawn per specimen within the ISO "
        f"1328-1:2013 tolerances of grade {span(config.specimen.accuracy_grade)} (0: "
        "ideal); they excite the mesh as a transmission error, each tooth pair acting on "
        "its deflection less its combined deviation (Velex & Maatar 1996)."
    )


def _background(config: Config) -> str:
    """The background noise in words: its colour, and the tones of every regime."""
    tables = (
        [config.conditions(i)[1] for i in range(len(config.regimes))]
        if config.regimes
        else [config.noise]
    )
    spans = sorted({span(noise.color_alpha) for noise in tables})
    colour = "white" if spans == ["0"] else "spectral density 1/f^alpha, alpha " + "; ".join(spans)
    tones = sorted({(t.frequency_hz, t.level_db) for noise in tables for t in noise.tones})
    if tones:
        colour += "; tones " + ", ".join(f"{f:g} Hz at {level:g} dB" for f, level in tones)
    return colour


def _versions(config: Config, config_hash: str, version: str, content_hash: str) -> str:
    return (
        "## Licence and versions\n\n"
        f"Data licence: `{config.dataset.license}`. Generator: `gearbox-datagen` "
        f"{datagen.__version__} (MIT). Data version {version}; config hash `{config_hash}` "
        "(SHA-256 of the canonical JSON of `config.toml` less `[output]`); content hash "
        f"`{content_hash}` (SHA-256 of the decoded rows and file metadata, independent of file "
        "format and sharding). A change of generator version may change the bytes; the data "
        "version changes with them."
    )


def _regenerate() -> str:
    return (
        "## Regenerate and verify\n\n"
        "```bash\n"
        "datagen release config.toml --out DIR2 --version X.Y.Z   # the same data, splits and "
        "baselines\n"
        "datagen verify DIR --regenerate 20                       # checksums, then 20 records "
        "re-simulated and compared\n"
        "```\n\n"
        "`manifest.json` lists every shard (path, split, rows, bytes, sha256) and, under "
        "`files`, the split files, `results.json` and `config.toml` with their checksums; "
        "`datagen verify` fails naming any file that is missing or altered.\n\n" + GUARANTEE
    )
