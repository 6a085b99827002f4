"""Every shipped params file validates: a vehicle alone, a scenario named after a vehicle
(config/scenarios/<vehicle>_*.yaml) on that vehicle, any other overlay on
config/paper.yaml."""

from pathlib import Path

import pytest

from wind_vector_estimator.cli.stack import check_configuration
from wind_vector_estimator.config.loading import load_params_file, read_params_files

CONFIG = Path(__file__).resolve().parents[1] / "config"
VEHICLES = {p.stem: p for p in (CONFIG / "vehicles").glob("*.yaml")}
FILES = sorted(p for p in CONFIG.rglob("*.yaml") if p.name != "paper.yaml")


def base_of(path: Path) -> list[Path]:
    """The params files ``path`` is used with."""
    if path.parent.name == "vehicles":
        return []
    vehicle = path.stem.split("_")[0]
    if path.parent.name == "scenarios" and vehicle in VEHICLES:
        return [VEHICLES[vehicle]]
    return [CONFIG / "paper.yaml"]


def _rotor_names(path: Path):
    return load_params_file(path, "/fusion").get("rotor_names")


#: Vehicles with fewer rotors than the paper's stand are complete rigs of their own
#: (overlaid on paper.yaml, its rotor2 would be a parameter of no rotor).
RIGS = [p for p in FILES if _rotor_names(p) is not None and len(_rotor_names(p)) < 2]
OVERLAYS = [p for p in FILES if p not in RIGS]


@pytest.mark.parametrize("rig", RIGS, ids=lambda p: str(p.relative_to(CONFIG)))
def test_small_vehicle_validates_on_its_own(rig):
    with_sim = any(b.key.endswith("propeller_sim") for b in read_params_files(rig))
    rotors, fused, samples, _ = check_configuration([str(rig)], "", with_sim)
    assert fused == tuple(rotors) and (samples > 0 if with_sim else samples is None)


def test_paper_configuration_is_complete():
    rotors, fused, samples, period = check_configuration([str(CONFIG / "paper.yaml")], "", True)
    assert rotors == ["rotor1", "rotor2"] and fused == ("rotor1", "rotor2")
    assert samples == 10000 and period == 0.001


@pytest.mark.parametrize("overlay", OVERLAYS, ids=lambda p: str(p.relative_to(CONFIG)))
def test_every_params_file_validates_on_its_base(overlay):
    rotors, fused, samples, _ = check_configuration(
        [str(p) for p in (*base_of(overlay), overlay)], "", True)
    assert set(fused) <= set(rotors) and samples > 0


def test_the_testing_library_rig_is_config_paper_yaml(tmp_path):
    """Package tests use wind_vector_estimator.testing.rigs (they read no file outside
    their package); it must be the same rig and scenario as config/paper.yaml."""
    from wind_vector_estimator.config.loading import load_params_file
    from wind_vector_estimator.testing.rigs import write_paper_params

    copy = write_paper_params(tmp_path)
    for node in ("/rotor1/observer", "/rotor2/observer", "/fusion", "/propeller_sim"):
        assert load_params_file(copy, node) == load_params_file(CONFIG / "paper.yaml", node)
