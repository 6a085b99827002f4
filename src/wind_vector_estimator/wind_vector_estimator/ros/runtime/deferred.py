"""Work a node's callback leaves for after its executor's pass over the subscriptions.

The fusion publishes a stamp's wind first and then computes that stamp's wrench and
drag force (about 1 ms for eight rotors). A subscriber in the same process (a
controller composed with the estimator, the stack's recorder) can take the wind only
when the callback has returned; so the fusion hands the rest to :class:`Deferred`:
:class:`.executor.BatchExecutor` runs it after the pass over the subscriptions that
follows the callback's (the wind, delivered at once within the process, is taken in one
of the two, whatever the subscriptions' order), and the node runs it itself at the
start of its next callback, so its state sees every operation in the order of a call
made at once: the same numbers.
Under any other executor (nothing drains it) the work runs at once.
"""

from __future__ import annotations

from collections.abc import Callable


class Deferred:
    """A node's queue of deferred work (see the module docstring)."""

    def __init__(self):
        self._work: list[Callable[[], None]] = []
        #: Set while an executor that drains the queue after every pass holds the node.
        self.drained = False

    def later(self, fn: Callable[[], None]) -> None:
        """Run ``fn`` after the executor's pass (now, if no executor drains the queue)."""
        if self.drained:
            self._work.append(fn)
        else:
            fn()

    def run(self) -> None:
        """Run the queued work, oldest first (also work that it queues)."""
        while self._work:
            work, self._work = self._work, []
            for fn in work:
                fn()

    def release(self) -> None:
        """The executor lets go of the queue: its work runs now, later work at once."""
        self.run()
        self.drained = False

    def __len__(self) -> int:
        return len(self._work)
