"""The truth in the estimate's definitions (WindEstimate: velocity, azimuth, elevation,
angle) for any geometry, and the log that carries it."""

import csv
import math

import numpy as np
import pytest

from propeller_sim.params import sim_config
from propeller_sim.sample_log import TRUTH_COLUMNS, WORLD_COLUMNS, simulate_log
from propeller_sim.simulator import Simulator
from propeller_sim.truth import TruthDefinitions, direction_angles
from wind_vector_estimator.core.fusion.base import direction
from wind_vector_estimator.core.fusion.vector import VectorConfig, VectorFusion
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.testing.estimates import inflow_estimates

HEX = {f"r{i}": (math.cos(math.radians(60 * i)) * 0.5, math.sin(math.radians(60 * i)) * 0.5,
                 math.sqrt(0.75)) for i in range(6)}


def truth_of(paper_rig, az, el, speed=5.0, rotors=()):
    values = {**paper_rig, "duration": 0.01, "wind.speed.times": [0.0],
              "wind.speed.values": [speed], "wind.angle.times": [0.0],
              "wind.angle.values": [az], "wind.elevation.times": [0.0],
              "wind.elevation.values": [el]}
    cfg, _ = sim_config(values)
    sample = Simulator(cfg).step()
    return TruthDefinitions({r.name: r.axis for r in cfg.rotors}, rotors)(sample)


@pytest.mark.parametrize("az,el", [(0.3, 0.2), (-2.5, -0.7), (3.0, 1.2), (5.5, 0.4)])
def test_direction_and_velocity_are_the_estimates(paper_rig, az, el):
    t = truth_of(paper_rig, az, el)
    u = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    np.testing.assert_allclose(t.velocity, -5.0 * u, atol=1e-12)  # where the air goes
    # the estimator's own definition of the direction of a velocity
    est_az, est_el, _, _ = direction(t.velocity, (0.0,) * 9)
    assert t.azimuth == pytest.approx(est_az, abs=1e-12)
    assert t.elevation == pytest.approx(est_el, abs=1e-12)
    assert -math.pi <= t.azimuth <= math.pi  # wrapped, as the estimate's


def test_no_airflow_keeps_the_scheduled_direction(paper_rig):
    t = truth_of(paper_rig, 0.5, -0.25, speed=0.0)
    assert t.velocity == (0.0, 0.0, 0.0) and t.speed == 0.0 and t.angle == 0.0
    assert (t.azimuth, t.elevation) == pytest.approx((0.5, -0.25))
    assert direction_angles((0.0, 0.0, 1.0)) == (0.0, math.pi / 2)


def test_angle_is_the_vector_fusions_angle_for_any_first_two_rotors():
    """Default truth_angle_rotors (empty) = rotor_names: the plane of their first two,
    as the vector fusion without 'rotors' defines its angle."""
    rng = np.random.default_rng(1)
    for order in (list(HEX), ["r3", "r1", "r0", "r2", "r4", "r5"]):
        axes = {n: HEX[n] for n in order}
        truth = TruthDefinitions(axes)
        A = np.array(list(axes.values()))
        for _ in range(5):
            q = rng.normal(size=3) * 4  # noiseless V_p = a . q: the fusion converges to q
            fusion = VectorFusion(VectorConfig(tuple(axes.values()), tuple(axes)))
            for _ in range(1000):
                est = fusion.update(inflow_estimates(A @ q, (1e-4,) * 6))
            np.testing.assert_allclose(est.velocity, -q, atol=1e-6)
            assert truth.angle(-q) == pytest.approx(est.angle, abs=1e-6)


def test_angle_without_a_plane_is_0_as_the_estimates():
    axes = {"a": (1.0, 0.0, 0.0), "b": (1.0, 0.0, 0.0), "c": (0.0, 1.0, 0.0)}
    assert TruthDefinitions(axes).angle((-3.0, -1.0, 0.5)) == 0.0
    assert TruthDefinitions({"a": (1.0, 0.0, 0.0)}).angle((-3.0, -1.0, 0.5)) == 0.0
    assert TruthDefinitions(axes, ["b", "c"]).angle((-3.0, -1.0, 0.0)) != 0.0
    with pytest.raises(ConfigError, match=r"parameter 'truth_angle_rotors' = \['x', 'a'\]"):
        TruthDefinitions(axes, ["x", "a"])


def test_the_log_has_the_input_and_the_truth_columns(paper_rig, tmp_path):
    cfg, _ = sim_config({**paper_rig, "duration": 0.02, "wind.speed.times": [0.0],
                         "wind.speed.values": [4.0], "wind.elevation.times": [0.0],
                         "wind.elevation.values": [0.3]})
    sim = Simulator(cfg)
    log = simulate_log(sim, TruthDefinitions({r.name: r.axis for r in cfg.rotors}))
    path = tmp_path / "log.csv"
    log.write(path)
    with path.open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 20 and float(rows[3]["time"]) == 0.003
    assert list(rows[0])[:4] == ["time", "current_1", "omega_1", "angle_1"]
    assert list(rows[0])[-11:] == [*TRUTH_COLUMNS, "publish_wall_time", *WORLD_COLUMNS]
    r = rows[-1]
    v = np.array([float(r[f"true_velocity_{c}"]) for c in "xyz"])
    # the stand at rest: the world is its body frame
    assert [float(r[c]) for c in WORLD_COLUMNS] == v.tolist()
    assert np.linalg.norm(v) == pytest.approx(float(r["true_wind_speed"]), rel=1e-12)
    assert float(r["true_elevation"]) == pytest.approx(0.3)
    assert float(r["true_azimuth"]) == pytest.approx(math.radians(10.0))  # paper, < 6 s
