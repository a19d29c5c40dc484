"""Dataset build configuration: TOML -> frozen pydantic models, cross-key checks, TOML and hash.

A config is a TOML file whose tables mirror the models below (``[dataset]``, ``[signal]``,
``[crack]``, ``[[classes]]``, ``[gears]`` (:mod:`datagen.dataset.config_gears`: the gear set, a
preset or its keys), ``[specimen]`` with its ``[specimen.gears]``, ``[operating]`` with its
``[operating.sinusoidal]``,
``[operating.ramp]`` and ``[operating.random]`` tables, ``[noise]``, optional ``[[regimes]]``
(:class:`RegimeConfig`: operating regimes dealt to whole specimens), ``[splits]``,
``[output]``). Every key is optional except the two keys of each class; a missing key takes its
default. Keys that draw a value per specimen or per sample hold a *distribution*
(:mod:`datagen.dataset.distributions`): a bare value or one of ``{ fixed = v }``,
``{ choice = [...] }`` (optional ``weights``), ``{ uniform = [low, high] }``,
``{ log_uniform = [low, high] }``, ``{ log_normal = [median, sigma] }``.

Unknown keys and bad values raise :class:`ConfigError` naming the key path, the value and the
allowed range, e.g. ``operating.sinusoidal.fluctuation: must be a distribution with support in
[0, 0.5], got {'uniform': [0.0, 0.7]}``. The key kinds are in :mod:`datagen.dataset.config_keys`;
``datagen config`` prints every key (:mod:`datagen.dataset.config_reference`) and
``datagen config --json-schema`` the JSON Schema of a config file.

Examples
--------
>>> config = parse_config({"noise": {"snr_db": {"uniform": [10, 30]}}})
>>> config.noise.snr_db
Uniform(low=10.0, high=30.0)
>>> parse_config({"noise": {"snr_db": {"uniform": [10, 200]}}})
Traceback (most recent call last):
...
datagen.dataset.config_keys.ConfigError: noise.snr_db: must be a distribution with support in [-20, 120] dB, got {'uniform': [10, 200]}
>>> parse_config({"noise": {"snr": 20}})
Traceback (most recent call last):
...
datagen.dataset.config_keys.ConfigError: noise.snr: must be a known key of [noise] (did you mean snr_db?), got 20
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from importlib import resources
from pathlib import Path

import tomli_w
from pydantic import Field, ValidationError, model_validator

from datagen.dataset.config_gears import PRESET_NAMES, GearsConfig, preset_values, scattered
from datagen.dataset.config_keys import (
    ConfigError,
    Table,
    config_error,
    key,
    overrides,
    table,
)
from datagen.dataset.config_tables import (
    DEFAULT_CLASSES,
    FORMATS,
    PROFILES,
    RANDOM_COMPONENTS,
    SPLIT_SIDES,
    SPLITS,
    TACHO_CHANNEL,
    ClassConfig,
    CrackConfig,
    DatasetConfig,
    GrowthConfig,
    NoiseConfig,
    OperatingConfig,
    OutputConfig,
    RegimeConfig,
    SignalConfig,
    SpecimenConfig,
    SplitConfig,
    TachoConfig,
)
from datagen.dataset.distributions import (
    KINDS,
    Choice,
    Distribution,
    Fixed,
    LogUniform,
    Uniform,
    bounds,
)
from datagen.dataset.gears import check_gears, depth_limit_m
from datagen.errors import ParameterError
from datagen.physics.acquisition import ANTI_ALIAS
from datagen.physics.bearing_defects import BearingDefect, is_bearing_kind
from datagen.physics.bearings import default_bearing
from datagen.physics.gear_errors import GRADES

__all__ = [
    "DEFAULT_CONFIG",
    "FORMATS",
    "PROFILES",
    "RANDOM_COMPONENTS",
    "SPLITS",
    "SPLIT_SIDES",
    "Choice",
    "Config",
    "ConfigError",
    "Distribution",
    "Fixed",
    "LogUniform",
    "Uniform",
    "config_data",
    "config_hash",
    "differing_keys",
    "load_config",
    "parse_config",
    "to_toml",
]

DEFAULT_CONFIG = "quick.toml"
"""The built-in default, shipped in the package as ``datagen/configs/quick.toml``."""


class Config(Table):
    """A resolved build configuration (every key set)."""

    dataset: DatasetConfig = table(DatasetConfig, "dataset size and seed")
    signal: SignalConfig = table(SignalConfig, "sampling")
    tacho: TachoConfig = table(TachoConfig, "the tacho channel's pulses")
    crack: CrackConfig = table(CrackConfig, "crack bands and angle")
    classes: tuple[ClassConfig, ...] = Field(
        DEFAULT_CLASSES,
        min_length=1,
        description="severity classes in increasing order; label = index, class 0 healthy",
    )
    gears: GearsConfig = table(GearsConfig, "the simulated gear set")
    specimen: SpecimenConfig = table(SpecimenConfig, "specimen scatter")
    operating: OperatingConfig = table(OperatingConfig, "operating conditions")
    noise: NoiseConfig = table(NoiseConfig, "sensor noise")
    regimes: tuple[RegimeConfig, ...] = key(
        (),
        "operating regimes dealt to whole specimens; none: every sample draws from "
        "[operating] and [noise]",
    )
    growth: GrowthConfig = table(GrowthConfig, "run-to-failure lives")
    splits: SplitConfig = table(SplitConfig, "split fractions")
    output: OutputConfig = table(OutputConfig, "storage")

    @model_validator(mode="before")
    @classmethod
    def _modulus_from_gears(cls, data: object) -> object:
        """``specimen.youngs_modulus_pa`` not set: ``gears.youngs_modulus_pa`` (of its preset)."""
        if not isinstance(data, dict):
            return data
        gears, specimen = data.get("gears", {}), data.get("specimen", {})
        if (
            not isinstance(gears, dict)
            or not isinstance(specimen, dict)
            or "youngs_modulus_pa" in specimen
        ):
            return data
        modulus = gears.get("youngs_modulus_pa")
        if modulus is None and gears.get("preset", "tian-2004") in PRESET_NAMES:
            modulus = preset_values(gears.get("preset", "tian-2004"))["youngs_modulus_pa"]
        if modulus is None:
            return data
        return {**data, "specimen": {**specimen, "youngs_modulus_pa": modulus}}

    @model_validator(mode="after")
    def _check(self) -> Config:
        check_gears(self.gears, self.specimen.gears)
        _check_classes(self)
        _check_regimes(self)
        _check_splits(self)
        _check_signal(self)
        _check_grades(self)
        _check_growth(self)
        _check_references(self)
        _check_tacho(self)
        return self

    def conditions(self, regime: int | None = None) -> tuple[OperatingConfig, NoiseConfig]:
        """The ``[operating]`` and ``[noise]`` tables that samples in ``regime`` draw from.

        ``regime`` is an index into ``regimes`` (None: the top-level tables as they are).
        """
        if regime is None:
            return self.operating, self.noise
        chosen = self.regimes[regime]
        return overrides(self.operating, chosen.operating), overrides(self.noise, chosen.noise)

    @property
    def regime_names(self) -> tuple[str, ...]:
        """Regime names, index = regime (empty without regimes)."""
        return tuple(r.name for r in self.regimes)

    @property
    def class_names(self) -> tuple[str, ...]:
        """Class names, index = label."""
        return tuple(c.name for c in self.classes)

    @property
    def specimen_groups(self) -> int:
        """Groups of ``dataset.specimens_per_class`` specimens: one per class, or one group of
        lives with ``[growth]`` (their records are labelled by depth, not by specimen)."""
        return 1 if self.growth.enabled else len(self.classes)

    @property
    def n_samples(self) -> int:
        """Samples in the whole dataset."""
        d = self.dataset
        return self.specimen_groups * d.specimens_per_class * d.samples_per_specimen


# --- cross-key checks ----------------------------------------------------------------------


def _check_classes(config: Config) -> None:
    names = [c.name for c in config.classes]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise ConfigError(f"classes[{i}].name", name, "a name no earlier class has")
    first = config.classes[0]
    if first.faults is not None:
        raise ConfigError("classes[0].faults", "set", "not set: class 0 is the healthy class")
    if first.fault is not None:
        raise ConfigError("classes[0].fault", first.fault, "not set: class 0 is the healthy class")
    if first.depth != (0.0, 0.0):
        raise ConfigError(
            "classes[0].depth",
            None if first.depth is None else list(first.depth),
            "[0, 0]: class 0 is the healthy class",
        )
    high = _depth_limit(config)
    prev_i = 0
    for i in range(1, len(config.classes)):
        if not is_crack_class(config.classes[i]):
            if config.growth.enabled:
                raise ConfigError(
                    f"classes[{i}].fault",
                    config.classes[i].fault,
                    "not set with [growth] (a life grows a root crack)",
                )
            _check_fault_class(config, i)
            continue
        _require_depth(config, i)
        low_i, high_i = config.classes[i].depth
        prev = config.classes[prev_i].depth
        key_path, shown = f"classes[{i}].depth", list(config.classes[i].depth)
        if low_i <= 0:
            raise ConfigError(key_path, shown, "a band with low > 0 (only class 0 is healthy)")
        if low_i < prev[1] or high_i <= prev[1]:
            raise ConfigError(
                key_path,
                shown,
                f"a band above classes[{prev_i}].depth = "
                f"{list(prev)} (labels increase with severity among the crack classes; "
                "bands may touch)",
            )
        if high_i > high[0]:
            raise ConfigError(key_path, shown, f"inside [0, {high[0]:.6g}]{high[1]}")
        prev_i = i


def is_crack_class(cls) -> bool:
    """Whether a class is a root-crack class read by its ``depth`` band."""
    if cls.faults is not None:
        return False
    return cls.fault is None or (cls.fault == "crack" and cls.severity is None)


def _require_depth(config: Config, i: int) -> None:
    cls = config.classes[i]
    extra = sorted(cls.size_bands()) + (["severity"] if cls.severity is not None else [])
    if extra:
        raise ConfigError(f"classes[{i}].{extra[0]}", "set", "a key of a fault class only")
    if cls.depth is None:
        raise ConfigError(f"classes[{i}].depth", None, "a crack-depth band, or a fault")


def _check_fault_class(config: Config, i: int) -> None:
    """A fault class: a severity band in (0, 1], or bands of exactly its kind's size keys whose
    ends its model accepts on the config's gear pair."""
    from datagen.physics.tooth_faults import FAULT_CLASSES, make_fault

    cls = config.classes[i]
    path = f"classes[{i}]"
    if cls.depth is not None:
        raise ConfigError(f"{path}.depth", list(cls.depth), "not set in a fault class")
    if cls.faults is not None:
        _check_compound(path, cls)
        return
    if cls.bearing is not None and not is_bearing_class(cls):
        raise ConfigError(f"{path}.bearing", cls.bearing, "set with a bearing_* fault only")
    sizes = cls.size_bands()
    if cls.severity is not None:
        if sizes:
            raise ConfigError(f"{path}.{sorted(sizes)[0]}", "set", "not set beside severity")
        low, high = cls.severity
        if not 0 < low <= high <= 1:
            raise ConfigError(f"{path}.severity", list(cls.severity), "a band within (0, 1]")
        return
    if is_bearing_class(cls):
        _check_bearing_sizes(path, cls, sizes)
        return
    allowed = list(FAULT_CLASSES[cls.fault].SIZE_KEYS)
    if not sizes:
        raise ConfigError(f"{path}.severity", None, f"a band, or bands of {allowed}")
    for name in sizes:
        if name not in allowed:
            raise ConfigError(f"{path}.{name}", "set", f"a key of {cls.fault}: {allowed}")
    from datagen.dataset.gears import nominal_pair

    pair = nominal_pair(config.gears)
    for end in (0, 1):
        try:
            make_fault(cls.fault, pair, **{k: v[end] for k, v in sizes.items()})
        except ParameterError as error:
            key = error.name.split(".")[-1]
            raise ConfigError(
                f"{path}.{key}", list(sizes.get(key, (error.value,))), error.allowed
            ) from None


def _check_compound(path: str, cls) -> None:
    """A compound class: ``faults`` only (no ``fault``, ``severity`` or sizes), two or more
    parts, at most one tooth fault and one bearing defect, each band within (0, 1]."""
    for name, value in (("fault", cls.fault), ("severity", cls.severity), ("bearing", cls.bearing)):
        if value is not None:
            raise ConfigError(f"{path}.{name}", "set", "not set beside faults")
    if sizes := cls.size_bands():
        raise ConfigError(f"{path}.{sorted(sizes)[0]}", "set", "not set beside faults")
    parts = cls.faults
    if len(parts) < 2:
        raise ConfigError(f"{path}.faults", len(parts), "two or more faults")
    bearings = [p for p in parts if is_bearing_kind(p.fault)]
    if len(bearings) > 1 or len(parts) - len(bearings) > 1:
        raise ConfigError(
            f"{path}.faults",
            [p.fault for p in parts],
            "at most one tooth fault and one bearing defect",
        )
    for k, part in enumerate(parts):
        low, high = part.severity
        if not 0 < low <= high <= 1:
            raise ConfigError(
                f"{path}.faults[{k}].severity", list(part.severity), "a band within (0, 1]"
            )
        if part.bearing is not None and not is_bearing_kind(part.fault):
            raise ConfigError(
                f"{path}.faults[{k}].bearing", part.bearing, "set with a bearing_* fault only"
            )


def class_fault_kinds(cls) -> list[str]:
    """The fault kinds of a class: its parts' for a compound class, else its own (if any)."""
    if cls.faults is not None:
        return [part.fault for part in cls.faults]
    return [] if cls.fault is None else [cls.fault]


def fault_size_keys(kind: str) -> tuple[str, ...]:
    """The size keys of a fault kind: a tooth fault's or a bearing defect's."""
    if is_bearing_kind(kind):
        return BearingDefect.SIZE_KEYS
    from datagen.physics.tooth_faults import FAULT_CLASSES

    return FAULT_CLASSES[kind].SIZE_KEYS


def is_bearing_class(cls) -> bool:
    """Whether a class is a bearing-defect class (``fault = "bearing_*"``)."""
    return is_bearing_kind(cls.fault)


def _check_bearing_sizes(path: str, cls, sizes: dict) -> None:
    """A bearing class's size bands: ``width_mm`` only, both ends a width its bearing takes."""
    allowed = list(BearingDefect.SIZE_KEYS)
    if not sizes:
        raise ConfigError(f"{path}.severity", None, f"a band, or bands of {allowed}")
    for name in sizes:
        if name not in allowed:
            raise ConfigError(f"{path}.{name}", "set", f"a key of {cls.fault}: {allowed}")
    geometry = default_bearing(cls.bearing)
    for end in (0, 1):
        try:
            BearingDefect(kind=cls.fault, geometry=geometry, width_mm=sizes["width_mm"][end])
        except ParameterError as error:
            raise ConfigError(f"{path}.width_mm", list(sizes["width_mm"]), error.allowed) from None


def _depth_limit(config: Config) -> tuple[float, str]:
    """Largest allowed band end, and the text explaining it."""
    if config.crack.depth_unit == "ratio":
        return 1.0, " (q / q_max)"
    steepest = bounds(config.crack.angle_deg)[1]
    q_max_mm = 1e3 * depth_limit_m(config.gears, config.specimen.gears, math.radians(steepest))
    drawn = (
        ", of the smallest pinion [specimen.gears] draws"
        if scattered(config.specimen.gears)
        else ""
    )
    return q_max_mm, (
        f" mm (q_max = h_b / sin(nu) at the largest crack.angle_deg, {steepest:g} deg{drawn})"
    )


def _check_regimes(config: Config) -> None:
    names = [r.name for r in config.regimes]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise ConfigError(f"regimes[{i}].name", name, "a name no earlier regime has")
    if names and config.dataset.specimens_per_class < len(names):
        raise ConfigError(
            "dataset.specimens_per_class",
            config.dataset.specimens_per_class,
            f"an integer >= {len(names)} (one specimen per class in each regime)",
        )


def _check_splits(config: Config) -> None:
    fractions = config.splits.fractions()
    if abs(sum(fractions.values()) - 1.0) > 1e-9:
        raise ConfigError("splits", fractions, "fractions summing to 1")
    positive = sum(1 for f in fractions.values() if f > 0)
    if config.dataset.specimens_per_class < positive:
        raise ConfigError(
            "dataset.specimens_per_class",
            config.dataset.specimens_per_class,
            f"an integer >= {positive} (one specimen per class in each split "
            "with a positive fraction)",
        )


def _speed_extremes_hz(op: OperatingConfig, sig: SignalConfig) -> tuple[float, float]:
    """Lowest and highest shaft speed any sample of ``op`` can reach, over settle and record."""
    kinds = set(op.profile.support)
    mean_low, mean_high = bounds(op.mean_speed_hz)
    lows, highs = [], []
    if "constant" in kinds:
        lows.append(mean_low)
        highs.append(mean_high)
    if "sinusoidal" in kinds:
        spread = bounds(op.sinusoidal.fluctuation)[1]
        lows.append(mean_low * (1 - spread))
        highs.append(mean_high * (1 + spread))
    if "random" in kinds:
        spread = bounds(op.random.std_fraction)[1] * math.sqrt(2 * RANDOM_COMPONENTS)
        lows.append(mean_low * (1 - spread))
        highs.append(mean_high * (1 + spread))
    if "ramp" in kinds:
        rate = max(abs(r) for r in bounds(op.ramp.rate_hz_per_s))
        lead = sig.settle_s + sig.duration_s / 2
        lows.append(mean_low - rate * lead)
        highs.append(mean_high + rate * lead)
    return min(lows), max(highs)


def _operating_tables(config: Config) -> list[tuple[str, OperatingConfig]]:
    """``(key prefix, table)`` of every ``[operating]`` table samples draw from."""
    if not config.regimes:
        return [("operating.", config.operating)]
    return [
        (f"regimes[{i}].operating.", config.conditions(i)[0]) for i in range(len(config.regimes))
    ]


def _noise_tables(config: Config) -> list[tuple[str, NoiseConfig]]:
    """``(key prefix, table)`` of every ``[noise]`` table samples draw from."""
    if not config.regimes:
        return [("noise.", config.noise)]
    return [(f"regimes[{i}].noise.", config.conditions(i)[1]) for i in range(len(config.regimes))]


def _check_grades(config: Config) -> None:
    grade = config.specimen.accuracy_grade
    if isinstance(grade, Uniform | LogUniform) or any(v != int(v) for v in grade.support):
        raise ConfigError(
            "specimen.accuracy_grade",
            grade.to_data(),
            f"0 (ideal gears) or whole grades {GRADES[0]}-{GRADES[1]}: a number "
            "or { choice = [...] }",
        )


def _check_tacho(config: Config) -> None:
    from datagen.physics.speed import ConstantSpeed
    from datagen.physics.tacho import Tachometer

    tacho, sig = config.tacho, config.signal
    if TACHO_CHANNEL not in sig.channels:
        if tacho != TachoConfig():
            raise ConfigError(
                "tacho", tacho.model_dump(), "left out unless signal.channels holds 'tacho'"
            )
        return
    meter = Tachometer(pulses_per_rev=tacho.pulses_per_rev, jitter_s=tacho.jitter_s)
    for _, op in _operating_tables(config):
        top_hz = _speed_extremes_hz(op, sig)[1]
        try:
            meter.check_rate(ConstantSpeed(mean_hz=top_hz), sig.fs_hz)
        except ParameterError as error:
            raise ConfigError("tacho.pulses_per_rev", tacho.pulses_per_rev, error.allowed) from None


def _check_references(config: Config) -> None:
    d = config.dataset
    if d.reference_records > d.samples_per_specimen:
        raise ConfigError(
            "dataset.reference_records",
            d.reference_records,
            f"0 to dataset.samples_per_specimen = {d.samples_per_specimen} (reference r is "
            "recorded at the condition of record r)",
        )


def _check_growth(config: Config) -> None:
    growth = config.growth
    if not growth.enabled:
        return
    if config.dataset.reference_records:
        raise ConfigError(
            "dataset.reference_records",
            config.dataset.reference_records,
            "0 with [growth] (a life's first records, before its crack grows, are its reference)",
        )
    if config.crack.depth_unit != "ratio":
        raise ConfigError(
            "crack.depth_unit",
            config.crack.depth_unit,
            "ratio with [growth] (records are labelled by their q / q_max)",
        )
    if growth.threshold_mpa_sqrt_m >= growth.toughness_mpa_sqrt_m:
        raise ConfigError(
            "growth.threshold_mpa_sqrt_m",
            growth.threshold_mpa_sqrt_m,
            f"below growth.toughness_mpa_sqrt_m = {growth.toughness_mpa_sqrt_m:g} "
            "MPa m^0.5 (a crack must grow before it breaks the tooth)",
        )
    for prefix, op in _operating_tables(config):
        if bounds(op.load_nm)[0] <= 0:
            raise ConfigError(
                f"{prefix}load_nm",
                op.load_nm.to_data(),
                "a distribution with support above 0 N m (with [growth], the "
                "duty torque that grows the crack)",
            )


def _check_signal(config: Config) -> None:
    sig = config.signal
    if round(sig.duration_s * sig.fs_hz) < 2:
        raise ConfigError(
            "signal.duration_s",
            sig.duration_s,
            f">= {2 / sig.fs_hz:g} s (at least 2 samples at signal.fs_hz)",
        )
    teeth = config.gears.teeth_pinion
    for prefix, op in _operating_tables(config):
        low, high = _speed_extremes_hz(op, sig)
        if low <= 0:
            lead = sig.settle_s + sig.duration_s / 2
            limit = bounds(op.mean_speed_hz)[0] / lead
            raise ConfigError(
                f"{prefix}ramp.rate_hz_per_s",
                op.ramp.rate_hz_per_s.to_data(),
                f"within +-{limit:.4g} Hz/s, so that the lowest mean_speed_hz "
                f"stays positive over settle_s + duration_s / 2 = {lead:g} s",
            )
        if 2 * teeth * high >= sig.fs_hz:
            raise ConfigError(
                "signal.fs_hz",
                sig.fs_hz,
                f"> {2 * teeth * high:.6g} Hz, twice the highest mesh frequency "
                f"({teeth} teeth x {high:.6g} Hz)",
            )
    for prefix, noise in _noise_tables(config):
        for i, tone in enumerate(noise.tones):
            if tone.frequency_hz >= sig.fs_hz / 2:
                raise ConfigError(
                    f"{prefix}tones[{i}].frequency_hz",
                    tone.frequency_hz,
                    f"below {sig.fs_hz / 2:g} Hz (signal.fs_hz / 2)",
                )
    lead = ANTI_ALIAS.lead_samples()
    if sig.acquisition == "anti_aliased" and math.ceil(sig.settle_s * sig.fs_hz) + 1 < lead:
        raise ConfigError(
            "signal.settle_s",
            sig.settle_s,
            f">= {(lead - 1) / sig.fs_hz:.3g} s (the anti-aliasing chain needs "
            f"{lead} samples before the record)",
        )
    resonance = bounds(config.specimen.transfer_path_resonance_hz)[1]
    if resonance >= 0.45 * sig.fs_hz:
        raise ConfigError(
            "specimen.transfer_path_resonance_hz",
            config.specimen.transfer_path_resonance_hz.to_data(),
            f"below {0.45 * sig.fs_hz:g} Hz (0.45 x signal.fs_hz)",
        )


# --- loading, writing, hashing -------------------------------------------------------------


def parse_config(data: dict) -> Config:
    """Return the :class:`Config` of a TOML document given as a dict (missing keys: defaults)."""
    try:
        return Config.model_validate(data)
    except ValidationError as error:
        raise config_error(error, Config, data) from None


def load_config(path: str | Path | None = None) -> Config:
    """Read a TOML config file; None reads the built-in default (:data:`DEFAULT_CONFIG`).

    Raises
    ------
    ConfigError
        For a file that is not valid TOML (naming the file), an unknown key or a bad value.
    """
    if path is None:
        text = resources.files("datagen").joinpath("configs", DEFAULT_CONFIG).read_text("utf-8")
        source = f"<built-in {DEFAULT_CONFIG}>"
    else:
        source = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as error:
            raise ConfigError(source, error.strerror, "a readable TOML file") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(source, str(error), "a valid TOML file") from None
    return parse_config(data)


def config_data(config: Config) -> dict:
    """The config as plain TOML-ready data (nested dicts, lists, str, float, int, bool).

    A regime's unset override keys are left out, and so are an empty ``regimes`` array, a
    ``[growth]`` table that is not enabled, a ``[gears]`` table of the default set (tian-2004
    as it is), an empty ``[specimen.gears]``, ``[tacho]`` without a ``tacho`` channel and
    ``dataset.reference_records = 0``, so configs without them keep the data (and the
    :func:`config_hash`) they had before they existed.
    """
    data = config.model_dump(mode="json", exclude_none=True)
    if not data["regimes"]:
        del data["regimes"]
    if not config.growth.enabled:
        del data["growth"]
    if config.gears == GearsConfig():
        del data["gears"]
    if not data["specimen"]["gears"]:
        del data["specimen"]["gears"]
    if TACHO_CHANNEL not in config.signal.channels:
        del data["tacho"]
    if not config.dataset.reference_records:
        del data["dataset"]["reference_records"]
    return data


def to_toml(config: Config) -> str:
    """The resolved config as TOML text (by tomli-w); :func:`parse_config` of it gives it back.

    Examples
    --------
    >>> config = load_config()
    >>> parse_config(tomllib.loads(to_toml(config))) == config
    True
    """
    return tomli_w.dumps(config_data(config))


def config_hash(config: Config) -> str:
    """SHA-256 of the canonical JSON of everything that shapes the decoded content.

    The ``[output]`` table (format, shard size) is left out: it changes files, not content.
    """
    data = config_data(config)
    del data["output"]
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def is_table(value: object) -> bool:
    """Whether config data ``value`` is a table (a dict that is not a distribution)."""
    return isinstance(value, dict) and not set(value) <= {*KINDS, "weights"}


def differing_keys(a: Config, b: Config) -> list[str]:
    """Key paths whose values differ between two configs, sorted."""
    return sorted(_diff(config_data(a), config_data(b), ""))


def _diff(a: object, b: object, path: str) -> list[str]:
    if is_table(a) and is_table(b):
        return [
            key_path
            for name in a.keys() | b.keys()
            for key_path in _diff(a.get(name), b.get(name), f"{path}.{name}".lstrip("."))
        ]
    return [] if a == b else [path]
