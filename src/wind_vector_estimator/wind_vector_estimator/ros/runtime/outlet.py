"""In-process wiring of composed nodes (rclpy has no intra-process communication).

With every node in one process (``wind_stack --mode single``), a message still costs
a DDS publication, a wait and a take per hop when it goes through a topic. An
:class:`Outlet` lets the composer connect a node's output directly to the next node's
callback (the same callback the subscription would call, with the same message), and
publishes on the topic only while it has DDS subscribers (a recorder, a user's tool).
Without connected sinks it simply publishes, as a node in its own process does.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class Outlet:
    """A publisher plus optional in-process sinks.

    ``optional=True``: publish only while the topic has DDS subscribers, even without
    sinks (a topic for some consumers only, e.g. wind/twist).
    """

    def __init__(self, publisher, recheck: float = 0.1, optional: bool = False):
        self.publisher = publisher
        self.optional = optional
        self.sinks: list[Callable] = []
        self.payload_sinks: list[Callable] = []
        self.recheck = recheck
        self._subscribed = False
        self._next_check = 0.0

    def connect(self, sink: Callable, payload: bool = False) -> None:
        """Deliver every message to ``sink`` too (and publish only while subscribed).
        ``payload``: deliver the numbers of :meth:`emit_lazy` instead of the message
        (a composed node then never builds a message nobody reads)."""
        (self.payload_sinks if payload else self.sinks).append(sink)

    def emit(self, msg) -> None:
        for sink in self.sinks:
            sink(msg)
        if (not self.sinks and not self.optional) or self.has_subscribers():
            self.publisher.publish(msg)

    def emit_lazy(self, payload, build: Callable) -> None:
        """``payload`` to the payload sinks; the message ``build()`` makes (only if
        needed) to the message sinks and the topic, as :meth:`emit`."""
        for sink in self.payload_sinks:
            sink(payload)
        connected = self.sinks or self.payload_sinks
        publish = (not connected and not self.optional) or self.has_subscribers()
        if self.sinks or publish:
            msg = build()
            for sink in self.sinks:
                sink(msg)
            if publish:
                self.publisher.publish(msg)

    def has_subscribers(self) -> bool:
        """Whether the topic has DDS subscribers (checked at most every ``recheck`` s)."""
        now = time.monotonic()
        if now >= self._next_check:
            self._subscribed = self.publisher.get_subscription_count() > 0
            self._next_check = now + self.recheck
        return self._subscribed
