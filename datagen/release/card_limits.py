"""The "Uses and limits" section of a release card: what the data may be used for, and what
the twin does not model (:func:`datagen.release.card.write_release_card`)."""

from __future__ import annotations

from datagen.dataset.config import Config, class_fault_kinds
from datagen.dataset.reader import open_dataset
from datagen.physics.bearing_defects import is_bearing_kind
from datagen.physics.dynamics import GearboxParams


def span(dist) -> str:
    """A distribution as a table cell: ``v``, ``[low, high]`` or ``one of a, b, c``."""
    from datagen.dataset.distributions import Choice, Fixed

    if isinstance(dist, Fixed):
        return f"{dist.value:g}"
    if isinstance(dist, Choice):
        return "one of " + ", ".join(f"{v:g}" for v in dist.support)
    return f"[{dist.low:g}, {dist.high:g}]"


def contact_losses(root) -> int:
    """Records of the release in which the teeth separated (``contact_loss`` > 0)."""
    separations = open_dataset(root).metadata.get("contact_loss")
    return 0 if separations is None else int((separations > 0).sum())


def fault_limits(config: Config) -> str:
    """The limits lines of the faults the release's classes hold."""
    kinds = {k for c in config.classes for k in class_fault_kinds(c)} - {"crack"}
    tooth = sorted(k for k in kinds if not is_bearing_kind(k))
    bearing = sorted(k for k in kinds if is_bearing_kind(k))
    lines = ""
    if tooth:
        lines += (
            f"* Tooth faults ({', '.join(tooth)}) on pinion tooth 0 (wear: every tooth) as flank "
            "geometry in a 2-D potential-energy model (no twist across the face; the faults "
            "page's FE check bounds it)" + (".\n" if bearing else "; no bearing fault.\n")
        )
    if bearing:
        lines += (
            f"* Bearing defects ({', '.join(bearing)}) act along the line of action only, on "
            "bearings that are linear springs (no Hertzian ball contacts, no varying "
            "compliance); above about 0.1 mm of width a pulse's height is the Stribeck ball "
            "load, so a wider defect lengthens the pulse rather than raising it.\n"
        )
    if lines:
        return lines
    return (
        "* One fault type (a straight root crack through the whole face of one pinion tooth, "
        "up to the Tian/Wu horizontal limit line); no other tooth or bearing fault.\n"
    )


def uses_and_limits(config: Config, contact_losses: int, rows: int) -> str:
    backlash = span(b) if (b := config.specimen.backlash_m) else f"{GearboxParams().backlash_m:g}"
    if config.signal.acquisition == "box_average":
        sampling = (
            "* The box-average sampling attenuates 5 kHz by about 10 % and folds mesh "
            "harmonics above the Nyquist frequency into the record.\n"
        )
    else:
        sampling = (
            f"* The solver's longest step here is {config.signal.max_step_s:g} s. Its "
            "error leaves lines off the shaft orders (healthy pair, 15 Hz, 20 kHz, "
            "relative to the strongest line): 1.7e-4 at 5e-5 s, 6e-6 at 2.5e-5 s, 2e-6 "
            "at 1.25e-5 s. The band above 0.4 fs is the filter's transition band.\n"
        )
    return (
        "## Intended uses\n\n"
        "Developing and comparing diagnosis methods under controlled, labelled conditions: "
        "severity classification and regression, generalisation across operating conditions, "
        "noise levels and unseen crack depths, order tracking and condition indicators under "
        "variable speed, and ablations that real test rigs cannot afford (many independent "
        "gear pairs per class). Not for certifying a method for a real machine.\n\n"
        "## Known limits\n\n"
        "* Simulation, not a gearbox: no casing modes, shaft bending, nonlinear bearings, "
        "gear-train neighbours or temperature effects; a real accelerometer signal has all of "
        "them. Manufacturing errors (where `accuracy_grade` > 0) are drawn within ISO 1328-1 "
        "tolerances, not measured on real gears.\n"
        "* Teeth may separate: a pair pushes only while its flanks touch, the back flanks at an "
        f"assumed backlash of {backlash} m, as stiff as the drive flanks; `contact_loss` counts "
        "separations. Contact is along the line of action, at nominal angles, and across a missing "
        "tooth at the neighbours' sharp tip corners; the extended contact of loaded teeth beyond "
        f"their path is left out. {contact_losses} of {rows} "
        f"records ({100.0 * contact_losses / max(rows, 1):.1f} %) separate. Expect a method to "
        "do worse on test-rig or field data than here: the gap between this simulation and real "
        "gearboxes has not been measured, and no result here stands in for one on real data.\n"
        + fault_limits(config)
        + "* Gaussian background noise, white or 1/f^alpha, and steady tones; no impulsive "
        "noise, sensor drift or clipping.\n"
        + sampling
        + "* The vibratory rotation (about 1e-4 rad) is neglected when indexing stiffness by "
        "angle.\n"
        "* Each specimen runs in one regime, so a specimen's records do not span the regimes."
    )
