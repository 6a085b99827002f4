"""Nodes by name: the stack's component registry (Python entry points).

Each package registers its nodes under the entry-point group ``windvec.components``
(in its setup.py), as ROS 2 components are registered by name. A :class:`Component`
names the node class and the function that lists the node's parameters, both as
``module:attribute`` strings that are imported only when needed. ``wind_stack``
composes the graph from these names, so the estimator package never imports the
simulator (which depends on it): there is no package cycle, and a vehicle package of
a user can add its own nodes to the graph the same way.

``python -m wind_vector_estimator.ros.runtime.components NAME --ros-args ...`` runs the
component NAME as a process (wind_stack's multi-process mode does this);
``... NAME --rotors r1,r2,... [--namespace NS] --ros-args ...`` runs one node of a
per-rotor component for each rotor (in ``NS/<rotor>``) in one process, on one executor
(wind_stack's grouped mode: one DDS participant for all the observers of a vehicle,
still one node per rotor).
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from wind_vector_estimator.core.validation import ConfigError

GROUP = "windvec.components"


def _load(target: str) -> Any:
    module, _, attribute = target.partition(":")
    obj = importlib.import_module(module)
    for part in attribute.split("."):
        obj = getattr(obj, part)
    return obj


@dataclass(frozen=True)
class Component:
    """A node the stack can start by name.

    Attributes
    ----------
    name : str
        The node's name (its params-file key is ``/**/<name>``).
    node : str
        ``module:Class`` of the rclpy node.
    parameters : str
        ``module:function``, ``f(rotor_names, rotor) -> {name: ParamSpec}``: what the
        node declares.
    per_rotor : bool
        One node per rotor, in the namespace ``<rotor>`` (the observers).
    check : str or None
        ``module:function``, ``f(values) -> dict``: validates the node's parameter values
        without ROS and returns facts the composer needs (the simulator: ``samples`` and
        ``period``).
    """

    name: str
    node: str
    parameters: str
    per_rotor: bool = False
    check: str | None = None

    def node_class(self):
        return _load(self.node)

    def parameter_specs(self, rotor_names, rotor: str | None = None) -> dict:
        return _load(self.parameters)(rotor_names, rotor)

    def check_parameters(self, values) -> dict:
        return _load(self.check)(values) if self.check else {}


OBSERVER = Component("observer", "wind_vector_estimator.ros.nodes.observer:ObserverNode",
                     "wind_vector_estimator.config.schema:observer_parameters", per_rotor=True)
FUSION = Component("fusion", "wind_vector_estimator.ros.nodes.fusion:FusionNode",
                   "wind_vector_estimator.config.schema:fusion_parameters")
WIND_WORLD = Component("wind_world", "wind_vector_estimator.ros.nodes.wind_world:WindWorldNode",
                       "wind_vector_estimator.config.schema:wind_world_parameters")
PLAYER = Component("wind_player", "wind_vector_estimator.ros.nodes.player:PlayerNode",
                   "wind_vector_estimator.config.schema:player_parameters")


def registry() -> dict[str, Component]:
    """Every registered component by name (installed packages' entry points)."""
    found = {}
    for ep in entry_points(group=GROUP):
        component = ep.load()
        found[component.name] = component
    return found


def component(name: str) -> Component:
    """The registered component ``name``; ConfigError listing what is there if none."""
    found = registry()
    if name not in found:
        raise ConfigError(f"no node component '{name}' is installed (entry-point group "
                          f"{GROUP}: {', '.join(sorted(found)) or 'none'}); is the workspace "
                          "built and sourced?")
    return found[name]


def stack_nodes(namespace: str, rotor_names) -> dict[str, set[str]]:
    """Every node of the stack (fully qualified name) with the parameters it declares."""
    nodes = {}
    for comp in registry().values():
        if comp.per_rotor:
            for rotor in rotor_names:
                nodes[f"{namespace}/{rotor}/{comp.name}"] = set(
                    comp.parameter_specs(rotor_names, rotor))
        else:
            nodes[f"{namespace}/{comp.name}"] = set(comp.parameter_specs(rotor_names))
    return nodes


def vocabulary(rotor_names) -> set[str]:
    """Every parameter name some node of the stack declares."""
    return set().union(*stack_nodes("", rotor_names).values())


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    if len(argv) < 2 or argv[1].startswith("-"):
        print(f"usage: python -m {__spec__.name if __spec__ else __name__} NAME "
              f"[--ros-args ...]; installed: {', '.join(sorted(registry()))}", file=sys.stderr)
        return 2
    from wind_vector_estimator.ros.runtime.runner import run

    name, rest = argv[1], argv[2:]
    options = {}
    while len(rest) >= 2 and rest[0] in ("--rotors", "--namespace"):
        options[rest[0]] = rest[1]
        rest = rest[2:]
    try:
        comp = component(name)
        node_class = comp.node_class()
    except ConfigError as exc:
        print(f"[ERROR] {exc}", file=sys.stderr)
        return 2
    if "--rotors" not in options:
        return run(node_class, [argv[0], *rest])
    if not comp.per_rotor:
        print(f"[ERROR] --rotors: {name} is not a per-rotor component", file=sys.stderr)
        return 2
    ns = options.get("--namespace", "").rstrip("/")
    rotors = [r for r in options["--rotors"].split(",") if r]
    return run(lambda: [node_class(namespace=f"{ns}/{r}") for r in rotors], [argv[0], *rest])


if __name__ == "__main__":
    sys.exit(main())
