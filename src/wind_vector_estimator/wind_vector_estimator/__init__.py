"""Sensorless wind vector estimation for multi-directional-propeller drones."""
