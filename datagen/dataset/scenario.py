"""One specimen's and one sample's scenario, drawn from the config with their own generators.

Ids. Specimen ``k`` of class ``label`` has ``specimen_id = label * K + k`` (K specimens per
class); sample ``j`` of a specimen has ``sample_id = specimen_id * J + j`` (J samples per
specimen). With ``dataset.reference_records = R``, reference record ``r`` of a specimen follows
all of them: ``sample_id = S * J + specimen_id * R + r`` (S specimens in all), so adding
reference records keeps every other record's id and bytes (:func:`locate_sample`).

Seeds. Every draw comes from ``numpy.random.SeedSequence(dataset.seed, spawn_key=key)`` with

- ``key = (0, label, k)`` for a specimen (crack, material, the ``[specimen.gears]`` scatter,
  bearings, damping, transfer path),
- ``key = (1, label, k, j)`` for a sample; its first child draws the operating condition and
  the SNR and noise colour (drawn also when the noise is off, so that switching it off keeps
  every condition), its second the sensor noise,
- ``key = (2, label)`` for the split assignment of a class's specimens (:mod:`datagen.dataset.build`),
- ``key = (3, label)`` for the deal of a class's specimens to the operating regimes
  (:func:`regime_of`; only for configs with ``[[regimes]]``),
- ``key = (4, set, label)`` for the choices of the named split sets (:mod:`datagen.dataset.splits`),
- ``key = (5, label, k, r)`` for reference record ``r`` of a specimen, drawn like a sample.

So a sample's bytes depend on the config and its ids only, never on workers, shard sizes,
backends or execution order; and the keys do not depend on the class, specimen or sample
counts, so growing a dataset keeps the draws of the specimens it already had.

The physics knows nothing of configs: this module turns config distributions into physics
value objects (:class:`~datagen.physics.geometry.GearPair`,
:class:`~datagen.physics.crack.RootCrack`, speed profiles, loads, a
:class:`~datagen.physics.sensor.Sensor`) and records the simulated response.

Examples
--------
>>> from datagen.dataset.config import load_config
>>> config = load_config()
>>> specimen = draw_specimen(config, specimen_id=4)
>>> specimen.label, 0.1 <= specimen.crack_ratio <= 0.25
(1, True)
>>> sample = draw_sample(config, specimen, index=2)
>>> sample.sample_id, sample.profile_kind in ("constant", "sinusoidal", "ramp", "random")
(18, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from datagen.dataset.config import RANDOM_COMPONENTS, Config, is_bearing_class, is_crack_class
from datagen.dataset.config_tables import TACHO_CHANNEL, OperatingConfig
from datagen.dataset.gears import draw_gears
from datagen.dataset.life import LifeDraw, LifePoint, draw_life, label_of_ratio, life_point
from datagen.errors import ParameterError
from datagen.physics.acquisition import ANTI_ALIAS, BOX_AVERAGE, AntiAliasFilter, BoxAverage
from datagen.physics.bearing_defects import BearingDefect, is_bearing_kind
from datagen.physics.bearing_excitation import bearing_force
from datagen.physics.bearings import default_bearing
from datagen.physics.crack import RootCrack
from datagen.physics.dynamics import GearboxParams, Response, SampleGrid, Scenario
from datagen.physics.gear_errors import GearErrors, draw_gear_errors
from datagen.physics.geometry import GearPair
from datagen.physics.mesh_table import MeshTable
from datagen.physics.noise import BackgroundNoise, Tone
from datagen.physics.sensor import Sensor, TransferPath
from datagen.physics.speed import (
    ConstantLoad,
    ConstantSpeed,
    LoadTorque,
    RampSpeed,
    RandomSpeed,
    SinusoidalSpeed,
    SpeedCoupledLoad,
    SpeedProfile,
)
from datagen.physics.tacho import Tachometer
from datagen.physics.tooth_faults import ToothFault, fault_from_severity, make_fault

SPECIMEN_STREAM, SAMPLE_STREAM, SPLIT_STREAM, REGIME_STREAM, SPLIT_SET_STREAM = 0, 1, 2, 3, 4
REFERENCE_STREAM = 5
"""First element of the spawn key of each kind of draw."""

REFERENCE_SPLIT = "reference"
"""The ``split`` value of reference records: they belong to no train, validation or test."""
REFERENCE_LABEL = -1
"""The ``label`` of reference records (``label_name`` :data:`REFERENCE_SPLIT`): no class."""

CHANNEL_UNITS = {
    "accel_pinion_x": "m/s^2",
    "accel_pinion_y": "m/s^2",
    "accel_gear_x": "m/s^2",
    "accel_gear_y": "m/s^2",
    "dte": "m",
    "speed_hz": "Hz",
    "angle_rad": "rad",
    "mesh_stiffness": "N/m",
    "tacho": "1",
}
"""Unit of every channel a config may store."""


@dataclass(frozen=True, kw_only=True)
class Specimen:
    """One gear pair instance: its crack, material, bearings, damping, transfer path and
    manufacturing errors (``errors`` None: ideal gears, ``accuracy_grade`` 0); with ``[growth]``
    its life (``crack`` is then the initial crack)."""

    specimen_id: int
    label: int
    pair: GearPair
    crack: RootCrack | None
    params: GearboxParams
    transfer_path: TransferPath
    regime: int | None = None
    accuracy_grade: int = 0
    errors: GearErrors | None = None
    life: LifeDraw | None = None
    fault: ToothFault | None = None
    bearing: BearingDefect | None = None
    bearing_shaft: str = "pinion"
    """A bearing-defect class's defect and the shaft whose bearing has it."""
    severity: float = 0.0
    """The class-band draw: crack depth (in the bands' unit), severity, or the position u in
    [0, 1) at which a fault class's size bands are taken."""

    @property
    def fault_kind(self) -> str:
        """``healthy``, ``crack``, the tooth fault's or the bearing defect's kind, or both
        joined by ``+`` (a compound class)."""
        kinds = [f.kind for f in (self.fault, self.bearing) if f is not None]
        if kinds:
            return "+".join(kinds)
        return "healthy" if self.crack is None else "crack"

    @property
    def crack_depth_m(self) -> float:
        """Crack depth q in metres (0 when healthy)."""
        return 0.0 if self.crack is None else self.crack.depth_m

    @property
    def crack_ratio(self) -> float:
        """q / q_max (0 when healthy)."""
        return 0.0 if self.crack is None else self.crack.ratio(self.pair.pinion)

    @property
    def crack_angle_rad(self) -> float:
        """Crack angle nu (NaN when healthy: there is no crack to have an angle)."""
        return math.nan if self.crack is None else self.crack.angle_rad

    def mesh_table(self, crack: RootCrack | None = None) -> MeshTable:
        """The mesh stiffness table of this pair with its crack, or with ``crack`` where given
        (a record of a life)."""
        return MeshTable.from_model(
            self.pair, self.crack if crack is None else crack, fault=self.fault
        )


@dataclass(frozen=True, kw_only=True, eq=False)
class Sample:
    """One operating condition and noise level of a specimen."""

    sample_id: int
    specimen_id: int
    seed: int
    profile_kind: str
    profile: SpeedProfile
    mean_speed_hz: float
    fluctuation: float
    load: LoadTorque
    load_nm: float
    snr_db: float
    color_alpha: float
    noise_seed: np.random.SeedSequence
    tacho_seed: np.random.SeedSequence | None = None  # the tacho channel's timing jitter
    bearing_seed: np.random.SeedSequence | None = None  # a bearing defect's slip and start
    point: LifePoint | None = None  # with [growth]: where in its specimen's life it is taken

    @property
    def crack(self) -> RootCrack | None:
        """The record's own crack (None: the specimen's)."""
        return None if self.point is None else self.point.crack


def specimen_id(config: Config, *, label: int, index: int) -> int:
    """Id of specimen ``index`` of class ``label``."""
    return label * config.dataset.specimens_per_class + index


def seed_sequence(config: Config, *key: int) -> np.random.SeedSequence:
    """``SeedSequence(dataset.seed, spawn_key=key)``, the source of one kind of draw."""
    return np.random.SeedSequence(config.dataset.seed, spawn_key=key)


def quota_counts(shares: dict[str, float], n: int) -> dict[str, int]:
    """Deal ``n`` items by ``shares``: one to each positive share, then greedily by quota.

    Each further item goes to the name furthest below its quota ``share / sum(shares) * n``
    (ties to the earlier name).

    Examples
    --------
    >>> quota_counts({"a": 3.0, "b": 1.0}, 8)
    {'a': 6, 'b': 2}
    >>> quota_counts({"train": 0.6, "validation": 0.2, "test": 0.2}, 3)
    {'train': 1, 'validation': 1, 'test': 1}
    """
    total = sum(shares.values())
    quotas = {name: share / total * n for name, share in shares.items()}
    counts = {name: int(share > 0) for name, share in shares.items()}
    order = list(shares)
    for _ in range(n - sum(counts.values())):
        best = max(order, key=lambda s: (quotas[s] - counts[s], -order.index(s)))
        counts[best] += 1
    return counts


def regime_of(config: Config, *, label: int, index: int) -> int | None:
    """Regime (index into ``config.regimes``) of specimen ``index`` of class ``label``.

    Each class's specimens are dealt to the regimes by weight with :func:`quota_counts`, in
    the order of a permutation drawn from key ``(3, label)``: every regime gets its share of
    every class (and so the class balance holds on both sides of a cross-condition split).
    None for a config without regimes. Unlike the per-specimen draws, the deal depends on
    ``dataset.specimens_per_class``.

    Examples
    --------
    >>> from datagen.dataset.config import parse_config
    >>> config = parse_config({"regimes": [{"name": "a", "weight": 2}, {"name": "b"}]})
    >>> sorted(regime_of(config, label=1, index=k) for k in range(3))
    [0, 0, 1]
    """
    if not config.regimes:
        return None
    per_class = config.dataset.specimens_per_class
    counts = quota_counts({str(i): r.weight for i, r in enumerate(config.regimes)}, per_class)
    order = np.random.default_rng(seed_sequence(config, REGIME_STREAM, label)).permutation(
        per_class
    )
    position = int(np.flatnonzero(order == index)[0])
    bounds = np.cumsum([counts[str(i)] for i in range(len(config.regimes))])
    return int(np.searchsorted(bounds, position, side="right"))


def draw_specimen(config: Config, *, specimen_id: int) -> Specimen:
    """Draw the specimen ``specimen_id`` from its own generator (key ``(0, label, k)``)."""
    label, index = divmod(specimen_id, config.dataset.specimens_per_class)
    rng = np.random.default_rng(seed_sequence(config, SPECIMEN_STREAM, label, index))
    scatter = config.specimen
    angle_rad = math.radians(config.crack.angle_deg.sample(rng))
    cls = config.classes[label]
    low, high = cls.depth if is_crack_class(cls) else (cls.severity or (0.0, 1.0))
    depth = float(rng.uniform(low, high))
    pair, bodies = draw_gears(
        config.gears, scatter.gears, rng, youngs_modulus_pa=scatter.youngs_modulus_pa.sample(rng)
    )
    params = GearboxParams(
        **bodies,
        bearing_stiffness_pinion_n_per_m=scatter.bearing_stiffness_n_per_m.sample(rng),
        bearing_stiffness_gear_n_per_m=scatter.bearing_stiffness_n_per_m.sample(rng),
        bearing_damping_pinion_n_s_per_m=scatter.bearing_damping_n_s_per_m.sample(rng),
        bearing_damping_gear_n_s_per_m=scatter.bearing_damping_n_s_per_m.sample(rng),
        mesh_damping_ratio=scatter.mesh_damping_ratio.sample(rng),
        friction_coeff=scatter.friction_coeff.sample(rng),
        **({} if scatter.backlash_m is None else {"backlash_m": scatter.backlash_m.sample(rng)}),
    )
    path = TransferPath(
        resonance_hz=scatter.transfer_path_resonance_hz.sample(rng),
        damping_ratio=scatter.transfer_path_damping_ratio.sample(rng),
    )
    grade = int(scatter.accuracy_grade.sample(rng))
    errors = draw_gear_errors(pair, grade=grade, rng=rng) if grade else None
    regime = regime_of(config, label=label, index=index)
    fault, life, bearing = None, None, None
    if is_crack_class(cls):
        crack = _crack(config, pair, depth, angle_rad)
    elif cls.faults is not None:
        crack, fault, bearing = None, *_compound(cls, pair, depth, angle_rad)
    elif is_bearing_class(cls):
        crack, bearing = None, _bearing_defect(cls, depth)
    else:
        crack, fault = _fault(cls, pair, depth, angle_rad)
    if config.growth.enabled:
        life = draw_life(
            config, pair, angle_rad, config.conditions(regime)[0], rng, specimen_id=specimen_id
        )
        crack = RootCrack(depth_m=life.life.initial_depth_m, angle_rad=angle_rad)
    return Specimen(
        specimen_id=specimen_id,
        label=label,
        pair=pair,
        params=params,
        crack=crack,
        transfer_path=path,
        regime=regime,
        accuracy_grade=grade,
        errors=errors,
        life=life,
        fault=fault,
        bearing=bearing,
        bearing_shaft=_bearing_shaft(cls),
        severity=depth,
    )


def _fault(cls, pair: GearPair, draw: float, angle_rad: float):
    """(crack, tooth fault) of a fault class at its band draw: a severity, or the position u
    at which every size band is taken (``pits`` rounded to a whole number)."""
    if cls.severity is not None:
        fault = fault_from_severity(cls.fault, draw, pair, crack_angle_rad=angle_rad)
        return (fault, None) if isinstance(fault, RootCrack) else (None, fault)
    sizes = {name: low + draw * (high - low) for name, (low, high) in cls.size_bands().items()}
    if "pits" in sizes:
        sizes["pits"] = float(round(sizes["pits"]))
    return None, make_fault(cls.fault, pair, **sizes)


def _compound(cls, pair: GearPair, draw: float, angle_rad: float):
    """(tooth fault, bearing defect) of a compound class, each part at the same position
    ``draw`` in its severity band (so its faults grow together)."""
    fault, bearing = None, None
    for part in cls.faults:
        low, high = part.severity
        severity = low + draw * (high - low)
        if is_bearing_kind(part.fault):
            bearing = BearingDefect.from_severity(
                part.fault, severity, default_bearing(part.bearing)
            )
        else:
            fault = fault_from_severity(part.fault, severity, pair, crack_angle_rad=angle_rad)
    return fault, bearing


def _bearing_shaft(cls) -> str:
    """The shaft of a class's bearing defect (pinion where none is named)."""
    for part in cls.faults or ():
        if is_bearing_kind(part.fault):
            return part.bearing or "pinion"
    return cls.bearing or "pinion"


def _bearing_defect(cls, draw: float) -> BearingDefect:
    """The bearing defect of a bearing class at its band draw (a severity, or the position u
    in the ``width_mm`` band), on the default bearing of its shaft."""
    geometry = default_bearing(cls.bearing)
    if cls.severity is not None:
        return BearingDefect.from_severity(cls.fault, draw, geometry)
    low, high = cls.width_mm
    return BearingDefect(kind=cls.fault, geometry=geometry, width_mm=low + draw * (high - low))


def _crack(config: Config, pair: GearPair, depth: float, angle_rad: float) -> RootCrack | None:
    if depth == 0.0:
        return None
    if config.crack.depth_unit == "ratio":
        return RootCrack.from_ratio(pair.pinion, depth, angle_rad)
    return RootCrack(depth_m=depth * 1e-3, angle_rad=angle_rad)


def draw_sample(config: Config, specimen: Specimen, *, index: int) -> Sample:
    """Draw sample ``index`` of ``specimen`` from its own generator (key ``(1, label, k, j)``).

    The condition comes from the specimen's regime (:meth:`datagen.dataset.config.Config.conditions`).
    With ``[growth]``, the mean speed and load are those of the life's duty segment at the
    record's point (:func:`datagen.dataset.life.life_point`); they are drawn all the same, so
    every other draw stays where it was.
    """
    sequence = seed_sequence(config, SAMPLE_STREAM, *_class_key(config, specimen), index)
    sample_id = specimen.specimen_id * config.dataset.samples_per_specimen + index
    return _draw_sample(config, specimen, sequence, sample_id=sample_id, index=index)


def draw_reference(config: Config, specimen: Specimen, *, index: int) -> Sample:
    """Draw reference record ``index`` of ``specimen`` (key ``(5, label, k, r)``).

    It is recorded at the operating condition of the specimen's record ``index`` (speed
    profile, load), as a baseline run at the same set point; its sensor noise (SNR, colour and
    the noise itself, from the specimen's regime) and tachometer jitter come from its own
    generator. Simulate it on :func:`fault_free` of the specimen.
    """
    condition = draw_sample(config, specimen, index=index)
    sequence = seed_sequence(config, REFERENCE_STREAM, *_class_key(config, specimen), index)
    level_seed, noise_seed, tacho_seed = sequence.spawn(3)
    rng = np.random.default_rng(level_seed)
    noise = config.conditions(specimen.regime)[1]
    levels = {"snr_db": noise.snr_db.sample(rng), "color_alpha": noise.color_alpha.sample(rng)}
    if not noise.enabled:
        levels = dict.fromkeys(levels, math.nan)
    seeds = {"noise_seed": noise_seed, "tacho_seed": tacho_seed, "bearing_seed": None}
    sample_id = reference_sample_id(config, specimen.specimen_id, index)
    return replace(condition, sample_id=sample_id, seed=_row_seed(sequence), **levels, **seeds)


def _class_key(config: Config, specimen: Specimen) -> tuple[int, int]:
    """``(label, k)`` of ``specimen``: its class and its index within the class."""
    return (
        specimen.label,
        specimen.specimen_id - specimen.label * config.dataset.specimens_per_class,
    )


def _row_seed(sequence: np.random.SeedSequence) -> int:
    """The ``seed`` column of a record: 63 bits of its sequence's state."""
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))


def fault_free(specimen: Specimen) -> Specimen:
    """``specimen`` before its fault: the same gear pair, errors, bearings and transfer path,
    with no crack, tooth fault or bearing defect."""
    return replace(specimen, crack=None, fault=None, bearing=None, life=None, severity=0.0)


def first_reference_id(config: Config) -> int:
    """``sample_id`` of the first reference record: one past every specimen's records."""
    d = config.dataset
    return config.specimen_groups * d.specimens_per_class * d.samples_per_specimen


def reference_sample_id(config: Config, specimen_id: int, index: int) -> int:
    """``sample_id`` of reference record ``index`` of specimen ``specimen_id``."""
    d = config.dataset
    if not 0 <= index < d.reference_records:
        raise ParameterError("index", index, f"0 to {d.reference_records - 1} (reference_records)")
    return first_reference_id(config) + specimen_id * d.reference_records + index


def locate_sample(config: Config, sample_id: int) -> tuple[int, int, bool]:
    """``(specimen_id, index, is_reference)`` of ``sample_id`` (see the module's ids).

    Examples
    --------
    >>> from datagen.dataset.config import load_config
    >>> config = load_config()
    >>> locate_sample(config, 18)
    (4, 2, False)
    """
    d = config.dataset
    first = first_reference_id(config)
    end = first + config.specimen_groups * d.specimens_per_class * d.reference_records
    if not 0 <= sample_id < end:
        raise ParameterError("sample_id", sample_id, f"an id of this config, 0 to {end - 1}")
    if sample_id < first:
        return (*divmod(int(sample_id), d.samples_per_specimen), False)
    specimen_id, index = divmod(int(sample_id) - first, d.reference_records)
    return specimen_id, index, True


def _draw_sample(
    config: Config,
    specimen: Specimen,
    sequence: np.random.SeedSequence,
    *,
    sample_id: int,
    index: int = 0,
) -> Sample:
    """The condition, noise and seeds of one record from ``sequence`` (``index``: its place in
    a life)."""
    # a third child for the tachometer's jitter, a fourth for a bearing defect: spawning them
    # leaves the first ones as they were
    condition_seed, noise_seed, tacho_seed, bearing_seed = sequence.spawn(4)
    rng = np.random.default_rng(condition_seed)
    op, noise = config.conditions(specimen.regime)
    kind = op.profile.sample(rng)
    mean_hz = op.mean_speed_hz.sample(rng)
    load_nm = op.load_nm.sample(rng)
    point = None
    if specimen.life is not None:
        point = life_point(config, specimen.life, specimen.pair, index=index)
        mean_hz, load_nm = point.mean_speed_hz, point.load_nm
    exponent = op.load_exponent.sample(rng)
    # drawn even with the noise off, so that switching it off keeps every condition: the
    # noise-free twin of a dataset has the same speeds and loads
    snr_db = noise.snr_db.sample(rng)
    profile, fluctuation = _profile(config, op, kind, mean_hz, rng)
    color_alpha = noise.color_alpha.sample(rng)
    if not noise.enabled:
        snr_db = color_alpha = math.nan
    load = (
        ConstantLoad(nominal_torque_nm=load_nm)
        if exponent == 0.0
        else SpeedCoupledLoad(
            nominal_torque_nm=load_nm, reference_speed_hz=mean_hz, exponent=exponent
        )
    )
    return Sample(
        sample_id=sample_id,
        specimen_id=specimen.specimen_id,
        seed=_row_seed(sequence),
        profile_kind=kind,
        profile=profile,
        mean_speed_hz=mean_hz,
        fluctuation=fluctuation,
        load=load,
        load_nm=load_nm,
        snr_db=snr_db,
        color_alpha=color_alpha,
        noise_seed=noise_seed,
        tacho_seed=tacho_seed,
        bearing_seed=bearing_seed,
        point=point,
    )


def _profile(
    config: Config, op: OperatingConfig, kind: str, mean_hz: float, rng: np.random.Generator
) -> tuple[SpeedProfile, float]:
    """The speed profile of ``kind`` drawn from ``op`` and its fluctuation column value."""
    sig = config.signal
    if kind == "constant":
        return ConstantSpeed(mean_hz=mean_hz), 0.0
    if kind == "sinusoidal":
        f = op.sinusoidal.fluctuation.sample(rng)
        profile = SinusoidalSpeed(
            mean_hz=mean_hz,
            fluctuation=f,
            modulation_hz=op.sinusoidal.modulation_hz.sample(rng),
            phase_rad=math.radians(op.sinusoidal.phase_deg.sample(rng)),
        )
        return profile, f
    if kind == "ramp":
        # linear through settle time and record, with mean_hz at the middle of the record
        rate = op.ramp.rate_hz_per_s.sample(rng)
        start = mean_hz - rate * (sig.settle_s + sig.duration_s / 2)
        profile = RampSpeed(
            start_hz=start,
            end_hz=mean_hz + rate * sig.duration_s / 2,
            ramp_s=sig.settle_s + sig.duration_s,
        )
        return profile, abs(rate) * sig.duration_s / mean_hz
    sigma = op.random.std_fraction.sample(rng)
    profile = RandomSpeed.draw(
        mean_hz=mean_hz,
        std_fraction=sigma,
        bandwidth_hz=op.random.bandwidth_hz.sample(rng),
        n_components=RANDOM_COMPONENTS,
        rng=rng,
    )
    return profile, sigma


def sample_grid(config: Config) -> SampleGrid:
    """The output sampling of every sample."""
    sig = config.signal
    return SampleGrid(fs_hz=sig.fs_hz, duration_s=sig.duration_s, settle_s=sig.settle_s)


def simulated_channels(config: Config) -> tuple[str, ...]:
    """The stored channels the simulation gives (all but the tacho, which the tachometer makes)."""
    return tuple(name for name in config.signal.channels if name != TACHO_CHANNEL)


def acquisition_chain(config: Config) -> AntiAliasFilter | BoxAverage:
    """How the accelerations of every sample are recorded (``signal.acquisition``)."""
    return ANTI_ALIAS if config.signal.acquisition == "anti_aliased" else BOX_AVERAGE


def physics_scenario(
    specimen: Specimen, sample: Sample, table: MeshTable, end_s: float | None = None
) -> Scenario:
    """The simulation input of ``sample`` on ``specimen`` (``table``: its mesh table); a
    bearing defect's pulses over [0, ``end_s``] s, drawn from the sample's bearing seed."""
    scenario = Scenario(
        pair=specimen.pair,
        table=table,
        profile=sample.profile,
        load=sample.load,
        params=specimen.params,
        errors=specimen.errors,
    )
    if specimen.bearing is None:
        return scenario
    if end_s is None:
        raise ParameterError("end_s", end_s, "the record's end time with a bearing defect")
    rng = np.random.default_rng(sample.bearing_seed)
    force = bearing_force(specimen.bearing, specimen.bearing_shaft, scenario, end_s, rng)
    return replace(scenario, bearing_force=force)


def sample_label(config: Config, specimen: Specimen, sample: Sample) -> int:
    """The class of a record: its specimen's, or with ``[growth]`` the band of its depth."""
    if sample.point is None:
        return specimen.label
    return label_of_ratio(config, sample.point.crack.ratio(specimen.pair.pinion))


def record(
    config: Config, specimen: Specimen, sample: Sample, response: Response
) -> dict[str, np.ndarray]:
    """The stored channels of a simulated ``response``, float32, in ``signal.channels`` order.

    Acceleration channels pass the specimen's transfer path and, unless the noise is off, get
    background noise of the sample's colour at the sample's SNR, and the ``[noise]`` tones,
    from the sample's noise generator (one background per channel, in channel order); the
    other channels are the exact simulated values.
    """
    noisy = not math.isnan(sample.snr_db)
    tones = config.conditions(specimen.regime)[1].tones
    background = BackgroundNoise(
        color_alpha=sample.color_alpha if noisy else 0.0,
        tones=tuple(Tone(frequency_hz=t.frequency_hz, level_db=t.level_db) for t in tones),
    )
    sensor = Sensor(
        snr_db=sample.snr_db if noisy else None,
        transfer_path=specimen.transfer_path,
        background=background,
    )
    rng = np.random.default_rng(sample.noise_seed)
    fs_hz = config.signal.fs_hz
    return {
        name: (
            sensor.record(response[name], fs_hz, rng)
            if name.startswith("accel_")
            else _tacho(config, sample)
            if name == TACHO_CHANNEL
            else response[name].astype(np.float32)
        )
        for name in config.signal.channels
    }


def _tacho(config: Config, sample: Sample) -> np.ndarray:
    meter = Tachometer(pulses_per_rev=config.tacho.pulses_per_rev, jitter_s=config.tacho.jitter_s)
    rng = np.random.default_rng(sample.tacho_seed) if meter.jitter_s > 0 else None
    return meter.record_train(sample.profile, sample_grid(config), rng)
