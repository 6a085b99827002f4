"""One rotor: counter-torque observer (eqs. 13-15), inflow inversion (eqs. 16-17), input
gate, and the stamp-driven estimator that combines them."""
