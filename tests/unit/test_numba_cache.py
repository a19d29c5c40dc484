"""numba's cache folder is named by the content of the physics sources, so that an edit of a
file whose code another file's cached function inlines starts a fresh cache."""

import shutil
from pathlib import Path

import numba

import datagen.physics  # noqa: F401  (points the cache before the solver is imported)
from datagen.physics import numba_cache


def test_the_digest_follows_every_source_file(tmp_path):
    for name in ("solver.py", "etd_weights.py"):
        shutil.copy(numba_cache.PACKAGE / name, tmp_path / name)
    before = numba_cache.source_digest(tmp_path)
    assert numba_cache.source_digest(tmp_path) == before
    weights = tmp_path / "etd_weights.py"
    weights.write_bytes(weights.read_bytes() + b"\n")
    assert numba_cache.source_digest(tmp_path) != before


def test_the_package_caches_under_its_digest():
    assert Path(numba.config.CACHE_DIR) == numba_cache.cache_base() / numba_cache.source_digest()


def test_the_base_honours_numba_cache_dir(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert numba_cache.cache_base() == tmp_path
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert numba_cache.cache_base() == tmp_path / "xdg" / "datagen" / "numba"
