"""The vehicle: the rotors' propulsion wrench on the body, and the air's drag force."""
