"""The tables of a build config (``[dataset]``, ``[signal]``, ..., ``[[regimes]]``, ``[output]``):
one frozen pydantic model each, with every key's default, allowed range and meaning.

:class:`datagen.dataset.config.Config` puts them together and checks the keys that depend on
each other.
"""

from __future__ import annotations

from typing import Annotated, ClassVar

from datagen.dataset.config_gears import SpecimenGearsConfig
from datagen.dataset.config_keys import (
    Band,
    Flag,
    Integer,
    Names,
    OneOf,
    Real,
    Table,
    Text,
    key,
    overrides_of,
    required,
    table,
)
from datagen.dataset.distributions import (
    Categorical,
    Choice,
    Distribution,
    Fixed,
    LogNormal,
    LogUniform,
    Support,
    Uniform,
)
from datagen.physics.bearing_defects import KINDS as BEARING_KINDS
from datagen.physics.dynamics import OUTPUT_NAMES
from datagen.physics.gear_errors import GRADES
from datagen.physics.tooth_faults import FAULT_CLASSES, FAULT_KINDS

FAULT_SIZE_KEYS = tuple(dict.fromkeys(k for c in FAULT_CLASSES.values() for k in c.SIZE_KEYS))
"""Size keys of the tooth-fault kinds that a class may give as bands (each a key of
:class:`ClassConfig`)."""

PROFILES = ("constant", "sinusoidal", "ramp", "random")
"""Speed-profile kinds, as stored in the ``profile`` column."""
FORMATS = ("parquet", "npz")
DEPTH_UNITS = ("ratio", "mm")
RANDOM_COMPONENTS = 16
"""Sine terms of a random speed profile (:meth:`datagen.physics.speed.RandomSpeed.draw`)."""
SPLITS = ("train", "validation", "test")
ACQUISITIONS = ("anti_aliased", "box_average")
TACHO_CHANNEL = "tacho"
"""The pulse-train channel (not a simulated output: :mod:`datagen.physics.tacho` makes it)."""
SPLIT_SIDES = ("train", "test", "none")
"""Sides of a regime in a cross-condition split set: the train (and validation) pool, the
test split, or left out."""

_MAX_SEED = 2**63 - 1


# --- the tables ----------------------------------------------------------------------------


class DatasetConfig(Table):
    """Size, seed and card fields of the dataset."""

    _path: ClassVar[str] = "dataset."
    name: Annotated[str, Text()] = key("gearbox-root-crack", "pretty name on the dataset card")
    license: Annotated[str, Text()] = key("cc-by-4.0", "license identifier on the dataset card")
    seed: Annotated[int, Integer(0, _MAX_SEED)] = key(20240601, "root seed of every random draw")
    specimens_per_class: Annotated[int, Integer(1, 1_000_000)] = key(
        3, "gear pairs (specimens) per class; each specimen lies in one split"
    )
    samples_per_specimen: Annotated[int, Integer(1, 1_000_000)] = key(
        4,
        "samples (operating conditions) per specimen; with [growth], the most records a "
        "life may have",
    )
    reference_records: Annotated[int, Integer(0, 1000)] = key(
        0,
        "extra records of every specimen's own gear pair before the fault (crack depth 0, "
        "same errors, bearings and transfer path); reference r is recorded at the speed and "
        "load of the specimen's record r, with its own sensor noise; split 'reference', "
        "label -1; at most samples_per_specimen, not with [growth]",
    )


class SignalConfig(Table):
    """Sampling and stored channels of each sample."""

    _path: ClassVar[str] = "signal."
    fs_hz: Annotated[float, Real(1000.0, 1e6, unit="Hz")] = key(20_000.0, "sampling rate")
    duration_s: Annotated[float, Real(0.0, 60.0, low_open=True, unit="s")] = key(
        1.0, "recorded duration of each sample"
    )
    settle_s: Annotated[float, Real(0.0, 10.0, unit="s")] = key(
        0.05, "simulated start-up discarded before the record"
    )
    channels: Annotated[tuple[str, ...], Names((*OUTPUT_NAMES, TACHO_CHANNEL))] = key(
        ("accel_pinion_y", "speed_hz"),
        "stored signals; accel_* pass the sensor (transfer path + noise), tacho is the pulse "
        "train of [tacho], the others are exact (leave speed_hz out to withhold the ideal "
        "tachometer)",
    )
    acquisition: Annotated[str, OneOf(ACQUISITIONS)] = key(
        "anti_aliased",
        "how accel_* are sampled: anti_aliased (elliptic prefilter integrated "
        "exactly, flat to 0.4 fs, aliases >= 100 dB down from 0.6 fs) or "
        "box_average (interval means, generator 0.2.0: folds mesh harmonics)",
    )
    max_step_s: Annotated[float, Real(1e-6, 5e-5, unit="s")] = key(
        2.5e-5,
        "longest solver step; its error leaves lines off the shaft orders (healthy "
        "pair, 15 Hz, 20 kHz): 5e-5 (generator 0.3.0's default) ~1.7e-4 of the "
        "strongest line, 2.5e-5 ~6e-6, 1.25e-5 ~2e-6; 2.5e-5 takes ~1.4x the time "
        "of 5e-5",
    )
    min_steps_per_sample: Annotated[int, Integer(1, 16)] = key(
        2,
        "least solver steps per sampling interval (generator 0.5.0 on): the step is the "
        "sampling interval cut into at least this many parts of at most max_step_s, so the "
        "default keeps the off-order lines under 1e-5 at any fs_hz (25 us at 20 kHz, 10 us "
        "at 50 kHz); 1 is the rule of generator 0.4.0",
    )


class TachoConfig(Table):
    """The ``tacho`` channel: a 0/1 train with a 1 at the first sample at or after each pulse of
    a once-per-revolution key phasor or an N-line encoder on the pinion shaft, with Gaussian
    timing jitter (:mod:`datagen.physics.tacho`); only with ``tacho`` in ``signal.channels``."""

    _path: ClassVar[str] = "tacho."
    pulses_per_rev: Annotated[int, Integer(1, 65536)] = key(
        1, "pulses per pinion revolution N (1: key phasor; e.g. 60 or 1024: encoder)"
    )
    jitter_s: Annotated[float, Real(0.0, 5e-4, unit="s")] = key(
        0.0, "standard deviation of each pulse's timing jitter"
    )


class CrackConfig(Table):
    """How class bands are read, and the crack angle of each specimen."""

    _path: ClassVar[str] = "crack."
    depth_unit: Annotated[str, OneOf(DEPTH_UNITS)] = key(
        "ratio", "unit of classes[].depth: q / q_max (ratio) or millimetres"
    )
    angle_deg: Annotated[Distribution, Support(10.0, 80.0, unit="deg")] = key(
        Fixed(value=45.0), "crack angle nu to the tooth centreline, per specimen"
    )


class FaultPart(Table):
    """One fault of a compound class: its kind and its severity band (and, for a bearing
    defect, its shaft); see :class:`ClassConfig`."""

    _path: ClassVar[str] = "classes[].faults[]."
    fault: Annotated[str, OneOf(FAULT_KINDS[1:] + BEARING_KINDS)] = required(
        "fault kind of this part (a tooth fault other than crack, or a bearing defect)"
    )
    severity: Annotated[tuple[float, float], Band()] = required(
        "normalised severity band [low, high] within (0, 1]"
    )
    bearing: Annotated[str, OneOf(("pinion", "gear"))] = key(
        None, "bearing_*: the shaft whose bearing has the defect (not set: pinion)"
    )


class ClassConfig(Table):
    """One class: its name and its crack-depth band, or its tooth fault.

    A fault class names ``fault`` and gives either ``severity`` (mapped onto the kind's sizes,
    see :data:`datagen.physics.tooth_faults.SEVERITY_MAPS`) or a band for each of the kind's
    size keys; a specimen draws one position u in [0, 1) and takes every band at it, so its
    sizes grow together.
    """

    _path: ClassVar[str] = "classes[]."
    name: Annotated[str, Text()] = required("class name (label_name)")
    depth: Annotated[tuple[float, float], Band()] = key(
        None,
        "crack-depth band [low, high]; [0, 0] is healthy (class 0 only); for a crack class "
        "(no fault, or fault = crack without severity)",
    )
    fault: Annotated[str, OneOf(FAULT_KINDS + BEARING_KINDS)] = key(
        None,
        "fault kind: a tooth fault on pinion tooth 0 (wear: every tooth) or a bearing defect "
        "(bearing_outer, bearing_inner, bearing_ball) on the bearing of `bearing`; not set: a "
        "root crack",
    )
    bearing: Annotated[str, OneOf(("pinion", "gear"))] = key(
        None, "bearing_*: the shaft whose bearing has the defect (not set: pinion)"
    )
    faults: tuple[FaultPart, ...] = key(
        None,
        "a compound class: two or more faults simulated together (at most one tooth fault "
        "and one bearing defect), each with its severity band; instead of fault",
    )
    severity: Annotated[tuple[float, float], Band()] = key(
        None, "normalised severity band [low, high] within (0, 1] of the fault kind"
    )
    length_mm: Annotated[tuple[float, float], Band()] = key(
        None, "spall: extent along the profile (arc length), mm"
    )
    width_mm: Annotated[tuple[float, float], Band()] = key(
        None,
        "spall: width across the face; chipping: face width lost at the tip; bearing_*: defect "
        "width along the race, mm",
    )
    depth_mm: Annotated[tuple[float, float], Band()] = key(
        None, "spall, pitting: depth normal to the flank, mm"
    )
    centre: Annotated[tuple[float, float], Band()] = key(
        None, "spall: centre as a fraction of the active profile (not set: the pitch line)"
    )
    pits: Annotated[tuple[float, float], Band()] = key(
        None, "pitting: number of pits in the row on the pitch line (rounded)"
    )
    radius_mm: Annotated[tuple[float, float], Band()] = key(None, "pitting: pit radius, mm")
    height_mm: Annotated[tuple[float, float], Band()] = key(
        None, "chipping, tip_loss: radial height below the tip, mm"
    )
    broken_fraction: Annotated[tuple[float, float], Band()] = key(
        None, "missing_tooth: fraction of the face width broken off at the root (1: missing)"
    )
    depth_um: Annotated[tuple[float, float], Band()] = key(
        None, "wear: deepest wear of every pinion flank, um"
    )

    def size_bands(self) -> dict[str, tuple[float, float]]:
        """The size keys set, with their bands."""
        return {
            name: getattr(self, name) for name in FAULT_SIZE_KEYS if getattr(self, name) is not None
        }


DEFAULT_CLASSES = (
    ClassConfig(name="healthy", depth=(0.0, 0.0)),
    ClassConfig(name="small", depth=(0.1, 0.25)),
    ClassConfig(name="medium", depth=(0.3, 0.5)),
    ClassConfig(name="large", depth=(0.55, 0.8)),
)


class SpecimenConfig(Table):
    """Scatter between specimens (gear pair instances), drawn once per specimen."""

    _path: ClassVar[str] = "specimen."
    youngs_modulus_pa: Annotated[Distribution, Support(5e10, 5e11, unit="Pa")] = key(
        Fixed(value=2.068e11), "Young's modulus of both gears (default: gears.youngs_modulus_pa)"
    )
    bearing_stiffness_n_per_m: Annotated[Distribution, Support(1e6, 1e11, unit="N/m")] = key(
        Fixed(value=6.56e8), "bearing stiffness, drawn for pinion and gear independently"
    )
    bearing_damping_n_s_per_m: Annotated[Distribution, Support(0.0, 1e6, unit="N s/m")] = key(
        Fixed(value=1.8e3), "bearing damping, drawn for pinion and gear independently"
    )
    mesh_damping_ratio: Annotated[Distribution, Support(0.0, 0.5)] = key(
        Fixed(value=0.07), "mesh damping ratio zeta"
    )
    friction_coeff: Annotated[Distribution, Support(0.0, 0.3)] = key(
        Fixed(value=0.05), "tooth sliding friction coefficient mu"
    )
    backlash_m: Annotated[float, Support(0.0, 1e-2, low_open=True, unit="m")] = key(
        None,
        "backlash along the line of action: the back flanks touch at delta < -backlash_m "
        "(not set: 1e-4 m, an assumed value for the module-3.2 mm pair)",
    )
    transfer_path_resonance_hz: Annotated[Distribution, Support(100.0, 1e5, unit="Hz")] = key(
        Fixed(value=4000.0),
        "resonance of the path from the mesh to the accelerometer (< 0.45 fs_hz)",
    )
    transfer_path_damping_ratio: Annotated[Distribution, Support(0.0, 1.0, low_open=True)] = key(
        Fixed(value=0.05), "damping ratio of that resonance"
    )
    accuracy_grade: Annotated[Distribution, Support(0.0, float(GRADES[1]))] = key(
        Fixed(value=0.0),
        "ISO 1328-1 accuracy grade of both gears (pitch, profile, run-out "
        f"errors drawn within it), integers {GRADES[0]}-{GRADES[1]}; 0: ideal "
        "gears",
    )
    gears: SpecimenGearsConfig = table(
        SpecimenGearsConfig,
        "[gears] keys (not the tooth counts, not youngs_modulus_pa) as "
        "distributions drawn per specimen, e.g. face_width_m = { uniform = "
        "[0.0159, 0.0161] }; a key not set: as in [gears]",
    )


class SinusoidalConfig(Table):
    """f(t) = f0 (1 + F sin(2 pi fm t + phi))."""

    _path: ClassVar[str] = "operating.sinusoidal."
    fluctuation: Annotated[Distribution, Support(0.0, 0.5)] = key(
        Uniform(low=0.01, high=0.1), "relative amplitude F"
    )
    modulation_hz: Annotated[Distribution, Support(0.0, 100.0, low_open=True, unit="Hz")] = key(
        Uniform(low=0.5, high=5.0), "fluctuation frequency fm"
    )
    phase_deg: Annotated[Distribution, Support(0.0, 360.0, unit="deg")] = key(
        Uniform(low=0.0, high=360.0), "phase phi at t = 0"
    )


class RampConfig(Table):
    """Linear run-up (rate > 0) or coast-down (rate < 0) through the record."""

    _path: ClassVar[str] = "operating.ramp."
    rate_hz_per_s: Annotated[Distribution, Support(-1000.0, 1000.0, unit="Hz/s")] = key(
        Uniform(low=-10.0, high=10.0),
        "speed change per second; the record's mean speed is mean_speed_hz",
    )


class RandomConfig(Table):
    """Smooth random speed: 16 random sines whose sum has the given standard deviation."""

    _path: ClassVar[str] = "operating.random."
    std_fraction: Annotated[Distribution, Support(0.0, 0.17)] = key(
        Uniform(low=0.01, high=0.05), "standard deviation of the speed over its mean"
    )
    bandwidth_hz: Annotated[Distribution, Support(0.0, 100.0, low_open=True, unit="Hz")] = key(
        Uniform(low=1.0, high=5.0), "highest fluctuation frequency"
    )


class OperatingConfig(Table):
    """Operating condition of each sample, drawn per sample."""

    _path: ClassVar[str] = "operating."
    profile: Annotated[Fixed | Choice, Categorical(PROFILES)] = key(
        Choice(values=PROFILES), "speed-profile kind"
    )
    mean_speed_hz: Annotated[Distribution, Support(0.0, 1000.0, low_open=True, unit="Hz")] = key(
        Uniform(low=15.0, high=25.0), "mean pinion-shaft speed f0"
    )
    load_nm: Annotated[Distribution, Support(0.0, 1e4, unit="N m")] = key(
        Uniform(low=15.0, high=35.0), "load torque on the gear (output) shaft at f0"
    )
    load_exponent: Annotated[Distribution, Support(-1.0, 3.0)] = key(
        Fixed(value=0.0),
        "load law T = load_nm (f / f0)^n: 0 constant, 2 fan/pump, -1 constant power",
    )
    sinusoidal: SinusoidalConfig = table(SinusoidalConfig, "sinusoidal profile")
    ramp: RampConfig = table(RampConfig, "ramp profile")
    random: RandomConfig = table(RandomConfig, "random profile")


class ToneConfig(Table):
    """A tone in the background (a motor, a neighbouring shaft), with a random phase."""

    _path: ClassVar[str] = "noise.tones[]."
    frequency_hz: Annotated[float, Real(0.0, 1e6, low_open=True, unit="Hz")] = required(
        "tone frequency (below signal.fs_hz / 2)"
    )
    level_db: Annotated[float, Real(-120.0, 20.0, unit="dB")] = required(
        "10 log10(P_tone / P_signal), P_tone = A^2 / 2 of the tone's amplitude A"
    )


class NoiseConfig(Table):
    """Additive Gaussian background noise, and tones, on the accelerometer channels.

    SNR = 10 log10(P_signal / P_noise): P_signal the mean square of the clean signal after the
    transfer path, P_noise the mean square of the broadband background over the record, in
    [0, fs/2]; tones are not counted in P_noise (:mod:`datagen.physics.noise`).
    """

    _path: ClassVar[str] = "noise."
    enabled: Annotated[bool, Flag()] = key(True, "add noise (false: snr_db is stored as NaN)")
    snr_db: Annotated[Distribution, Support(-20.0, 120.0, unit="dB")] = key(
        Uniform(low=10.0, high=40.0), "signal-to-noise ratio against the filtered clean signal"
    )
    color_alpha: Annotated[Distribution, Support(0.0, 2.0)] = key(
        Fixed(value=0.0),
        "exponent alpha of the background's spectral density 1/f^alpha, per "
        "sample: 0 white, 1 pink, 2 brown",
    )
    tones: tuple[ToneConfig, ...] = key(
        (), "tones added to the background ([[noise.tones]]); none by default"
    )


SinusoidalOverrides = overrides_of(SinusoidalConfig)
RampOverrides = overrides_of(RampConfig)
RandomOverrides = overrides_of(RandomConfig)
OperatingOverrides = overrides_of(
    OperatingConfig, sinusoidal=SinusoidalOverrides, ramp=RampOverrides, random=RandomOverrides
)
NoiseOverrides = overrides_of(NoiseConfig)


class RegimeConfig(Table):
    """An operating regime: the conditions of every sample of the specimens dealt to it.

    Regimes make the operating condition a property of the specimen, as a gearbox installed in
    one plant runs in that plant's conditions: each class's specimens are dealt to the regimes
    in proportion to ``weight`` (:func:`datagen.dataset.scenario.regime_of`), and every sample of
    a specimen draws its condition from ``[operating]`` and ``[noise]`` with the regime's
    ``operating`` and ``noise`` keys put in. ``cross_speed`` and ``cross_snr`` place the
    regime's specimens in the split sets of those names (:mod:`datagen.dataset.splits`), so that
    the train and test sides of a domain-shift split never share a specimen.

    Examples
    --------
    >>> regime = RegimeConfig(name="fast", operating={"mean_speed_hz": {"uniform": [30, 40]},
    ...                                               "sinusoidal": {"fluctuation": 0.05}})
    >>> regime.operating.mean_speed_hz, regime.operating.load_nm
    (Uniform(low=30.0, high=40.0), None)
    >>> regime.operating.sinusoidal
    SinusoidalOverrides(fluctuation=Fixed(value=0.05))
    """

    _path: ClassVar[str] = "regimes[]."
    name: Annotated[str, Text()] = required("regime name (the regime column)")
    weight: Annotated[float, Real(0.0, 1e6, low_open=True)] = key(
        1.0, "relative share of each class's specimens dealt to this regime"
    )
    operating: OperatingOverrides = table(
        OperatingOverrides, "[operating] keys set in this regime (the others as in [operating])"
    )
    noise: NoiseOverrides = table(
        NoiseOverrides, "[noise] keys set in this regime (the others as in [noise])"
    )
    cross_speed: Annotated[str, OneOf(SPLIT_SIDES)] = key(
        "none", "side of its specimens in the cross_speed split set"
    )
    cross_snr: Annotated[str, OneOf(SPLIT_SIDES)] = key(
        "none", "side of its specimens in the cross_snr split set"
    )


class GrowthConfig(Table):
    """Run-to-failure lives: the root crack of every specimen grows by fatigue, and its records
    are taken along its life (:mod:`datagen.physics.crack_growth`).

    Each specimen draws its Paris coefficient, its initial depth and a duty block of
    ``duty_segments`` segments (cycles from ``segment_cycles``; torque and speed from the
    ``load_nm`` and ``mean_speed_hz`` of its ``[operating]`` table), repeated until failure.
    Records come every ``record_interval_cycles`` from cycle 0 until failure (more often past
    ``dense_from_ratio``), a schedule that does not depend on the failure cycle, so lives have
    different record counts. Each record is taken in the segment running at its cycle: its crack
    depth, torque and mean speed are the life's there. The class bands label each record by its
    depth; specimens are not grouped by class.
    """

    _path: ClassVar[str] = "growth."
    enabled: Annotated[bool, Flag()] = key(
        False, "run-to-failure lives (false: every specimen has one fixed crack)"
    )
    paris_c: Annotated[Distribution, Support(0.0, 1e-6, low_open=True)] = key(
        LogNormal(median=6.9e-12, sigma=0.3),
        "Paris coefficient C, (m/cycle) / (MPa m^0.5)^m, per specimen",
    )
    paris_m: Annotated[float, Real(0.0, 10.0, low_open=True)] = key(3.0, "Paris exponent m")
    threshold_mpa_sqrt_m: Annotated[float, Real(0.0, 100.0, unit="MPa m^0.5")] = key(
        5.0, "threshold Delta K_th below which the crack does not grow (< toughness)"
    )
    toughness_mpa_sqrt_m: Annotated[float, Real(0.0, 500.0, low_open=True, unit="MPa m^0.5")] = key(
        80.0, "fracture toughness K_IC: the tooth breaks when K_max reaches it"
    )
    initial_ratio: Annotated[Distribution, Support(0.0, 1.0, low_open=True)] = key(
        Uniform(low=0.05, high=0.1),
        "initial crack depth q0 / q_max, per specimen (q_max = "
        "h_b / sin nu, the stiffness model's limit)",
    )
    duty_segments: Annotated[int, Integer(1, 1000)] = key(
        4, "segments of each specimen's duty block, repeated until failure"
    )
    segment_cycles: Annotated[Distribution, Support(1.0, 1e12, unit="cycles")] = key(
        LogUniform(low=1e4, high=1e5), "pinion revolutions of each duty segment"
    )
    record_interval_cycles: Annotated[float, Real(1.0, 1e12, unit="cycles")] = key(
        2e4,
        "pinion revolutions between records, from cycle 0 to failure; dataset."
        "samples_per_specimen is the most records a life may have",
    )
    dense_from_ratio: Annotated[float, Real(0.0, 1.0, low_open=True)] = key(
        1.0, "q / q_max from which records come dense_factor times as often (1: never)"
    )
    dense_factor: Annotated[int, Integer(1, 1000)] = key(
        1, "how many times as often records come once the crack passes dense_from_ratio"
    )
    max_cycles: Annotated[float, Real(1.0, 1e15, unit="cycles")] = key(
        1e10, "longest life; a specimen that would outlive it is a config error"
    )


class SplitConfig(Table):
    """Fractions of each class's specimens per split; they sum to 1."""

    _path: ClassVar[str] = "splits."
    train: Annotated[float, Real(0.0, 1.0, low_open=True)] = key(
        0.6, "fraction of specimens in train"
    )
    validation: Annotated[float, Real(0.0, 1.0)] = key(0.2, "fraction of specimens in validation")
    test: Annotated[float, Real(0.0, 1.0)] = key(0.2, "fraction of specimens in test")

    def fractions(self) -> dict[str, float]:
        """``{split: fraction}`` in the order train, validation, test."""
        return {name: getattr(self, name) for name in SPLITS}


class OutputConfig(Table):
    """File format and shard size; they do not change the decoded content."""

    _path: ClassVar[str] = "output."
    format: Annotated[str, OneOf(FORMATS)] = key("parquet", "shard file format")
    shard_size: Annotated[int, Integer(1, 1_000_000)] = key(
        64, "samples per shard (the last may be short)"
    )
