"""A node's deferred work: at once unless an executor drains it; in order; before the
node's next callback when the node runs it."""

from wind_vector_estimator.ros.runtime.deferred import Deferred


def test_work_runs_at_once_when_no_executor_drains_the_queue():
    done = []
    q = Deferred()
    q.later(lambda: done.append(1))
    assert done == [1] and len(q) == 0


def test_drained_work_waits_and_runs_in_order_with_the_work_it_queues():
    done = []
    q = Deferred()
    q.drained = True
    q.later(lambda: done.append("a"))
    q.later(lambda: (done.append("b"), q.later(lambda: done.append("c"))))
    assert done == [] and len(q) == 2
    q.run()
    assert done == ["a", "b", "c"] and len(q) == 0
    q.run()  # nothing left: nothing runs twice
    assert done == ["a", "b", "c"]


def test_released_work_runs_now_and_later_work_at_once():
    done = []
    q = Deferred()
    q.drained = True
    q.later(lambda: done.append("a"))
    q.release()
    assert done == ["a"] and not q.drained
    q.later(lambda: done.append("b"))
    assert done == ["a", "b"]
