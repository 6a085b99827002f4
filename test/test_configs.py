"""Every shipped params file validates, alone or as an overlay on config/paper.yaml."""

from pathlib import Path

import pytest

from wind_vector_estimator.cli.stack import check_configuration

CONFIG = Path(__file__).resolve().parents[1] / "config"
OVERLAYS = sorted(p for p in CONFIG.rglob("*.yaml") if p.name != "paper.yaml")


def test_paper_configuration_is_complete():
    rotors, fused, samples, period = check_configuration([str(CONFIG / "paper.yaml")], "", True)
    assert rotors == ["rotor1", "rotor2"] and fused == ("rotor1", "rotor2")
    assert samples == 10000 and period == 0.001


@pytest.mark.parametrize("overlay", OVERLAYS, ids=lambda p: str(p.relative_to(CONFIG)))
def test_overlay_validates_on_the_paper_configuration(overlay):
    rotors, fused, samples, _ = check_configuration(
        [str(CONFIG / "paper.yaml"), str(overlay)], "", True)
    assert set(fused) <= set(rotors) and samples > 0
