"""The pure estimator: numpy/scipy only, time as float seconds, no ROS, no YAML.

Layers of the package, each importing only from the ones before it::

    core/      the method (propeller maps, rotor observer + inversion, fusion, calibration)
    config/    the parameter schema, params-file loading, core configs from parameters
    io/        motor logs and estimate files
    ros/       messages <-> numbers, parameter declaration, runtime, nodes
    cli/       command-line tools (wind_stack, wind_replay, report, converters)
    testing/   the node-graph test library

``core`` imports nothing outside ``core``.
"""
