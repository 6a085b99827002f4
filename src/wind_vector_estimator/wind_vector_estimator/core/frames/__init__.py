"""Frames: the vehicle's odometry and the wind over the ground (REP-103/105)."""
