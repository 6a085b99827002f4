from pathlib import Path

import pytest

from wind_vector_estimator.cli.uiuc import main
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.propeller.uiuc import load_uiuc

DATA = Path(__file__).resolve().parents[2] / "data"


def test_command_line_writes_a_loadable_table(tmp_path, capsys):
    src = DATA / "apce_9x7.5_uiuc.csv"
    out = tmp_path / "maps.csv"
    assert main([str(src), str(out)]) == 0
    assert "4 curves" in capsys.readouterr().out
    cq = CoefficientMap.from_csv(out)
    assert cq.evaluate_scalar(0.5, 3013.0)[0] == pytest.approx(
        load_uiuc(src)[0].evaluate_scalar(0.5, 3013.0)[0], rel=1e-4)


def test_a_bad_uiuc_file_is_refused_and_nothing_is_written(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("rpm,advance_ratio\n3000,0.1\n")
    assert main([str(path), str(tmp_path / "out.csv")]) == 2
    assert "missing UIUC column" in capsys.readouterr().err
    assert not (tmp_path / "out.csv").exists()


def test_a_table_the_estimator_cannot_invert_leaves_no_file_behind(tmp_path, capsys):
    """Defect: the converter wrote its output before validating it."""
    path = tmp_path / "flat.csv"
    path.write_text("rpm,advance_ratio,thrust_coefficient,power_coefficient\n"
                    "3000,0.000,0.110,0.060\n" + "".join(
                        f"3000,{0.1 * k:.2f},0.100,{0.060 + 0.001 * k:.4f}\n"
                        for k in range(1, 8)))
    out = tmp_path / "out.csv"
    assert main([str(path), str(out)]) == 2
    assert "no invertible branch" in capsys.readouterr().err
    assert not out.exists()
