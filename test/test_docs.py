"""The README's parameter tables are the ones generated from the code."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_documents_every_parameter_as_the_code_declares_it():
    tables = subprocess.run([sys.executable, str(ROOT / "tools" / "param_docs.py")],
                            capture_output=True, text=True, check=True).stdout
    assert tables.count("| `") > 60
    assert tables in (ROOT / "README.md").read_text(), \
        "README.md is out of date: paste the output of `python tools/param_docs.py`"
