"""The bootstrap is a no-op when nothing changed (it runs no command)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bootstrap_is_a_noop_when_nothing_changed():
    build_stamp = (ROOT / "install" / ".windvec-build").read_text()
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "bootstrap.py")],
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert "requirements unchanged" in out.stdout
    assert "colcon build skipped" in out.stdout
    assert "$ " not in out.stdout, "the bootstrap ran a command although nothing changed"
    assert (ROOT / "install" / ".windvec-build").read_text() == build_stamp


def test_cached_kernels_are_dropped_when_a_kernel_module_changes(tmp_path, monkeypatch):
    """numba checks only a cached kernel's own file: an edit of another kernel module
    (whose code the kernel carries) must drop every cached kernel; any other edit none."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bootstrap", ROOT / "tools" / "bootstrap.py")
    bootstrap = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bootstrap)
    monkeypatch.setattr(bootstrap, "KERNEL_STAMP", tmp_path / "stamp")
    site = tmp_path / "site-packages"
    compiled = site / "wind_vector_estimator" / "core" / "compiled"
    (compiled / "__pycache__").mkdir(parents=True)
    (site / "propeller_sim" / "__pycache__").mkdir(parents=True)
    (compiled / "coefficients.py").write_text("A = 1\n")
    (site / "propeller_sim" / "compiled_plant.py").write_text("B = 1\n")
    (site / "wind_vector_estimator" / "other.py").write_text("C = 1\n")

    def caches():
        for d in (compiled / "__pycache__", site / "propeller_sim" / "__pycache__"):
            (d / "k.py311.nbi").write_text("index")
            (d / "k.py311.1.nbc").write_text("code")
        return sorted(site.rglob("*.nb[ic]"))

    made = caches()
    bootstrap.drop_stale_kernels([str(site)])  # no stamp yet: dropped
    assert not any(f.exists() for f in made)
    made = caches()
    bootstrap.drop_stale_kernels([str(site)])  # unchanged: kept
    (site / "wind_vector_estimator" / "other.py").write_text("C = 2\n")
    bootstrap.drop_stale_kernels([str(site)])  # not a kernel module: kept
    assert all(f.exists() for f in made)
    for edited in (compiled / "coefficients.py", site / "propeller_sim" / "compiled_plant.py"):
        edited.write_text(edited.read_text() + "# edited\n")
        bootstrap.drop_stale_kernels([str(site)])
        assert not any(f.exists() for f in made), edited
        made = caches()
