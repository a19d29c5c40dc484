"""The release card's words for its models: how each CNN was trained, the ensemble, the ceilings.

They are read from ``results.json`` (``models``), so the card says what the runs did, including
for results written by earlier generator versions (which lack some keys).
"""

from __future__ import annotations

__all__ = [
    "AXIS_WORDS",
    "ceiling_words",
    "cnn_training_words",
    "ensemble_rule",
    "second_member",
    "second_member_words",
    "selection_words",
]

AXIS_WORDS = {
    "order": "orders",
    "frequency": "Hz (order bins mapped with the record's mean shaft speed)",
    "both": "orders and Hz stacked",
}
"""The synchronous input's spectral axis, in words."""


def cnn_training_words(cnn: dict) -> str:
    """How a CNN run's inputs were drawn in training, in words, from its ``models`` entry."""
    hp = cnn["hyperparameters"]
    axis = (cnn.get("transform") or {}).get("axis")
    words = [] if axis is None else [f"spectral axis in {AXIS_WORDS.get(axis, axis)}"]
    if hp.get("circular_shift"):
        words.append("each training input turned by a random whole number of frames")
    if hp.get("noise_copies"):
        low, high = hp["noise_snr_db"]
        words.append(
            f"each drawn from the record or one of its {hp['noise_copies']} noisy copies "
            f"(white noise at an SNR of {low:g}-{high:g} dB against the record, `ml.augment`)"
        )
    return "; ".join(words) if words else "whole records, unturned"


def second_member(results: dict) -> str:
    return "cnn_order" if "cnn_order" in results["models"] else "cnn_frequency"


def second_member_words(results: dict) -> str:
    member = second_member(results)
    described = results["models"].get(member)
    if described is None:
        return "No second CNN"
    return f"The same CNN, {cnn_training_words(described)} (`{member}`)"


def ceiling_words(results: dict) -> str:
    twin = (results.get("ceiling") or {}).get("config_hash", "n/a")[:16]
    models = (
        "the indicator model and the CNN (without noisy copies) are"
        if "cnn_ceiling" in results["models"]
        else "the indicator model is"
    )
    return (
        f"For the noise-free ceilings {models} fitted and scored on the noise-free twin of the "
        "data (the same specimens, conditions and seeds, background noise off; rebuilt by the "
        f"release, config hash `{twin}`): what each method reads with a perfect sensor, so "
        "what the noise costs it and what the physics itself hides."
    )


def ensemble_rule(results: dict) -> str:
    """How the CNN ensemble combines its members, in words (results before 1.3.0 and 2.2.0
    took the plain mean and carry no ``rule_key``)."""
    if (results["models"].get("cnn_ensemble") or {}).get("rule_key") != "speed_gated":
        return "mean of their class probabilities"
    return (
        "mean class probability of the members that may read each record: a record whose "
        "mean shaft speed lies outside the range of the order-axis member's train records "
        "is left to the frequency-axis member, whose spectral axis keeps the structure's "
        "resonances in their bins at every speed"
    )


def selection_words(cnn: dict) -> str:
    """How the CNN's kept epoch was chosen (results without the key kept the lowest
    validation loss)."""
    return cnn.get("selection", "lowest validation loss")
