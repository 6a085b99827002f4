"""The layers of the packages and what their package.xml files declare.

* ``wind_vector_estimator.core`` imports nothing outside core (numpy, scipy, numba for
  the compiled kernels of core.compiled, and the standard library); ``config`` only
  core and PyYAML; ``io`` only core, numpy, pyarrow (CSV) and rosbags (bags; wind_msgs'
  definitions through the ament index).
* Nothing in the estimator package imports ``propeller_sim`` (which depends on it):
  the simulator is composed by name (entry points), so there is no package cycle.
* Every ROS package or system dependency a package's code imports is declared in its
  package.xml, and nothing is declared that the code does not use (rosdep must be able
  to install what it needs, and only that).
* Package tests read no file outside their package (``colcon test`` of a copied ``src/``).
"""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
ESTIMATOR = SRC / "wind_vector_estimator" / "wind_vector_estimator"
STDLIB = set(sys.stdlib_module_names)

#: Import name -> rosdep key, for what is not a ROS package of the same name.
ROSDEP = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml",
          "matplotlib": "python3-matplotlib", "pytest": "python3-pytest",
          "hypothesis": "python3-hypothesis", "pyarrow": "python3-pyarrow",
          "rosbags": "python3-rosbags", "numba": "python3-numba"}
#: Declared dependencies that are not Python imports.
NOT_IMPORTED = {"rosidl_default_runtime"}


def imports(path: Path) -> set[str]:
    """Top-level names of the modules a file imports (absolute imports)."""
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def full_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
    return out


@pytest.mark.parametrize("layer,allowed", [
    ("core", {"numpy", "scipy", "numba"}),
    ("config", {"numpy", "scipy", "yaml", "ament_index_python"}),
    ("io", {"numpy", "pyarrow", "rosbags", "ament_index_python"}),
])
def test_lower_layers_import_only_what_they_may(layer, allowed):
    below = {"core": ("core",), "config": ("core", "config"), "io": ("core", "io")}[layer]
    for path in sorted((ESTIMATOR / layer).rglob("*.py")):
        for name in full_imports(path):
            top = name.split(".")[0]
            if top == "wind_vector_estimator":
                assert any(name.startswith(f"wind_vector_estimator.{b}") for b in below) \
                    or name == "wind_vector_estimator", f"{path.relative_to(SRC)} imports {name}"
            else:
                assert top in STDLIB or top in allowed or top == "__future__", \
                    f"{path.relative_to(SRC)} imports {name}"


def test_the_core_never_mentions_rclpy():
    for path in (ESTIMATOR / "core").rglob("*.py"):
        assert not re.search(r"\brclpy\b", path.read_text()), path


def test_the_estimator_never_imports_the_simulator():
    for path in ESTIMATOR.rglob("*.py"):
        assert "propeller_sim" not in imports(path), path


def declared(package: str) -> tuple[set[str], set[str]]:
    root = ET.parse(SRC / package / "package.xml").getroot()
    run = {e.text for tag in ("depend", "exec_depend") for e in root.iter(tag)}
    test = {e.text for e in root.iter("test_depend")}
    return run, test


def used(paths, own: str) -> set[str]:
    out = set()
    for path in paths:
        for name in imports(path):
            if name in STDLIB or name in (own, "__future__"):
                continue
            out.add(ROSDEP.get(name, name))
    return out


@pytest.mark.parametrize("package", ["wind_vector_estimator", "propeller_sim"])
def test_package_xml_declares_exactly_what_the_code_imports(package):
    """Defect: rcl_interfaces was used but not declared, rosgraph_msgs declared unused."""
    run, test = declared(package)
    code = used((SRC / package / package).rglob("*.py"), package)
    tests = used((SRC / package / "test").rglob("*.py"), package)
    assert code <= run, f"imported but not declared: {sorted(code - run)}"
    assert run - NOT_IMPORTED <= code, f"declared but not imported: {sorted(run - code)}"
    assert tests - code <= test, f"tests import undeclared: {sorted(tests - code - test)}"
    assert test <= tests, f"test_depend unused: {sorted(test - tests)}"


@pytest.mark.parametrize("package", ["wind_vector_estimator", "propeller_sim"])
def test_package_tests_read_no_file_outside_their_package(package):
    root = (SRC / package).resolve()
    for path in (SRC / package / "test").rglob("*.py"):
        text = path.read_text()
        for n in re.findall(r"parents\[(\d+)\]", text):
            assert root in [path.resolve().parents[int(n)], *path.resolve().parents[int(n)]
                            .parents] and path.resolve().parents[int(n)] != root.parent, \
                f"{path.relative_to(SRC)} reaches outside its package with parents[{n}]"
        assert "config/" not in text and "paper.yaml\"" not in text, path
