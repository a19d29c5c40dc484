"""The release card's words and table for the reference-record task (:mod:`ml.reference`).

A release whose dataset has reference records scores ``indicators_ref`` and ``cnn_ref`` beside
the single-record models; the card says what reading the reference buys on every split set:
the reference models' accuracy against the best single-record model and the noise-free
ceilings.
"""

from __future__ import annotations

from datagen.release.baselines import MODELS, REFERENCE_MODELS

__all__ = ["SINGLE_RECORD_MODELS", "reference_section"]

CEILINGS = ("ceiling", "cnn_ceiling")
"""The noise-free ceilings (:mod:`datagen.release.ceiling`), listed apart."""
SINGLE_RECORD_MODELS = tuple(
    m for m in MODELS if m not in (*REFERENCE_MODELS, *CEILINGS, "majority")
)
"""The models that read one record alone, of which the card names the best."""


def reference_section(results: dict, model_names: dict[str, str]) -> str:
    """The card's paragraph and table on the reference records ("" without them)."""
    summary = results["summary"]
    split_sets = [n for n, models in summary.items() if set(REFERENCE_MODELS) & set(models)]
    if not split_sets:
        return ""
    present = [
        m for m in (*REFERENCE_MODELS, *CEILINGS) if any(m in summary[s] for s in split_sets)
    ]
    header = ["split set", "best single record"] + [model_names[m] for m in present]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in split_sets:
        models = summary[name]
        singles = {m: _accuracy(models, m) for m in SINGLE_RECORD_MODELS if m in models}
        best = max(singles, key=singles.get)
        cells = [name, f"{singles[best]:.3f} ({model_names[best]})"]
        for model in present:
            if model not in models:
                cells.append("")
            elif model in REFERENCE_MODELS:
                gain = _accuracy(models, model) - singles[best]
                cells.append(f"{_accuracy(models, model):.3f} ({gain:+.3f})")
            else:
                cells.append(f"{_accuracy(models, model):.3f}")
        lines.append("| " + " | ".join(cells) + " |")
    return (
        "### What the reference records buy\n\n"
        "Every specimen has reference records: its own gear pair before the fault (the same "
        "errors, bearings and transfer path, no crack), each at the speed and load of one of "
        "its records, with its own sensor noise (split `reference`, label -1; no model trains "
        "or is scored on them). Both reference models (`ml.reference`) pair each record with "
        "the reference of its specimen nearest in measured mean speed. `indicators against the "
        "reference` reads the indicators, their changes against the reference, and the "
        "indicators of the change of the synchronous average (the record's minus the "
        "reference's: what the gear errors leave out), with the indicators' classifier grid, "
        "chosen on validation; `CNN against the reference` is the default CNN on its input "
        "stacked on the change of that input against the reference's. Mean test accuracy over "
        "the seeds, the gain over the best single-record model of the split set in brackets, "
        "and the noise-free ceilings (which read one record):\n\n" + "\n".join(lines) + "\n\n"
    )


def _accuracy(models: dict, model: str) -> float:
    return float(models[model]["accuracy"]["mean"])
