import pytest

from wind_vector_estimator.cli import ping


def test_main_with_argv_keeps_the_first_argument(monkeypatch):
    """Defect: ``main(argv)`` called directly dropped its first argument."""
    seen = {}
    monkeypatch.setattr(ping, "run_ping", lambda count, timeout: seen.update(
        count=count, timeout=timeout) or 0)
    monkeypatch.setattr(ping, "run_echo", lambda *a: pytest.fail("not an echo"))
    assert ping.main(["--count", "7", "--timeout", "3"]) == 0
    assert seen == {"count": 7, "timeout": 3.0}
    monkeypatch.setattr(ping, "run_echo", lambda t, i, o: seen.update(echo=(t, i, o)) or 0)
    assert ping.main(["--echo", "--in", "a", "--out", "b", "--ros-args", "-r", "x:=y"]) == 0
    assert seen["echo"] == ("wind_msgs/msg/MotorState", "a", "b")
