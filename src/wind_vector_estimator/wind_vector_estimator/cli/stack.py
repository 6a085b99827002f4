"""wind_stack: compose simulator + observers + fusion from one params YAML and run it.

    wind_stack --params-file config/paper.yaml [--params-file MORE.yaml]
               [--mode single|grouped|multi] [--namespace NS] [--output DIR]
               [--rate-factor X]
               [--no-sim | --sim-process] [--timeout S] [--world-wind] [--bag RUN.mcap]
               [--record-airflow] [--record-wrench]

``--mode single`` (default) composes every node in this process on one single-threaded
executor (:class:`BatchExecutor`), wired directly (simulator -> observers -> fusion by
function call; rclpy has no intra-process transport), still publishing every topic that
has subscribers: the least CPU and latency in every measurement (docs/benchmarks.md).
``--mode grouped`` runs the observers of the vehicle as one process (one node per rotor,
one executor, one DDS participant) and the fusion (and wind_world) each as another;
``multi`` runs one process per node. ``--namespace``
puts the whole graph under a namespace so several vehicles can run side by side.
``--sim-process`` (single mode) runs the simulator in its own process instead, so the
composed estimator takes the motor samples over DDS as it would from a real driver.
``--no-sim`` runs only the estimator (observers + fusion) for real motor drivers, until
Ctrl-C. ``--world-wind`` adds the ``wind_world`` node (the wind over the ground from
``wind`` and ``odom``, on ``wind/world``; the simulator publishes ``odom`` in its
vehicle motion mode) and records ``wind_world.csv``.

With the simulator, the estimator nodes start first; the simulator starts once they
(and the recorder) are connected, and the stack exits 0 when the wind estimate of
the scenario's last sample has arrived (non-zero if a node failed or samples were
lost). ``--output DIR`` writes the simulator's log ``motor_log.csv`` (every sample and
its truth; wind_replay's input format), the recorded estimates ``airflow.csv`` and
``wind.csv``, ``fig7.png``, ``results.md`` and the nodes' logs. ``--record-wrench`` also
records the fusion's ``propulsion_wrench/estimate`` and ``wind/force/estimate`` (``wrench.csv``,
``wind_force.csv``) and the simulator's truth of them (``truth.csv``: each rotor's thrust,
the propulsion wrench, the wind force, the contact force in the wall mode, the wind over
the ground; :mod:`propeller_sim.truth_topics`); the run then also waits for the last
sample's wrench and force and the last truth stamp. ``--bag RUN.mcap`` (or
``.db3``) writes a ROS 2 bag of what the recorder receives: every ``<rotor>/motor_state``
sample (the recorder subscribes them for this), ``wind`` and, with
``--record-airflow``, ``<rotor>/airflow``, with ``--record-wrench`` its topics
(``wind_replay --input RUN.mcap`` replays it).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from wind_vector_estimator.config.build import (
    drag_config,
    pipeline_config,
    rig_values,
    rotor_geometry,
    rotor_setup,
    world_wind_config,
)
from wind_vector_estimator.config.loading import check_keys, merged, read_params_files
from wind_vector_estimator.config.schema import FUSION_NODE
from wind_vector_estimator.core.fusion.output_period import published
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.ros.runtime.components import component, stack_nodes
from wind_vector_estimator.ros.runtime.gc_tuning import enter_steady_state
from wind_vector_estimator.ros.runtime.processes import NodeProcess

EXIT_INCOMPLETE = 3
#: The simulator's component name (registered by the propeller_sim package).
SIMULATOR = "propeller_sim"
COMPONENTS_MODULE = "wind_vector_estimator.ros.runtime.components"


def namespaced(ns: str, name: str) -> str:
    return f"{ns}/{name}" if ns else f"/{name}"


def component_command(files: list[str], component_name: str, remap_ns: str | None,
                      options=(), extra=()) -> list[str]:
    """The command that runs a registered component as a process: in ``remap_ns``
    (``__ns`` remap; None: the nodes name their own namespaces), with the component
    runner's ``options`` (e.g. --rotors) and ``extra`` ROS arguments."""
    remap = ["-r", f"__ns:={remap_ns}"] if remap_ns is not None else []
    return [sys.executable, "-m", COMPONENTS_MODULE, component_name, *options, "--ros-args",
            *remap, *ros_args(files)[1:], *extra]


class Configuration:
    """The validated configuration of a run (everything checked before a node starts)."""

    def __init__(self, files: list[str], ns: str, with_sim: bool, world: bool = False):
        blocks = read_params_files(files)
        if world:
            world_wind_config(merged(blocks, namespaced(ns, "wind_world")))
        fusion_values = merged(blocks, namespaced(ns, "fusion"))
        self.rotors = rig_values(fusion_values)["rotor_names"]
        check_keys(blocks, stack_nodes(ns, self.rotors))
        for r in self.rotors:
            rotor_setup(merged(blocks, namespaced(ns, f"{r}/observer")), r)
        self.fused = pipeline_config(fusion_values).rotors
        self.output_period = float(fusion_values.get(
            "output_period", FUSION_NODE["output_period"].default))
        # what the fusion publishes besides the wind (as fusion.py decides it)
        self.wrench = set(self.fused) == set(self.rotors) and \
            rotor_geometry(fusion_values, self.fused) is not None
        self.force = drag_config(fusion_values) is not None
        self.samples = self.period = self.rate_factor = None
        self.truth_every = 0
        if with_sim:
            facts = component(SIMULATOR).check_parameters(
                merged(blocks, namespaced(ns, SIMULATOR)))
            self.samples, self.period = facts["samples"], facts["period"]
            self.rate_factor = facts["rate_factor"]
            self.truth_every = facts["truth_every"]


def check_configuration(files: list[str], ns: str, with_sim: bool):
    """Validate everything before any node starts; (rotors, fused rotors, samples, period)."""
    c = Configuration(files, ns, with_sim)
    return c.rotors, c.fused, c.samples, c.period


class Run:
    """State shared by both modes: what to wait for and what was seen."""

    def __init__(self, rotors, samples, period, timeout, fused, record_airflow, world=False,
                 bag=False, output_period: float = 0.0, vehicle=None):
        self.rotors = rotors
        self.world = world
        self.fused = fused
        # airflow readers per rotor: the fusion (its two rotors) and the recorder (all)
        self.airflow_readers = {r: (r in fused) + bool(record_airflow) for r in rotors}
        # motor_state readers per rotor: the observer, and the recorder for a bag
        self.bag = bag
        self.motor_readers = 1 + bool(bag)
        self.samples = samples
        self.last_ns = None if samples is None else (samples - 1) * int(round(period * 1e9))
        # with the fusion's output_period, the estimates it publishes: the first stamp at
        # or after each multiple of the period (the last one at or after the last multiple)
        self.expected = samples
        if samples is not None and output_period > 0:
            stamps = np.arange(samples, dtype=np.int64) * int(round(period * 1e9))
            out = stamps[published(stamps, round(output_period * 1e9))]
            self.expected, self.last_ns = len(out), int(out[-1])
        self.deadline = time.monotonic() + timeout
        # --record-wrench: (fusion publishes the wrench, the force, truth every n samples)
        self.vehicle = vehicle
        self.recorder_options = {"vehicle": vehicle is not None,
                                 "truth": vehicle is not None and samples is not None}
        self.last_truth_ns = None
        if vehicle is not None and vehicle[2] and samples:
            every = vehicle[2]
            self.last_truth_ns = (samples - 1) // every * every * int(round(period * 1e9))

    def complete(self, recorder) -> bool:
        """The last sample's wind estimate arrived (and, for a bag, every sample)."""
        return self.last_ns is not None and recorder.last_wind_stamp is not None and \
            recorder.last_wind_stamp >= self.last_ns and (
                not self.bag or all(recorder.motor_samples[r] >= self.samples
                                    for r in self.rotors)) and self.vehicle_complete(recorder)

    def vehicle_complete(self, recorder) -> bool:
        """--record-wrench: the last sample's wrench and force, and the last truth, came."""
        if self.vehicle is None:
            return True
        wrench, force, _ = self.vehicle

        def reached(stamp, last):
            return stamp is not None and stamp >= last

        return (not wrench or reached(recorder.last_stamp(recorder.wrench), self.last_ns)) \
            and (not force or reached(recorder.last_stamp(recorder.force), self.last_ns)) \
            and (self.last_truth_ns is None
                 or reached(recorder.last_truth_stamp, self.last_truth_ns))

    def estimator_ready(self, recorder, ns: str) -> bool:
        """The estimator nodes subscribe to the simulator's topics, and every node process
        reports (on /diagnostics) that its output's writer has matched all its readers
        here: seeing both ends of a topic in the graph does not mean the two processes
        have matched (with many participants, or a loaded machine, that takes seconds),
        and a sample published earlier would be lost."""
        subscribed = all(recorder.count_subscribers(f"{r}/motor_state") >= self.motor_readers
                         for r in self.rotors) and \
            (not self.world or recorder.count_subscribers("odom") > 0)
        need = {f"{namespaced(ns, r)}/observer": self.airflow_readers[r] for r in self.rotors}
        need[namespaced(ns, "fusion")] = 2 if self.world else 1  # the recorder, wind_world
        if self.world:
            need[namespaced(ns, "wind_world")] = 1
        return subscribed and all(recorder.matched.get(node, -1) >= n
                                  for node, n in need.items())


def ros_args(files: list[str]) -> list[str]:
    args = ["--ros-args"]
    for f in files:
        args += ["--params-file", str(Path(f).resolve())]
    return args


def spin_until(executor, condition, deadline: float, poll=None) -> bool:
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if condition():
            return True
        if poll is not None and poll():
            return False
    return False


def simulator_process(files, ns, run: Run, rate_factor, record: Path | None, log_dir: Path,
                      env: dict[str, str]) -> NodeProcess:
    """Start the simulator as its own process, waiting for the estimator's subscribers."""
    extra = ["-p", f"wait_for_subscribers:={run.motor_readers}",
             "-p", f"truth_angle_rotors:=[{','.join(run.fused)}]"]
    if run.world:
        extra += ["-p", "odometry.wait_for_subscribers:=1"]
    if rate_factor is not None:
        extra += ["-p", f"rate_factor:={float(rate_factor)}"]
    if record is not None:
        extra += ["-p", f"log_file:={(record / 'motor_log.csv').resolve()}"]
    return NodeProcess(SIMULATOR, component_command(files, SIMULATOR, ns or "/", extra=extra),
                       env, log_dir).start()


def node_env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def run_single(files, ns, run: Run, with_sim: bool, rate_factor, record: Path | None,
               airflow: bool, sim_process: bool = False, log_dir: Path | None = None):
    """Every node in this process, wired directly (simulator -> observers -> fusion by
    function call, see :mod:`wiring`); topics are still published while subscribed.
    ``sim_process``: the estimator's nodes here, the simulator in its own process
    (the motor samples come over DDS, as from a real driver)."""
    import rclpy
    from rclpy.parameter import Parameter

    from wind_vector_estimator.ros.nodes.fusion import FusionNode
    from wind_vector_estimator.ros.nodes.observer import ObserverNode
    from wind_vector_estimator.ros.nodes.recorder import Recorder
    from wind_vector_estimator.ros.runtime.executor import make_executor

    rclpy.init(args=ros_args(files))
    direct = with_sim and not sim_process  # simulator -> observers by function call
    observers = {r: ObserverNode(direct=direct, namespace=namespaced(ns, r))
                 for r in run.rotors}
    # observers -> fusion by function call, also for real drivers (--no-sim)
    fusion = FusionNode(direct=True, namespace=ns or "/")
    executor = make_executor(fusion.get_logger())
    for r in fusion.config.rotors:
        observers[r].outlet.connect(lambda msg, _r=r: fusion.on_airflow(_r, msg))
        observers[r].batch_outlet.connect(
            lambda numbers, _r=r: fusion.on_estimates(_r, numbers), payload=True)
    nodes = [*observers.values(), fusion]
    world = component("wind_world").node_class()(direct_odometry=direct, namespace=ns or "/") \
        if run.world else None
    if world is not None:
        nodes.append(world)
    # estimator only (real drivers) with nothing to record: no recorder, whose wind
    # subscription would make the fusion publish to it at the sample rate
    recorder = Recorder(run.rotors, airflow=airflow, world=run.world, bag=run.bag,
                        namespace=ns or "/", **run.recorder_options) \
        if with_sim or record is not None or run.bag else None
    recorded = [recorder] if recorder is not None else []
    for n in nodes + recorded:
        executor.add_node(n)

    def recorder_connected() -> bool:
        if world is not None and not (fusion.pub.get_subscription_count() > 1
                                      and world.pub.get_subscription_count() > 0):
            return False
        vehicle = [p[1] for p in (fusion.wrench_pubs, fusion.force_pubs) if p is not None] \
            if run.vehicle is not None else []
        return fusion.pub.get_subscription_count() > 0 and all(
            not airflow or o.pub.get_subscription_count() > 0 for o in observers.values()) \
            and all(p.get_subscription_count() > 0 for p in vehicle)

    ok = True
    try:
        if not with_sim:
            executor.spin()
            return recorder, {}, True
        if not spin_until(executor, recorder_connected, run.deadline):
            print("wind_stack: the recorder did not connect", file=sys.stderr)
            return recorder, {}, False
        if sim_process:
            enter_steady_state()
            proc = simulator_process(files, ns, run, rate_factor, record, log_dir, node_env())
            try:
                ok = spin_until(executor, lambda: run.complete(recorder), run.deadline,
                                lambda: proc.returncode not in (None, 0))
                spin_until(executor, lambda: not proc.is_running(), time.monotonic() + 30.0)
            finally:
                proc.stop()
            return recorder, {"single process": 0, SIMULATOR: proc.returncode}, ok
        # the observers are wired directly; a bag's recorder subscribes motor_state
        overrides = [Parameter("wait_for_subscribers", value=int(run.bag)),
                     Parameter("truth_angle_rotors", value=list(fusion.config.rotors))]
        if rate_factor is not None:
            overrides.append(Parameter("rate_factor", value=float(rate_factor)))
        if record is not None:
            overrides.append(Parameter("log_file", value=str(record / "motor_log.csv")))
        sim = component(SIMULATOR).node_class()(namespace=ns or "/",
                                                parameter_overrides=overrides)
        for name, outlet in sim.motor_outlets.items():
            outlet.connect(observers[name].on_batch if sim.batcher is not None
                           else observers[name].on_sample)
        if world is not None and getattr(sim, "odom_outlet", None) is not None:
            sim.odom_outlet.connect(world.on_odometry)
        executor.add_node(sim)
        nodes.append(sim)
        enter_steady_state()
        ok = spin_until(executor, lambda: run.complete(recorder), run.deadline)
        if sim.finished:  # let the last messages through, then write the log
            spin_until(executor, lambda: run.complete(recorder), time.monotonic() + 2.0)
            ok = run.complete(recorder)
            sim.on_finished()
    except KeyboardInterrupt:
        ok = False
    finally:
        for n in nodes + recorded:
            executor.remove_node(n)
            if n is not recorder:
                n.destroy_node()
    return recorder, {"single process": 0}, ok


def run_multi(files, ns, run: Run, with_sim: bool, rate_factor, record: Path | None,
              airflow: bool, log_dir: Path, grouped: bool = False):
    import rclpy

    from wind_vector_estimator.ros.nodes.recorder import Recorder
    from wind_vector_estimator.ros.runtime.executor import make_executor

    env = node_env()
    procs: list[NodeProcess] = []

    def start(name, component_name, remap_ns, options=()):
        cmd = component_command(files, component_name, remap_ns, options)
        proc = NodeProcess(name, cmd, env, log_dir)
        procs.append(proc.start())
        return proc

    if grouped:  # one process, one node per rotor (each names its namespace)
        start("observers", "observer", None,
              ("--rotors", ",".join(run.rotors), "--namespace", ns))
    else:
        for r in run.rotors:
            start(f"observer_{r}", "observer", namespaced(ns, r))
    start("fusion", "fusion", ns or "/")
    if run.world:
        start("wind_world", "wind_world", ns or "/")
    rclpy.init(args=ros_args(files))
    recorder = Recorder(run.rotors, airflow=airflow, world=run.world, bag=run.bag,
                        namespace=ns or "/", **run.recorder_options)
    executor = make_executor(recorder.get_logger())
    executor.add_node(recorder)

    def failed():
        return any(p.returncode not in (None, 0) for p in procs)

    ok = False
    try:
        if not with_sim:
            while not failed():
                executor.spin_once(timeout_sec=0.1)
            return recorder, _stop(procs), False
        if not spin_until(executor, lambda: run.estimator_ready(recorder, ns), run.deadline,
                          failed):
            print("wind_stack: the estimator nodes did not start or connect", file=sys.stderr)
            return recorder, _stop(procs), False
        enter_steady_state()
        sim = simulator_process(files, ns, run, rate_factor, record, log_dir, env)
        procs.append(sim)
        ok = spin_until(executor, lambda: run.complete(recorder), run.deadline, failed)
        # The simulator ends by itself after the last sample (log written, all acked).
        spin_until(executor, lambda: not sim.is_running(), time.monotonic() + 30.0)
    except KeyboardInterrupt:
        ok = False
    finally:
        codes = _stop(procs)
        executor.remove_node(recorder)
    return recorder, codes, ok


def _stop(procs: list[NodeProcess]) -> dict[str, int]:
    for p in reversed(procs):
        p.stop()
    return {p.name: p.returncode for p in procs}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="wind_stack", description=__doc__.split("\n")[0])
    parser.add_argument("--params-file", action="append", required=True,
                        help="ROS 2 params YAML (repeatable; resolved as rcl does)")
    parser.add_argument("--mode", choices=("single", "grouped", "multi"), default="single",
                        help="all nodes in this process (default), the observers in one "
                        "process and the fusion in another, or one process per node")
    parser.add_argument("--namespace", default="", help="namespace of the whole graph")
    parser.add_argument("--output", help="record the run here; write fig7.png and results.md")
    parser.add_argument("--record-airflow", action="store_true",
                        help="with --output: also record every rotor's airflow estimate "
                        "(airflow.csv, the V_p panels of fig7.png; costs CPU at 1 kHz)")
    parser.add_argument("--record-wrench", action="store_true",
                        help="with --output or --bag: also record the fusion's "
                        "propulsion_wrench/estimate and wind/force/estimate (wrench.csv, "
                        "wind_force.csv) and the simulator's truth topics (truth.csv)")
    parser.add_argument("--rate-factor", type=float, help="override the simulator's "
                        "rate_factor (simulated seconds per wall-clock second)")
    parser.add_argument("--sim-process", action="store_true",
                        help="with --mode single: run the simulator in its own process "
                        "(the composed estimator gets the motor samples over DDS, as from "
                        "a real driver)")
    parser.add_argument("--no-sim", action="store_true",
                        help="estimator only (real motor drivers), until Ctrl-C")
    parser.add_argument("--timeout", type=float, help="give up after this many seconds")
    parser.add_argument("--world-wind", action="store_true", help="add the wind_world node "
                        "(wind over the ground on wind/world, from wind and odom); with "
                        "--output, record it (wind_world.csv)")
    parser.add_argument("--bag", help="also write a ROS 2 bag (.mcap or .db3) of the motor "
                        "samples and the recorded estimates")
    args = parser.parse_args(argv)
    if args.bag and Path(args.bag).suffix not in (".mcap", ".db3"):
        parser.error(f"--bag {args.bag}: give a .mcap or .db3 file")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ns = "/" + args.namespace.strip("/") if args.namespace.strip("/") else ""
    with_sim = not args.no_sim
    try:
        config = Configuration(args.params_file, ns, with_sim, args.world_wind)
    except ConfigError as exc:
        print(f"wind_stack: invalid configuration: {exc}", file=sys.stderr)
        return 2
    rotors, fused, samples, period = config.rotors, config.fused, config.samples, config.period
    timeout = args.timeout or (1e9 if not with_sim else
                               samples * period / (args.rate_factor or config.rate_factor) + 60.0)
    vehicle = (config.wrench, config.force, config.truth_every) if args.record_wrench else None
    run = Run(rotors, samples, period, timeout, fused, args.record_airflow, args.world_wind,
              bool(args.bag), config.output_period, vehicle)
    out = Path(args.output) if args.output else None
    log_dir = (out / "logs") if out else Path(tempfile.mkdtemp(prefix="wind_stack-"))
    start = time.monotonic()
    from wind_vector_estimator.ros.runtime.runner import shutdown
    try:
        if args.mode == "single":
            recorder, codes, complete = run_single(args.params_file, ns, run, with_sim,
                                                   args.rate_factor, out, args.record_airflow,
                                                   args.sim_process, log_dir)
        else:
            recorder, codes, complete = run_multi(args.params_file, ns, run, with_sim,
                                                  args.rate_factor, out, args.record_airflow,
                                                  log_dir, grouped=args.mode == "grouped")
        winds = len(recorder.wind) if recorder is not None else 0
        if out is not None:
            recorder.write(out)
        if args.bag:
            messages = recorder.write_bag(Path(args.bag))
            print(f"wind_stack: {messages} messages -> {args.bag}")
        if recorder is not None:
            recorder.destroy_node()
    finally:
        shutdown()
    elapsed = time.monotonic() - start
    bad = {name: code for name, code in codes.items() if code != 0}
    print(f"wind_stack: {args.mode} mode, {elapsed:.1f} s; wind estimates {winds}"
          + (f" of {run.expected}" if samples else ""))
    for name, code in bad.items():
        proc_log = log_dir / f"{name}.stderr"
        tail = proc_log.read_text()[-2000:] if proc_log.exists() else ""
        print(f"wind_stack: {name} exited with {code}\n{tail}", file=sys.stderr)
    if out is not None and with_sim and winds:
        from wind_vector_estimator.cli.report import write_report
        fig, md, _ = write_report(out, title="windvec: " + ", ".join(args.params_file))
        print(md.read_text())
        print(f"wind_stack: results in {out.resolve()} (fig7.png, results.md, motor_log.csv, "
              f"{'airflow.csv, ' if args.record_airflow else ''}wind.csv, "
              f"{'wrench.csv, wind_force.csv, truth.csv, ' if args.record_wrench else ''}"
              "logs/)")
    if bad:
        return next(iter(bad.values())) or 1
    if with_sim and samples and winds < run.expected:
        print(f"wind_stack: {run.expected - winds} of {run.expected} wind estimates were lost "
              "(the machine did not keep up, or a node matched its readers late)",
              file=sys.stderr)
        return EXIT_INCOMPLETE
    if with_sim and not complete:
        print("wind_stack: the scenario did not complete (timeout or lost samples)",
              file=sys.stderr)
        return EXIT_INCOMPLETE
    return 0


if __name__ == "__main__":
    sys.exit(main())
