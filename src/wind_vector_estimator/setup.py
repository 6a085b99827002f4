from glob import glob

from setuptools import find_packages, setup

PACKAGE = "wind_vector_estimator"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/data", glob("data/*")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="windvec maintainers",
    maintainer_email="windvec-maintainers@windvec.org",
    description="Sensorless wind vector estimation from motor current and encoder speed.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "observer_node = wind_vector_estimator.ros.nodes.observer:main",
            "fusion_node = wind_vector_estimator.ros.nodes.fusion:main",
            "wind_stack = wind_vector_estimator.cli.stack:main",
            "wind_replay = wind_vector_estimator.cli.replay:entry",
            "wind_calibrate = wind_vector_estimator.cli.calibrate:main",
            "wind_player = wind_vector_estimator.ros.nodes.player:main",
            "wind_world_node = wind_vector_estimator.ros.nodes.wind_world:main",
            "windvec_ping = wind_vector_estimator.cli.ping:main",
            "wind_observability = wind_vector_estimator.cli.observability:main",
        ],
        # Nodes by name, for wind_stack (see wind_vector_estimator.ros.runtime.components).
        "windvec.components": [
            "observer = wind_vector_estimator.ros.runtime.components:OBSERVER",
            "fusion = wind_vector_estimator.ros.runtime.components:FUSION",
            "wind_player = wind_vector_estimator.ros.runtime.components:PLAYER",
            "wind_world = wind_vector_estimator.ros.runtime.components:WIND_WORLD",
        ],
    },
)
