"""fusion_node: pairs the rotors' airflow estimates by stamp and publishes the wind.

Subscribes ``<rotor>/airflow`` (wind_msgs/RotorAirflow) and ``<rotor>/airflow/batch``
(wind_msgs/RotorAirflowBatch, several samples per message: when every fused rotor's batch
has the same stamps they are fused together as rows, otherwise each sample is taken as a
RotorAirflow would be; the same numbers to rounding) of the rotors named by ``rotors``
(all of ``rotor_names`` when empty); publishes, in stamp order (with ``output_period``
> 0 only the estimate of the first stamp at or after each multiple of ``output_period``
on every output below; every stamp is still fused):

* ``wind`` (wind_msgs/WindEstimate), one per set of samples with equal stamps (one from
  each fused rotor);
* ``wind/twist`` (geometry_msgs/TwistWithCovarianceStamped): the same airflow
  velocity for consumers that only know standard messages (as mavros publishes wind),
  published while it has subscribers;
* with the rotors' ``position`` and ``spin`` given (and every rotor fused):
  ``propulsion_wrench`` (geometry_msgs/WrenchStamped) and ``propulsion_wrench/estimate``
  (wind_msgs/WrenchEstimate, with its covariance and status), the rotors' wrench on the
  body at each stamp (:mod:`core.vehicle.wrench`);
* with ``drag_areas`` given: ``wind/force`` (geometry_msgs/WrenchStamped, torque 0) and
  ``wind/force/estimate`` (wind_msgs/ForceEstimate), the air's drag force on the body
  from the fused air velocity (:mod:`core.vehicle.drag`);
* ``/diagnostics`` (diagnostic_msgs/DiagnosticArray, 1 Hz wall time): status, input
  rates, paired / unpaired / late samples, and the last error.

A stamp's wind goes out first. Of rows fused together (aligned batches), the wrench,
force and twist are computed once the executor has taken the messages the wind's
callback published (:mod:`ros.runtime.deferred`), so a subscriber in the same process
takes the wind without waiting for them (about 1 ms for eight rotors); the numbers are
the same.

A rotor whose samples stop (``stale_timeout`` behind the others' newest sample and
silent for ``stale_timeout`` of wall time, from the middleware's reception stamps) or
skip a stamp gives a STALE estimate at each of the other rotors' stamps it misses, with
the last numbers and unobserved variances, never the last numbers as if fresh: one
estimate per stamp. A jump back of the stamps
by more than ``restart_jump`` (a simulator restart) restarts the fusion.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_msgs.msg import (
    ForceEstimate,
    RotorAirflow,
    RotorAirflowBatch,
    WindEstimate,
    WrenchEstimate,
)
from wind_vector_estimator.config.build import (
    drag_config,
    fused_rotors,
    pipeline_config,
    rig_values,
    rotor_geometry,
)
from wind_vector_estimator.config.schema import FUSION, FUSION_NODE, RIG, fusion_parameters
from wind_vector_estimator.core.compiled.warmup import warm
from wind_vector_estimator.core.fusion.base import sample_at
from wind_vector_estimator.core.fusion.batch_gate import Aligned, HeldBatch
from wind_vector_estimator.core.fusion.output_period import OutputPeriod
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.core.vehicle.outputs import VehicleOutputs
from wind_vector_estimator.ros.conversions import (
    EstimateBatch,
    MalformedBatchError,
    batch_rows,
    estimate_batch,
    force_msgs,
    rotor_estimate,
    stamp_ns,
    twist_msg,
    wind_msg,
    wrench_msgs,
)
from wind_vector_estimator.ros.diagnostics import MATCHED, DiagnosticsPublisher
from wind_vector_estimator.ros.parameters import declare
from wind_vector_estimator.ros.runtime.deferred import Deferred
from wind_vector_estimator.ros.runtime.outlet import Outlet
from wind_vector_estimator.ros.runtime.runner import run


def arrival(info) -> float:
    """Arrival time [s, system clock] of a message: the middleware's reception stamp, or
    now without one."""
    received = info.get("received_timestamp", 0) if info else 0
    return received * 1e-9 if received > 0 else time.time()


class FusionNode(Node):
    """``direct=True`` (composed mode): no airflow subscriptions; the composer connects
    the observers' outlets to :meth:`on_airflow` and :meth:`on_airflow_batch`."""

    def __init__(self, direct: bool = False, **kwargs):
        super().__init__("fusion", **kwargs)
        node = declare(self, FUSION_NODE)
        values = declare(self, {**RIG, **FUSION})
        names = rig_values(values)["rotor_names"]
        values.update(declare(self, fusion_parameters(
            names, [r for r in (values["rotors"] or names) if r in names])))
        self.config = pipeline_config(values)
        self.frame = values["body_frame"]
        self.core = WindPipeline(self.config)
        self.deferred = Deferred()  # the vehicle outputs of aligned rows (see above)
        warm()  # the compiled kernels loaded before the first sample, not with it
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=node["qos_depth"],
                         reliability=ReliabilityPolicy.RELIABLE)
        self.pub = self.create_publisher(WindEstimate, "wind", qos)
        self.twist = Outlet(self.create_publisher(TwistWithCovarianceStamped, "wind/twist",
                                                  qos), optional=True) \
            if node["publish_twist"] else None
        geometry = rotor_geometry(values, self.config.rotors) \
            if set(self.config.rotors) == set(names) else None
        self.vehicle = VehicleOutputs(geometry, drag_config(values),
                                      int(round(self.config.restart_jump * 1e9)))
        self.wrench_pubs = (self.create_publisher(WrenchStamped, "propulsion_wrench", qos),
                            self.create_publisher(WrenchEstimate, "propulsion_wrench/estimate",
                                                  qos)) if geometry is not None else None
        self.force_pubs = (self.create_publisher(WrenchStamped, "wind/force", qos),
                           self.create_publisher(ForceEstimate, "wind/force/estimate", qos)) \
            if self.vehicle.drag is not None else None
        self.output = OutputPeriod(round(node["output_period"] * 1e9))
        self.subs = [] if direct else [self.create_subscription(
            RotorAirflow, f"{name}/airflow",
            lambda msg, info, _n=name: self.on_airflow(_n, msg, info), qos)
            for name in self.config.rotors] + [self.create_subscription(
                RotorAirflowBatch, f"{name}/airflow/batch",
                lambda msg, info, _n=name: self.on_airflow_batch(_n, msg, info), qos)
            for name in self.config.rotors]
        self.received = {name: 0 for name in self.config.rotors}
        self.malformed = 0
        self.published = 0
        self.counts = {s: 0 for s in WindStatus}
        self._rate_window = (time.monotonic(), dict(self.received))
        self.diagnostics = DiagnosticsPublisher(self, self.get_fully_qualified_name(),
                                                self.report)
        self.get_logger().info(
            f"fusing {', '.join(fused_rotors(values))} ({values['method']}); propulsion "
            f"wrench {'on' if geometry else 'off (needs every rotor fused, position, spin)'}"
            f", wind force {'on' if self.force_pubs else 'off (no drag_areas)'}")

    def on_airflow(self, rotor: str, msg: RotorAirflow, info=None) -> None:
        """One rotor estimate in. Its arrival time (for the STALE rule) is when the
        middleware received it (``info``: rclpy's MessageInfo), not when this callback
        runs: a fusion busy with a backlog must not take a rotor whose messages wait in
        its queue for a silent one. Wired directly (composed mode): now."""
        self.deferred.run()
        self._take_held(self.core.gate.flush())  # batches held before it go first
        self._take(rotor, stamp_ns(msg.header), rotor_estimate(msg), msg.thrust,
                   msg.thrust_variance, msg.counter_torque_variance, msg.thrust_available,
                   arrival(info))

    def on_airflow_batch(self, rotor: str, msg: RotorAirflowBatch, info=None) -> None:
        """A batch of one rotor's estimates, as :meth:`on_estimates` takes them (all with
        the batch's arrival time)."""
        try:
            batch = estimate_batch(msg)
        except MalformedBatchError as exc:
            self.malformed += 1
            self.core.last_error = f"{rotor}: batch {msg.sequence} dropped: {exc}"
            self.get_logger().error(self.core.last_error, throttle_duration_sec=5.0)
            return
        self.on_estimates(rotor, batch, arrival(info))

    def on_estimates(self, rotor: str, batch: EstimateBatch, now: float | None = None
                     ) -> None:
        """A batch of one rotor's estimates as numbers (composed mode: the observer's
        payload, no message). When every fused rotor has sent a batch of the same stamps
        they are fused together as rows (:mod:`core.fusion.batch_gate`); otherwise each
        sample is paired as a RotorAirflow would be."""
        self.deferred.run()
        now = arrival(None) if now is None else now
        fused, rest = self.core.on_batch(HeldBatch(rotor, batch.stamps, batch, now))
        for aligned, wind in fused:
            self._publish_aligned(aligned, wind)
        if rest:
            self.deferred.run()  # the vehicle's numbers in the order of the samples
            self._take_held(rest)

    def _take_held(self, held: list[HeldBatch]) -> None:
        for b in held:
            available = bool(b.item.loads["thrust_available"].all())
            for ns, est, (thrust, thrust_variance, torque_variance) in batch_rows(b.item):
                self._take(b.rotor, ns, est, thrust, thrust_variance, torque_variance,
                           available, b.now)

    def _publish_aligned(self, aligned: Aligned, wind: dict) -> None:
        """Every rotor's batch at the same stamps, fused as rows: the due stamps out."""
        stamps = aligned.stamps
        due = [(k, ns) for k, ns in enumerate(stamps.tolist()) if self.output.due(ns)]
        samples = [sample_at(wind, k) for k, _ in due]
        for sample, (_, ns) in zip(samples, due, strict=True):  # the wind first
            self._publish_wind(sample, ns)
        for b in aligned.batches:
            self.received[b.rotor] += len(stamps)
        for status, n in zip(*np.unique(wind["status"], return_counts=True), strict=True):
            self.counts[WindStatus(int(status))] += int(n)
        self.deferred.later(lambda: self._vehicle_aligned(aligned, samples, due))

    def _vehicle_aligned(self, aligned: Aligned, samples: list, due: list) -> None:
        """The wrench, force and twist of the published stamps of aligned rows."""
        wrench = [None] * len(due)
        if self.wrench_pubs is not None:
            wrench = self.vehicle.wrench_aligned(aligned.stamps, {
                b.rotor: {**b.item.estimates, **b.item.loads} for b in aligned.batches},
                [k for k, _ in due])
        for sample, (_, ns), w in zip(samples, due, wrench, strict=True):
            self._publish_vehicle(sample, ns, w)

    def _take(self, rotor: str, ns: int, est, thrust: float, thrust_variance: float,
              counter_torque_variance: float, thrust_available: bool, now: float) -> None:
        self.received[rotor] += 1
        restarts = self.core.restarts
        if self.wrench_pubs is not None:
            self.vehicle.add(rotor, ns, est.status, thrust, thrust_variance,
                             est.counter_torque, counter_torque_variance, thrust_available)
        for stamp, sample in self.core.on_estimate(rotor, ns, est, now):
            self.publish(sample, stamp)
        if self.core.restarts != restarts:
            self.get_logger().warning("stamps jumped back: the fusion restarted")

    def publish(self, sample, ns: int) -> None:
        """One fused sample at ``ns``: counted, and published if due (output_period)."""
        self.counts[WindStatus(sample.status)] += 1
        if not self.output.due(ns):
            return
        self._publish_wind(sample, ns)
        wrench = None
        if self.wrench_pubs is not None:
            wrench = self.vehicle.wrench_at(ns, sample.status == WindStatus.STALE)
        self._publish_vehicle(sample, ns, wrench)

    def _publish_wind(self, sample, ns: int) -> None:
        """The wind of one published stamp (first: a controller waits for it)."""
        self.pub.publish(wind_msg(sample, ns, self.frame))
        self.published += 1

    def _publish_vehicle(self, sample, ns: int, wrench) -> None:
        """The wrench (given: (status, wrench, covariance)), force and twist of one
        published stamp."""
        if wrench is not None:
            for pub, msg in zip(self.wrench_pubs, wrench_msgs(*wrench, ns, self.frame),
                                strict=True):
                pub.publish(msg)
        if self.force_pubs is not None:
            force = self.vehicle.force_of(sample.velocity, sample.velocity_covariance,
                                          sample.status)
            for pub, msg in zip(self.force_pubs, force_msgs(*force, ns, self.frame),
                                strict=True):
                pub.publish(msg)
        if self.twist is not None and self.twist.has_subscribers():
            self.twist.emit(twist_msg(sample, ns, self.frame))

    def destroy_node(self):
        self.deferred.run()
        pairer = self.core.pairer
        self.get_logger().info(
            f"received {self.received}, paired {pairer.paired}, unpaired "
            f"{pairer.unpaired}, late {pairer.late}, batches fused as rows "
            f"{self.core.gate.aligned}, paired per sample {self.core.gate.flushed}, "
            f"published {self.published} "
            f"({', '.join(f'{s.name} {n}' for s, n in self.counts.items() if n)})")
        return super().destroy_node()

    def report(self):
        now = time.monotonic()
        pairer = self.core.pairer
        then, before = self._rate_window
        rates = {r: (self.received[r] - before[r]) / max(now - then, 1e-9)
                 for r in self.received}
        self._rate_window = (now, dict(self.received))
        last = WindStatus(self.core.last.status) if self.published else None
        stale = pairer.stale_rotors(arrival(None)) if self.published else ()
        values = {f"input rate {r} [Hz]": f"{rates[r]:.1f}" for r in rates}
        values.update({f"received {r}": str(n) for r, n in self.received.items()})
        values["published"] = str(self.published)
        values["malformed batches"] = str(self.malformed)
        values["batches fused as rows"] = str(self.core.gate.aligned)
        values["batches paired per sample"] = str(self.core.gate.flushed)
        values["paired"] = str(pairer.paired)
        values.update({f"unpaired {r}": str(n) for r, n in pairer.unpaired.items()})
        values.update({f"late {r}": str(n) for r, n in pairer.late.items()})
        values.update({f"estimates {s.name}": str(n) for s, n in self.counts.items()})
        values["last error"] = self.core.last_error
        values["restarts"] = str(self.core.restarts)
        values[MATCHED] = str(self.pub.get_subscription_count())
        if last is None:
            return 1, "waiting for rotor estimates", values
        if all(rate == 0.0 for rate in rates.values()):
            return 2, f"no input for {now - then:.1f} s (last estimate {last.name})", values
        level = {WindStatus.OK: 0, WindStatus.NO_AIRFLOW: 0, WindStatus.DEGRADED: 1,
                 WindStatus.PARTIAL: 1, WindStatus.STALE: 2, WindStatus.INVALID: 2}[last]
        message = last.name if not stale else f"{last.name}: missing {', '.join(stale)}"
        return level, message, values


def main(argv: list[str] | None = None) -> int:
    return run(FusionNode, argv)


if __name__ == "__main__":
    sys.exit(main())
