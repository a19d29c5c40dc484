"""The dataset card: the ``README.md`` of a built dataset.

It is YAML front matter (:func:`write_card`, through :func:`yaml.safe_dump`) listing the data
files in a ``configs:`` entry, so that ``datasets.load_dataset(DIR, NAME)`` reads them without a
custom loader, followed by Markdown. The build's card (:func:`write_dataset_card`) is short:
splits, classes, columns, hashes; a release's card (:mod:`datagen.release.card`) says much more.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import yaml

import datagen
from datagen.dataset.bearing_info import bearing_card
from datagen.dataset.config import SPLITS, Config, is_crack_class
from datagen.dataset.files import atomic_write_text
from datagen.dataset.gears import gears_card
from datagen.dataset.guarantee import GUARANTEE
from datagen.dataset.manifest import ManifestEntry
from datagen.dataset.plan import Plan
from datagen.dataset.scenario import CHANNEL_UNITS, REFERENCE_SPLIT
from datagen.errors import ParameterError

CARD_NAME = "README.md"
TAGS = ["gearbox", "vibration", "fault-diagnosis", "synthetic", "time-series-classification"]

_FRONT_MATTER = re.compile(r"---\r?\n(.*?)^---\r?$", re.DOTALL | re.MULTILINE)
_FRONT_MATTER_TYPES = "nested dicts with str keys and lists of str, int, float, bool or None"


# --- YAML front matter ---------------------------------------------------------------------


def write_card(root: str | os.PathLike, *, front_matter: Mapping[str, object], body: str) -> Path:
    """Write ``root/README.md`` atomically: YAML front matter between ``---`` lines, then ``body``.

    ``front_matter`` is nested dicts (str keys) and lists or tuples of str, int, float, bool
    and None (numpy scalars too), written in block style by :func:`yaml.safe_dump` in the
    given key order; NaN and infinities come back from :func:`parse_front_matter` as such.
    """
    if not isinstance(front_matter, Mapping):
        raise ParameterError("front_matter", front_matter, "a dict")
    text = yaml.safe_dump(
        _plain(front_matter, "front_matter"),
        sort_keys=False,
        allow_unicode=True,
        default_flow_style=False,
    )
    if body and not body.endswith("\n"):
        body += "\n"
    return atomic_write_text(Path(root) / CARD_NAME, f"---\n{text}---\n{body}")


def parse_front_matter(text: str) -> dict[str, object]:
    """Return the YAML front matter of a card (as :func:`write_card` writes it) as a dict.

    Raises
    ------
    ValueError
        If ``text`` does not start with front matter between ``---`` lines, or the front
        matter is not YAML (:func:`yaml.safe_load`) or not a mapping.

    Examples
    --------
    >>> parse_front_matter("---\\nlicense: mit\\ntags:\\n- gearbox\\n---\\n# Title\\n")
    {'license': 'mit', 'tags': ['gearbox']}
    """
    match = _FRONT_MATTER.match(text)
    if match is None:
        raise ValueError("front matter: must be enclosed in '---' lines at the top")
    try:
        value = yaml.safe_load(match[1])
    except yaml.YAMLError as error:
        raise ValueError(f"front matter: not YAML: {error}") from None
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"front matter: must be a mapping, got {type(value).__name__}")
    return value


def _plain(value: object, where: str) -> object:
    """Return ``value`` as dicts, lists and plain scalars, naming at ``where`` any other value.

    :func:`yaml.safe_dump` writes these, and :func:`yaml.safe_load` reads them back as equal
    values; tuples become lists and numpy or other subclassed scalars their base type.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, bool):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, str):
        return str.__str__(value)  # a plain str even for a str subclass (an enum member)
    if isinstance(value, Mapping):
        for key in value:
            if not isinstance(key, str):
                raise ParameterError(f"{where} key", key, "a str")
        return {key: _plain(item, f"{where}[{key!r}]") for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(item, f"{where}[{index}]") for index, item in enumerate(value)]
    raise ParameterError(where, value, _FRONT_MATTER_TYPES)


# --- the Hugging Face metadata -------------------------------------------------------------


def size_category(rows: int) -> str:
    """The Hugging Face ``size_categories`` bucket of ``rows``.

    Examples
    --------
    >>> size_category(3600)
    '1K<n<10K'
    """
    for limit, name in (
        (1_000, "n<1K"),
        (10_000, "1K<n<10K"),
        (100_000, "10K<n<100K"),
        (1_000_000, "100K<n<1M"),
    ):
        if rows < limit:
            return name
    return "n>1M"


def files_by_split(entries: list[ManifestEntry]) -> dict[str, list[str]]:
    splits = [
        split for split in (*SPLITS, REFERENCE_SPLIT) if any(e.split == split for e in entries)
    ]
    return {split: sorted(e.path for e in entries if e.split == split) for split in splits}


def data_files(files: dict[str, list[str]]) -> list[dict]:
    return [{"split": split, "path": paths} for split, paths in files.items() if paths]


# --- the build's card ----------------------------------------------------------------------


def reference_text(config: Config) -> str:
    """What the ``reference`` split holds."""
    return (
        f"The `reference` split holds {config.dataset.reference_records} reference records of "
        "every specimen: its own gear pair before the fault (the same gear errors, bearings and "
        "transfer path; no crack, tooth fault or bearing defect), reference r at the speed "
        "profile and load of the specimen's record r, with its own sensor noise. They carry "
        "label -1 (`label_name` `reference`) and belong to no train, validation or test split: "
        "read a record against its specimen's references (`ml.reference`), never as a row."
    )


def write_dataset_card(root: Path, plan: Plan, entries: list[ManifestEntry]) -> Path:
    """Write ``README.md``: YAML front matter listing the data files per split, then the card."""
    config = plan.config
    rows = sum(e.rows for e in entries)
    files = files_by_split(entries)
    front_matter = {
        "license": config.dataset.license,
        "pretty_name": config.dataset.name,
        "task_categories": ["other"],
        "tags": TAGS,
        "size_categories": [size_category(rows)],
        "configs": [{"config_name": "default", "data_files": data_files(files)}],
    }
    return write_card(root, front_matter=front_matter, body=_card_body(plan, files, rows))


def _card_body(plan: Plan, files: dict[str, list[str]], rows: int) -> str:
    config = plan.config
    sig = config.signal
    lives = config.growth.enabled
    lines = [
        f"# {config.dataset.name}",
        "",
        f"Synthetic vibration of a {config.gears.teeth_pinion}/{config.gears.teeth_gear} spur "
        + (
            "gear pair with a pinion root crack, simulated by "
            if all(is_crack_class(c) for c in config.classes)
            else "gear pair with the faults of the class table, simulated by "
        )
        + f"the gearbox digital twin `datagen` {datagen.__version__}. {rows} samples of "
        f"{sig.duration_s:g} s at {sig.fs_hz:g} Hz; {len(config.classes)} classes; "
        f"{plan.n_specimens} specimens (gear pair instances), each in one split only.",
        "",
        f"| split | shards | samples | {'lives' if lives else 'specimens per class'} |",
        "|---|---|---|---|",
    ]
    for split, paths in files.items():
        if split == REFERENCE_SPLIT:
            n, records = plan.n_specimens, plan.n_specimens * config.dataset.reference_records
        else:
            n, records = len(plan.specimens[split]), int(plan.records[split].sum())
        lines.append(f"| {split} | {len(paths)} | {records} | {n // config.specimen_groups} |")
    if config.dataset.reference_records:
        lines += ["", reference_text(config)]
    lines += ["", *class_table(config)]
    lines += [
        "",
        *gears_card(
            config.gears, config.specimen.gears, config.specimen.youngs_modulus_pa.to_data()
        ),
    ]
    if lives:
        lines += ["", *growth_text(plan)]
    if bearing := bearing_card(config):
        lines += ["", *bearing]
    regime = ", `regime` (operating regime of the specimen)" if config.regimes else ""
    lines += [
        "",
        "Columns: `sample_id`, `specimen_id`, `split`, `label`, `label_name`, `crack_depth_m`, "
        "`crack_ratio` (q / q_max), `crack_angle_rad` (NaN when healthy), "
        + (
            "`cycle`, `life_fraction`, `rul_cycles`, `failure_cycle`, `failure_mode`, `hours` "
            "(the record's point of its life), "
            if lives
            else ""
        )
        + "`accuracy_grade` "
        "(ISO 1328-1, 0: ideal gears), `profile` "
        "(constant, sinusoidal, ramp, random), `mean_speed_hz`, `fluctuation` (sinusoidal F, "
        "random standard deviation over the mean, ramp |end - start| / mean over the record, "
        "0 when constant), `load_nm` (torque on the output shaft), `snr_db` (NaN without "
        f"noise){regime}, `noise_color_alpha` (background spectrum 1/f^alpha, NaN without "
        "noise), `min_mesh_force_n` (smallest mesh or tooth-pair force in contact, N), "
        "`contact_loss` (how many times a tooth pair separated before its contact ended, after "
        "settling: the contact model simulates it; 0: the teeth stayed in contact), `seed`; "
        "signals as `fixed_size_list<float32>`: "
        + ", ".join(f"`{name}` ({CHANNEL_UNITS[name]})" for name in sig.channels)
        + ".",
        "",
        f"Config hash `{plan.config_hash}`; the resolved config is `config.toml` and "
        "`manifest.json` lists every file with its SHA-256.",
        "",
        "Read it with `datagen.dataset.reader.open_dataset(DIR)`; Parquet shards also read as is "
        'with `pandas.read_parquet` or `datasets.load_dataset("parquet", data_files=...)` '
        "(the `configs` entry above lists the files of each split).",
        "",
        "Rebuild and check: `datagen build config.toml --out DIR` gives the same decoded content; "
        "`datagen verify DIR` re-hashes every shard.",
        "",
        GUARANTEE,
    ]
    return "\n".join(lines) + "\n"


def growth_text(plan: Plan) -> list[str]:
    """What a run-to-failure dataset's lives are, for its card."""
    config = plan.config
    g = config.growth
    counts = np.concatenate(list(plan.records.values()))
    dense = (
        f"; once a record finds q / q_max >= {g.dense_from_ratio:g}, every "
        f"{g.record_interval_cycles / g.dense_factor:.6g}"
        if g.dense_factor > 1 and g.dense_from_ratio < 1
        else ""
    )
    return [
        "## Run-to-failure lives",
        "",
        f"Every specimen is one life: its pinion root crack starts at q0 / q_max drawn from "
        f"`{g.initial_ratio.to_data()}` and grows by the Paris-Erdogan law dq/dN = C dK^m "
        f"(C from `{g.paris_c.to_data()}` per specimen, m = {g.paris_m:g}; no growth below "
        f"dK_th = {g.threshold_mpa_sqrt_m:g} MPa m^0.5), one load cycle per pinion revolution "
        "(R = 0), with the mode-I stress intensity of an edge crack in the tooth's root section "
        "under the single-tooth load (`datagen.physics.crack_growth`). The tooth fails when "
        f"K_max reaches K_IC = {g.toughness_mpa_sqrt_m:g} MPa m^0.5 (`failure_mode` fracture) "
        "or the crack reaches q_max, where the stiffness model ends (depth_limit): a life ending "
        "at the depth limit ends where the model stops being valid, not at tooth loss.",
        "",
        f"The duty is a block of {g.duty_segments} segments per specimen (cycles from "
        f"`{g.segment_cycles.to_data()}`, torque and mean speed from its `[operating]` table), "
        f"repeated until failure. Records come every {g.record_interval_cycles:.6g} cycles from "
        f"cycle 0 until failure{dense}: the schedule does not depend on the failure cycle, so "
        "neither the spacing nor the number of records seen so far tells when a life ends. "
        f"Lives have {counts.min()}-{counts.max()} records (mean {counts.mean():.1f}). Each is "
        "taken in the duty segment running at its cycle, at its torque and speed, and labelled by "
        "the class band its depth falls in. Split by life: no life has records on two sides.",
        "",
    ]


def class_table(config: Config) -> list[str]:
    unit = "q / q_max" if config.crack.depth_unit == "ratio" else "mm"
    if all(is_crack_class(c) for c in config.classes):
        lines = ["| label | class | crack depth band |", "|---|---|---|"]
        for label, cls in enumerate(config.classes):
            lines.append(f"| {label} | {cls.name} | [{cls.depth[0]:g}, {cls.depth[1]:g}] {unit} |")
        return lines
    lines = ["| label | class | fault | band |", "|---|---|---|---|"]
    for label, cls in enumerate(config.classes):
        if is_crack_class(cls):
            kind = "healthy" if label == 0 else "crack"
            band = f"depth [{cls.depth[0]:g}, {cls.depth[1]:g}] {unit}"
        elif cls.faults is not None:
            kind = " + ".join(part.fault for part in cls.faults)
            band = "; ".join(
                f"{part.fault}{f' on the {part.bearing}' if part.bearing else ''} severity "
                f"[{part.severity[0]:g}, {part.severity[1]:g}]"
                for part in cls.faults
            )
        elif cls.severity is not None:
            kind, band = cls.fault, f"severity [{cls.severity[0]:g}, {cls.severity[1]:g}]"
            if cls.bearing:
                band += f" on the {cls.bearing} bearing"
        else:
            kind = cls.fault
            band = ", ".join(f"{k} [{lo:g}, {hi:g}]" for k, (lo, hi) in cls.size_bands().items())
        lines.append(f"| {label} | {cls.name} | {kind} | {band} |")
    return lines
