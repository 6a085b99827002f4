"""A single-threaded executor for 1 kHz topics in Python: drains subscriptions in batches.

rclpy's SingleThreadedExecutor (7.1) rebuilds its wait set in Python on every
``spin_once`` and then runs a single callback, which costs on the order of 100-300 us
per message on a small machine: at 1 kHz that alone is 10-30 % of a core per topic.
:class:`BatchExecutor` keeps the node's subscriptions and timers, waits on one reused
wait set, and on every wake-up takes *every* message waiting on *every*
subscription (an empty take costs about 2 us, a wait 100 us or more with a vehicle's
subscriptions, so messages that arrived on other topics during the wake share it),
takes again while a pass over the subscriptions found messages (at most
:data:`REPOLL_PASSES` more: the messages that arrived while the callbacks ran, such as
the other rotors' batches of a stamp, without a wait each), and runs every ready timer,
in that order, in this thread. The work the nodes' callbacks deferred
(:mod:`.deferred`: the fusion's vehicle outputs) runs after the pass that follows
theirs, so the messages they published (the wind) have been taken by this process's
subscribers, whatever the order of the subscriptions (the executor's nodes are a set).

Everything else (services such as the parameter services, QoS event handlers, guard
conditions of other waitables) is served by the standard executor at least every
``housekeeping_period`` seconds (default 1 s: a service call waits up to that long) and
whenever one of its guard conditions fires. The standard executor's pass costs 1-2 ms
with a vehicle's nodes (it builds its wait set of every entity in Python), a delay for
the estimates of the cycle it falls in.

Callbacks run in the order: subscriptions (each drained, in its arrival order), then
ready timers. Message order within a topic is preserved.

The fast path uses rclpy internals (the C extension's WaitSet, the executor's guard
conditions and context, a subscription's handle and callback type). They are checked
against the rclpy version it was tested with: :func:`make_executor` returns a
BatchExecutor only where they are there, else rclpy's SingleThreadedExecutor with a
logged warning (same callbacks, more CPU per message).
"""

from __future__ import annotations

import time
from pathlib import Path

from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

from wind_vector_estimator.ros.runtime.deferred import Deferred

#: rclpy release series the fast path was written and tested against.
TESTED_RCLPY = ("7.1",)
#: The private attributes the fast path relies on.
_EXECUTOR_INTERNALS = ("_guard", "_sigint_gc", "_context")
_SUBSCRIPTION_INTERNALS = ("handle", "msg_type", "raw", "callback", "_callback_type")
#: Passes over the subscriptions after the first of a wake, while the pass before took a
#: message (bounded: timers and guard conditions are seen at the next wait).
REPOLL_PASSES = 3


def rclpy_version() -> str | None:
    """The installed rclpy's version (from its package.xml), or None if not found."""
    try:
        from ament_index_python.packages import get_package_share_directory
        text = (Path(get_package_share_directory("rclpy")) / "package.xml").read_text()
    except (ImportError, LookupError, OSError):
        return None
    start = text.find("<version>")
    return text[start + 9:text.find("</version>", start)].strip() if start >= 0 else None


def unsupported_reason(version: str | None = None) -> str | None:
    """Why the fast path cannot be used here (None: it can)."""
    version = rclpy_version() if version is None else version
    if version is None or not any(version == s or version.startswith(s + ".")
                                  for s in TESTED_RCLPY):
        return f"rclpy {version or '(unknown version)'} is not a release the batch executor " \
               f"was tested with ({', '.join(TESTED_RCLPY)}.x)"
    if not hasattr(_rclpy, "WaitSet") or not hasattr(Subscription, "CallbackType"):
        return "rclpy has no WaitSet or Subscription.CallbackType"
    return None


def make_executor(logger=None, version: str | None = None, context=None) -> Executor:
    """A :class:`BatchExecutor` where rclpy's internals are as expected, else rclpy's
    SingleThreadedExecutor and a warning through ``logger`` (``context``: rclpy's, the
    default one if None)."""
    reason = unsupported_reason(version)
    if reason is None:
        executor = BatchExecutor(context=context)
        missing = [a for a in _EXECUTOR_INTERNALS if not hasattr(executor, a)]
        if not missing:
            return executor
        executor.shutdown()
        reason = f"rclpy's executor has no {', '.join(missing)}"
    if logger is not None:
        logger.warning(f"{reason}: using rclpy's SingleThreadedExecutor (more CPU per message)")
    return SingleThreadedExecutor(context=context)


class BatchExecutor(SingleThreadedExecutor):
    """Drop-in SingleThreadedExecutor with a fast path for subscriptions and timers."""

    def __init__(self, *, context=None, housekeeping_period: float = 1.0):
        super().__init__(context=context)
        self.housekeeping_period = housekeeping_period
        self._next_housekeeping = 0.0
        self._signature = None
        self._wait_set = None
        self._deferred: list[Deferred] = []

    def _entities(self):
        subs, timers = [], []
        for node in self.get_nodes():
            subs.extend(node.subscriptions)
            timers.extend(node.timers)
        return subs, timers

    def _refresh(self) -> None:
        subs, timers = self._entities()
        signature = (tuple(id(s) for s in subs), tuple(id(t) for t in timers),
                     tuple(id(n) for n in self.get_nodes()))
        if signature == self._signature:
            return
        self._signature = signature
        self._attach_deferred()
        self._subs = subs
        self._timers = timers
        missing = sorted({a for s in subs for a in _SUBSCRIPTION_INTERNALS if not hasattr(s, a)})
        if missing:
            raise RuntimeError(f"rclpy subscriptions have no {', '.join(missing)}: use "
                               "make_executor(), which falls back to SingleThreadedExecutor")
        self._timer_by_ptr = {t.handle.pointer: t for t in timers}
        # per subscription, what a take needs (looked up once, not on every pass)
        self._takes = [(s.handle.take_message, s.msg_type, s.raw, s.callback,
                        s._callback_type is Subscription.CallbackType.MessageOnly)
                       for s in subs]
        self._guards = [self._guard, self._sigint_gc]
        self._wait_set = _rclpy.WaitSet(len(subs), len(self._guards), len(timers), 0, 0, 0,
                                        self._context.handle)

    def _attach_deferred(self) -> None:
        """Drain the deferred work of the nodes held (and let go of the others')."""
        queues = [q for q in (getattr(n, "deferred", None) for n in self.get_nodes())
                  if isinstance(q, Deferred)]
        for q in self._deferred:
            if all(q is not held for held in queues):
                q.release()
        for q in queues:
            q.drained = True
        self._deferred = queues

    def _run_deferred(self) -> None:
        for q in self._deferred:
            q.run()

    def remove_node(self, node) -> None:
        queue = getattr(node, "deferred", None)
        if isinstance(queue, Deferred):
            queue.release()
        super().remove_node(node)

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        for q in self._deferred:
            q.release()
        self._deferred = []
        self._wait_set = None
        self._signature = None
        return super().shutdown(timeout_sec)

    def spin_once(self, timeout_sec: float | None = None) -> None:
        now = time.monotonic()
        if now >= self._next_housekeeping:
            self._next_housekeeping = now + self.housekeeping_period
            super().spin_once(timeout_sec=0)  # services, events, other waitables
            self._run_deferred()
        self._refresh()
        ws = self._wait_set
        ws.clear_entities()
        for s in self._subs:
            ws.add_subscription(s.handle)
        for t in self._timers:
            ws.add_timer(t.handle)
        for g in self._guards:
            ws.add_guard_condition(g.handle)
        if timeout_sec is None or timeout_sec < 0:
            timeout_ns = -1
        else:
            timeout_ns = int(min(timeout_sec, self.housekeeping_period) * 1e9)
        ws.wait(timeout_ns)
        if ws.get_ready_entities("guard_condition"):
            self._next_housekeeping = 0.0  # let the standard executor see the guard
        if self._take_all():
            # again: the messages the callbacks published to subscribers of this process
            # (taken before the work they deferred runs, whatever the subscriptions' order)
            # and those that arrived meanwhile; then the deferred work
            for _ in range(REPOLL_PASSES):
                more = self._take_all()
                self._run_deferred()
                if not more:
                    break
        for ptr in ws.get_ready_entities("timer"):
            timer = self._timer_by_ptr.get(ptr)
            if timer is None:
                continue
            timer.handle.call_timer()
            timer.callback()
        if any(len(q) for q in self._deferred):
            self._take_all()  # what the timers' callbacks published (the wind), first
        self._run_deferred()

    def _take_all(self) -> bool:
        """Take every waiting message of every subscription, running its callback (each
        subscription drained in turn); whether any was taken."""
        taken = False
        for take, msg_type, raw, callback, only in self._takes:
            while True:
                got = take(msg_type, raw)
                if got is None:
                    break
                taken = True
                if only:
                    callback(got[0])
                else:
                    callback(*got)
        return taken
