from setuptools import find_packages, setup

PACKAGE = "propeller_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="windvec maintainers",
    maintainer_email="windvec-maintainers@windvec.org",
    description="Plant, sensor models and simulator node of the two-rotor test stand.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "propeller_sim_node = propeller_sim.sim_node:main",
        ],
        # The simulator by name, for wind_stack (wind_vector_estimator.ros.runtime.components).
        "windvec.components": [
            "propeller_sim = propeller_sim.component:COMPONENT",
        ],
    },
)
