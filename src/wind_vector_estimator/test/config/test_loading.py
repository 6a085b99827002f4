import math

import pytest

from wind_vector_estimator.config.loading import (
    check_keys,
    load_params_file,
    parse_yaml,
    rcl_scalar,
    read_params_files,
)
from wind_vector_estimator.config.schema import fusion_parameters, observer_parameters
from wind_vector_estimator.core.validation import ConfigError

SCALARS = """\
/**:
  ros__parameters:
    a: 6e-06
    b: 1e3
    c: .5
    d: 5.
    e: +1
    f: 0x10
    g: 010
    h: 1_000
    i: inf
    j: .inf
    k: -.Inf
    l: yes
    m: "1.0"
    n: 'true'
    o: null
    p: ~
    q: [1, 2]
    r: [1.0, 2.5]
    s: -0
    t: 1:20
    u: Infinity
    v: 0x1p3
    w: [a, "b"]
    x: !!str 12
    y: 12abc
    z: 08
    aa: 1e999
    ab: 99999999999999999999
    ac: OFF
    ad: 2001-12-14
    ae: !!float 1
    af: {nested: {deeper: 3}}
"""


def rcl_values(path) -> dict:
    """The values rcl's own parser gives a node for this params file (the reference)."""
    import rclpy
    from rclpy.node import Node

    context = rclpy.Context()
    rclpy.init(args=["--ros-args", "--params-file", str(path)], context=context)
    try:
        node = Node("probe", context=context, start_parameter_services=False,
                    enable_rosout=False, automatically_declare_parameters_from_overrides=True)
        values = {name: node.get_parameter(name).value for name in node._parameters
                  if name not in ("use_sim_time", "start_type_description_service")}
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return values


def same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def test_values_are_typed_as_rcl_types_them(tmp_path, ros_domain_id):
    """Defect: params files were typed by PyYAML's YAML 1.1 rules (``6e-06`` a string), the
    nodes by rcl's; the same text must give the same values both ways."""
    path = tmp_path / "scalars.yaml"
    path.write_text(SCALARS)
    ours = load_params_file(path, "/probe")
    theirs = {k: list(v) if isinstance(v, (list, tuple)) or hasattr(v, "tolist") else v
              for k, v in rcl_values(path).items()}
    assert set(ours) == set(theirs)
    for name in sorted(ours):
        assert same(ours[name], theirs[name]), (name, ours[name], theirs[name])
    assert ours["a"] == 6e-06 and ours["g"] == 8 and ours["h"] == "1_000" and ours["z"] == 8.0


@pytest.mark.parametrize("text,value", [("1", 1), ("1.0", 1.0), ("-0x1F", -31), ("017", 15),
                                        ("Yes", True), ("n", False), (".NaN", math.nan),
                                        ("1e-400", "1e-400"), ("0x", "0x"), ("abc", "abc")])
def test_plain_scalars(text, value):
    assert same(rcl_scalar(text), value)


@pytest.mark.parametrize("text,match", [
    ("a: [1, 2.0]", r"mixes double and integer values"),
    ("a: [[1], [2]]", r"must hold scalars"),
])
def test_arrays_rcl_refuses_are_refused_with_how_to_fix(text, match):
    with pytest.raises(ConfigError, match=match):
        parse_yaml(text)


NODES = {"/rotor1/observer": set(observer_parameters(["rotor1"], "rotor1")),
         "/fusion": set(fusion_parameters(["rotor1"]))}


def blocks(tmp_path, text):
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return read_params_files(path)


def test_an_unknown_key_is_refused_with_its_block_and_the_closest_name(tmp_path):
    """Defect: ``forgeting_factor: 0.99`` under /**/fusion ran with the default."""
    with pytest.raises(ConfigError, match=r"p.yaml: unknown parameter 'forgeting_factor' in "
                                          r"block '/\*\*/fusion' \(node fusion\) \(did you "
                                          r"mean 'forgetting_factor'\?\)"):
        check_keys(blocks(tmp_path, "/**/fusion:\n  ros__parameters: {forgeting_factor: 0.99}\n"),
                   NODES)
    with pytest.raises(ConfigError, match=r"unknown parameter 'rotor1.inerta' .*'rotor1.inertia'"):
        check_keys(blocks(tmp_path, "/**:\n  ros__parameters: {rotor1: {inerta: 1.0e-4}}\n"),
                   NODES)
    # a key valid for another node the block also addresses is fine
    check_keys(blocks(tmp_path, "/**:\n  ros__parameters: {forgetting_factor: 0.99, "
                                "poles: [1.0, 2.0]}\n"), NODES)
    # but not in a block that addresses only the observers
    with pytest.raises(ConfigError, match=r"unknown parameter 'dead_zone' in block "
                                          r"'/\*\*/observer'"):
        check_keys(blocks(tmp_path, "/**/observer:\n  ros__parameters: "
                                    "{dead_zone: 0.7}\n"), NODES)


def test_blocks_of_other_nodes_are_left_alone_but_near_misses_are_refused(tmp_path):
    check_keys(blocks(tmp_path, "/my_controller:\n  ros__parameters: {gain: 2.0}\n"), NODES)
    with pytest.raises(ConfigError, match=r"block '/\*\*/fusoin' addresses no node of the "
                                          r"stack .*did you mean '/\*\*/fusion'\?"):
        check_keys(blocks(tmp_path, "/**/fusoin:\n  ros__parameters: {dead_zone: 0.2}\n"), NODES)


def test_params_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="params file not found"):
        load_params_file(tmp_path / "none.yaml", "/fusion")
    bad = tmp_path / "bad.yaml"
    bad.write_text("fusion: {forgetting_factor: 0.9}\n")
    with pytest.raises(ConfigError, match="'fusion' has no ros__parameters"):
        load_params_file(bad, "/fusion")
    bad.write_text("fusion: [\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_params_file(bad, "/fusion")
    bad.write_text("/**:\n  ros__parameters:\n    a:\n")
    with pytest.raises(ConfigError, match="has no value"):
        load_params_file(bad, "/fusion")


def test_a_key_seen_first_is_applied_first_as_rcl_does(tmp_path, ros_domain_id):
    """Defect: a later file's ``/**`` overrode an earlier ``/**/propeller_sim`` in
    merged() (later block wins), while rcl keeps one entry per key in the order the keys
    first appear, a later block of a key updating its entry: wind_stack validated a 3 s
    scenario and the simulator node ran 6 s. merged() now gives what rcl gives a node."""
    import rclpy
    from rclpy.node import Node

    from wind_vector_estimator.config.loading import merged, read_params_files

    def file(name, text):
        path = tmp_path / name
        path.write_text(text)
        return path

    def block(key, value):
        return f"{key}:\n  ros__parameters:\n    duration: {value}\n"

    sim, anyone, sim_again, exact = (file("a.yaml", block("/**/propeller_sim", 6.0)),
                                     file("b.yaml", block("/**", 3.0)),
                                     file("c.yaml", block("/**/propeller_sim", 9.0)),
                                     file("d.yaml", block("/propeller_sim", 7.0)))
    both = file("e.yaml", "/**:\n  ros__parameters:\n    other: 1.0\n" +
                block("/**/propeller_sim", 6.0))

    def rcl(files):
        context = rclpy.Context()
        args = ["--ros-args"] + [a for f in files for a in ("--params-file", str(f))]
        rclpy.init(args=args, context=context)
        try:
            node = Node("propeller_sim", context=context, start_parameter_services=False,
                        enable_rosout=False)
            value = node.declare_parameter("duration", 0.0).value
            node.destroy_node()
        finally:
            rclpy.try_shutdown(context=context)
        return value

    cases = [[sim, anyone], [anyone, sim], [sim, anyone, sim_again], [exact, anyone],
             [anyone, exact, anyone], [both, anyone]]
    got = [merged(read_params_files(files), "/propeller_sim")["duration"] for files in cases]
    assert got == [rcl(files) for files in cases]
    assert got == [3.0, 6.0, 3.0, 3.0, 7.0, 6.0]  # the last: the overlay does not win
