from wind_vector_estimator.core.fusion.pairing import Missing, Paired, SamplePairer

MS = 1_000_000


def pairer(timeout_ms=50):
    return SamplePairer(("a", "b"), timeout_ms * MS, max_pending=100)


def test_pairs_equal_stamps_in_order_whatever_the_arrival_order():
    p = pairer()
    out = []
    for rotor, k in [("a", 0), ("a", 1), ("b", 0), ("a", 2), ("b", 2), ("b", 1)]:
        out += p.add(rotor, k * MS, f"{rotor}{k}", now=0.0)
    # b2 before b1: a rotor's samples are taken to come in stamp order, so at b2 stamp 1
    # is a gap (published STALE), and b1 is late
    assert out == [Paired(0, ("a0", "b0")), Missing(MS, ("b",), "gap"),
                   Paired(2 * MS, ("a2", "b2"))]
    assert p.unpaired == {"a": 1, "b": 0} and p.late == {"a": 0, "b": 1}


def test_a_missing_sample_does_not_stall_and_is_counted():
    p = pairer()
    out = []
    for k in range(10):
        out += p.add("a", k * MS, k, now=k * 1e-3)
        if k != 4:
            out += p.add("b", k * MS, k, now=k * 1e-3)
    assert [e.stamp // MS for e in out] == list(range(10))  # one event per stamp
    assert out[4] == Missing(4 * MS, ("b",), "gap")
    assert all(isinstance(e, Paired) for i, e in enumerate(out) if i != 4)
    assert p.unpaired["a"] == 1


def test_a_silent_rotor_becomes_missing_but_a_late_one_does_not():
    p = pairer(timeout_ms=50)
    events = []
    for k in range(200):  # b stops after 100 samples; a goes on
        events += p.add("a", k * MS, k, now=k * 1e-3)
        if k < 100:
            events += p.add("b", k * MS, k, now=k * 1e-3)
    missing = [e for e in events if isinstance(e, Missing)]
    assert missing and {e.rotors for e in missing} == {("b",)}
    # b is stale at a's stamp 150 (more than 50 ms behind and silent): every stamp of a
    # from b's last (99) on gets an output, in order, none lost
    assert [e.stamp // MS for e in events] == list(range(200))
    assert [e.stamp // MS for e in missing] == list(range(100, 200))
    assert p.unpaired == {"a": 100, "b": 0}
    # b falls behind (half rate: 150 ms of stamps) but keeps arriving, then catches up.
    late = SamplePairer(("a", "b"), 50 * MS, max_pending=1000)
    sent_b = 0
    events = []
    for k in range(300):
        events += late.add("a", k * MS, k, now=k * 1e-3)
        if k % 2 == 0:
            events += late.add("b", sent_b * MS, sent_b, now=k * 1e-3)
            sent_b += 1
    while sent_b < 300:
        events += late.add("b", sent_b * MS, sent_b, now=0.3)
        sent_b += 1
    assert not any(isinstance(e, Missing) for e in events)
    assert late.paired == 300


def test_never_published_rotor_counts_from_the_first_sample():
    p = pairer(timeout_ms=50)
    assert p.add("a", 0, 0, now=0.0) == []
    out = []
    for k in range(1, 60):
        out += p.add("a", k * MS, k, now=k * 1e-3)
    assert any(isinstance(e, Missing) and e.rotors == ("b",) for e in out)
    assert p.stale_rotors(now=0.0) == ()


def test_buffers_are_bounded():
    p = pairer()
    events = []
    for k in range(500):
        events += p.add("a", k * MS, k, now=0.0)  # b never comes, no time passes
    assert len(p.pending["a"]) == 100 and p.unpaired["a"] == 400
    # the oldest 400 come out as missing b (buffer full), in order
    assert events == [Missing(k * MS, ("b",), "full") for k in range(400)]
    # b's samples for those stamps are late now; the buffered ones still pair
    assert p.add("b", 10 * MS, 10, now=0.0) == [] and p.late["b"] == 1
    assert p.add("b", 400 * MS, 400, now=0.0) == [Paired(400 * MS, (400, 400))]


def test_samples_reordered_within_one_rotor_pair_in_stamp_order():
    """Defect: the out-of-order branch was dead (a new key is always last in the buffer)."""
    p = pairer()
    out = []
    for k in (3, 1, 2, 0):  # rotor a's samples arrive reordered
        out += p.add("a", k * MS, f"a{k}", now=0.0)
    assert list(p.pending["a"]) == [0, MS, 2 * MS, 3 * MS]
    for k in range(4):
        out += p.add("b", k * MS, f"b{k}", now=0.0)
    assert [e.items for e in out] == [(f"a{k}", f"b{k}") for k in range(4)]


def test_a_full_buffer_drops_its_oldest_sample_not_the_newest():
    """Defect: after a reordered arrival the max_pending trim dropped the newest sample."""
    p = SamplePairer(("a", "b"), 50 * MS, max_pending=3)
    for k in (5, 2, 4, 3):
        p.add("a", k * MS, f"a{k}", now=0.0)
    assert list(p.pending["a"]) == [3 * MS, 4 * MS, 5 * MS] and p.unpaired["a"] == 1
    assert p.late == {"a": 0, "b": 0} and p.add("b", 2 * MS, "b2", now=0.0) == []
    assert p.late["b"] == 1  # stamp 2 went out as missing b when the buffer was full
    out = p.add("b", 5 * MS, "b5", now=0.0)
    assert out == [Missing(3 * MS, ("b",), "gap"), Missing(4 * MS, ("b",), "gap"),
                   Paired(5 * MS, ("a5", "b5"))]


def test_a_rotor_silent_while_the_other_lags_gives_one_output_per_stamp():
    """Defect: rotor b silent 0.5 s while rotor a's process lagged 0.6 s behind (a loaded
    machine): b never looked stale (a's newest stamps were older than b's last), and when
    b came back its first sample paired and the 500 stamps between were dropped."""
    p = SamplePairer(("a", "b"), 250 * MS, max_pending=1000)
    # a falls behind gradually (never silent for the timeout), 0.6 s from stamp 1300 on
    arrivals = sorted([(k * 1e-3 + 0.6 * min(k, 1300) / 1300, "a", k) for k in range(3000)]
                      + [(k * 1e-3, "b", k) for k in range(3000) if not 1400 <= k < 1900])
    events = []
    for now, rotor, k in arrivals:
        events += p.add(rotor, k * MS, k, now)
    assert [e.stamp // MS for e in events] == list(range(3000))
    assert {e.stamp // MS for e in events if isinstance(e, Missing)} == set(range(1400, 1900))
    assert p.unpaired == {"a": 500, "b": 0} and p.late == {"a": 0, "b": 0}
