"""An on-disk cache of a measured table's smoothing fits (:mod:`smoothing`).

The fits of a table's curves (the penalty by REML over the table, then one monotone
least-squares fit per curve) are a deterministic function of the curves' points and
weights, the smoothing settings and the fit's code; they cost about 0.35 s at every
start-up of a node or of wind_replay, most of it importing ``scipy.optimize``. They
are stored in ``<cache>/curve-fits/<key>.npz`` (plain float64 arrays, no pickle) with

* ``<cache>``: ``$WINDVEC_CACHE_DIR`` if set (``off`` disables the cache), else
  ``$XDG_CACHE_HOME/windvec`` (an absolute ``XDG_CACHE_HOME``), else
  ``~/.cache/windvec``;
* ``<key>``: the SHA-256 of everything the fits depend on: :data:`smoothing.FIT_VERSION`
  (bumped when the fit changes) and the bytes of ``smoothing.py`` itself, every
  smoothing setting (its module constants), the numpy and scipy versions, the
  machine and the CPU features numpy dispatches on (their linear algebra may round
  differently elsewhere), and each curve's J, C and w arrays (bytes and lengths).

A hit gives bit for bit the numbers of a fresh fit (the file also holds the key,
checked on reading). A cache that cannot be read (missing, corrupt, another key or
layout) or written (read-only, no home) is skipped with a debug log: the fits are
then computed as without a cache, never a crash, never another number.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import platform
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.propeller import smoothing as sm

#: The environment variable naming the cache directory (``off``: no cache).
CACHE_ENV = "WINDVEC_CACHE_DIR"
#: Its value that disables the cache.
DISABLED = "off"
#: The sub-directory of the fits.
SUBDIR = "curve-fits"
#: CurveFit's fields by how they are stored: float64 arrays, 2-tuples of floats, floats.
ARRAYS = ("nodes", "values", "slopes", "slope_variance", "slope_covariance")
PAIRS = ("branch",)
FLOATS = ("scatter", "dof", "knee", "penalty")

_log = logging.getLogger(__name__)


def cache_dir() -> Path | None:
    """The cache directory (see the module docstring); None when disabled or there is
    no home directory."""
    value = os.environ.get(CACHE_ENV, "")
    if value.strip().lower() == DISABLED:
        return None
    if value:
        return Path(value).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if xdg and os.path.isabs(xdg):
        return Path(xdg) / "windvec"
    try:
        return Path.home() / ".cache" / "windvec"
    except (RuntimeError, KeyError):  # no home directory
        return None


def _environment() -> bytes:
    """What the numbers of a fit depend on besides its input and settings."""
    try:
        import scipy  # already imported by the core (scipy.linalg); its top level is light

        scipy_version = scipy.__version__
    except ImportError:  # pragma: no cover - scipy is a dependency of the core
        scipy_version = "none"
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # pragma: no cover - numpy < 2
        from numpy.core import _multiarray_umath as umath
    features = sorted(k for k, on in getattr(umath, "__cpu_features__", {}).items() if on)
    return repr((np.__version__, scipy_version, platform.machine(), features)).encode()


def _settings() -> list[bytes]:
    """The fit's version, code and every setting of :mod:`smoothing` (its constants)."""
    parts = [repr(sm.FIT_VERSION).encode(), Path(sm.__file__).read_bytes()]
    for name in sorted(k for k in dir(sm) if k.isupper()):
        value = getattr(sm, name)
        parts.append(name.encode())
        parts.append(np.ascontiguousarray(value, dtype=np.float64).tobytes()
                     if isinstance(value, np.ndarray) else repr(value).encode())
    return parts


def fit_key(curves: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> str:
    """The SHA-256 (hex) of the fits of ``curves`` [(J, C, w)] (module docstring); every
    part is preceded by its length, so no two inputs give the same bytes."""
    h = hashlib.sha256()
    for part in (*_settings(), _environment()):
        h.update(len(part).to_bytes(8, "little"))
        h.update(part)
    h.update(len(curves).to_bytes(8, "little"))
    for curve in curves:
        for a in curve:
            data = np.ascontiguousarray(a, dtype=np.float64)
            h.update(data.size.to_bytes(8, "little"))
            h.update(data.tobytes())
    return h.hexdigest()


def _to_arrays(key: str, fits: Sequence[sm.CurveFit]) -> dict[str, np.ndarray]:
    out = {"key": np.array(key), "count": np.array(len(fits), dtype=np.int64)}
    for i, fit in enumerate(fits):
        for name in ARRAYS:
            out[f"{i}_{name}"] = np.asarray(getattr(fit, name), dtype=np.float64)
        for name in PAIRS + FLOATS:
            out[f"{i}_{name}"] = np.array(getattr(fit, name), dtype=np.float64)
    return out


def _from_arrays(key: str, data, count: int) -> list[sm.CurveFit]:
    """The fits stored in ``data`` (an open npz); ValueError when it is not what
    :func:`_to_arrays` wrote for ``key`` and ``count`` curves."""
    if str(data["key"][()]) != key or int(data["count"][()]) != count:
        raise ValueError("another key or curve count")
    fits = []
    for i in range(count):
        values = {}
        for name in ARRAYS + PAIRS + FLOATS:
            a = data[f"{i}_{name}"]
            shape = (2,) if name in PAIRS else () if name in FLOATS else None
            if a.dtype != np.float64 or (shape is not None and a.shape != shape) or (
                    shape is None and a.ndim != 1):
                raise ValueError(f"{i}_{name}: dtype {a.dtype}, shape {a.shape}")
            values[name] = (tuple(float(x) for x in a) if name in PAIRS
                            else float(a[()]) if name in FLOATS else a)
        fits.append(sm.CurveFit(**values))
    return fits


def _read(path: Path, key: str, count: int) -> list[sm.CurveFit] | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            return _from_arrays(key, data, count)
    except FileNotFoundError:
        return None
    except Exception as exc:  # any unreadable file: fit afresh
        _log.debug("propeller fit cache: %s not used (%s: %s)", path, type(exc).__name__, exc)
        return None


def _write(path: Path, key: str, fits: Sequence[sm.CurveFit]) -> None:
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".npz")
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **_to_arrays(key, fits))
        os.replace(tmp, path)  # atomic: a reader sees the old file or the whole new one
        tmp = None
    except Exception as exc:  # an unwritable cache: just not stored
        _log.debug("propeller fit cache: %s not written (%s: %s)", path, type(exc).__name__,
                   exc)
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def cached_fits(curves: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
                compute: Callable[[], Sequence[sm.CurveFit]]) -> list[sm.CurveFit]:
    """The fits of ``curves`` [(J, C, w)], one per curve: from the cache, or
    ``compute()`` (which must compute exactly those fits; its errors propagate and
    nothing is stored) stored into it.

    Parameters
    ----------
    curves : sequence of (J, C, w)
        Every input of the fits: each curve's advance ratios, coefficients and weights.
    compute : callable
        The fits of ``curves`` without the cache.
    """
    root = cache_dir()
    if root is None:
        return list(compute())
    try:
        key = fit_key(curves)
    except Exception as exc:  # e.g. smoothing.py unreadable: no cache
        _log.debug("propeller fit cache: no key (%s: %s)", type(exc).__name__, exc)
        return list(compute())
    path = root / SUBDIR / f"{key}.npz"
    fits = _read(path, key, len(curves))
    if fits is not None:
        return fits
    fits = list(compute())
    if len(fits) == len(curves):
        _write(path, key, fits)
    return fits
