"""Params files read as the nodes read them (rcl's rules), without ROS.

The nodes get their parameters from rcl's own YAML parser, so ``wind_stack`` and
``wind_replay`` read the same files with the same rules:

* **Typing** (rcl_yaml_param_parser): a quoted scalar, or one tagged ``!!str``, is a
  string; a plain one is a bool if it is one of ``y Y yes Yes YES true True TRUE on On
  ON`` (``n ... off`` for false), else an integer if all of it is a C integer (``12``,
  ``-3``, ``0x1F``, ``017`` octal), else a double if all of it is a C double (``6e-06``,
  ``.5``, ``5.``, ``inf``, ``nan``, ``.inf``, hex floats; out of range is a string), else
  a string. So ``inertia: 6e-06`` is a double here as for the nodes (PyYAML's YAML 1.1
  rules would make it a string), and ``1`` is an integer, not a double.
* **Blocks**: the top-level keys are node names with wildcards (``/**`` any number of
  tokens, ``*`` one); nested keys are joined with ``.``; blocks apply in order (files
  in order, blocks in file order), later values win.
* **Unknown keys** (:func:`check_keys`): a block that addresses a node of the stack may
  only hold that node's parameters; a misspelt name is refused with the closest known
  one. A block that addresses none of the stack's nodes belongs to someone else's node
  and is left alone, unless its node name is a near miss of one of ours.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from wind_vector_estimator.core.validation import ConfigError

_TRUE = frozenset(["y", "Y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"])
_FALSE = frozenset(["n", "N", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"])
_C_INT = re.compile(r"[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)")
_C_DOUBLE = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
                       r"|(?i:inf(?:inity)?|nan(?:\([0-9a-zA-Z_]*\))?))")
_C_HEX_DOUBLE = re.compile(r"[+-]?0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)"
                           r"(?:[pP][+-]?[0-9]+)?")
_YAML_SPECIAL = {f"{sign}.{word}": float(f"{sign or '+'}{word}") for sign in ("", "+", "-")
                 for word in ("inf", "Inf", "INF")}
_YAML_SPECIAL.update({f".{w}": math.nan for w in ("nan", "NaN", "NAN")})
_INT64 = (-(2 ** 63), 2 ** 63 - 1)
_PLAIN = "tag:windvec:rcl-plain"


def rcl_scalar(text: str) -> Any:
    """The value of a plain (unquoted, untagged) YAML scalar, typed as rcl types it."""
    if text == "":
        raise ConfigError("a parameter has no value (write a value, or quote '' for an "
                          "empty string)")
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if _C_INT.fullmatch(text):
        value = int(text, 0) if not re.fullmatch(r"[+-]?0[0-7]+", text) else int(text, 8)
        if _INT64[0] <= value <= _INT64[1]:
            return value
    if text in _YAML_SPECIAL:
        return _YAML_SPECIAL[text]
    if _C_HEX_DOUBLE.fullmatch(text):
        return float.fromhex(text)
    if _C_DOUBLE.fullmatch(text):
        if "nan" in text.lower():
            return math.nan
        value = float(text)
        mantissa = re.sub(r"[eE].*", "", text)
        if math.isinf(value) and "inf" not in text.lower():
            return text  # strtod overflow (ERANGE): rcl keeps the text
        if (value == 0.0 and re.search(r"[1-9]", mantissa)) or 0.0 < abs(value) < 2.2e-308:
            return text  # strtod underflow (ERANGE)
        return value
    return text


class _RclLoader(yaml.SafeLoader):
    """PyYAML with rcl's scalar typing (see the module docstring)."""

    def resolve(self, kind, value, implicit):
        if kind is yaml.ScalarNode and implicit[0]:
            return _PLAIN
        return super().resolve(kind, value, implicit)

    def construct_mapping(self, node, deep=False):
        """Keys are names as written (``y:`` is the key "y", not True)."""
        if not isinstance(node, yaml.MappingNode):
            return super().construct_mapping(node, deep)
        mapping = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise ConfigError(f"line {key_node.start_mark.line + 1}: a key must be a name")
            mapping[key_node.value] = self.construct_object(value_node, deep=deep)
        return mapping


def _construct_plain(loader, node):
    return rcl_scalar(node.value)


def _construct_sequence(loader, node):
    items = loader.construct_sequence(node, deep=True)
    if any(isinstance(x, (list, dict)) for x in items):
        raise ConfigError(f"line {node.start_mark.line + 1}: a parameter array must hold "
                          "scalars, not lists or mappings")
    kinds = {type(x) for x in items}
    if len(kinds) > 1:
        names = {bool: "bool", int: "integer", float: "double", str: "string"}
        raise ConfigError(
            f"line {node.start_mark.line + 1}: the array {items} mixes "
            f"{' and '.join(sorted(names[k] for k in kinds))} values, which rcl refuses "
            "(write 2.0, not 2, in an array of doubles)")
    return items


_RclLoader.add_constructor(_PLAIN, _construct_plain)
for _tag in ("int", "float", "bool", "null", "timestamp"):  # rcl types by value, not tag
    _RclLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", _construct_plain)
_RclLoader.add_constructor("tag:yaml.org,2002:seq", _construct_sequence)


def parse_yaml(text: str) -> Any:
    """YAML text with rcl's typing (strings, bools, ints, doubles, arrays, mappings)."""
    return yaml.load(text, Loader=_RclLoader)  # noqa: S506 - a SafeLoader subclass


# ----------------------------------------------------------------------- blocks
def _key_regex(key: str) -> re.Pattern:
    key = key if key.startswith("/") else "/" + key
    parts = []
    for token in key.strip("/").split("/"):
        if token == "**":
            parts.append(r"(?:/[^/]+)*")
        else:
            parts.append("/" + re.escape(token).replace(r"\*", "[^/]*"))
    return re.compile("^" + "".join(parts) + "$")


def _flatten(tree: Mapping, prefix: str = "") -> dict[str, Any]:
    flat = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


@dataclass(frozen=True)
class Block:
    """One node block of a params file: its key, its flattened values, where it is."""

    key: str
    values: dict[str, Any]
    source: str

    def matches(self, node: str) -> bool:
        """Does this block apply to the node with fully qualified name ``node``?"""
        return bool(_key_regex(self.key).match(node))


def read_params_files(paths: str | Path | Iterable[str | Path]) -> list[Block]:
    """Every block of the files, in order (ConfigError for a missing or malformed file)."""
    if isinstance(paths, (str, Path)):
        paths = [paths]
    blocks = []
    for path in paths:
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"params file not found: {path}")
        try:
            doc = parse_yaml(path.read_text()) or {}
        except yaml.YAMLError as exc:
            raise ConfigError(f"{path}: not valid YAML: {exc}") from None
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None
        if not isinstance(doc, Mapping):
            raise ConfigError(f"{path}: the top level must map node names to ros__parameters")
        for key, block in doc.items():
            if not isinstance(block, Mapping) or "ros__parameters" not in block:
                raise ConfigError(f"{path}: '{key}' has no ros__parameters")
            params = block["ros__parameters"] or {}
            if not isinstance(params, Mapping):
                raise ConfigError(f"{path}: '{key}': ros__parameters must be a mapping")
            blocks.append(Block(str(key), _flatten(params), str(path)))
    return blocks


def merged(blocks: Iterable[Block], node: str) -> dict[str, Any]:
    """The parameter values the node ``node`` (e.g. "/rotor1/observer") gets, as rcl
    resolves them: rcl keeps one entry per node-name key, in the order the keys first
    appear (over all files), a later block of the same key updating that entry; a node
    gets the matching entries applied in that order. So a later file's ``/**`` does not
    override an earlier ``/**/propeller_sim`` (measured with rclpy 7.1: the first key
    seen is applied first)."""
    entries: dict[str, dict[str, Any]] = {}  # insertion order: the keys' first appearance
    matching: dict[str, bool] = {}
    for block in blocks:
        entries.setdefault(block.key, {}).update(block.values)
        matching.setdefault(block.key, block.matches(node))
    values: dict[str, Any] = {}
    for key, entry in entries.items():
        if matching[key]:
            values.update(entry)
    return values


def load_params_file(paths: str | Path | Iterable[str | Path], node: str) -> dict[str, Any]:
    """Parameter values for the node ``node`` from params files, as rcl resolves them."""
    return merged(read_params_files(paths), node)


def closest(name: str, known: Collection[str]) -> str:
    """' (did you mean 'x'?)' for the closest known name, or ''."""
    match = difflib.get_close_matches(name, sorted(known), n=1, cutoff=0.6)
    return f" (did you mean '{match[0]}'?)" if match else ""


def check_keys(blocks: Iterable[Block], nodes: Mapping[str, Collection[str]]) -> None:
    """Refuse parameters no addressed node declares (see the module docstring).

    ``nodes`` maps each node of the stack (fully qualified name) to the names of the
    parameters it declares.
    """
    node_names = {fqn.rsplit("/", 1)[-1] for fqn in nodes}
    for block in blocks:
        addressed = [fqn for fqn in nodes if block.matches(fqn)]
        if not addressed:
            last = block.key.rstrip("/").rsplit("/", 1)[-1]
            near = difflib.get_close_matches(last, sorted(node_names), n=1, cutoff=0.75)
            if near and last not in node_names and "*" not in last:
                raise ConfigError(f"{block.source}: block '{block.key}' addresses no node of "
                                  f"the stack ({', '.join(sorted(node_names))}); did you mean "
                                  f"'{block.key[: len(block.key) - len(last)]}{near[0]}'?")
            continue
        known = set().union(*(nodes[fqn] for fqn in addressed))
        for name in block.values:
            if name not in known:
                where = ", ".join(sorted({fqn.rsplit("/", 1)[-1] for fqn in addressed}))
                raise ConfigError(f"{block.source}: unknown parameter '{name}' in block "
                                  f"'{block.key}' (node {where}){closest(name, known)}")


# ------------------------------------------------------------------------ paths
def resolve_path(value: str, parameter: str) -> Path:
    """A path parameter: absolute, relative to the working directory, or package://."""
    if value.startswith("package://"):
        package, _, rel = value[len("package://"):].partition("/")
        try:
            from ament_index_python.packages import (
                PackageNotFoundError,
                get_package_share_directory,
            )
            share = Path(get_package_share_directory(package))
        except (ImportError, LookupError, PackageNotFoundError):
            raise ConfigError(f"parameter '{parameter}' = {value!r}: package '{package}' not "
                              "found (is the workspace sourced?)") from None
        path = share / rel
    else:
        path = Path(value).expanduser()
    if not path.is_file():
        raise ConfigError(f"parameter '{parameter}' = {value!r}: file not found ({path})")
    return path
