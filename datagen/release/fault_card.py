"""What the card of a multi-fault release says beyond a crack release's: labels, how the faults
are made, their columns, and the tables of per-class recall and within-type severity; and the
results-section phrases that differ by release kind (the scores' meaning, a resumed build).

A release is multi-fault when a class of its config has a fault other than the root crack
(:func:`is_fault_config`); its runs then carry the scores of :mod:`ml.fault_scores`.
"""

from __future__ import annotations

from datagen.dataset.config import Config, class_fault_kinds, fault_size_keys, is_crack_class
from datagen.physics.bearing_defects import is_bearing_kind

__all__ = [
    "FAULT_METRIC_NAMES",
    "cell_rows",
    "cell_table",
    "fault_column_docs",
    "fault_labels",
    "fault_making",
    "fault_scores_text",
    "fault_tables",
    "is_fault_config",
    "is_fault_results",
    "kept_shards_words",
    "recall_table",
    "scores_text",
    "severity_table",
]

FAULT_METRIC_NAMES = {
    "fault_type_accuracy": "fault-type accuracy",
    "healthy_auroc": "AUROC healthy/faulty",
    "severity_spearman": "Spearman severity within type (mean)",
}
"""Column labels of a multi-fault release that differ from a crack release's."""

CELL_MODELS = ("indicators", "cnn", "ceiling")
"""Models of a cell of :func:`recall_table` and :func:`severity_table`, in cell order."""

SIZE_WORDS = {
    "length_mm": ("mm", "length along the profile"),
    "width_mm": ("mm", "width (across the face; for a bearing defect, along the race)"),
    "depth_mm": ("mm", "depth into the flank"),
    "centre": ("1", "position of the centre along the active profile (0 root, 1 tip)"),
    "pits": ("1", "number of pits"),
    "radius_mm": ("mm", "pit radius"),
    "height_mm": ("mm", "height of the lost corner or tip, down from the tip"),
    "broken_fraction": ("1", "fraction of the face width broken off at the root"),
    "depth_um": ("um", "deepest wear along the profile"),
}
"""Unit and meaning of every fault size key (``<kind>_<key>`` columns)."""


def is_fault_config(config: Config) -> bool:
    """Whether a class of ``config`` has a fault other than the root crack."""
    return any(not is_crack_class(c) for c in config.classes)


def is_fault_results(results: dict) -> bool:
    """Whether a ``results.json`` document scores fault types."""
    return "fault_type_accuracy" in results.get("metrics", ())


def fault_labels(config: Config) -> str:
    """The paragraph under the class table of a multi-fault release."""
    return (
        "The label is the class: a fault type at a severity band, class 0 healthy. A class's "
        "fault type is its `fault` column (a compound class's is its parts joined by `+`, e.g. "
        "`spall+bearing_outer`). Every record of a specimen has the specimen's class and "
        "fault; the severity is drawn uniformly inside the band, once per specimen, and "
        "stored continuously (`fault_severity`, and each size as `<kind>_<size>`), so the "
        "data also serve severity regression within a type. Tooth faults sit on pinion tooth "
        "0 (wear on every pinion tooth); a bearing defect on the bearing its class names. A "
        "label says nothing about the operating condition."
    )


def fault_making(config: Config) -> str:
    """The card's bullet on how the faults of ``config`` are made."""
    kinds = {k for c in config.classes for k in class_fault_kinds(c)}
    tooth = sorted(k for k in kinds if not is_bearing_kind(k) and k != "crack")
    bearing = sorted(k for k in kinds if is_bearing_kind(k))
    parts = []
    if tooth:
        parts.append(
            f"tooth faults ({', '.join(tooth)}) as flank geometry: the sections they remove "
            "enter the potential-energy stiffness and the profile they change enters the mesh "
            "as a deviation, so the mesh may separate where a fault removes the contact "
            "(Chaari et al. 2008, Ma et al. 2016, Liang et al. 2016, Flodin & Andersson 1997)"
        )
    if bearing:
        parts.append(
            f"bearing defects ({', '.join(bearing)}) as force pulses into the bearing's degree "
            "of freedom along the line of action, at the defect frequency of the shaft angle with "
            "1 % random slip, modulated by the Stribeck load zone (inner race at the shaft "
            "frequency, ball at the cage frequency), raised-cosine edges and a plateau while a "
            "ball crosses the defect (McFadden & Smith 1984)"
        )
    if any(c.faults is not None for c in config.classes):
        parts.append("compound classes simulate both of their faults in one run")
    return "* **Faults**: " + "; ".join(parts) + ". Models and checks: the faults page of the docs."


def fault_column_docs(config: Config) -> list[tuple[str, str, str, str]]:
    """``(column, type, unit, meaning)`` of the fault columns of ``config``'s rows."""
    docs = [
        (
            "fault",
            "string",
            "",
            "fault type: healthy, crack, a tooth fault, a bearing defect, or a compound's parts "
            "joined by +",
        ),
        (
            "fault_severity",
            "float64",
            "1",
            "position in the class's severity band mapped onto the kind's sizes (crack: q / "
            "q_max; compound: the band position its parts share; 0 when healthy)",
        ),
    ]
    kinds = dict.fromkeys(
        k for c in config.classes if not is_crack_class(c) for k in class_fault_kinds(c)
    )
    for kind in kinds:
        if kind == "crack":
            continue
        for key in fault_size_keys(kind):
            unit, words = SIZE_WORDS.get(key, ("", key))
            docs.append((f"{kind}_{key}", "float64", unit, f"{kind}: {words} (NaN in other rows)"))
    return docs


def fault_scores_text(results: dict) -> str:
    """What the fault scores of the results table mean, in words."""
    bearing = any(f.startswith("env_") for f in results["models"]["indicators"].get("features", []))
    extra = (
        " On this release the indicators also read each shaft's bearing: the squared-envelope "
        "spectrum (1.5-4.5 kHz band) of the record less that shaft's synchronous average, its "
        "level at BPFO, BPFI and 2 BSF over the floor, and the spectral kurtosis."
        if bearing
        else ""
    )
    return (
        "Fault-type accuracy counts a prediction right when its class has the true fault type, "
        "whatever the severity; AUROC healthy/faulty ranks healthy against faulty records by "
        "the predicted probability of a fault; Spearman severity within type correlates, "
        "within each fault type of two or more classes, the true `fault_severity` with the "
        "predicted severity (the classes' mean severity weighted by the class probabilities "
        "renormalised over the type), and the table gives their mean (`ml.fault_scores`)." + extra
    )


def recall_table(results: dict, class_names: list[str] | None = None) -> str:
    """Markdown table of the mean test recall per class: class x split set, each cell the
    indicators / CNN / noise-free ceiling; rows in ``class_names`` order where given."""
    return cell_table("class", *cell_rows(results, "recall_per_class", class_names))


def severity_table(results: dict) -> str:
    """Markdown table of the mean within-type severity Spearman: type x split set, each cell the
    indicators / CNN / noise-free ceiling."""
    return cell_table("fault type", *cell_rows(results, "severity_spearman_per_type"))


def cell_rows(
    results: dict, key: str, order: list[str] | None = None
) -> tuple[list[str], list[dict]]:
    """The split sets and the rows of a per-class or per-type table of ``results``: each row
    ``{"name", "values"}``, ``values`` one ``[indicators, CNN, ceiling]`` (``None`` where
    undefined) per split set, from the summary's ``key``; rows in ``order`` where given (the
    JSON file holds them sorted by name), others after them."""
    summary = results["summary"]
    split_sets = list(results.get("split_sets", list(summary)))
    names = dict.fromkeys(
        name
        for split_set in split_sets
        for model in CELL_MODELS
        for name in summary.get(split_set, {}).get(model, {}).get(key, {})
    )
    if order is not None:
        rank = {name: i for i, name in enumerate(order)}
        names = sorted(names, key=lambda name: rank.get(name, len(rank)))
    rows = [
        {
            "name": name,
            "values": [
                [
                    summary.get(split_set, {}).get(model, {}).get(key, {}).get(name)
                    for model in CELL_MODELS
                ]
                for split_set in split_sets
            ],
        }
        for name in names
    ]
    return split_sets, rows


def cell_table(head: str, split_sets: list[str], rows: list[dict]) -> str:
    """Markdown of the rows of :func:`cell_rows`, cells ``a / b / c`` to two decimals."""
    lines = [
        f"| {head} | " + " | ".join(split_sets) + " |",
        "|---|" + "---|" * len(split_sets),
    ]
    for row in rows:
        cells = [
            " / ".join("n/a" if v is None else f"{v:.2f}" for v in values)
            for values in row["values"]
        ]
        lines.append(f"| {row['name']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def kept_shards_words(results: dict) -> str:
    """How much of the data the release's build kept from an earlier build ("" if none)."""
    build = results.get("build") or {}
    if not build.get("shards_kept"):
        return ""
    return (
        f" ({build['records_simulated']} records simulated; {build['shards_kept']} shards "
        "kept from an earlier build of this config, whose time is not counted)"
    )


def scores_text(results: dict) -> str:
    """What the detection and severity scores of the results table mean."""
    if is_fault_results(results):
        return fault_scores_text(results)
    return (
        "AUROC healthy/cracked ranks healthy against cracked records by the predicted "
        "probability of a crack; Spearman severity correlates the predicted severity (expected "
        "class index) with the true crack ratio."
    )


def fault_tables(results: dict, class_names: list[str]) -> str:
    """The per-class recall and within-type severity tables of a multi-fault release."""
    if not is_fault_results(results):
        return ""
    return (
        "Test recall per class (mean over the seeds; each cell indicators / CNN / noise-free "
        "ceiling):\n\n" + recall_table(results, class_names) + "\n\n"
        "Spearman correlation of the predicted with the true severity within each fault type "
        "(mean over the seeds; same cells):\n\n" + severity_table(results) + "\n\n"
    )
