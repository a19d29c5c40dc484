"""Reference records: a specimen's own gear pair before the fault, beside its records."""

import numpy as np
import pytest

from datagen.dataset.build import build
from datagen.dataset.config import ConfigError, config_data, config_hash, parse_config
from datagen.dataset.plan import make_plan
from datagen.dataset.reader import open_dataset
from datagen.dataset.regenerate import regenerate
from datagen.dataset.scenario import (
    REFERENCE_LABEL,
    REFERENCE_SPLIT,
    draw_reference,
    draw_sample,
    draw_specimen,
    fault_free,
    locate_sample,
    reference_sample_id,
)
from datagen.dataset.splits import make_split_sets, write_split_sets
from datagen.errors import ParameterError

SPECIMENS, RECORDS, REFERENCES = 3, 3, 2
BASE = {
    "dataset": {"specimens_per_class": SPECIMENS, "samples_per_specimen": RECORDS, "seed": 11},
    "signal": {"duration_s": 0.2},
    "classes": [
        {"name": "healthy", "depth": [0.0, 0.0]},
        {"name": "cracked", "depth": [0.4, 0.6]},
    ],
    "specimen": {"accuracy_grade": {"choice": [5]}},
    "output": {"shard_size": 4},
}


def _config(references: int, *, noise: bool = True):
    data = {**BASE, "dataset": {**BASE["dataset"], "reference_records": references}}
    return parse_config(data | {"noise": {"enabled": noise}})


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    """The same config built with and without reference records."""
    roots = {}
    for references in (0, REFERENCES):
        roots[references] = tmp_path_factory.mktemp(f"references{references}")
        build(_config(references), out=roots[references], jobs=2)
    return {n: open_dataset(root) for n, root in roots.items()}


def _by_id(dataset, channel="accel_pinion_y"):
    ids = dataset.metadata["sample_id"].to_numpy()
    return dict(zip(ids, dataset.signals(channel))), dataset.metadata.set_index("sample_id")


def test_reference_records_keep_every_other_record_and_its_id(builds):
    plain_signals, plain = _by_id(builds[0])
    signals, rows = _by_id(builds[REFERENCES])
    columns = [c for c in plain.columns if c != "shard"]
    assert rows.loc[plain.index, columns].equals(plain[columns])
    for sample_id, values in plain_signals.items():
        assert np.array_equal(signals[sample_id], values)


def test_every_specimen_has_its_reference_records_in_their_own_split(builds):
    rows = builds[REFERENCES].metadata
    references = rows[rows["split"] == REFERENCE_SPLIT]
    n_specimens = 2 * SPECIMENS
    assert len(references) == n_specimens * REFERENCES
    assert sorted(references["sample_id"]) == list(
        range(n_specimens * RECORDS, n_specimens * (RECORDS + REFERENCES))
    )
    assert (references.groupby("specimen_id").size() == REFERENCES).all()
    assert (references["label"] == REFERENCE_LABEL).all()
    assert (references["label_name"] == REFERENCE_SPLIT).all()
    assert (references["crack_ratio"] == 0.0).all()
    # the same gear errors: the specimen's accuracy grade on every one of its rows
    grades = rows.groupby("specimen_id")["accuracy_grade"].nunique()
    assert (grades == 1).all()
    assert builds[REFERENCES].manifest.extra["splits"][REFERENCE_SPLIT] == len(references)


def test_a_reference_is_recorded_at_the_speed_and_load_of_its_record(builds):
    rows = builds[REFERENCES].metadata.set_index("sample_id")
    config = _config(REFERENCES)
    for specimen_id in range(2 * SPECIMENS):
        for r in range(REFERENCES):
            record = rows.loc[specimen_id * RECORDS + r]
            reference = rows.loc[reference_sample_id(config, specimen_id, r)]
            for column in ("profile", "mean_speed_hz", "fluctuation", "load_nm"):
                assert reference[column] == record[column]
            assert reference["seed"] != record["seed"]  # its own sensor noise


def test_without_noise_a_healthy_specimens_reference_is_its_record_and_a_cracked_ones_is_not(
    tmp_path,
):
    config = _config(REFERENCES, noise=False)
    build(config, out=tmp_path, jobs=2)
    signals, rows = _by_id(open_dataset(tmp_path))
    for specimen_id, cracked in ((0, False), (SPECIMENS, True)):
        record = signals[specimen_id * RECORDS]
        reference = signals[reference_sample_id(config, specimen_id, 0)]
        assert np.array_equal(reference, record) is not cracked
        if cracked:  # the crack is a small part of the same gear pair's response
            change = np.linalg.norm(record - reference) / np.linalg.norm(reference)
            assert 1e-4 < change < 0.5


def test_the_fault_free_twin_keeps_the_pair_errors_bearings_and_path():
    config = _config(REFERENCES)
    specimen = draw_specimen(config, specimen_id=SPECIMENS)
    twin = fault_free(specimen)
    assert specimen.crack is not None and twin.crack is None
    assert twin.pair == specimen.pair and twin.params == specimen.params
    assert twin.errors is specimen.errors and twin.transfer_path == specimen.transfer_path
    assert twin.regime == specimen.regime and twin.accuracy_grade == specimen.accuracy_grade
    reference = draw_reference(config, specimen, index=1)
    record = draw_sample(config, specimen, index=1)
    assert reference.profile == record.profile and reference.load == record.load


def test_sample_ids_locate_records_and_references():
    config = _config(REFERENCES)
    first = 2 * SPECIMENS * RECORDS
    assert locate_sample(config, 4) == (1, 1, False)
    assert locate_sample(config, first + 3) == (1, 1, True)
    assert reference_sample_id(config, 1, 1) == first + 3
    with pytest.raises(
        ParameterError, match=r"sample_id: must be an id of this config, 0 to 29, got 30"
    ):
        locate_sample(config, first + 2 * SPECIMENS * REFERENCES)
    with pytest.raises(ParameterError, match="index"):
        reference_sample_id(config, 0, REFERENCES)


def test_inspect_counts_the_references_apart_from_the_classes(builds):
    from datagen.dataset.inspection import summary

    text = summary(builds[REFERENCES].root)
    assert f"references   {2 * SPECIMENS * REFERENCES} of {2 * SPECIMENS} specimens" in text
    assert "\nreferences " not in summary(builds[0].root)
    all_row = next(line for line in text.splitlines() if line.strip().startswith("all"))
    assert int(all_row.split()[-2]) == 2 * SPECIMENS * RECORDS  # records, not references


def test_regenerate_finds_the_reference_records_identical(builds):
    report = regenerate(builds[REFERENCES].root, count=len(builds[REFERENCES].metadata))
    assert report.passed and len(report.checked) == len(builds[REFERENCES].metadata)


def test_no_split_set_assigns_a_reference_record(builds, tmp_path):
    from ml.data import split_assignment

    dataset = builds[REFERENCES]
    plan = make_plan(_config(REFERENCES))
    split_sets = make_split_sets(plan.config, plan.specimens, names=("iid",))
    write_split_sets(
        dataset.root, split_sets, records=plan.records_of(), config_hash=plan.config_hash
    )
    assignment = split_assignment(dataset, "iid")
    is_reference = (dataset.metadata["split"] == REFERENCE_SPLIT).to_numpy()
    assert (assignment[is_reference] == "").all()
    assert (assignment[~is_reference] == dataset.metadata["split"].to_numpy()[~is_reference]).all()


def test_no_reference_records_keep_the_config_hash():
    assert "reference_records" not in config_data(_config(0))["dataset"]
    assert config_hash(_config(0)) == config_hash(parse_config(BASE))
    assert config_hash(_config(REFERENCES)) != config_hash(_config(0))


@pytest.mark.parametrize(
    ("dataset", "extra", "message"),
    [
        (
            {"reference_records": RECORDS + 1},
            {},
            r"dataset.reference_records: must be 0 to dataset.samples_per_specimen = 3",
        ),
        ({"reference_records": -1}, {}, r"dataset.reference_records: must be"),
    ],
)
def test_bad_reference_counts_name_the_key_and_range(dataset, extra, message):
    data = {**BASE, "dataset": {**BASE["dataset"], **dataset}, **extra}
    with pytest.raises(ConfigError, match=message):
        parse_config(data)


def test_a_life_dataset_refuses_reference_records():
    from datagen.dataset.config import load_config

    config = load_config("configs/prognostics-mini.toml")
    data = config_data(config)
    data["dataset"]["reference_records"] = 1
    with pytest.raises(ConfigError, match=r"dataset.reference_records: must be 0 with \[growth\]"):
        parse_config(data)
