#!/usr/bin/env python3
"""Bootstrap the windvec workspace: virtual environment, requirements, colcon build.

Idempotent and fast when nothing changed: each step records a content hash of its
inputs and is skipped when the hash is unchanged. After a build, the core's numba
kernels are compiled once into their on-disk cache (``warm_kernels``).

Two ways to get ROS 2 Jazzy:

* ``wheels`` (default): ROS 2 Jazzy from the PyPI ``ros-jazzy-*`` wheels, installed
  into ``.venv`` from ``requirements.txt``. The build-machine paths baked into the
  wheels' exported CMake targets are repaired so that ``colcon build`` of a rosidl
  package works.
* ``system``: a ROS 2 Jazzy from apt is already sourced (``ROS_DISTRO=jazzy`` and
  its ``rclpy`` importable). ``.venv`` is created with ``--system-site-packages``
  on that interpreter and only ``requirements-system.txt`` is installed; colcon,
  numpy, scipy, PyYAML, matplotlib and pytest come from the system (rosdep).
  Set ``WINDVEC_USE_WHEELS=1`` to force the wheels even with a sourced ROS.

Usage: ``python3 tools/bootstrap.py [--force]`` (``make build`` runs it).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / ".venv"
INSTALL = ROOT / "install"
MODE_FILE = VENV / ".windvec-mode"
REQ_STAMP = VENV / ".windvec-requirements"
BUILD_STAMP = INSTALL / ".windvec-build"
SUPPORTED_PYTHONS = ((3, 11), (3, 12))  # the CPython versions the ros-jazzy wheels exist for

# The wheels' exported CMake targets name the build machine's interpreter and numpy.
_BAKED_NUMPY = re.compile(
    r"/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include"
)
_BAKED_PYTHON_INCLUDE = re.compile(r"/opt/python/cp3\d+-cp3\d+/include/python3\.\d+")


def log(msg: str) -> None:
    print(f"[bootstrap] {msg}", flush=True)


def fail(msg: str) -> None:
    print(f"[bootstrap] ERROR: {msg}", file=sys.stderr, flush=True)
    sys.exit(1)


def run(cmd: list[str], env: dict[str, str] | None = None) -> None:
    log("$ " + " ".join(cmd))
    result = subprocess.run(cmd, cwd=ROOT, env=env)
    if result.returncode != 0:
        fail(f"command failed with exit code {result.returncode}: {' '.join(cmd)}")


def digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(len(part).to_bytes(8, "little"))
        h.update(part)
    return h.hexdigest()


def tree_digest(base: Path) -> bytes:
    """Hash of every file's relative path and content under ``base`` (caches skipped)."""
    h = hashlib.sha256()
    for path in sorted(base.rglob("*")):
        if "__pycache__" in path.parts or path.suffix == ".pyc" or not path.is_file():
            continue
        h.update(str(path.relative_to(base)).encode())
        h.update(path.read_bytes())
    return h.digest()


def read(path: Path) -> str:
    return path.read_text() if path.exists() else ""


def python_version(python: str) -> tuple[int, int] | None:
    try:
        out = subprocess.run(
            [python, "-c", "import sys; print(sys.version_info[0], sys.version_info[1])"],
            capture_output=True, text=True, check=True,
        ).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        return None
    return int(out[0]), int(out[1])


def system_ros_python() -> str | None:
    """The interpreter of a sourced system ROS 2 Jazzy, or None when there is none."""
    if os.environ.get("WINDVEC_USE_WHEELS") == "1" or os.environ.get("ROS_DISTRO") != "jazzy":
        return None
    env = dict(os.environ)
    venv = env.pop("VIRTUAL_ENV", None)
    if venv:  # look past an activated virtual environment for the system interpreter
        env["PATH"] = os.pathsep.join(
            p for p in env["PATH"].split(os.pathsep) if not p.startswith(venv)
        )
    python = shutil.which("python3", path=env["PATH"])
    if python is None:
        return None
    probe = subprocess.run([python, "-c", "import rclpy"], env=env, capture_output=True)
    return python if probe.returncode == 0 else None


def wheel_python() -> str:
    candidates = [sys.executable, "python3.12", "python3.11", "python3"]
    if os.environ.get("PYTHON"):
        candidates.insert(0, os.environ["PYTHON"])
    for cand in candidates:
        exe = shutil.which(cand) or (cand if Path(cand).exists() else None)
        if exe and python_version(exe) in SUPPORTED_PYTHONS:
            return exe
    fail("the ros-jazzy PyPI wheels need CPython 3.11 or 3.12; none found "
         "(set PYTHON=/path/to/python3.12)")
    raise AssertionError  # unreachable


def ensure_venv(mode: str, python: str) -> Path:
    venv_python = VENV / "bin" / "python"
    if venv_python.exists() and read(MODE_FILE).strip() != mode:
        log(f"ROS source changed to '{mode}': recreating .venv")
        shutil.rmtree(VENV)
    if not venv_python.exists():
        cmd = [python, "-m", "venv", str(VENV)]
        if mode == "system":
            cmd.append("--system-site-packages")
        run(cmd)
        MODE_FILE.write_text(mode + "\n")
    if python_version(str(venv_python)) not in SUPPORTED_PYTHONS and mode == "wheels":
        fail(f"{venv_python} is not CPython 3.11/3.12; remove .venv and retry")
    return venv_python


def install_requirements(mode: str, venv_python: Path) -> str:
    files = ["requirements-system.txt"] if mode == "system" else [
        "requirements.txt", "requirements-dev.txt", "requirements-system.txt"]
    version = subprocess.run([str(venv_python), "-V"], capture_output=True, text=True).stdout
    stamp = digest(mode.encode(), version.encode(), *[(ROOT / f).read_bytes() for f in files])
    if read(REQ_STAMP).strip() == stamp:
        log("requirements unchanged")
        return stamp
    run([str(venv_python), "-m", "pip", "install", "--disable-pip-version-check",
         "-r", str(ROOT / files[0])])
    REQ_STAMP.write_text(stamp + "\n")
    return stamp


def repair_wheel_cmake_paths(venv_python: Path) -> None:
    """Point the wheels' exported CMake targets at this interpreter and this numpy."""
    out = subprocess.run(
        [str(venv_python), "-c",
         "import sysconfig, numpy; print(sysconfig.get_paths()['include']); "
         "print(numpy.get_include())"],
        capture_output=True, text=True, check=True,
    ).stdout.split("\n")
    python_include, numpy_include = out[0], out[1]
    repaired = 0
    for path in (VENV / "share").glob("*/cmake/*.cmake"):
        text = path.read_text()
        if "/opt/python/cp3" not in text:
            continue
        new = _BAKED_NUMPY.sub(numpy_include, text)
        new = _BAKED_PYTHON_INCLUDE.sub(python_include, new)
        if new != text:
            path.write_text(new)
            repaired += 1
    if repaired:
        log(f"repaired build-machine paths in {repaired} exported CMake files")


def build_env(mode: str) -> dict[str, str]:
    env = dict(os.environ)
    env["VIRTUAL_ENV"] = str(VENV)
    env["PATH"] = f"{VENV / 'bin'}{os.pathsep}{env['PATH']}"
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if mode == "wheels":
        for var in ("AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"):
            old = env.get(var)
            env[var] = str(VENV) + (os.pathsep + old if old else "")
    return env


def colcon_build(mode: str, venv_python: Path, req_stamp: str, force: bool) -> None:
    stamp = digest(req_stamp.encode(), tree_digest(ROOT / "src"))
    if not force and read(BUILD_STAMP).strip() == stamp:
        log("sources unchanged: colcon build skipped")
        return
    colcon = VENV / "bin" / "colcon"
    colcon_cmd = [str(colcon)] if colcon.exists() else ["colcon"]
    if mode == "system" and not colcon.exists() and shutil.which("colcon") is None:
        fail("no colcon found: install python3-colcon-common-extensions")
    start = time.monotonic()
    run(colcon_cmd + ["build", "--base-paths", "src",
                      "--cmake-args", f"-DPython3_EXECUTABLE={venv_python}",
                      "-DBUILD_TESTING=OFF"],
        env=build_env(mode))
    log(f"colcon build took {time.monotonic() - start:.1f} s")
    warm_kernels(venv_python, mode)
    BUILD_STAMP.write_text(stamp + "\n")


def warm_kernels(venv_python: Path, mode: str) -> None:
    """Compile the core's and the simulator's numba kernels into their on-disk cache
    (``__pycache__`` beside the installed modules), so nodes, wind_replay and tests load
    them instead of each compiling them (several seconds) on first use."""
    sites = []
    for package in ("wind_vector_estimator", "propeller_sim"):
        site = sorted((INSTALL / package / "lib").glob("python3*/site-packages"))
        if not site:
            fail(f"the built {package} package is not under install/")
        sites.append(str(site[-1]))
    env = build_env(mode)
    env["PYTHONPATH"] = os.pathsep.join(sites) + (os.pathsep + env["PYTHONPATH"]
                                                  if env.get("PYTHONPATH") else "")
    drop_stale_kernels(sites)
    start = time.monotonic()
    run([str(venv_python), "-c",
         "from wind_vector_estimator.core.compiled.warmup import warm; warm(); "
         "from propeller_sim.warmup import warm as warm_simulator; warm_simulator()"], env=env)
    log(f"numba kernels compiled into their cache in {time.monotonic() - start:.1f} s")
    # the installed modules' bytecode too: with PYTHONDONTWRITEBYTECODE set (as on these
    # machines) no process writes it, and each would compile ~75 modules (~0.1 s) at start
    every_site = [str(s) for s in sorted(INSTALL.glob("*/lib/python3*/site-packages"))]
    run([str(venv_python), "-m", "compileall", "-q", *every_site], env=env)


#: The modules with numba kernels (relative to a site-packages directory).
KERNEL_SOURCES = ("wind_vector_estimator/core/compiled", "propeller_sim/compiled_plant.py")
KERNEL_STAMP = INSTALL / ".windvec-kernels"


def drop_stale_kernels(sites: list[str]) -> None:
    """Delete every cached numba kernel when any kernel module changed. numba checks only
    the cached function's own source file, while a kernel carries the code of the
    kernels it calls (inlined or linked in) from other modules: an edit of
    coefficients.py would leave the estimator's and the simulator's cached kernels with
    the old code."""
    files = sorted(f for site in sites for src in KERNEL_SOURCES
                   for f in ([Path(site) / src] if src.endswith(".py")
                             else (Path(site) / src).glob("*.py")) if f.is_file())
    stamp = digest(*(f.name.encode() + b"\0" + f.read_bytes() for f in files))
    if read(KERNEL_STAMP).strip() == stamp:
        return
    dropped = 0
    for site in sites:
        for cached in Path(site).rglob("__pycache__/*.nb[ic]"):
            cached.unlink()
            dropped += 1
    if dropped:
        log(f"kernel sources changed: {dropped} cached numba files dropped")
    KERNEL_STAMP.write_text(stamp + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--force", action="store_true", help="run colcon build even if unchanged")
    args = parser.parse_args()
    start = time.monotonic()
    system_python = system_ros_python()
    mode = "system" if system_python else "wheels"
    python = system_python or wheel_python()
    log(f"ROS 2 from: {'the sourced system ROS 2 Jazzy' if system_python else 'PyPI wheels'}"
        f" ({python})")
    venv_python = ensure_venv(mode, python)
    req_stamp = install_requirements(mode, venv_python)
    if mode == "wheels":
        repair_wheel_cmake_paths(venv_python)
    colcon_build(mode, venv_python, req_stamp, args.force)
    log(f"workspace ready in {time.monotonic() - start:.1f} s; "
        "use it with: source setup.sh")


if __name__ == "__main__":
    main()
