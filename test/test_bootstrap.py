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
