"""The on-disk cache of the smoothing fits: a hit is bit for bit a fresh fit; a cache
that cannot be read or written falls back to the fit."""

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wind_vector_estimator.core.propeller import fit_cache
from wind_vector_estimator.core.propeller import smoothing as sm
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, TableError
from wind_vector_estimator.core.propeller.uiuc import load_uiuc

DATA = Path(__file__).resolve().parents[3] / "data" / "apce_9x7.5_uiuc.csv"


def _bits(value):
    """A field's exact content: dtype, shape and bytes of an array, hex of floats."""
    if isinstance(value, np.ndarray):
        return (value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, tuple):
        return tuple(_bits(v) for v in value)
    assert type(value) is float
    return value.hex()


def _fits_bits(cq: CoefficientMap):
    return [{f.name: _bits(getattr(c.fit, f.name)) for f in dataclasses.fields(c.fit)}
            for c in cq.curves]


def _map_bits(cq: CoefficientMap):
    """The fits and every array the compiled kernels get (core.compiled.coefficients)."""
    return _fits_bits(cq), [_bits(np.asarray(a)) for a in cq.packed]


def _fresh(monkeypatch):
    monkeypatch.setenv(fit_cache.CACHE_ENV, "off")
    return load_uiuc(DATA)[0]


def _files(root: Path):
    return sorted((root / fit_cache.SUBDIR).glob("*.npz"))


def test_a_hit_gives_the_fresh_fits_bit_for_bit_without_fitting(tmp_path, monkeypatch):
    fresh = _map_bits(_fresh(monkeypatch))
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path))
    miss = load_uiuc(DATA)[0]
    assert len(_files(tmp_path)) == 1
    assert _map_bits(miss) == fresh

    def no_fit(*args, **kwargs):
        raise AssertionError("fitted although the fits are in the cache")

    monkeypatch.setattr(sm, "fit_curve", no_fit)
    monkeypatch.setattr(sm, "choose_penalty", no_fit)
    hit = load_uiuc(DATA)[0]
    assert _map_bits(hit) == fresh
    assert len(hit.curves) == 4 and hit.scatter == miss.scatter > 0.0
    # the numbers the estimator uses: inversion and evaluation over the whole table
    J = np.linspace(0.0, 0.8, 57)
    rpm = np.full_like(J, 5000.0)
    for a, b in zip(hit.evaluate(J, rpm), miss.evaluate(J, rpm), strict=True):
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes()


def test_a_one_d_measured_table_is_cached_too(tmp_path, monkeypatch):
    J = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    C = [0.0130, 0.0129, 0.0125, 0.0118, 0.0107, 0.0093, 0.0076, 0.0057]
    monkeypatch.setenv(fit_cache.CACHE_ENV, "off")
    fresh = _map_bits(CoefficientMap.from_arrays("torque_coefficient", J, C,
                                                 smoothing="monotone"))
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path))
    for _ in range(2):  # miss, then hit
        cq = CoefficientMap.from_arrays("torque_coefficient", J, C, smoothing="monotone")
        assert _map_bits(cq) == fresh and math.isnan(cq.curves[0].rpm)
    assert len(_files(tmp_path)) == 1


@pytest.mark.parametrize("damage", ["garbage", "truncated", "other_key", "bad_dtype"])
def test_a_damaged_file_falls_back_to_the_fit_and_is_replaced(tmp_path, monkeypatch, damage):
    fresh = _map_bits(_fresh(monkeypatch))
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path))
    load_uiuc(DATA)
    (path,) = _files(tmp_path)
    good = path.read_bytes()
    if damage == "garbage":
        path.write_bytes(b"not an npz file")
    elif damage == "truncated":
        path.write_bytes(good[: len(good) // 2])
    else:
        with np.load(path) as data:
            arrays = dict(data)
        if damage == "other_key":
            arrays["key"] = np.array("0" * 64)
        else:
            arrays["0_nodes"] = arrays["0_nodes"].astype(np.float32)
        with path.open("wb") as f:
            np.savez(f, **arrays)
    assert _map_bits(load_uiuc(DATA)[0]) == fresh
    assert path.read_bytes() == good  # rewritten by the fresh fit
    assert _map_bits(load_uiuc(DATA)[0]) == fresh


def test_an_unwritable_cache_falls_back_to_the_fit(tmp_path, monkeypatch):
    fresh = _map_bits(_fresh(monkeypatch))
    blocker = tmp_path / "a_file"
    blocker.write_text("the cache directory cannot be made under a file")
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(blocker / "cache"))
    for _ in range(2):
        assert _map_bits(load_uiuc(DATA)[0]) == fresh
    # a cache directory that is a file (mkdir works, the file cannot be created)
    (tmp_path / "cache" / fit_cache.SUBDIR).mkdir(parents=True)
    (tmp_path / "cache" / fit_cache.SUBDIR / "x").write_text("")
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path / "cache" / fit_cache.SUBDIR / "x"))
    assert _map_bits(load_uiuc(DATA)[0]) == fresh


def test_an_unreadable_key_falls_back_to_the_fit(tmp_path, monkeypatch):
    fresh = _map_bits(_fresh(monkeypatch))
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path))

    def broken(curves):
        raise OSError("smoothing.py unreadable")

    monkeypatch.setattr(fit_cache, "fit_key", broken)
    assert _map_bits(load_uiuc(DATA)[0]) == fresh
    assert _files(tmp_path) == []


def test_a_table_that_cannot_be_fitted_raises_as_without_a_cache(tmp_path, monkeypatch):
    J = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    C = [0.010, 0.011, 0.012, 0.013, 0.014, 0.015, 0.016]  # never decreases
    monkeypatch.setenv(fit_cache.CACHE_ENV, "off")
    with pytest.raises(TableError) as without:
        CoefficientMap.from_arrays("torque_coefficient", J, C, smoothing="monotone")
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path))
    with pytest.raises(TableError) as cached:
        CoefficientMap.from_arrays("torque_coefficient", J, C, smoothing="monotone")
    assert str(cached.value) == str(without.value) and "never decreases" in str(cached.value)
    assert _files(tmp_path) == []


def test_the_key_covers_the_data_the_settings_and_the_version(monkeypatch):
    J = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    C = np.array([0.013, 0.012, 0.011, 0.009, 0.007, 0.005])
    w = np.array([0.25, 1, 1, 1, 1, 1.0])
    base = fit_cache.fit_key([(J, C, w)])
    assert fit_cache.fit_key([(J.copy(), C.copy(), w.copy())]) == base
    C2 = C.copy()
    C2[3] = np.nextafter(C2[3], 1.0)  # one ulp
    changed = [fit_cache.fit_key([(J, C2, w)]), fit_cache.fit_key([(J, C, np.ones(6))]),
               fit_cache.fit_key([(J[:5], C[:5], w[:5])]),
               fit_cache.fit_key([(J, C, w), (J, C, w)])]
    # the same bytes split differently between the arrays
    changed.append(fit_cache.fit_key([(np.concatenate((J, C[:1])), C[1:], w)]))
    for name, value in (("FIT_VERSION", sm.FIT_VERSION + 1), ("SPACING", 0.021),
                        ("PENALTIES", np.logspace(-9, 0, 38)), ("MIN_SLOPE", 2e-6),
                        ("STATIC_WEIGHT", 0.3)):
        with monkeypatch.context() as m:
            m.setattr(sm, name, value)
            changed.append(fit_cache.fit_key([(J, C, w)]))
    assert len(set(changed)) == len(changed) and base not in changed
    assert fit_cache.fit_key([(J, C, w)]) == base


def test_the_cache_directory(monkeypatch, tmp_path):
    monkeypatch.setenv(fit_cache.CACHE_ENV, str(tmp_path / "mine"))
    assert fit_cache.cache_dir() == tmp_path / "mine"
    monkeypatch.setenv(fit_cache.CACHE_ENV, "OFF")
    assert fit_cache.cache_dir() is None
    monkeypatch.delenv(fit_cache.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert fit_cache.cache_dir() == tmp_path / "xdg" / "windvec"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/is/ignored")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert fit_cache.cache_dir() == tmp_path / "home" / ".cache" / "windvec"


def test_curve_fit_fields_are_all_stored():
    names = {f.name for f in dataclasses.fields(sm.CurveFit)}
    assert names == set(fit_cache.ARRAYS + fit_cache.PAIRS + fit_cache.FLOATS)


def test_the_package_tests_do_not_write_into_the_users_cache():
    """conftest.py points the cache at a directory of the test session (unless the
    cache is off)."""
    root = fit_cache.cache_dir()
    assert root is None or "windvec-test-cache-" in root.name


def test_a_hit_does_not_import_scipy_optimize(tmp_path):
    """The start-up cost the cache removes: a process that reads the fits does not
    import scipy.optimize (0.3 s); the one that stores them does."""
    code = ("import sys; from wind_vector_estimator.core.propeller.uiuc import load_uiuc; "
            "load_uiuc(sys.argv[1]); print('scipy.optimize' in sys.modules)")
    env = {**os.environ, fit_cache.CACHE_ENV: str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code, str(DATA)], env=env, check=True,
                           capture_output=True, text=True).stdout.strip() for _ in range(2)]
    assert runs == ["True", "False"]
