import math

import numpy as np
import pytest

from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.testing.fusion_streams import (
    FIELDS,
    MS,
    as_published,
    config,
    estimate,
    rotor_streams,
)


@pytest.mark.parametrize("method", ["paper_rls", "vector"])
@pytest.mark.parametrize("notch", [False, True])
def test_batch_equals_the_node_path(notch, method, twins):
    streams = rotor_streams()
    stamps = np.arange(len(streams[0]["status"])) * MS
    published = as_published(WindPipeline(config(notch, method)), stamps, streams)
    assert [k for k, _ in published] == list(range(len(stamps)))
    out = WindPipeline(config(notch, method)).run_batch(stamps, streams)
    twins(list(published.values()), out, FIELDS)


@pytest.mark.parametrize("method", ["paper_rls", "vector"])
def test_replay_restarts_where_the_node_restarts_and_holds_late_rows(method, twins):
    """Defect: wind_replay did not restart its fusion when the stamps jumped back; after
    a restart inside a log it differed from the nodes by 20 deg."""
    streams = rotor_streams(8000)
    stamps = np.arange(8000) * MS
    stamps[4000:] -= 3000 * MS              # jumps back by 3 s: a new run
    stamps[6000] = stamps[5990]             # one row late (the node drops it)
    node = WindPipeline(config(False, method))
    published = as_published(node, stamps, streams)
    assert node.restarts == 1
    assert [k for k, _ in published] == [k for k in range(8000) if k != 6000]
    replay = WindPipeline(config(False, method))
    out = replay.run_batch(stamps, streams)
    assert replay.restarts == 1
    keep = np.array([k != 6000 for k in range(8000)])
    twins(list(published.values()), {k: v[keep] for k, v in out.items()}, FIELDS)
    assert out["status"][6000] == WindStatus.INVALID
    assert out["speed"][6000] == out["speed"][5999]
    # the restarted run forgot the first: its first fused sample is the RLS's first
    fresh = WindPipeline(config(False, method)).run_batch(stamps[4000:] - stamps[4000],
                                                  [{k: v[4000:] for k, v in s.items()}
                                                   for s in streams])
    np.testing.assert_allclose(out["angle"][4000:6000], fresh["angle"][:2000], atol=1e-12)


def test_notch_removes_the_rotation_ripple_from_the_speed():
    streams = rotor_streams()
    stamps = np.arange(6000) * MS
    raw = WindPipeline(config(False)).run_batch(stamps, streams)["speed"][1000:3000]
    filtered = WindPipeline(config(True)).run_batch(stamps, streams)["speed"][1000:3000]
    assert np.std(filtered) < 0.5 * np.std(raw)
    assert abs(np.mean(filtered) - 5.0) < 0.02


def test_a_silent_rotor_is_reported_stale_with_held_numbers():
    streams = rotor_streams(1000)
    pipeline = WindPipeline(config(False))
    out = []
    for k in range(1000):
        now = k * 1e-3
        out += pipeline.on_estimate("rotor1", k * MS, estimate(streams[0], k), now)
        if k < 600:
            out += pipeline.on_estimate("rotor2", k * MS, estimate(streams[1], k), now)
    stale = [s for _, s in out if s.status == WindStatus.STALE]
    assert stale and stale[0].speed_variance == 1e6
    assert abs(stale[-1].speed - 5.0) < 0.2
    assert "rotor2" in pipeline.last_error


@pytest.mark.parametrize("method", ["paper_rls", "vector"])
def test_estimates_with_numbers_out_of_range_are_invalid_input_on_both_paths(method, twins):
    """From a message anything can arrive: a negative or NaN variance, |rho| >= 1."""
    streams = rotor_streams(3000)
    bad = streams[1]
    bad["inflow_velocity_noise_variance"][1000:1010] = -1.0
    bad["inflow_velocity_correlation"][1200:1205] = 1.0
    bad["inflow_velocity_variance"][1400] = math.nan
    stamps = np.arange(3000) * MS
    published = as_published(WindPipeline(config(False, method)), stamps, streams)
    out = WindPipeline(config(False, method)).run_batch(stamps, streams)
    twins(list(published.values()), out, FIELDS)
    assert np.all(np.isfinite(out["velocity_covariance"]))
    expected = WindStatus.INVALID if method == "paper_rls" else WindStatus.PARTIAL
    assert set(out["status"][[1000, 1204, 1400]].tolist()) == {expected}


def test_a_rotor_far_behind_is_stale_then_late_not_a_new_run():
    """Defect: a rotor 0.6 s behind whose process stalled 0.3 s (a loaded machine) went
    stale, and its backlog, more than restart_jump (0.5 s) before the last published
    stamp, restarted the fusion: the whole rest of the run then differed from replay."""
    streams = rotor_streams(3000)
    pipeline = WindPipeline(config(False, "vector"))
    published = []
    lag = 600
    for k in range(3000):
        now = k * 1e-3
        published += pipeline.on_estimate("rotor1", k * MS, estimate(streams[0], k), now)
        j = k - lag
        if j >= 0 and not 1000 <= k < 1300:  # rotor2 600 samples behind, silent 0.3 s
            published += pipeline.on_estimate("rotor2", j * MS, estimate(streams[1], j), now)
    assert pipeline.restarts == 0
    stamps = [s for s, _ in published]
    assert stamps == sorted(stamps) and len(stamps) == len(set(stamps))
    status = {s // MS: w.status for s, w in published}
    # rotor1's stamps while rotor2 was gone: STALE, each one once (up to rotor1's newest)
    assert all(status[k] == WindStatus.STALE for k in range(400, 1100))
    # rotor2's backlog is late, then its samples past what was published pair again
    assert status[2399] != WindStatus.STALE and pipeline.pairer.late["rotor2"] > 0
