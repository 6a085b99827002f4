"""The simulator as a named component of the stack (entry point ``windvec.components``).

wind_stack finds it by name, so the estimator package never imports the simulator.
"""

from wind_vector_estimator.ros.runtime.components import Component

COMPONENT = Component(
    name="propeller_sim",
    node="propeller_sim.sim_node:PropellerSimNode",
    parameters="propeller_sim.params:sim_parameters",
    check="propeller_sim.params:check",
)
